//! Outputs a robot can run: the result's path points resampled for a controller, and written as
//! ROS 2 `trajectory_msgs/JointTrajectory` (JSON, YAML), ABB RAPID modules for YuMi (a zip of the
//! two arm tasks), Inspire-hand actuator targets (CSV, JSON) and plain CSV.
//!
//! Everything here is a pure function over a typed [`Trajectory`]; nothing knows of HTTP.
//!
//! - [`sample`]: the interpolant through the path points (clamped cubic spline, shape-preserving
//!   where the spline would leave a position limit) and the uniform retiming to the limits.
//! - [`ros`]: `JointTrajectory` messages, per group or for all joints.
//! - [`rapid`]: one RAPID module per arm task with synchronised, timed `MoveAbsJ`.
//! - [`inspire`]: the hands' six actuators in their command units (0-1000).
//! - [`zip`]: a minimal stored (uncompressed) zip archive.
//! - [`csv`]: path points or samples as CSV.

pub mod csv;
pub mod inspire;
pub mod rapid;
pub mod ros;
pub mod sample;
pub mod zip;

use serde::Deserialize;

use crate::demo::Side;
use crate::robot::Robot;

pub use sample::{sample, Sampled};

/// A joint trajectory through path points: what the result document (`signmotion.result/v1`)
/// holds in `joint_names`, `times` and `positions` (its other fields are ignored when parsed).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Trajectory {
    /// Actuated joint names, in the order of each row of `positions`.
    pub joint_names: Vec<String>,
    /// Time of each path point (s), strictly increasing.
    pub times: Vec<f64>,
    /// Joint positions (rad), one row per path point.
    pub positions: Vec<Vec<f64>>,
}

/// The limits the samples must respect, per joint (rad, rad/s, rad/s²).
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// Velocity limits (the URDF's `<limit velocity>`); a non-positive or non-finite one is none.
    pub velocity: Vec<f64>,
    /// Acceleration limits, when the robot model has them. Neither the URDF format nor this
    /// project's robot configuration gives any, so for the built-in robot this is `None` and only
    /// position and velocity limits are enforced.
    pub acceleration: Option<Vec<f64>>,
}

impl Limits {
    /// The robot's position and velocity limits (no acceleration limits: the model has none).
    pub fn of_robot(robot: &Robot) -> Limits {
        Limits {
            lower: robot.lower().to_vec(),
            upper: robot.upper().to_vec(),
            velocity: robot.velocity_limits().to_vec(),
            acceleration: None,
        }
    }
}

/// Why a trajectory cannot be exported.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExportError {
    /// A request parameter out of its range (`parameter` names it: `rate`, `group`, ...).
    #[error("{parameter}: {message}")]
    Parameter {
        parameter: &'static str,
        message: String,
    },
    /// The trajectory itself cannot be exported as it is.
    #[error("{0}")]
    Trajectory(String),
    /// A joint outside its position limit (rad, or the robot's own unit for RAPID).
    #[error("joint {joint} is {value} {unit} at t = {time} s, outside its limits [{lower}, {upper}] {unit}")]
    PositionLimit {
        joint: String,
        time: f64,
        value: f64,
        lower: f64,
        upper: f64,
        unit: &'static str,
    },
    /// A joint faster than its velocity limit (in the robot's own unit for RAPID).
    #[error(
        "joint {joint} moves at {value} {unit} at t = {time} s, beyond its limit {limit} {unit}"
    )]
    VelocityLimit {
        joint: String,
        time: f64,
        value: f64,
        limit: f64,
        unit: &'static str,
    },
}

/// The joint groups of the built-in dual-arm robots, in variable order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    LeftArm,
    RightArm,
    LeftHand,
    RightHand,
}

impl Group {
    pub const ALL: [Group; 4] = [
        Group::LeftArm,
        Group::RightArm,
        Group::LeftHand,
        Group::RightHand,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Group::LeftArm => "left_arm",
            Group::RightArm => "right_arm",
            Group::LeftHand => "left_hand",
            Group::RightHand => "right_hand",
        }
    }

    pub fn from_name(s: &str) -> Option<Group> {
        Group::ALL.into_iter().find(|g| g.as_str() == s)
    }

    /// The group's variables in `robot`.
    pub fn joints(self, robot: &Robot) -> std::ops::Range<usize> {
        match self {
            Group::LeftArm => robot.arm_joints(Side::Left),
            Group::RightArm => robot.arm_joints(Side::Right),
            Group::LeftHand => robot.hand_joints(Side::Left),
            Group::RightHand => robot.hand_joints(Side::Right),
        }
    }
}

impl Trajectory {
    /// Checks the shape: at least two path points, strictly increasing finite times, one finite
    /// value per joint in every row.
    pub fn check(&self) -> Result<(), ExportError> {
        let n = self.times.len();
        if n < 2 {
            return Err(ExportError::Trajectory(format!(
                "the trajectory has {n} path point(s); at least 2 are needed to interpolate"
            )));
        }
        if self.positions.len() != n {
            return Err(ExportError::Trajectory(format!(
                "{} rows of positions for {n} times",
                self.positions.len()
            )));
        }
        for (k, w) in self.times.windows(2).enumerate() {
            if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
                return Err(ExportError::Trajectory(format!(
                    "times are not strictly increasing at path point {}",
                    k + 1
                )));
            }
        }
        let dof = self.joint_names.len();
        for (k, row) in self.positions.iter().enumerate() {
            if row.len() != dof {
                return Err(ExportError::Trajectory(format!(
                    "path point {k} has {} values for {dof} joints",
                    row.len()
                )));
            }
            if row.iter().any(|v| !v.is_finite()) {
                return Err(ExportError::Trajectory(format!(
                    "path point {k} has a value that is not a finite number"
                )));
            }
        }
        Ok(())
    }

    /// Checks that the joints are `robot`'s, in its variable order.
    pub fn check_robot(&self, robot: &Robot) -> Result<(), ExportError> {
        if self.joint_names != robot.joint_names() {
            return Err(ExportError::Trajectory(format!(
                "the trajectory's joints are not those of robot {} in its order",
                robot.id()
            )));
        }
        Ok(())
    }
}

/// Seconds as ROS `builtin_interfaces/Duration` `{sec, nanosec}` (rounded to the nanosecond).
pub fn duration_parts(t: f64) -> (i64, u32) {
    let ns = (t * 1e9).round() as i64;
    (
        ns.div_euclid(1_000_000_000),
        ns.rem_euclid(1_000_000_000) as u32,
    )
}

/// Format tag of the sampled trajectory's JSON document ([`sampled_document`]).
pub const SAMPLED_FORMAT: &str = "signmotion.sampled/v1";

/// The samples as a JSON document: `format`, `robot`, then the fields of [`Sampled`], and what the
/// interpolant and the retiming were.
pub fn sampled_document(s: &Sampled, robot: &str) -> serde_json::Value {
    let mut v = serde_json::to_value(s).unwrap_or(serde_json::Value::Null);
    if let Some(m) = v.as_object_mut() {
        m.insert("format".into(), SAMPLED_FORMAT.into());
        m.insert("robot".into(), robot.into());
        m.insert(
            "interpolation".into(),
            "clamped cubic spline with zero end velocities (C2); the joints in shape_preserving by \
             PCHIP (C1), their spline having left a position limit"
                .into(),
        );
    }
    v
}
