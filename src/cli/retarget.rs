//! `signmotion retarget INPUT`: a demonstration (native JSON or mocap CSV) in, the result document out,
//! or (`--format`) an output a robot can run.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use signmotion_core::demo::Demonstration;
use signmotion_core::export::ros::Selection;
use signmotion_core::export::{self, sample, Trajectory};
use signmotion_core::retarget::{retarget, Method, Observer, Options, Progress};
use signmotion_core::robot::Robot;

use crate::export::ExportFormat;

#[derive(Debug, Args)]
pub struct RetargetArgs {
    /// The demonstration: `.json` (signmotion.demonstration/v1), `.csv` (mocap layout) or `.pose`
    /// (MediaPipe Holistic poses in the pose-format binary format).
    pub input: PathBuf,
    /// Robot model.
    #[arg(long, default_value = "yumi-inspire")]
    pub robot: String,
    /// Retargeting method: dmp, pure-ik, position-scaling, affine.
    #[arg(long, default_value = "dmp")]
    pub method: Method,
    /// Number of path points the demonstration is resampled to.
    #[arg(long)]
    pub points: Option<usize>,
    #[command(flatten)]
    pub read: crate::input::InputOptions,
    /// Options as a JSON file (fields of the retarget options; command-line flags override it).
    #[arg(long)]
    pub options: Option<PathBuf>,
    /// Where to write the result (default: standard output).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// What to write: json (the result document; with --sample-rate the samples), csv (the path points;
    /// with --sample-rate the samples with velocities and accelerations), joint-trajectory,
    /// joint-trajectory-yaml (ROS 2 trajectory_msgs/JointTrajectory), rapid (a zip of the YuMi
    /// arm tasks' RAPID modules), inspire, inspire-csv (the hands' actuator targets, 0-1000).
    #[arg(long, default_value = "json", value_parser = clap::builder::PossibleValuesParser::new(crate::export::ExportFormat::NAMES))]
    pub format: String,
    /// Sampling rate (Hz, 1-1000) of the robot formats; default 100 (25 for rapid). (`--rate` is
    /// the input's, a mocap CSV's rate.)
    #[arg(long = "sample-rate")]
    pub sample_rate: Option<f64>,
    /// Joints of the joint-trajectory formats: all (one message), split (one per arm and hand),
    /// left_arm, right_arm, left_hand, right_hand.
    #[arg(long, default_value = "all")]
    pub group: String,
}

/// Prints progress on one terminal line.
struct TerminalProgress {
    tty: bool,
}

impl Observer for TerminalProgress {
    fn progress(&mut self, p: &Progress) {
        if self.tty {
            eprint!(
                "\r\x1b[Kround {} · {:?} · iteration {} · cost {:.6}",
                p.round, p.stage, p.iteration, p.cost
            );
        }
    }
}

/// Reads a demonstration from a file in any supported format, chosen by the extension: `.json`
/// (signmotion.demonstration/v1), `.csv` (mocap layout), `.pose` (MediaPipe Holistic, pose-format),
/// with the input options ([`super::input::load`]).
pub fn load_demonstration(path: &Path, read: &crate::input::InputOptions) -> Result<Demonstration> {
    super::input::load(path, read)
        .map(|(demo, _)| demo)
        .map_err(anyhow::Error::msg)
}

pub fn run(args: RetargetArgs) -> Result<()> {
    let format = ExportFormat::from_name(&args.format)
        .ok_or_else(|| anyhow::anyhow!("--format {}: unknown format", args.format))?;
    if let Some(rate) = args.sample_rate {
        sample::check_rate(rate).map_err(|e| anyhow::anyhow!("--sample-{e}"))?;
    }
    let selection = Selection::from_name(&args.group).map_err(|e| anyhow::anyhow!("--{e}"))?;
    let robot = Robot::builtin(&args.robot).with_context(|| format!("--robot {}", args.robot))?;
    let mut options = match &args.options {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            serde_json::from_str::<Options>(&text)
                .with_context(|| format!("{}: invalid options", p.display()))?
        }
        None => Options::default(),
    };
    options.method = args.method;
    if let Some(n) = args.points {
        options.points = n;
    }
    options.max_frames = args.read.max_frames;
    options.strict = args.read.strict;
    let demo = load_demonstration(&args.input, &args.read)?;
    let tty = std::io::stderr().is_terminal();
    let mut observer = TerminalProgress { tty };
    // The error already names its cause; drop the source chain so it is not printed twice.
    let outcome =
        retarget(&robot, &demo, &options, &mut observer).map_err(|e| anyhow::anyhow!("{e}"))?;
    if tty {
        eprintln!();
    }
    let f = &outcome.feasibility;
    eprintln!(
        "{:?}: {} rounds, min distance {:.4} m ({} / {}), colliding segments {}, within limits {}",
        outcome.status,
        outcome.rounds_used,
        f.min_distance,
        f.min_distance_pair[0],
        f.min_distance_pair[1],
        f.colliding_segments,
        f.within_position_limits
    );
    for w in &outcome.warnings {
        eprintln!("warning ({}): {}", w.code.as_str(), w.message);
    }
    let bytes = match (format, args.sample_rate) {
        (ExportFormat::Json, None) => (serde_json::to_string_pretty(&outcome)? + "\n").into_bytes(),
        (ExportFormat::Csv, None) => export::csv::path_points(&Trajectory {
            joint_names: outcome.joint_names.clone(),
            times: outcome.times.clone(),
            positions: outcome.positions.clone(),
        })
        .into_bytes(),
        _ => {
            let traj = Trajectory {
                joint_names: outcome.joint_names.clone(),
                times: outcome.times.clone(),
                positions: outcome.positions.clone(),
            };
            let label = format!(
                "{}, method {}",
                args.input.display(),
                outcome.method.as_str()
            );
            let out =
                crate::export::render(&robot, &traj, format, args.sample_rate, selection, &label)
                    .map_err(|e| anyhow::anyhow!("--format {}: {e}", args.format))?;
            eprintln!(
                "{}: {} Hz, time scale {} (1: the trajectory's own timing)",
                args.format, out.rate, out.time_scale
            );
            out.body
        }
    };
    match &args.output {
        Some(p) => std::fs::write(p, bytes).with_context(|| format!("writing {}", p.display()))?,
        None => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            out.write_all(&bytes)?;
            out.flush()?;
        }
    }
    Ok(())
}
