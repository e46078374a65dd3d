//! The input options, defined once: how a demonstration file is read. The command line's
//! `import`, `retarget` and `evaluate` flatten [`InputOptions`] as flags (`--hand-offset`), and the
//! upload `POST /v1/demonstrations` takes the very same struct as query parameters
//! (`?hand_offset=`); both turn it into the core's options with [`InputOptions::mocap_options`]
//! and [`InputOptions::validation_limits`], so a value means the same in both places.

use serde::Deserialize;
use signmotion_core::demo::mocap::{HandOffset, MocapOptions};
use signmotion_core::demo::validate::ValidationLimits;
use signmotion_core::demo::{DemoFrame, GloveCalibration};

/// How to read a demonstration. Options that concern one format only say which.
#[derive(Debug, Clone, PartialEq, clap::Args, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InputOptions {
    /// Name of the demonstration (default: the file's stem on the command line, none in an upload).
    #[arg(long)]
    pub name: Option<String>,
    /// Mocap CSV: build the missing arm of a one-armed file by mirroring the recorded one through
    /// the sagittal plane (y -> -y).
    #[arg(long)]
    pub mirror: bool,
    /// Mocap CSV: the rigid body's hand-frame offset: `estimate` (from the forearm direction;
    /// where that is ill conditioned, the default with a warning), `identity`, or a quaternion
    /// `w,x,y,z` (R_canonical = R_body * R_offset).
    #[arg(long, default_value = DEFAULT_HAND_OFFSET)]
    pub hand_offset: String,
    /// Mocap CSV: sampling rate (Hz) of a file without a `t` column.
    #[arg(long = "rate-hz", visible_alias = "rate", default_value_t = DEFAULT_RATE_HZ)]
    #[serde(alias = "rate")]
    pub rate_hz: f64,
    /// Mocap CSV: the frame the positions are in: `robot_base` or `torso`.
    #[arg(long, default_value = DEFAULT_FRAME)]
    pub frame: String,
    /// Mocap CSV: read R00..R22 column-major instead of row-major.
    #[arg(long)]
    pub column_major: bool,
    /// Mocap CSV with glove columns: the glove angles' ranges, as JSON `{"min": [...], "max":
    /// [...]}` (on the command line also the path of a file holding it).
    #[arg(long)]
    pub glove_calibration: Option<String>,
    /// Largest number of frames accepted.
    #[arg(long, default_value_t = DEFAULT_MAX_FRAMES)]
    pub max_frames: usize,
    /// Refuse the input where an estimate is ill conditioned (the hand-frame offset, an estimated
    /// upper arm that wanders) instead of using the documented default with a warning.
    #[arg(long)]
    pub strict: bool,
}

const DEFAULT_HAND_OFFSET: &str = "estimate";
const DEFAULT_RATE_HZ: f64 = 30.0;
const DEFAULT_FRAME: &str = "robot_base";
const DEFAULT_MAX_FRAMES: usize = 20_000;

impl Default for InputOptions {
    fn default() -> Self {
        InputOptions {
            name: None,
            mirror: false,
            hand_offset: DEFAULT_HAND_OFFSET.into(),
            rate_hz: DEFAULT_RATE_HZ,
            frame: DEFAULT_FRAME.into(),
            column_major: false,
            glove_calibration: None,
            max_frames: DEFAULT_MAX_FRAMES,
            strict: false,
        }
    }
}

/// An input option with a bad value: which option, and what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{option}: {message}")]
pub struct InputError {
    /// The option's name as a query parameter (`hand_offset`).
    pub option: &'static str,
    pub message: String,
}

/// Where a glove calibration may come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Files {
    /// Inline JSON or the path of a file (the command line).
    Allowed,
    /// Inline JSON only (an upload must not name the server's files).
    Refused,
}

