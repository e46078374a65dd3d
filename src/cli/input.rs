//! The loader every command that reads a demonstration file shares (`import`, `retarget`,
//! `evaluate`), with the input options of [`crate::input`].

use std::path::Path;

use signmotion_core::demo::mocap::import_csv;
use signmotion_core::demo::validate::{parse_json, validate};
use signmotion_core::demo::Demonstration;
use signmotion_core::pose::{import_pose_with_report, PoseImportOptions};

use crate::input::Files;
use crate::input::InputOptions;

/// Reads, converts and validates the demonstration in `path` (by its extension), with a one-line
/// summary of what was read.
pub fn load(path: &Path, args: &InputOptions) -> Result<(Demonstration, String), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let text = || {
        std::str::from_utf8(&bytes).map_err(|e| format!("{}: not UTF-8 text: {e}", path.display()))
    };
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let limits = args.validation_limits();
    let at = |e: signmotion_core::demo::validate::DemoError| format!("{}: {e}", path.display());
    let stem = || path.file_stem().map(|s| s.to_string_lossy().into_owned());
    let (demo, mut summary) = match ext.as_str() {
        "csv" => {
            let mut opts = args
                .mocap_options(Files::Allowed)
                .map_err(|e| format!("--{}: {}", e.option.replace('_', "-"), e.message))?;
            opts.name = opts.name.or_else(stem);
            let imp = import_csv(text()?, &opts).map_err(at)?;
            let demo = imp.validate(&limits).map_err(at)?;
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
            (demo, summary)
        }
        "json" => {
            let demo = validate(&parse_json(text()?).map_err(at)?, &limits).map_err(at)?;
            let summary = format!("{} frames", demo.frames.len());
            (demo, summary)
        }
        "pose" => {
            if args.mirror {
                return Err("--mirror applies to one-armed mocap CSV files, not to .pose clips".into());
            }
            let opts = PoseImportOptions {
                name: args.name.clone().or_else(stem),
                ..PoseImportOptions::default()
            };
            let (demo, report) = import_pose_with_report(&bytes, &opts)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            let demo = validate(&demo, &limits).map_err(at)?;
            let summary = format!(
                "{} frames at {} fps, hands seen in {}/{} frames (left/right)",
                demo.frames.len(),
                report.fps,
                report.hand_seen_frames[0],
                report.hand_seen_frames[1]
            );
            (demo, summary)
        }
        _ => return Err(format!(
            "{}: unsupported input type {ext:?}; import reads .csv (mocap), .json (demonstration) and .pose (MediaPipe Holistic)",
            path.display()
        )),
    };
    for w in &demo.warnings {
        summary += &format!("\n  warning ({}): {}", w.code.as_str(), w.message);
    }
    Ok((demo, summary))
}
