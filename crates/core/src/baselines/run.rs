//! A baseline end to end, for [`crate::retarget::retarget`]: validation, the same pre-processing as
//! `dmp` (placement, shoulders, resampling, Eq. (4) wrist translation), the baseline's joint
//! trajectory, hands, timing, the feasibility check and the result document (the similarity block is
//! added by `retarget()` for every method).

use std::collections::BTreeMap;
use std::time::Instant;

use nalgebra::Vector3;

use super::{solve_until, BaselineInput};
use crate::demo::shoulder::{fill_missing_shoulders, SphereFitOptions};
use crate::demo::Demonstration;
use crate::math::quat_to_wxyz;
use crate::optim::timing::respect_velocity_limits;
use crate::preprocess::{self, ArmPath, HumanPaths};
use crate::retarget::assess::{assess_until, build_outcome, OutcomeParts};
use crate::retarget::dmp_method::{default_placement, hand_targets, robot_hands};
use crate::retarget::{
    ArmTrajectories, Observer, Options, Outcome, Progress, RetargetError, RoundReport, Stage,
    Status,
};
use crate::robot::Robot;

fn trajectories(p: &HumanPaths) -> ArmTrajectories {
    let pos = |v: &[Vector3<f64>]| v.iter().map(|x| [x.x, x.y, x.z]).collect::<Vec<_>>();
    let rot = |a: &ArmPath| {
        a.wrist_rot
            .iter()
            .map(|r| quat_to_wxyz(&nalgebra::UnitQuaternion::from_matrix(r)))
            .collect::<Vec<_>>()
    };
    ArmTrajectories {
        lw: pos(&p.left.wrist),
        rw: pos(&p.right.wrist),
        le: pos(&p.left.elbow),
        re: pos(&p.right.elbow),
        lwo: rot(&p.left),
        rwo: rot(&p.right),
    }
}

fn invalid(field: String, message: String) -> RetargetError {
    RetargetError::InvalidOptions { field, message }
}

/// Runs `options.method` (a baseline) on `demo`; [`crate::retarget::retarget`] has validated the
/// options and the demonstration.
pub(crate) fn run(
    robot: &Robot,
    demo: &Demonstration,
    options: &Options,
    observer: &mut dyn Observer,
) -> Result<Outcome, RetargetError> {
    let mut timings = BTreeMap::new();
    let t0 = Instant::now();
    // The same pre-processing as dmp: placement, shoulders (recorded or fitted), resampling, then the
    // wrist translation (kept separately: position scaling and the human-arm fit need the raw wrist).
    let mut placed =
        preprocess::place(demo, options.placement.as_ref(), &default_placement(robot))?;
    fill_missing_shoulders(&mut placed, &SphereFitOptions::default());
    let raw = preprocess::resample(&preprocess::paths(&placed), options.points)
        .map_err(|e| invalid("points".into(), e.to_string()))?;
    let mut translated = raw.clone();
    let lh = demo
        .body
        .as_ref()
        .and_then(|b| b.hand_length)
        .unwrap_or(preprocess::DEFAULT_HUMAN_HAND_LENGTH);
    preprocess::translate_wrists(&mut translated, lh, &robot_hands(robot))
        .map_err(|e| invalid("body.hand_length".into(), e.to_string()))?;
    let shoulders = [&raw.left, &raw.right].map(|a| {
        let s = a
            .shoulder
            .as_ref()
            .expect("fill_missing_shoulders gave every arm a shoulder");
        s.iter().sum::<Vector3<f64>>() / s.len() as f64
    });
    let input = BaselineInput {
        reference: trajectories(&translated),
        raw: trajectories(&raw),
        shoulders,
    };
    timings.insert("preprocess".to_string(), t0.elapsed().as_secs_f64() * 1e3);
    observer.progress(&Progress {
        round: 0,
        stage: Stage::Preprocess,
        iteration: 0,
        cost: 0.0,
    });
    let t1 = Instant::now();
    let hands = hand_targets(robot, demo, &raw)?;
    let out = solve_until(robot, options.method, &input, Some(&hands), &mut || {
        observer.should_stop()
    })
    .map_err(|e| RetargetError::Internal(e.to_string()))?;
    timings.insert(
        "joint_trajectory".to_string(),
        t1.elapsed().as_secs_f64() * 1e3,
    );
    // The solve asked the observer before every IK frame and every affine iteration; a stop ends
    // the run `cancelled` with what it had computed.
    let cancelled = out.stopped || observer.should_stop();
    observer.progress(&Progress {
        round: 1,
        stage: Stage::JointTrajectory,
        iteration: out.iterations,
        cost: 0.0,
    });

    let t2 = Instant::now();
    // The same timing as dmp: the demonstration's rhythm, stretched where a joint would exceed its
    // velocity limit.
    let flat: Vec<f64> = out.positions.concat();
    let times =
        respect_velocity_limits(&raw.times, &flat, robot.dof(), robot.velocity_limits(), 1.0);
    timings.insert("timing".to_string(), t2.elapsed().as_secs_f64() * 1e3);
    let t3 = Instant::now();
    // A cancelled run is not checked for collision, as `dmp`'s cut-short round: answering the stop
    // comes first; not proven free, so not reported feasible.
    // The check asks before every segment (at 3000 path points it took 0.2-20 s): a stop during
    // it cancels the run the same way.
    let checked = if cancelled {
        None
    } else {
        assess_until(robot, &times, &flat, &mut || observer.should_stop())
    };
    let cancelled = checked.is_none();
    let feasibility =
        checked.unwrap_or_else(|| crate::retarget::assess::assess_unchecked(robot, &times, &flat));
    timings.insert("check".to_string(), t3.elapsed().as_secs_f64() * 1e3);
    observer.progress(&Progress {
        round: 1,
        stage: Stage::Check,
        iteration: 0,
        cost: feasibility.min_distance,
    });

    let round = RoundReport {
        round: 1,
        tracking_cost: 0.0,
        collision_cost: 0.0,
        smoothness_cost: 0.0,
        limit_cost: 0.0,
        iterations: out.iterations,
        starts_goals_cost: None,
        min_distance: feasibility.min_distance,
        colliding_segments: feasibility.colliding_segments,
        within_position_limits: feasibility.within_position_limits,
        feasible: feasibility.feasible,
        termination: out.termination.clone(),
    };
    timings.insert("total".to_string(), t0.elapsed().as_secs_f64() * 1e3);
    observer.progress(&Progress {
        round: 1,
        stage: Stage::Done,
        iteration: 0,
        cost: 0.0,
    });
    let outcome = build_outcome(
        robot,
        OutcomeParts {
            method: options.method,
            status: if cancelled {
                Status::Cancelled
            } else if feasibility.feasible {
                Status::Feasible
            } else {
                Status::Infeasible
            },
            times,
            positions: flat,
            reference: out.reference,
            human: input.reference,
            feasibility,
            history: vec![round],
            rounds_used: 1,
            timings_ms: timings,
            dmps: Vec::new(),
        },
    );
    Ok(outcome)
}