impl InputOptions {
    /// The mocap importer's options.
    pub fn mocap_options(&self, files: Files) -> Result<MocapOptions, InputError> {
        let hand_offset: HandOffset = self.hand_offset.parse().map_err(|m| InputError {
            option: "hand_offset",
            message: m,
        })?;
        let frame = match self.frame.as_str() {
            "robot_base" | "robot-base" => DemoFrame::RobotBase,
            "torso" => DemoFrame::Torso,
            f => {
                return Err(InputError {
                    option: "frame",
                    message: format!("expected robot_base or torso, got {f:?}"),
                })
            }
        };
        Ok(MocapOptions {
            rate_hz: self.rate_hz,
            mirror: self.mirror,
            hand_offset,
            frame,
            rotation_column_major: self.column_major,
            glove_calibration: self.glove_calibration(files)?,
            name: self.name.clone(),
            strict: self.strict,
            ..MocapOptions::default()
        })
    }

    /// Checks every option against its bounds, whatever the format it will read (an upload's query
    /// parameters are checked even where a JSON body makes them moot, as `openapi.yaml` states
    /// them): the hand offset, the frame, the glove calibration parse, the rate is in [0.1, 10000]
    /// Hz and the frame limit in [2, 1000000].
    pub fn check(&self, files: Files) -> Result<(), InputError> {
        let opts = self.mocap_options(files)?;
        if let HandOffset::Given(q) = opts.hand_offset {
            if q.iter().any(|v| !v.is_finite()) {
                return Err(InputError {
                    option: "hand_offset",
                    message: format!(
                        "a quaternion's numbers are finite; got {:?}",
                        self.hand_offset
                    ),
                });
            }
        }
        if !(self.rate_hz.is_finite() && (0.1..=10_000.0).contains(&self.rate_hz)) {
            return Err(InputError {
                option: "rate_hz",
                message: format!(
                    "must be a sampling rate in [0.1, 10000] Hz, got {}",
                    self.rate_hz
                ),
            });
        }
        let max = signmotion_core::retarget::MAX_FRAMES;
        if !(2..=max).contains(&self.max_frames) {
            return Err(InputError {
                option: "max_frames",
                message: format!("must be in 2..={max}, got {}", self.max_frames),
            });
        }
        Ok(())
    }

    /// The validation's limits: the frame limit and the strictness.
    pub fn validation_limits(&self) -> ValidationLimits {
        ValidationLimits {
            max_frames: self.max_frames,
            strict: self.strict,
            ..ValidationLimits::default()
        }
    }

    fn glove_calibration(&self, files: Files) -> Result<Option<GloveCalibration>, InputError> {
        let Some(v) = &self.glove_calibration else {
            return Ok(None);
        };
        let err = |message: String| InputError {
            option: "glove_calibration",
            message,
        };
        let text = if v.trim_start().starts_with('{') {
            v.clone()
        } else if files == Files::Allowed {
            std::fs::read_to_string(v).map_err(|e| err(format!("{v}: {e}")))?
        } else {
            return Err(err(
                "expected the calibration itself as JSON {\"min\": [...], \"max\": [...]}".into(),
            ));
        };
        serde_json::from_str(&text).map(Some).map_err(|e| {
            err(format!(
                "not a calibration {{\"min\": [...], \"max\": [...]}}: {e}"
            ))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        input: InputOptions,
    }

    /// The command line's defaults and the upload's are one set.
    #[test]
    fn flags_and_query_parameters_share_their_defaults() {
        let from_flags = Cli::try_parse_from(["x"]).unwrap().input;
        let from_query: InputOptions = serde_json::from_str("{}").unwrap();
        assert_eq!(from_flags, InputOptions::default());
        assert_eq!(from_query, InputOptions::default());
    }

    #[test]
    fn an_upload_cannot_name_a_file_for_the_glove_calibration() {
        let o = InputOptions {
            glove_calibration: Some("/etc/passwd".into()),
            ..InputOptions::default()
        };
        let e = o.mocap_options(Files::Refused).unwrap_err();
        assert_eq!(e.option, "glove_calibration");
        let o = InputOptions {
            glove_calibration: Some(r#"{"min": [0, 0], "max": [1, 2]}"#.into()),
            ..InputOptions::default()
        };
        let cal = o
            .mocap_options(Files::Refused)
            .unwrap()
            .glove_calibration
            .unwrap();
        assert_eq!(cal.max, vec![1.0, 2.0]);
    }
}
