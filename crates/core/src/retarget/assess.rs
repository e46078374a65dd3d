//! Pieces every method shares: the dense feasibility verdict of a joint trajectory and the
//! assembly of the [`Outcome`] document.

use std::collections::BTreeMap;

use super::{
    ArmTrajectories, CollisionReport, DmpRecord, Feasibility, Method, Outcome, RoundReport, Status,
    OUTCOME_FORMAT,
};
use crate::demo::Side;
use crate::math::quat_to_wxyz;
use crate::optim::timing::velocity_ratio;
use crate::robot::{verdict, Robot};

/// Tolerance on the position limits (rad): a joint exactly at its limit is within it.
pub const LIMIT_TOLERANCE: f64 = 1e-9;

/// The feasibility of a joint trajectory (`positions` point-major, `robot.dof()` per point, at
/// `times`): collision-free when no checked pair of the robot's exact shapes (its meshes)
/// intersects at a path point or between them, checked so densely that no link point moves more
/// than [`verdict::DEFAULT_MAX_STEP`] between two checked configurations
/// ([`Robot::check_path`]); feasible = collision-free, every joint within its position limits and
/// within its velocity limit.
pub fn assess(robot: &Robot, times: &[f64], positions: &[f64]) -> Feasibility {
    assess_until(robot, times, positions, &mut || false).expect("never stopped")
}

/// [`assess`], asking `stop` before every segment of the dense check
/// ([`Robot::check_path_until`]): `None` when it said stop (the caller then has a run cut short,
/// [`assess_unchecked`]).
pub fn assess_until(
    robot: &Robot,
    times: &[f64],
    positions: &[f64],
    stop: &mut dyn FnMut() -> bool,
) -> Option<Feasibility> {
    let check = robot.check_path_until(positions, verdict::DEFAULT_MAX_STEP, stop)?;
    let (within_position_limits, within_velocity_limits) = limits(robot, times, positions);
    let names = robot.link_names();
    let pair_names = |p: Option<(usize, usize)>| match p {
        Some((a, b)) => [names[a].clone(), names[b].clone()],
        None => [String::new(), String::new()],
    };
    let time_at = |segment: usize, at: f64| {
        let t0 = times.get(segment).copied().unwrap_or(0.0);
        let t1 = times.get(segment + 1).copied().unwrap_or(t0);
        t0 + at * (t1 - t0)
    };
    let first_collision = check.first_collision.as_ref().map(|c| CollisionReport {
        pair: pair_names(Some(c.pair)),
        segment: c.segment,
        time: time_at(c.segment, c.at),
    });
    let collision_free = check.colliding_segments == 0;
    Some(Feasibility {
        feasible: collision_free && within_position_limits && within_velocity_limits,
        collision_free,
        within_position_limits,
        within_velocity_limits,
        geometry: check.geometry,
        first_collision,
        max_link_step: check.max_link_step,
        min_distance: check.min_distance,
        min_distance_pair: pair_names(check.min_pair),
        min_distance_at: check.min_at,
        colliding_segments: check.colliding_segments,
        checked_configurations: check.configurations,
    })
}

/// Whether every joint stays within its position limits, and within its velocity limit at `times`.
fn limits(robot: &Robot, times: &[f64], positions: &[f64]) -> (bool, bool) {
    let dof = robot.dof();
    let n = positions.len() / dof;
    let (lower, upper) = (robot.lower(), robot.upper());
    let position = positions.iter().enumerate().all(|(i, v)| {
        *v >= lower[i % dof] - LIMIT_TOLERANCE && *v <= upper[i % dof] + LIMIT_TOLERANCE
    });
    let velocity = times.len() == n
        && velocity_ratio(times, positions, dof, robot.velocity_limits()) <= 1.0 + 1e-9;
    (position, velocity)
}

/// The verdict on a run cut short by a stop request (every method): its limits, but no collision
/// check at all (answering the stop comes first: at 5000 path points even a check of the points
/// alone took 7-19 s). A trajectory not checked is not proven free, so it is reported neither
/// collision-free nor feasible; `checked_configurations` is 0, `min_distance` 0 and
/// `min_distance_pair` empty (not measured).
pub fn assess_unchecked(robot: &Robot, times: &[f64], positions: &[f64]) -> Feasibility {
    let (within_position_limits, within_velocity_limits) = limits(robot, times, positions);
    Feasibility {
        feasible: false,
        collision_free: false,
        within_position_limits,
        within_velocity_limits,
        geometry: robot.verdict_geometry(),
        first_collision: None,
        max_link_step: 0.0,
        min_distance: 0.0,
        min_distance_pair: [String::new(), String::new()],
        min_distance_at: 0.0,
        colliding_segments: 0,
        checked_configurations: 0,
    }
}

/// What the robot's wrists and elbows do along `positions` (point-major).
pub fn achieved_trajectories(robot: &Robot, positions: &[f64]) -> ArmTrajectories {
    let dof = robot.dof();
    let mut st = robot.new_state();
    let mut out = ArmTrajectories::default();
    for q in positions.chunks_exact(dof) {
        robot.fk(q, &mut st);
        for side in Side::BOTH {
            let w = robot.wrist_pose(&st, side);
            let e = robot.elbow_position(&st, side);
            let p = [w.translation.x, w.translation.y, w.translation.z];
            let o = quat_to_wxyz(&w.rotation);
            let e = [e.x, e.y, e.z];
            match side {
                Side::Left => {
                    out.lw.push(p);
                    out.lwo.push(o);
                    out.le.push(e);
                }
                Side::Right => {
                    out.rw.push(p);
                    out.rwo.push(o);
                    out.re.push(e);
                }
            }
        }
    }
    out
}

/// Everything a method contributes to its [`Outcome`]; [`build_outcome`] fills in the rest
/// (joint names, achieved trajectories).
pub struct OutcomeParts {
    pub method: Method,
    pub status: Status,
    pub times: Vec<f64>,
    /// Point-major joint positions.
    pub positions: Vec<f64>,
    pub reference: ArmTrajectories,
    pub human: ArmTrajectories,
    pub feasibility: Feasibility,
    pub history: Vec<RoundReport>,
    pub rounds_used: usize,
    pub timings_ms: BTreeMap<String, f64>,
    pub dmps: Vec<DmpRecord>,
}

/// Assemble the result document.
pub fn build_outcome(robot: &Robot, parts: OutcomeParts) -> Outcome {
    let dof = robot.dof();
    Outcome {
        format: OUTCOME_FORMAT.to_string(),
        robot: robot.id().to_string(),
        method: parts.method,
        status: parts.status,
        joint_names: robot.joint_names().to_vec(),
        times: parts.times,
        positions: parts
            .positions
            .chunks_exact(dof)
            .map(|c| c.to_vec())
            .collect(),
        achieved: achieved_trajectories(robot, &parts.positions),
        reference: parts.reference,
        human: parts.human,
        feasibility: parts.feasibility,
        similarity: None,
        history: parts.history,
        rounds_used: parts.rounds_used,
        timings_ms: parts.timings_ms,
        counters: BTreeMap::new(),
        dmps: parts.dmps,
        warnings: Vec::new(),
    }
}
