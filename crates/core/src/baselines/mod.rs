//! The paper's baselines (Section IV-A), beside the `dmp` method: direct mapping by nullspace IK
//! (`pure-ik`), position scaling about the shoulders (`position-scaling`) and affine deformation of
//! the human joint trajectories (`affine`). All use the same robot model, limits, feasibility check
//! and result document as `dmp`, through [`crate::retarget::retarget`].

pub mod affine;
pub mod human_arm;
pub mod ik;
pub mod lm;
pub mod position_scaling;
pub mod pure_ik;

use nalgebra::Vector3;

use crate::demo::Side;
use crate::math::quat_from_wxyz;
use crate::retarget::{ArmTrajectories, Method};
use crate::robot::{ArmJacobians, Robot};
use human_arm::{ArmPose, FitWeights, HumanArm};
use ik::IkSettings;

/// What every baseline starts from: the demonstration pre-processed exactly as for `dmp`.
#[derive(Debug, Clone, PartialEq)]
pub struct BaselineInput {
    /// After placement, resampling and the wrist translation (Eq. (4), wrist translation), in the
    /// robot's base frame: wrist-link positions and orientations, elbows (what `dmp` calls `human`).
    pub reference: ArmTrajectories,
    /// The same path points before the wrist translation: the human's wrists (`lw`, `rw`) and hand
    /// orientations in the canonical hand frame (`lwo`, `rwo`); the elbows are the same.
    pub raw: ArmTrajectories,
    /// The human's shoulders `[left, right]` (recorded or estimated), base frame.
    pub shoulders: [Vector3<f64>; 2],
}

/// What a baseline produced.
#[derive(Debug, Clone, PartialEq)]
pub struct BaselineOutput {
    /// Full robot configurations, one row per path point (hands at `hand_rows`' values).
    pub positions: Vec<Vec<f64>>,
    /// The trajectories the robot was asked to follow (positions scaled for `position-scaling`).
    pub reference: ArmTrajectories,
    /// Human-readable diagnostics (why the solver stopped, fit errors), for the round report.
    pub termination: String,
    /// Solver iterations in all.
    pub iterations: usize,
    /// A stop request ended the solve early (the positions are what it had, held to the end).
    pub stopped: bool,
}

