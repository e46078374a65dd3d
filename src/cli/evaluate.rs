//! `signmotion evaluate INPUT... [--methods dmp,pure-ik,position-scaling,affine] [--ablation]
//! [--format markdown|json] [--mirror]`: retargets every input with every method and prints the
//! paper's two tables (success rate per method; Fréchet distances per input and method, the best
//! value marked) and a third, the deviation from the human (wrist position and orientation, elbow
//! direction; mean and max) with the rounds used; or one JSON record per (input, method) with the
//! metrics and the time taken.
//!
//! `--ablation` compares variants of `dmp` instead of the methods (see [`VARIANTS`]): where the
//! collision is handled (step 1 alone, the paper's loop of steps 2-3) changes how close the motion
//! stays to the human's. `--reach` (on with `--ablation`) adds a fourth table: per input, at how
//! many path points the robot can reach the human's wrist poses at all ([`wrist_reach`]), each
//! result's wrist error at those points, and by how much the robot falls short at the others.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, ValueEnum};
use serde::Serialize;
use signmotion_core::metrics::Similarity;
use signmotion_core::optim::track::ElbowTerm;
use signmotion_core::retarget::reach::{wrist_reach, Reach};
use signmotion_core::retarget::{
    retarget, ArmTrajectories, Feasibility, Method, NoObserver, Options, Status,
};
use signmotion_core::robot::Robot;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Markdown,
    Json,
}

#[derive(Debug, Args)]
pub struct EvaluateArgs {
    /// Demonstrations (any format `retarget` accepts: .json, .csv, .pose).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Methods to compare, comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "dmp,pure-ik,position-scaling,affine"
    )]
    pub methods: Vec<Method>,
    #[arg(long, value_enum, default_value = "markdown")]
    pub format: Format,
    #[command(flatten)]
    pub read: crate::input::InputOptions,
    /// Robot model.
    #[arg(long, default_value = "yumi-inspire")]
    pub robot: String,
    /// Number of path points.
    #[arg(long, default_value_t = 50)]
    pub points: usize,
    /// Compare the variants of `dmp` (defaults; collision handled by step 1 alone; the paper's
    /// loop doing the moving; the elbow's position instead of its direction; without the hands'
    /// relative placement; the former, smoothed defaults) instead of the methods.
    #[arg(long)]
    pub ablation: bool,
    /// Also measure, per input, where the robot can reach the human's wrist poses at all
    /// (per-point IK clear of self-collision; about one retarget's time) and give each result's
    /// wrist error where they are reachable. On with `--ablation`.
    #[arg(long)]
    pub reach: bool,
}

/// Where the robot reaches the human's wrists ([`wrist_reach`]), and a result's wrist error there.
#[derive(Debug, Clone, Serialize)]
pub struct ReachSummary {
    /// Path points at which both wrist poses are reachable, of `points`.
    pub reachable_points: usize,
    pub points: usize,
    /// The result's wrist position error against the human at the reachable points, both arms
    /// pooled (m); `None` when no point is reachable.
    pub wrist_mean_where_reachable: Option<f64>,
    pub wrist_max_where_reachable: Option<f64>,
    /// At the other points, how far the closest reachable wrist lies from the human's (m; the
    /// farther arm's) and the angle (rad): by how much the robot cannot reach.
    pub shortfall_mean: Option<f64>,
    pub shortfall_max: Option<f64>,
    pub shortfall_angle_max: Option<f64>,
}

impl ReachSummary {
    fn of(reach: &Reach, achieved: &ArmTrajectories, human: &ArmTrajectories) -> ReachSummary {
        let d = signmotion_core::metrics::euclidean;
        let n = reach
            .position
            .len()
            .min(achieved.lw.len())
            .min(human.lw.len());
        let (mut errs, mut short, mut short_angle) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..n {
            if reach.reachable(k) {
                errs.push(d(&achieved.lw[k], &human.lw[k]));
                errs.push(d(&achieved.rw[k], &human.rw[k]));
            } else {
                short.push(reach.position[k][0].max(reach.position[k][1]));
                short_angle.push(reach.angle[k][0].max(reach.angle[k][1]));
            }
        }
        let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
        let max = |v: &[f64]| v.iter().copied().reduce(f64::max);
        ReachSummary {
            reachable_points: (0..n).filter(|&k| reach.reachable(k)).count(),
            points: n,
            wrist_mean_where_reachable: mean(&errs),
            wrist_max_where_reachable: max(&errs),
            shortfall_mean: mean(&short),
            shortfall_max: max(&short),
            shortfall_angle_max: max(&short_angle),
        }
    }
}

