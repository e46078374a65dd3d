//! Trajectories as CSV (numbers in Rust's shortest round-trip form, so a reader gets the same `f64`).

use super::{Sampled, Trajectory};

/// The path points: `time`, then one column per joint (rad).
pub fn path_points(t: &Trajectory) -> String {
    let mut out = String::with_capacity(t.times.len() * (t.joint_names.len() + 1) * 12);
    out.push_str("time");
    for n in &t.joint_names {
        out.push(',');
        out.push_str(n);
    }
    out.push('\n');
    for (time, row) in t.times.iter().zip(&t.positions) {
        out.push_str(&time.to_string());
        for v in row {
            out.push(',');
            out.push_str(&v.to_string());
        }
        out.push('\n');
    }
    out
}

/// The samples: `time`, one column per joint's position (named as the joint, rad), then its
/// velocity (`NAME.velocity`, rad/s) and acceleration (`NAME.acceleration`, rad/s²) columns.
pub fn samples(s: &Sampled) -> String {
    let mut out = String::with_capacity(s.times.len() * (3 * s.joint_names.len() + 1) * 12);
    out.push_str("time");
    for suffix in ["", ".velocity", ".acceleration"] {
        for n in &s.joint_names {
            out.push(',');
            out.push_str(n);
            out.push_str(suffix);
        }
    }
    out.push('\n');
    for (i, time) in s.times.iter().enumerate() {
        out.push_str(&time.to_string());
        for rows in [&s.positions, &s.velocities, &s.accelerations] {
            for v in &rows[i] {
                out.push(',');
                out.push_str(&v.to_string());
            }
        }
        out.push('\n');
    }
    out
}