/// Errors of a baseline (bad input only).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BaselineError {
    #[error("method {0} is not a baseline")]
    NotABaseline(&'static str),
    #[error("{0}: the trajectories need at least one path point and equal lengths")]
    BadInput(&'static str),
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn arm<'a>(t: &'a ArmTrajectories, side: Side) -> (&'a [[f64; 3]], &'a [[f64; 4]], &'a [[f64; 3]]) {
    match side {
        Side::Left => (&t.lw, &t.lwo, &t.le),
        Side::Right => (&t.rw, &t.rwo, &t.re),
    }
}

fn check(t: &ArmTrajectories, what: &'static str, n: usize) -> Result<(), BaselineError> {
    let lens = [
        t.lw.len(),
        t.rw.len(),
        t.le.len(),
        t.re.len(),
        t.lwo.len(),
        t.rwo.len(),
    ];
    if n == 0 || lens.iter().any(|&l| l != n) {
        return Err(BaselineError::BadInput(what));
    }
    Ok(())
}

/// Runs one baseline. `hands` gives the hand joints per path point (`robot.hand_joints` order, both
/// hands, 12 values), or `None` for the neutral pose.
pub fn solve(
    robot: &Robot,
    method: Method,
    input: &BaselineInput,
    hands: Option<&[[f64; 12]]>,
) -> Result<BaselineOutput, BaselineError> {
    solve_until(robot, method, input, hands, &mut || false)
}

/// [`solve`], asking `stop` before every path point of the IK baselines and every iteration of
/// the affine fit: a stop request is honoured within one IK frame or one LM iteration.
pub fn solve_until(
    robot: &Robot,
    method: Method,
    input: &BaselineInput,
    hands: Option<&[[f64; 12]]>,
    stop: &mut dyn FnMut() -> bool,
) -> Result<BaselineOutput, BaselineError> {
    let n = input.reference.lw.len();
    check(&input.reference, "reference", n)?;
    check(&input.raw, "raw", n)?;
    let settings = IkSettings::default();
    let mut out = match method {
        Method::Dmp => return Err(BaselineError::NotABaseline("dmp")),
        Method::PureIk => {
            let t = pure_ik::track_until(robot, &input.reference, &settings, stop);
            ik_output(t, input.reference.clone(), settings.max_iterations)
        }
        Method::PositionScaling => {
            let (scaled, hl, rl) =
                position_scaling::scale(robot, &input.reference, &input.raw, &input.shoulders);
            let t = pure_ik::track_until(robot, &scaled, &settings, stop);
            let mut o = ik_output(t, scaled, settings.max_iterations);
            o.termination = format!(
                "{}; upper arm x{:.3}/x{:.3}, forearm x{:.3}/x{:.3} (left/right)",
                o.termination,
                rl[0].upper_arm / hl[0].upper_arm,
                rl[1].upper_arm / hl[1].upper_arm,
                rl[0].forearm / hl[0].forearm,
                rl[1].forearm / hl[1].forearm
            );
            o
        }
        Method::Affine => solve_affine(robot, input, stop)?,
    };
    for (k, row) in out.positions.iter_mut().enumerate() {
        for (s, side) in Side::BOTH.into_iter().enumerate() {
            let range = robot.hand_joints(side);
            let values = match hands {
                Some(h) => h[k.min(h.len() - 1)][6 * s..6 * s + 6].to_vec(),
                None => robot.hand_neutral(side).to_vec(),
            };
            row[range].copy_from_slice(&values);
        }
    }
    Ok(out)
}

fn ik_output(t: ik::Tracked, reference: ArmTrajectories, max_it: usize) -> BaselineOutput {
    let reports = &t.reports;
    let worst = |f: fn(&ik::IkReport) -> f64| reports.iter().flatten().map(f).fold(0.0, f64::max);
    let stopped = if t.stopped {
        format!(
            "stopped after {} of {} path points; ",
            reports.len(),
            t.rows.len()
        )
    } else {
        String::new()
    };
    BaselineOutput {
        termination: format!(
            "{stopped}nullspace IK per frame ({} iterations max): worst wrist {:.4} m / {:.4} rad, worst elbow {:.4} m",
            max_it,
            worst(|r| r.wrist_position_error),
            worst(|r| r.wrist_angle_error),
            worst(|r| r.elbow_error)
        ),
        iterations: reports.iter().flatten().map(|r| r.iterations).sum(),
        positions: t.rows,
        reference,
        stopped: t.stopped,
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn solve_affine(
    robot: &Robot,
    input: &BaselineInput,
    stop: &mut dyn FnMut() -> bool,
) -> Result<BaselineOutput, BaselineError> {
    // The robot's start: IK of the first path point from home.
    let first = pure_ik::targets(&input.reference);
    let (start_rows, _) = ik::track(robot, &first[..1], &robot.home(), &IkSettings::default());
    let mut q_start = start_rows[0].clone();
    let mut st = robot.new_state();
    let mut jac = ArmJacobians::default();
    let mut rows: Vec<Vec<f64>> = vec![q_start.clone(); input.reference.lw.len()];
    let mut notes = Vec::new();
    let mut iterations = 0;
    let mut stopped = false;
    for (s, side) in Side::BOTH.into_iter().enumerate() {
        // A stop during the first arm's fit skips the second arm's (its human fit alone takes
        // 0.2 s at 5000 points, and asks before every frame): that arm stays at the start.
        if stopped {
            break;
        }
        // Human joint angles by the 7-DOF fit.
        let (w_raw, hand, elbow) = arm(&input.raw, side);
        let shoulder = input.shoulders[s];
        let human = HumanArm {
            side,
            shoulder,
            upper_arm: median(elbow.iter().map(|e| (v3(*e) - shoulder).norm()).collect()),
            forearm: median(
                elbow
                    .iter()
                    .zip(w_raw)
                    .map(|(e, w)| (v3(*w) - v3(*e)).norm())
                    .collect(),
            ),
        };
        let poses: Vec<ArmPose> = (0..elbow.len())
            .map(|k| ArmPose {
                elbow: v3(elbow[k]),
                wrist: v3(w_raw[k]),
                hand: quat_from_wxyz(hand[k]).to_rotation_matrix().into_inner(),
            })
            .collect::<Vec<_>>();
        let Some(fits) = human.fit_motion_until(&poses, &FitWeights::default(), stop) else {
            notes.push(format!("{side:?}: stopped in the human fit"));
            stopped = true;
            break;
        };
        let hq: Vec<[f64; human_arm::DOF]> = fits.iter().map(|f| f.q).collect();
        let worst_elbow = fits.iter().map(|f| f.elbow_error).fold(0.0, f64::max);
        // Initial map: the correspondence, signs from the joint axes at the start.
        let range = robot.arm_joints(side);
        q_start[range.start + affine::FREE_JOINT] = 0.0;
        robot.fk(&q_start, &mut st);
        robot.arm_jacobians(&st, side, &mut jac);
        let robot_axes: [Vector3<f64>; 7] =
            std::array::from_fn(|i| jac.wrist_ang.column(i).into_owned());
        let m0 = affine::initial_map(&robot_axes, &human.joint_axes(&hq[0]));
        let q0: [f64; 7] = std::array::from_fn(|i| q_start[range.start + i]);
        let targets: Vec<ik::ArmTarget> = first.iter().map(|t| t[s].clone()).collect();
        let fit = affine::AffineProblem::new(
            robot,
            side,
            &q_start,
            q0,
            m0,
            &hq,
            &targets,
            affine::AffineSettings::default(),
        )
        .solve_until(stop);
        iterations += fit.report.iterations;
        stopped |= fit.report.termination == "stopped";
        for (k, r) in fit.rows.iter().enumerate() {
            rows[k][range.clone()].copy_from_slice(r);
        }
        notes.push(format!(
            "{side:?}: human fit worst elbow {worst_elbow:.4} m; affine LM {} ({} iterations, cost {:.3e} -> {:.3e})",
            fit.report.termination, fit.report.iterations, fit.report.initial_cost, fit.report.cost
        ));
    }
    Ok(BaselineOutput {
        positions: rows,
        reference: input.reference.clone(),
        termination: notes.join("; "),
        iterations,
        stopped,
    })
}

/// What the robot's wrists and elbows do along a joint trajectory.
pub fn achieved(robot: &Robot, positions: &[Vec<f64>]) -> ArmTrajectories {
    let mut st = robot.new_state();
    let mut t = ArmTrajectories::default();
    for q in positions {
        robot.fk(q, &mut st);
        for side in Side::BOTH {
            let w = robot.wrist_pose(&st, side);
            let e = robot.elbow_position(&st, side);
            let p = [w.translation.x, w.translation.y, w.translation.z];
            let o = crate::math::quat_to_wxyz(&w.rotation);
            let e = [e.x, e.y, e.z];
            match side {
                Side::Left => {
                    t.lw.push(p);
                    t.lwo.push(o);
                    t.le.push(e);
                }
                Side::Right => {
                    t.rw.push(p);
                    t.rwo.push(o);
                    t.re.push(e);
                }
            }
        }
    }
    t
}
pub mod run;