/// A variant of `dmp`: its label, and what it changes in the default options.
pub type Variant = (&'static str, fn(&mut Options));

/// The variants of `dmp` that `--ablation` compares.
pub const VARIANTS: [Variant; 6] = [
    ("dmp", |_| {}),
    // Collision handled in step 1 only: one round, whose dense passes raise the collision weight
    // until the trajectory is free (or the passes are spent).
    ("dmp/step-1-only", |o| o.max_rounds = 1),
    // The paper's loop doing the moving: one dense pass per round, so a collision left by step 1
    // is for steps 2 and 3 (the DMPs' starts and goals) to resolve in the next rounds.
    ("dmp/paper-loop", |o| o.joint.dense_passes = 1),
    // The elbow's position tracked instead of its direction (at the former default weight).
    ("dmp/elbow-position", |o| {
        o.joint.elbow_term = ElbowTerm::Position;
        o.joint.elbow = 0.1;
    }),
    // Each wrist on its own, the hands' relative placement not tracked.
    ("dmp/no-lrw", |o| o.joint.relative_wrists = 0.0),
    // The former defaults (until #15): the elbow's position at 0.1, smoothness 0.3, no relative
    // placement, four dense passes; the smoothing outweighed the wrists' tracking.
    ("dmp/smoothed", |o| {
        o.joint.elbow_term = ElbowTerm::Position;
        o.joint.elbow = 0.1;
        o.joint.smoothness = 0.3;
        o.joint.relative_wrists = 0.0;
        o.joint.dense_passes = 4;
    }),
];

/// One (input, method) result.
#[derive(Debug, Clone, Serialize)]
pub struct Record {
    pub input: String,
    pub method: Method,
    /// The method's name, or the `dmp` variant's under `--ablation`.
    pub label: String,
    /// Rounds of the three-step loop used (1 for the baselines).
    pub rounds: Option<usize>,
    /// `None` when the run failed with an error (then `error` says why).
    pub status: Option<Status>,
    pub feasible: bool,
    pub feasibility: Option<Feasibility>,
    pub similarity: Option<Similarity>,
    /// Wall-clock time of `retarget()` (ms).
    pub time_ms: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// With `--reach`: where the robot reaches the human's wrists, and this result's error there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reach: Option<ReachSummary>,
}

pub fn run(args: EvaluateArgs) -> ExitCode {
    let robot = match Robot::builtin(&args.robot) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: robot {:?}: {e}", args.robot);
            return ExitCode::from(2);
        }
    };
    let mut records = Vec::new();
    let with_reach = args.reach || args.ablation;
    for path in &args.inputs {
        // The input's reach, measured once (every method sees the same pre-processed human).
        let mut reach: Option<Reach> = None;
        let demo = match super::retarget::load_demonstration(path, &args.read) {
            Ok(d) => d,
            Err(e) => {
                eprintln!("error: {}: {e:#}", path.display());
                return ExitCode::from(2);
            }
        };
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let runs: Vec<(String, Options)> = if args.ablation {
            VARIANTS
                .iter()
                .map(|(label, change)| {
                    let mut o = Options {
                        method: Method::Dmp,
                        ..Options::default()
                    };
                    change(&mut o);
                    (label.to_string(), o)
                })
                .collect()
        } else {
            args.methods
                .iter()
                .map(|&method| {
                    let o = Options {
                        method,
                        ..Options::default()
                    };
                    (method.as_str().to_string(), o)
                })
                .collect()
        };
        for (label, options) in runs {
            let options = Options {
                points: args.points,
                max_frames: args.read.max_frames,
                strict: args.read.strict,
                ..options
            };
            let method = options.method;
            let started = Instant::now();
            let result = retarget(&robot, &demo, &options, &mut NoObserver);
            let time_ms = started.elapsed().as_secs_f64() * 1e3;
            let summary = match &result {
                Ok(o) if with_reach => {
                    let r = reach.get_or_insert_with(|| {
                        wrist_reach(&robot, &o.human, options.safety_margin)
                    });
                    Some(ReachSummary::of(r, &o.achieved, &o.human))
                }
                _ => None,
            };
            records.push(match result {
                Ok(outcome) => Record {
                    reach: summary,
                    input: name.clone(),
                    method,
                    label: label.clone(),
                    rounds: Some(outcome.rounds_used),
                    status: Some(outcome.status),
                    feasible: outcome.feasibility.feasible,
                    similarity: outcome
                        .similarity
                        .as_ref()
                        .and_then(|v| serde_json::from_value(v.clone()).ok()),
                    feasibility: Some(outcome.feasibility),
                    time_ms,
                    error: None,
                },
                Err(e) => Record {
                    input: name.clone(),
                    method,
                    label: label.clone(),
                    rounds: None,
                    status: None,
                    feasible: false,
                    feasibility: None,
                    similarity: None,
                    time_ms,
                    error: Some(e.to_string()),
                    reach: None,
                },
            });
            if args.format == Format::Markdown {
                eprintln!("{name} / {label}: {:.0} ms", time_ms);
            }
        }
    }
    match args.format {
        Format::Json => {
            for r in &records {
                println!("{}", serde_json::to_string(r).expect("records serialise"));
            }
        }
        Format::Markdown => print!("{}", render_markdown(&records)),
    }
    ExitCode::SUCCESS
}

