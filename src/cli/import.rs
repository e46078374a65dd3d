//! `signmotion import INPUT [-o demo.json] [--mirror] [--hand-offset ...]`: converts a supported input
//! (a mocap CSV, a `.pose` clip, or a demonstration JSON to normalise) into a validated demonstration JSON document.

use std::path::PathBuf;
use std::process::ExitCode;

use signmotion_core::demo::mocap::{import_csv, HandOffset, MocapOptions};
use signmotion_core::demo::validate::{parse_json, validate, ValidationLimits};
use signmotion_core::demo::{DemoFrame, Demonstration, GloveCalibration};
use signmotion_core::pose::{import_pose_with_report, PoseImportOptions};

/// Arguments of `import`.
#[derive(Debug, clap::Args)]
pub struct ImportArgs {
    /// Input: a mocap CSV (`.csv`), a MediaPipe Holistic clip (`.pose`) or a demonstration JSON
    /// (`.json`, validated and normalised).
    pub input: PathBuf,
    /// Output file (default: standard output).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Build the missing arm by mirroring the recorded one through the sagittal plane (y -> -y).
    #[arg(long)]
    pub mirror: bool,
    /// Hand-frame offset of the mocap rigid body: `estimate` (from the forearm direction),
    /// `identity`, or a quaternion `w,x,y,z` (R_canonical = R_body * R_offset).
    #[arg(long, default_value = "estimate")]
    pub hand_offset: String,
    /// Sampling rate (Hz) of a CSV without a `t` column.
    #[arg(long, default_value_t = 30.0)]
    pub rate: f64,
    /// The frame the CSV's positions are in: `robot-base` or `torso`.
    #[arg(long, default_value = "robot-base")]
    pub frame: String,
    /// Read the CSV's R00..R22 column-major instead of row-major.
    #[arg(long)]
    pub column_major: bool,
    /// JSON file `{"min": [...], "max": [...]}` with the glove angles' ranges (CSV glove columns).
    #[arg(long)]
    pub glove_calibration: Option<PathBuf>,
    /// Largest number of frames accepted.
    #[arg(long, default_value_t = 20_000)]
    pub max_frames: usize,
}

fn parse_offset(s: &str) -> Result<HandOffset, String> {
    match s {
        "estimate" => Ok(HandOffset::Estimate),
        "identity" => Ok(HandOffset::Identity),
        _ => {
            let v: Vec<f64> = s
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    format!("--hand-offset: expected estimate, identity or w,x,y,z; got {s:?}")
                })?;
            let q: [f64; 4] = v.try_into().map_err(|_| {
                format!("--hand-offset: a quaternion has 4 numbers w,x,y,z; got {s:?}")
            })?;
            Ok(HandOffset::Given(q))
        }
    }
}

fn convert(args: &ImportArgs) -> Result<(Demonstration, String), String> {
    let bytes = std::fs::read(&args.input).map_err(|e| format!("{}: {e}", args.input.display()))?;
    let text = || {
        std::str::from_utf8(&bytes)
            .map_err(|e| format!("{}: not UTF-8 text: {e}", args.input.display()))
    };
    let ext = args
        .input
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let limits = ValidationLimits {
        max_frames: args.max_frames,
        ..Default::default()
    };
    let at =
        |e: signmotion_core::demo::validate::DemoError| format!("{}: {e}", args.input.display());
    match ext.as_str() {
        "csv" => {
            let frame = match args.frame.as_str() {
                "robot-base" | "robot_base" => DemoFrame::RobotBase,
                "torso" => DemoFrame::Torso,
                f => return Err(format!("--frame: expected robot-base or torso, got {f:?}")),
            };
            let glove_calibration = match &args.glove_calibration {
                Some(p) => {
                    let t = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
                    Some(
                        serde_json::from_str::<GloveCalibration>(&t)
                            .map_err(|e| format!("{}: {e}", p.display()))?,
                    )
                }
                None => None,
            };
            let opts = MocapOptions {
                rate_hz: args.rate,
                mirror: args.mirror,
                hand_offset: parse_offset(&args.hand_offset)?,
                frame,
                rotation_column_major: args.column_major,
                glove_calibration,
                name: args.input.file_stem().map(|s| s.to_string_lossy().into_owned()),
                ..Default::default()
            };
            let imp = import_csv(text()?, &opts).map_err(at)?;
            let demo = validate(&imp.demo, &limits).map_err(at)?;
            let mut summary = format!("{} frames", demo.frames.len());
            if let Some(side) = imp.mirrored {
                summary += &format!(", {side:?} arm mirrored");
            }
            for (name, q, s) in [("left", imp.hand_offsets[0], imp.offset_spread[0]), ("right", imp.hand_offsets[1], imp.offset_spread[1])] {
                if let Some(q) = q {
                    summary += &format!(", {name} hand offset [{:.4}, {:.4}, {:.4}, {:.4}]", q[0], q[1], q[2], q[3]);
                    if let Some(s) = s {
                        summary += &format!(" (forearm spread {:.1} deg)", s.to_degrees());
                    }
                }
            }
            Ok((demo, summary))
        }
        "json" => {
            let demo = validate(&parse_json(text()?).map_err(at)?, &limits).map_err(at)?;
            let summary = format!("{} frames", demo.frames.len());
            Ok((demo, summary))
        }
        "pose" => {
            if args.mirror {
                return Err("--mirror applies to one-armed mocap CSV files, not to .pose clips".into());
            }
            let opts = PoseImportOptions {
                name: args.input.file_stem().map(|s| s.to_string_lossy().into_owned()),
                ..PoseImportOptions::default()
            };
            let (demo, report) = import_pose_with_report(&bytes, &opts)
                .map_err(|e| format!("{}: {e}", args.input.display()))?;
            let demo = validate(&demo, &limits).map_err(at)?;
            let mut summary = format!(
                "{} frames at {} fps, hands seen in {}/{} frames (left/right)",
                demo.frames.len(),
                report.fps,
                report.hand_seen_frames[0],
                report.hand_seen_frames[1]
            );
            for note in &report.notes {
                summary += &format!("\n  note: {note}");
            }
            Ok((demo, summary))
        }
        _ => Err(format!(
            "{}: unsupported input type {ext:?}; import reads .csv (mocap), .json (demonstration) and .pose (MediaPipe Holistic)",
            args.input.display()
        )),
    }
}

/// Runs `import`.
pub fn run(args: &ImportArgs) -> ExitCode {
    let (demo, summary) = match convert(args) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let json = match serde_json::to_string_pretty(&demo) {
        Ok(j) => j + "\n",
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    match &args.output {
        Some(p) => {
            if let Err(e) = std::fs::write(p, json) {
                eprintln!("error: {}: {e}", p.display());
                return ExitCode::FAILURE;
            }
            eprintln!("{}: {summary} -> {}", args.input.display(), p.display());
        }
        None => print!("{json}"),
    }
    ExitCode::SUCCESS
}
