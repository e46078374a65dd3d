//! The demonstration: the input of every retargeting method.
//!
//! Native JSON format (`signmotion.demonstration/v1`), also the HTTP API's body:
//!
//! ```json
//! {
//!   "format": "signmotion.demonstration/v1",
//!   "name": "circle",
//!   "frame": "torso",
//!   "frames": [
//!     { "t": 0.0,
//!       "left":  { "wrist": [x, y, z], "wrist_quat": [w, x, y, z], "elbow": [x, y, z] },
//!       "right": { "wrist": [x, y, z], "wrist_quat": [w, x, y, z], "elbow": [x, y, z] } }
//!   ]
//! }
//! ```
//!
//! Units are metres and seconds. Coordinate frames:
//! - `frame: "torso"` (default): the demonstrator's torso frame: origin midway between the shoulders,
//!   x forward (out of the chest), y to the demonstrator's left, z up. The robot configuration says
//!   where this frame sits in the robot's base frame; [`Demonstration::placement`] overrides it.
//! - `frame: "robot_base"`: already in the robot's base frame.
//!
//! The canonical hand frame (what `wrist_quat` rotates into the demonstration frame): origin at the
//! wrist, **x along the fingers** (wrist to middle-finger base), **z out of the back of the hand**, y
//! completing a right-handed frame (for a flat right hand, palm down, fingers forward, y points to the
//! thumb side... for the left hand to the little-finger side). Quaternions are `[w, x, y, z]`.
//!
//! Optional per arm: `shoulder` (estimated from the elbow sphere when absent), `glove` (data-glove joint
//! angles, with `glove_calibration` giving each angle's range, mapped by paper Eq. 8) or `hand`
//! (6 values in [0, 1], the closure of little, ring, middle, index, thumb bend, thumb rotation, as
//! produced by the video importer).
//!
//! `warnings` (optional): what the importers and the validation assumed or noticed, a list of
//! [`Warning`] `{code, message, path?, frames?}`; kept through validation and copied into every
//! result, so that a user always learns what a trajectory rests on.

pub mod mocap;
pub mod shoulder;
pub mod validate;

use serde::{Deserialize, Serialize};

/// Format tag of the native JSON document.
pub const FORMAT: &str = "signmotion.demonstration/v1";

/// A human demonstration of a sign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Demonstration {
    /// Format tag; must be [`FORMAT`] when present.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<String>,
    /// Human-readable name (gloss or file stem).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The frame the positions and orientations are expressed in.
    #[serde(default)]
    pub frame: DemoFrame,
    /// Where the torso frame sits in the robot's base frame; overrides the robot configuration's default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub placement: Option<Placement>,
    /// Body measurements, when known; estimated from the data otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<BodyMeasurements>,
    /// Range of each data-glove angle (paper Eq. 8), required when any frame has `glove` data.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub glove_calibration: Option<GloveCalibration>,
    /// Where the data came from (free text: "mocap", "mediapipe", "synthetic", ...).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// The samples, time increasing.
    pub frames: Vec<Frame>,
    /// What was assumed or noticed in reading the data (an estimate replaced by a default, an
    /// estimated length that wanders, frames filled in); carried into the result of every run.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<Warning>,
}

/// Something a user should know about how a demonstration was read: an estimate that was poorly
/// conditioned and what replaced it, an estimated quantity that wanders, data filled in.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Warning {
    /// What kind of warning (stable, for programs).
    pub code: WarningCode,
    /// What was assumed or noticed, for people.
    pub message: String,
    /// The field concerned (`frames[*].right.elbow`, `hand_offset`), when there is one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    /// First and last frame concerned (inclusive), when it is a stretch of the motion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frames: Option<[usize; 2]>,
}

/// The kinds of [`Warning`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WarningCode {
    /// The mocap hand-frame offset could not be estimated (the forearm direction in the hand
    /// body's frame varies too much); the documented default was used.
    HandOffsetDefault,
    /// The shoulder could not be fitted (the elbow barely moves, or moves in a plane); it was
    /// placed by the documented fallback.
    ShoulderFallback,
    /// The upper-arm length implied by the estimated shoulder wanders through the motion beyond
    /// the rigid-link tolerance (the shoulder moved, or the estimate is poor).
    UpperArmWanders,
    /// A video clip's hand was not tracked (never seen, or no hand component): no finger data,
    /// wrist orientation from the body's coarse points.
    HandNotTracked,
    /// A video clip's wrist orientation comes from the body's coarse hand points in some frames.
    OrientationFromBody,
    /// A video clip has no usable wrist orientation for an arm; identity was used.
    NoOrientation,
}