/// The columns of the Fréchet table: (header, getter).
type Column = (&'static str, fn(&Similarity) -> f64);
const COLUMNS: [Column; 11] = [
    ("LW", |s| s.frechet.lw),
    ("RW", |s| s.frechet.rw),
    ("LE", |s| s.frechet.le),
    ("RE", |s| s.frechet.re),
    ("LRW", |s| s.frechet.lrw),
    ("LEW", |s| s.frechet.lew),
    ("REW", |s| s.frechet.rew),
    ("LWO", |s| s.frechet.lwo),
    ("RWO", |s| s.frechet.rwo),
    ("LWO eul", |s| s.frechet.lwo_euler),
    ("RWO eul", |s| s.frechet.rwo_euler),
];

/// The columns of the deviation table: (header, getter); positions in mm, angles in rad.
const DEVIATION: [Column; 6] = [
    ("wrist mean (mm)", |s| s.human.wrist_position_mean * 1e3),
    ("wrist max (mm)", |s| s.human.wrist_position_max * 1e3),
    ("wrist angle mean", |s| s.human.wrist_angle_mean),
    ("wrist angle max", |s| s.human.wrist_angle_max),
    ("elbow dir. mean", |s| s.human.elbow_direction_mean),
    ("elbow dir. max", |s| s.human.elbow_direction_max),
];

/// The tables as Markdown: success rate per method (or variant), Fréchet distances, deviation
/// from the human.
pub fn render_markdown(records: &[Record]) -> String {
    let mut methods: Vec<&str> = Vec::new();
    for r in records {
        if !methods.contains(&r.label.as_str()) {
            methods.push(&r.label);
        }
    }
    let mut out = String::new();
    out.push_str("Success rate (feasible under the dense check):\n\n|  |");
    for m in &methods {
        out.push_str(&format!(" {m} |"));
    }
    out.push_str("\n|---|");
    out.push_str(&"---|".repeat(methods.len()));
    out.push_str("\n| success rate |");
    for m in &methods {
        let of: Vec<&Record> = records.iter().filter(|r| r.label == *m).collect();
        let ok = of.iter().filter(|r| r.feasible).count();
        let pct = if of.is_empty() {
            0.0
        } else {
            100.0 * ok as f64 / of.len() as f64
        };
        out.push_str(&format!(" {pct:.1}% ({ok}/{}) |", of.len()));
    }
    out.push_str("\n| mean time (ms) |");
    for m in &methods {
        let of: Vec<f64> = records
            .iter()
            .filter(|r| r.label == *m)
            .map(|r| r.time_ms)
            .collect();
        let mean = of.iter().sum::<f64>() / of.len().max(1) as f64;
        out.push_str(&format!(" {mean:.0} |"));
    }
    out.push_str(
        "\n\nFréchet distances (LW..RE: curves min-max normalised per axis; LRW, LEW, REW: m; LWO, RWO: \
         geodesic angle, rad; \"eul\": the paper's XYZ Euler-angle figure, which wraps). Per input, the best \
         value among the feasible results is in bold.\n\n| input | method | feasible | time (ms) |",
    );
    for (h, _) in COLUMNS {
        out.push_str(&format!(" {h} |"));
    }
    out.push_str("\n|---|---|---|---|");
    out.push_str(&"---|".repeat(COLUMNS.len()));
    out.push('\n');
    let mut inputs: Vec<&str> = Vec::new();
    for r in records {
        if !inputs.contains(&r.input.as_str()) {
            inputs.push(&r.input);
        }
    }
    for input in inputs {
        let rows: Vec<&Record> = records.iter().filter(|r| r.input == input).collect();
        let best: Vec<Option<f64>> = COLUMNS
            .iter()
            .map(|(_, get)| {
                rows.iter()
                    .filter(|r| r.feasible)
                    .filter_map(|r| r.similarity.as_ref().map(get))
                    .fold(None, |acc: Option<f64>, v| {
                        Some(acc.map_or(v, |a| a.min(v)))
                    })
            })
            .collect();
        for r in rows {
            out.push_str(&format!(
                "| {} | {} | {} | {:.0} |",
                r.input,
                r.label,
                if r.error.is_some() {
                    "error"
                } else if r.feasible {
                    "yes"
                } else {
                    "no"
                },
                r.time_ms
            ));
            for (c, (_, get)) in COLUMNS.iter().enumerate() {
                match r.similarity.as_ref().map(get) {
                    Some(v) if r.feasible && best[c] == Some(v) => {
                        out.push_str(&format!(" **{v:.3}** |"))
                    }
                    Some(v) => out.push_str(&format!(" {v:.3} |")),
                    None => out.push_str(" - |"),
                }
            }
            out.push('\n');
        }
    }
    out.push_str(
        "\nDeviation from the human (the pre-processed demonstration, wrists translated by Eq. 4), \
         point by point over both arms: wrist position (mm), wrist orientation (geodesic angle, rad), \
         wrist-to-elbow direction (rad).\n\n| input | method | feasible | rounds |",
    );
    for (h, _) in DEVIATION {
        out.push_str(&format!(" {h} |"));
    }
    out.push_str("\n|---|---|---|---|");
    out.push_str(&"---|".repeat(DEVIATION.len()));
    out.push('\n');
    for r in records {
        out.push_str(&format!(
            "| {} | {} | {} | {} |",
            r.input,
            r.label,
            if r.feasible { "yes" } else { "no" },
            r.rounds.map_or("-".to_string(), |n| n.to_string())
        ));
        for (h, get) in DEVIATION {
            match r.similarity.as_ref().map(get) {
                Some(v) if h.contains("mm") => out.push_str(&format!(" {v:.1} |")),
                Some(v) => out.push_str(&format!(" {v:.3} |")),
                None => out.push_str(" - |"),
            }
        }
        out.push('\n');
    }
    if records.iter().any(|r| r.reach.is_some()) {
        out.push_str(
            "\nWhere the robot can reach the human's wrists (per path point, both wrist poses within \
             5 mm and 0.05 rad, found by IK on that point alone, clear of self-collision on the \
             meshes): the result's wrist error at those points (mm), and at the others by how much \
             the closest reachable wrist falls short (mm, the farther arm; angle in rad).\n\n\
             | input | method | reachable points | wrist mean where reachable | wrist max where reachable | shortfall mean | shortfall max | shortfall angle max |\n\
             |---|---|---|---|---|---|---|---|\n",
        );
        let mm = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.1}", v * 1e3));
        for r in records {
            let Some(x) = &r.reach else { continue };
            out.push_str(&format!(
                "| {} | {} | {}/{} | {} | {} | {} | {} | {} |\n",
                r.input,
                r.label,
                x.reachable_points,
                x.points,
                mm(x.wrist_mean_where_reachable),
                mm(x.wrist_max_where_reachable),
                mm(x.shortfall_mean),
                mm(x.shortfall_max),
                x.shortfall_angle_max
                    .map_or("-".to_string(), |v| format!("{v:.3}"))
            ));
        }
    }
    for r in records.iter().filter(|r| r.error.is_some()) {
        out.push_str(&format!(
            "\n{} / {}: {}",
            r.input,
            r.label,
            r.error.as_deref().unwrap_or("")
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use signmotion_core::metrics::{FrechetDistances, HumanDeviation, Smoothness, TrackingErrors};

    fn record(input: &str, method: Method, feasible: bool, lw: f64) -> Record {
        let f = FrechetDistances {
            lw,
            rw: 0.2,
            le: 0.3,
            re: 0.4,
            lrw: 0.05,
            lew: 0.06,
            rew: 0.07,
            lwo: 0.1,
            rwo: 0.1,
            lwo_euler: 0.1,
            rwo_euler: 6.1,
        };
        let t = TrackingErrors {
            wrist_position_mean: 0.0,
            wrist_position_max: 0.0,
            wrist_angle_mean: 0.0,
            wrist_angle_max: 0.0,
            elbow_mean: 0.0,
            elbow_max: 0.0,
        };
        Record {
            input: input.into(),
            method,
            label: method.as_str().to_string(),
            rounds: Some(1),
            status: Some(if feasible {
                Status::Feasible
            } else {
                Status::Infeasible
            }),
            feasible,
            feasibility: None,
            similarity: Some(Similarity {
                frechet: f,
                tracking: t,
                human: HumanDeviation {
                    wrist_position_mean: 0.0123,
                    wrist_position_max: 0.04,
                    wrist_angle_mean: 0.05,
                    wrist_angle_max: 0.2,
                    elbow_direction_mean: 0.3,
                    elbow_direction_max: 0.6,
                },
                smoothness: Smoothness {
                    mean_squared_jerk: 0.0,
                    mean_squared_jerk_per_point: 0.0,
                },
            }),
            time_ms: 12.0,
            error: None,
            reach: None,
        }
    }

    #[test]
    fn tables_count_successes_and_mark_the_best_feasible_value() {
        let records = vec![
            record("a", Method::Dmp, true, 0.30),
            // Smaller but infeasible: not marked (the paper compares feasible results only).
            record("a", Method::PureIk, false, 0.10),
            record("a", Method::Affine, true, 0.20),
            record("b", Method::Dmp, true, 0.50),
            record("b", Method::PureIk, false, 0.40),
            record("b", Method::Affine, false, 0.45),
        ];
        let md = render_markdown(&records);
        assert!(
            md.contains("| success rate | 100.0% (2/2) | 0.0% (0/2) | 50.0% (1/2) |"),
            "{md}"
        );
        let row = |input: &str, m: &str| {
            md.lines()
                .find(|l| l.starts_with(&format!("| {input} | {m} |")))
                .unwrap()
                .to_string()
        };
        assert!(row("a", "affine").contains("| **0.200** |"), "{md}");
        assert!(row("a", "pure-ik").contains("| 0.100 |"), "{md}");
        assert!(row("a", "dmp").contains("| 0.300 |"), "{md}");
        assert!(row("b", "dmp").contains("| **0.500** |"), "{md}");
        // Ties among feasible results are all marked.
        assert!(
            row("a", "dmp").contains("| **0.200** |")
                && row("a", "affine").contains("| **0.200** |")
        );
        // The deviation table: one row per record, millimetres and radians.
        let dev = md
            .split("Deviation from the human")
            .nth(1)
            .expect("a third table");
        assert_eq!(
            dev.lines()
                .filter(|l| l.starts_with("| a |") || l.starts_with("| b |"))
                .count(),
            6
        );
        assert!(
            dev.contains("| a | dmp | yes | 1 | 12.3 | 40.0 | 0.050 | 0.200 | 0.300 | 0.600 |"),
            "{dev}"
        );
        assert!(
            !md.contains("Where the robot can reach"),
            "no reach table without --reach"
        );
    }

    #[test]
    fn the_reach_table_gives_the_error_where_reachable_and_the_shortfall_elsewhere() {
        // Three points: the first two reachable, the third 30 mm short.
        let reach = Reach {
            position: vec![[0.001, 0.002], [0.0, 0.004], [0.030, 0.010]],
            angle: vec![[0.01, 0.0], [0.0, 0.02], [0.0, 0.07]],
            clear: vec![true, true, true],
        };
        let human = ArmTrajectories {
            lw: vec![[0.0; 3]; 3],
            rw: vec![[0.0; 3]; 3],
            le: vec![[0.0; 3]; 3],
            re: vec![[0.0; 3]; 3],
            lwo: vec![[1.0, 0.0, 0.0, 0.0]; 3],
            rwo: vec![[1.0, 0.0, 0.0, 0.0]; 3],
        };
        let mut achieved = human.clone();
        achieved.lw = vec![[0.010, 0.0, 0.0], [0.0, 0.020, 0.0], [0.5, 0.0, 0.0]];
        achieved.rw = vec![[0.0, 0.0, 0.030], [0.0; 3], [0.5, 0.0, 0.0]];
        let mut r = record("a", Method::Dmp, true, 0.3);
        r.reach = Some(ReachSummary::of(&reach, &achieved, &human));
        let md = render_markdown(&[r]);
        let table = md
            .split("Where the robot can reach")
            .nth(1)
            .expect("a reach table");
        // Where reachable: 10, 30, 20, 0 mm (the third point's 500 mm left out).
        assert!(
            table.contains("| a | dmp | 2/3 | 15.0 | 30.0 | 30.0 | 30.0 | 0.070 |"),
            "{table}"
        );
    }
}
