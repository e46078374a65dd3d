//! ROS 2 `trajectory_msgs/msg/JointTrajectory` messages (field names as in ROS 2: `joint_names`,
//! `points[].positions`, `velocities`, `accelerations`, `effort`, `time_from_start {sec, nanosec}`),
//! as JSON or YAML: ready for ros2_control's `joint_trajectory_controller` (its `~/joint_trajectory`
//! topic) or as the `trajectory` of a `control_msgs/action/FollowJointTrajectory` goal.
//!
//! `header.stamp` is zero ("start now", as the controller reads it) and `header.frame_id` empty.
//! `effort` is empty (not commanded).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::{duration_parts, ExportError, Group, Sampled};
use crate::robot::Robot;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    pub positions: Vec<f64>,
    pub velocities: Vec<f64>,
    pub accelerations: Vec<f64>,
    pub effort: Vec<f64>,
    pub time_from_start: Time,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectory {
    pub header: Header,
    pub joint_names: Vec<String>,
    pub points: Vec<JointTrajectoryPoint>,
}

/// Which joints, in how many messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Selection {
    /// One message with every joint.
    All,
    /// One message per arm and per hand, keyed `left_arm`, `right_arm`, `left_hand`, `right_hand`.
    Split,
    /// One message with one group's joints.
    One(Group),
}

impl Selection {
    /// `all`, `split`, or a group name.
    pub fn from_name(s: &str) -> Result<Selection, ExportError> {
        match s {
            "all" => Ok(Selection::All),
            "split" => Ok(Selection::Split),
            _ => Group::from_name(s)
                .map(Selection::One)
                .ok_or_else(|| ExportError::Parameter {
                    parameter: "group",
                    message: format!(
                    "{s:?} is not one of all, split, left_arm, right_arm, left_hand, right_hand"
                ),
                }),
        }
    }
}

/// The messages: one (`All`, `One`) or a map of group name to message (`Split`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Messages {
    One(JointTrajectory),
    Split(BTreeMap<String, JointTrajectory>),
}

/// The message of the joints `idx` of `s`.
pub fn message(s: &Sampled, idx: &[usize]) -> JointTrajectory {
    let pick = |row: &Vec<f64>| idx.iter().map(|&j| row[j]).collect::<Vec<f64>>();
    let points = s
        .times
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            let (sec, nanosec) = duration_parts(t);
            JointTrajectoryPoint {
                positions: pick(&s.positions[i]),
                velocities: pick(&s.velocities[i]),
                accelerations: pick(&s.accelerations[i]),
                effort: vec![],
                time_from_start: Time {
                    sec: sec as i32,
                    nanosec,
                },
            }
        })
        .collect();
    JointTrajectory {
        header: Header {
            stamp: Time { sec: 0, nanosec: 0 },
            frame_id: String::new(),
        },
        joint_names: idx.iter().map(|&j| s.joint_names[j].clone()).collect(),
        points,
    }
}

/// The messages of `sel` for `robot`'s samples `s`.
pub fn messages(s: &Sampled, robot: &Robot, sel: Selection) -> Messages {
    let idx = |g: Group| g.joints(robot).collect::<Vec<usize>>();
    match sel {
        Selection::All => Messages::One(message(s, &(0..s.joint_names.len()).collect::<Vec<_>>())),
        Selection::One(g) => Messages::One(message(s, &idx(g))),
        Selection::Split => Messages::Split(
            Group::ALL
                .into_iter()
                .map(|g| (g.as_str().to_string(), message(s, &idx(g))))
                .collect(),
        ),
    }
}

/// The messages as YAML (block mappings, flow sequences of numbers; as `ros2 topic pub` and a
/// parameter or goal file take them). Numbers are written in their shortest round-trip form.
pub fn to_yaml(m: &Messages, comment: &str) -> String {
    let mut out = String::new();
    for line in comment.lines() {
        out.push_str("# ");
        out.push_str(line);
        out.push('\n');
    }
    match m {
        Messages::One(jt) => write_yaml(&mut out, jt, ""),
        Messages::Split(map) => {
            for (name, jt) in map {
                out.push_str(name);
                out.push_str(":\n");
                write_yaml(&mut out, jt, "  ");
            }
        }
    }
    out
}

fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "''"))
}

fn numbers(xs: &[f64]) -> String {
    // Display never uses an exponent; a dot keeps an integral value a float for YAML 1.1 readers
    // (PyYAML, which the ROS 2 tools use).
    let parts: Vec<String> = xs
        .iter()
        .map(|x| {
            let s = x.to_string();
            if s.contains('.') {
                s
            } else {
                s + ".0"
            }
        })
        .collect();
    format!("[{}]", parts.join(", "))
}

fn write_yaml(out: &mut String, jt: &JointTrajectory, ind: &str) {
    use std::fmt::Write;
    let _ = writeln!(out, "{ind}header:");
    let _ = writeln!(out, "{ind}  stamp:");
    let _ = writeln!(out, "{ind}    sec: {}", jt.header.stamp.sec);
    let _ = writeln!(out, "{ind}    nanosec: {}", jt.header.stamp.nanosec);
    let _ = writeln!(out, "{ind}  frame_id: {}", quote(&jt.header.frame_id));
    let names: Vec<String> = jt.joint_names.iter().map(|n| quote(n)).collect();
    let _ = writeln!(out, "{ind}joint_names: [{}]", names.join(", "));
    if jt.points.is_empty() {
        let _ = writeln!(out, "{ind}points: []");
        return;
    }
    let _ = writeln!(out, "{ind}points:");
    for p in &jt.points {
        let _ = writeln!(out, "{ind}- positions: {}", numbers(&p.positions));
        let _ = writeln!(out, "{ind}  velocities: {}", numbers(&p.velocities));
        let _ = writeln!(out, "{ind}  accelerations: {}", numbers(&p.accelerations));
        let _ = writeln!(out, "{ind}  effort: {}", numbers(&p.effort));
        let _ = writeln!(out, "{ind}  time_from_start:");
        let _ = writeln!(out, "{ind}    sec: {}", p.time_from_start.sec);
        let _ = writeln!(out, "{ind}    nanosec: {}", p.time_from_start.nanosec);
    }
}
