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
