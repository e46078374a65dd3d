//! The input options every command that reads a demonstration file accepts (`import`,
//! `retarget`, `evaluate`), defined once, and the loader they share.

use std::path::Path;

use signmotion_core::demo::mocap::{import_csv, HandOffset, MocapOptions};
use signmotion_core::demo::validate::{parse_json, validate, ValidationLimits};
use signmotion_core::demo::{DemoFrame, Demonstration, GloveCalibration};
use signmotion_core::pose::{import_pose_with_report, PoseImportOptions};

/// How to read a demonstration file: a mocap CSV (`.csv`), a MediaPipe Holistic clip (`.pose`)
/// or a demonstration JSON (`.json`, validated and normalised).
#[derive(Debug, Clone, clap::Args)]
pub struct InputArgs {
    /// Build the missing arm of a one-armed mocap CSV by mirroring the recorded one through the
    /// sagittal plane (y -> -y).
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
    pub glove_calibration: Option<std::path::PathBuf>,
    /// Largest number of frames accepted.
    #[arg(long, default_value_t = 20_000)]
    pub max_frames: usize,
}

fn parse_offset(s: &str) -> Result<HandOffset, String> {
    s.parse().map_err(|e| format!("--hand-offset: {e}"))
}

/// Reads, converts and validates the demonstration in `path` (by its extension), with a one-line
/// summary of what was read.
pub fn load(path: &Path, args: &InputArgs) -> Result<(Demonstration, String), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let text = || {
        std::str::from_utf8(&bytes).map_err(|e| format!("{}: not UTF-8 text: {e}", path.display()))
    };
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let limits = ValidationLimits {
        max_frames: args.max_frames,
        ..Default::default()
    };
    let at = |e: signmotion_core::demo::validate::DemoError| format!("{}: {e}", path.display());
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
                name: path.file_stem().map(|s| s.to_string_lossy().into_owned()),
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
                name: path.file_stem().map(|s| s.to_string_lossy().into_owned()),
                ..PoseImportOptions::default()
            };
            let (demo, report) = import_pose_with_report(&bytes, &opts)
                .map_err(|e| format!("{}: {e}", path.display()))?;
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
            path.display()
        )),
    }
}