impl WarningCode {
    /// The code as it is serialised (`hand_offset_default`).
    pub fn as_str(self) -> &'static str {
        match self {
            WarningCode::HandOffsetDefault => "hand_offset_default",
            WarningCode::ShoulderFallback => "shoulder_fallback",
            WarningCode::UpperArmWanders => "upper_arm_wanders",
            WarningCode::HandNotTracked => "hand_not_tracked",
            WarningCode::OrientationFromBody => "orientation_from_body",
            WarningCode::NoOrientation => "no_orientation",
        }
    }
}

impl Warning {
    /// A warning not tied to a field or frames.
    pub fn new(code: WarningCode, message: impl Into<String>) -> Warning {
        Warning {
            code,
            message: message.into(),
            path: None,
            frames: None,
        }
    }

    /// The same warning, about the field `path`.
    pub fn at(mut self, path: impl Into<String>) -> Warning {
        self.path = Some(path.into());
        self
    }

    /// The same warning, about frames `first..=last`.
    pub fn in_frames(mut self, first: usize, last: usize) -> Warning {
        self.frames = Some([first, last]);
        self
    }
}

impl Demonstration {
    /// Adds `w` unless an equal warning is already there (reading the same data twice warns once).
    pub fn warn(&mut self, w: Warning) {
        if !self.warnings.contains(&w) {
            self.warnings.push(w);
        }
    }
}

/// Which frame a demonstration's data is in.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DemoFrame {
    /// The demonstrator's torso frame (see the module documentation).
    #[default]
    Torso,
    /// Already the robot's base frame.
    RobotBase,
}

/// A rigid placement of the torso frame in the robot's base frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    /// Torso origin in the robot's base frame (m).
    pub translation: [f64; 3],
    /// Torso orientation in the robot's base frame, `[w, x, y, z]`; identity when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<[f64; 4]>,
}

/// Optional body measurements of the demonstrator (m).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyMeasurements {
    /// Wrist to virtual hand tip (paper Eq. 4, L_H). Default 0.145 m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand_length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper_arm_length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub forearm_length: Option<f64>,
}

/// Range of every glove angle, in the glove's own units (paper Eq. 8: q_h,min and q_h,max).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GloveCalibration {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
}

/// One sample in time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Frame {
    /// Time (s), strictly increasing.
    pub t: f64,
    pub left: ArmSample,
    pub right: ArmSample,
}

/// One arm's state at one time: the paper's 9-variable arm model (Section III-A) plus extras.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSample {
    /// Wrist position (m).
    pub wrist: [f64; 3],
    /// Wrist orientation: canonical hand frame in the demonstration frame, `[w, x, y, z]`.
    pub wrist_quat: [f64; 4],
    /// Elbow position (m).
    pub elbow: [f64; 3],
    /// Shoulder position (m), when recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shoulder: Option<[f64; 3]>,
    /// Data-glove angles (the paper's gloves give 14 per hand).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub glove: Option<Vec<f64>>,
    /// Hand closure in [0, 1]: little, ring, middle, index, thumb bend, thumb rotation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand: Option<[f64; 6]>,
}

/// Which arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Left,
    Right,
}

impl Side {
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];

    /// `"l"` or `"r"`, as in the URDF's joint names.
    pub fn suffix(self) -> &'static str {
        match self {
            Side::Left => "l",
            Side::Right => "r",
        }
    }
}

impl Frame {
    pub fn arm(&self, side: Side) -> &ArmSample {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The command line prints `as_str`; the documents carry serde's spelling: they must agree.
    #[test]
    fn warning_codes_print_as_they_serialise() {
        for code in [
            WarningCode::HandOffsetDefault,
            WarningCode::ShoulderFallback,
            WarningCode::UpperArmWanders,
            WarningCode::HandNotTracked,
            WarningCode::OrientationFromBody,
            WarningCode::NoOrientation,
        ] {
            assert_eq!(serde_json::to_value(code).unwrap(), code.as_str());
        }
    }
}
