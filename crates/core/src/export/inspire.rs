//! Inspire-Robotics hands (RH56 family): per hand, the six actuators' targets in the hand's command
//! units, with their times.
//!
//! Actuator order is the robot configuration's hand order, `little, ring, middle, index, thumb bend,
//! thumb rotation`, which is also the order of the RH56's six angle registers (`ANGLE_SET(0..5)`).
//!
//! Units (an assumption, stated in every output): each actuated joint's URDF range `[lower, upper]`
//! maps linearly onto `0..1000`, with the RH56 convention that 1000 is open and 0 closed: the end of
//! the range nearer the configuration's closed hand (fist) is 0. So the fingers (`-1.6 .. 0` rad,
//! closed at -1.6) give `1000 (q + 1.6) / 1.6`, the thumb bend (`0 .. 0.4`, closed at 0.4) gives
//! `1000 (0.4 - q) / 0.4`, and the thumb rotation (`-1.0 .. 0.3`, closed at -1.0) gives
//! `1000 (q + 1.0) / 1.3` (so the open hand's 0 rad is 769). Targets are integers (the hand takes
//! integers): the precision is a thousandth of the range (1.6 mrad for a finger).

use std::fmt::Write;

use serde::{Deserialize, Serialize};

use super::Sampled;
use crate::demo::Side;
use crate::robot::Robot;

/// Names of the six actuators, in order.
pub const ACTUATORS: [&str; 6] = [
    "little",
    "ring",
    "middle",
    "index",
    "thumb_bend",
    "thumb_rotation",
];

/// How one actuator's radians map to its command: `command = 1000 (q - at_0) / (at_1000 - at_0)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mapping {
    pub actuator: String,
    pub joint: String,
    /// Joint position (rad) at command 0 (closed end of its range).
    pub at_0: f64,
    /// Joint position (rad) at command 1000 (open end).
    pub at_1000: f64,
}

impl Mapping {
    pub fn command(&self, q: f64) -> u16 {
        let c = 1000.0 * (q - self.at_0) / (self.at_1000 - self.at_0);
        c.round().clamp(0.0, 1000.0) as u16
    }
    /// The joint position (rad) of a command.
    pub fn position(&self, c: u16) -> f64 {
        self.at_0 + (self.at_1000 - self.at_0) * f64::from(c) / 1000.0
    }
}

/// One hand's targets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hand {
    pub mapping: Vec<Mapping>,
    /// One row of six commands per time.
    pub targets: Vec<[u16; 6]>,
}

/// The document of both hands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Targets {
    pub format: String,
    pub units: String,
    pub rate: f64,
    pub time_scale: f64,
    pub actuators: Vec<String>,
    /// Times (s) from the start, strictly increasing, shared by both hands.
    pub times: Vec<f64>,
    pub left: Hand,
    pub right: Hand,
}

/// Format tag of [`Targets`].
pub const FORMAT: &str = "signmotion.inspire/v1";
/// What the units are, as every output says.
pub const UNITS: &str = "Inspire command units 0-1000, 1000 = open, 0 = closed: each joint's URDF range mapped linearly, its end nearer the closed hand at 0 (an assumption, see the mapping)";

/// The mappings of `side`'s hand of `robot`.
pub fn mappings(robot: &Robot, side: Side) -> Vec<Mapping> {
    let closed = robot.hand_closed(side);
    robot
        .hand_joints(side)
        .enumerate()
        .map(|(k, v)| {
            let (lo, hi) = (robot.lower()[v], robot.upper()[v]);
            let (at_0, at_1000) = if (closed[k] - lo).abs() <= (closed[k] - hi).abs() {
                (lo, hi)
            } else {
                (hi, lo)
            };
            Mapping {
                actuator: ACTUATORS[k].to_string(),
                joint: robot.joint_names()[v].clone(),
                at_0,
                at_1000,
            }
        })
        .collect()
}

/// Both hands' targets of the samples `s` of `robot`.
pub fn targets(s: &Sampled, robot: &Robot) -> Targets {
    let hand = |side: Side| {
        let mapping = mappings(robot, side);
        let vars: Vec<usize> = robot.hand_joints(side).collect();
        let targets = s
            .positions
            .iter()
            .map(|row| {
                let mut c = [0u16; 6];
                for k in 0..6 {
                    c[k] = mapping[k].command(row[vars[k]]);
                }
                c
            })
            .collect();
        Hand { mapping, targets }
    };
    Targets {
        format: FORMAT.to_string(),
        units: UNITS.to_string(),
        rate: s.rate,
        time_scale: s.time_scale,
        actuators: ACTUATORS.iter().map(|a| a.to_string()).collect(),
        times: s.times.clone(),
        left: hand(Side::Left),
        right: hand(Side::Right),
    }
}

/// The targets as CSV: `time`, then `left_little … left_thumb_rotation`, `right_little …`.
pub fn to_csv(t: &Targets) -> String {
    let mut out = String::with_capacity(t.times.len() * 64);
    out.push_str("time");
    for side in ["left", "right"] {
        for a in ACTUATORS {
            let _ = write!(out, ",{side}_{a}");
        }
    }
    out.push('\n');
    for (i, time) in t.times.iter().enumerate() {
        out.push_str(&time.to_string());
        for h in [&t.left, &t.right] {
            for c in h.targets[i] {
                let _ = write!(out, ",{c}");
            }
        }
        out.push('\n');
    }
    out
}
