//! The paper's method (Section III): pre-processing, four leader-follower DMPs, and rounds of
//! {step 1 joint trajectory; dense feasibility check; step 2 shift; step 3 start/goal optimisation}
//! until the trajectory is feasible or the rounds are spent; the best round is kept.
//!
//! Round 1 starts from per-point IK (each point from its predecessor's solution). A later round
//! warm-starts from the previous round's joint trajectory when that trajectory was collision-free
//! (it failed on limits only); after a round that collided it starts again from per-point IK on the
//! new reference. Why: a trajectory whose arms collide *between* two path points (one arm passing
//! through the other, e.g. a left forearm crossing the right hand within one segment) is a
//! topological fault that step 1's collision potential, a local gradient, cannot undo from that
//! start: warm-started, every later round inherits the crossing however far steps 2 and 3 move the
//! references (a mirrored sweep whose wrists cross the midline, scaled x1.3, stayed in collision
//! for 10 rounds, even with step 3 switched off and LRW shifted by 33 cm; re-seeded, it is feasible
//! in 6). After a colliding round step 3 also keeps, for each relative DMP, the component of step 2's
//! increment along itself (a ratchet, [`optimise_starts_goals_keeping`]): free, step 3's Eq. 7
//! (quartic in the accumulated shift) took back most of each increment, and that sweep spent its
//! rounds at an equilibrium of about 6 cm of kept LRW shift; with the ratchet it is feasible in 3.
//! After a round that failed on limits only, step 3 is free.
//!
//! The observer is asked to stop after every LM trial, before every path point of step 1's
//! evaluations and every segment of a dense check (step 1's and the round's); a stop ends
//! the run at once with [`Status::Cancelled`] and the best round so far (the cut-short round is
//! not checked for collision and is reported as not proven free). Per-stage times go to
//! `timings_ms`, work counters to `counters`.

use std::collections::BTreeMap;
use std::time::Instant;

use nalgebra::{Matrix3, Vector3};

use super::assess::{
    achieved_trajectories, assess_unchecked, assess_until, build_outcome, OutcomeParts,
};
use super::{
    ArmTrajectories, Method, Observer, Options, Outcome, Progress, RetargetError, RoundReport,
    Stage, Status,
};
use crate::demo::validate::DemoError;
use crate::demo::{Demonstration, Placement, Side};
use crate::dmp::{optimise_starts_goals_keeping, shift_starts_goals, StartGoalOptions};
use crate::dmp::{ArmPoints, DmpConfig, LeaderFollower, StartGoal};
use crate::math::quat_to_wxyz;
use crate::optim::joint::{
    solve_joint_trajectory, Control, JointSettings, JointSolution, JointTargets, StepProfile,
};
use crate::optim::timing::respect_velocity_limits;
use crate::optim::track::ArmTarget;
use crate::optim::{LmWorkspace, Termination};
use crate::preprocess::{
    map_glove, map_hand_closure, preprocess, GloveMap, HumanPaths, PreprocessError, RobotHand,
};
use crate::robot::Robot;

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn preprocess_error(e: PreprocessError) -> RetargetError {
    match e {
        PreprocessError::TooFewPoints(n) => RetargetError::InvalidOptions {
            field: "points".into(),
            message: format!("at least 3 path points are needed, got {n}"),
        },
        PreprocessError::Invalid { field, message } => {
            RetargetError::InvalidDemonstration(DemoError::new(field, message))
        }
    }
}

/// The robot's side of Eq. (4), wrist translation, `[left, right]`.
pub fn robot_hands(robot: &Robot) -> [RobotHand; 2] {
    Side::BOTH.map(|s| RobotHand {
        hand_length: robot.hand_length(),
        pointing_axis: robot.hand_axis(),
        fixed_rotation: robot.hand_frame_offset(s).to_rotation_matrix().into_inner(),
    })
}

/// The robot configuration's default placement of the demonstrator.
pub fn default_placement(robot: &Robot) -> Placement {
    let iso = robot.default_torso_placement();
    let t = iso.translation.vector;
    Placement {
        translation: [t.x, t.y, t.z],
        rotation: Some(quat_to_wxyz(&iso.rotation)),
    }
}

/// Hand joint targets per path point (left 6, right 6): Eq. (8) from glove angles, or closures,
/// mapped from the robot's open hand (its neutral pose) to its fist (its closed pose); the neutral
/// hand when the demonstration has no finger data. Each closing ends at contact of the hand's own
/// links plus a margin ([`Robot::hand_within_contact`]): a pinch stops where the fingers touch.
pub fn hand_targets(
    robot: &Robot,
    demo: &Demonstration,
    paths: &HumanPaths,
) -> Result<Vec<[f64; 12]>, RetargetError> {
    let n = paths.times.len();
    let mut out = vec![[0.0; 12]; n];
    for (a, side) in Side::BOTH.into_iter().enumerate() {
        let arm = paths.arm(side);
        let neutral = robot.hand_neutral(side);
        let closed = robot.hand_closed(side);
        // The last target and what it became (hands often hold a shape for many points).
        let mut last: Option<([f64; 6], [f64; 6])> = None;
        for k in 0..n {
            let q = if let Some(h) = &arm.hand {
                map_hand_closure(&h[k], &neutral, &closed)
            } else if let Some(g) = &arm.glove {
                let calib = demo.glove_calibration.as_ref().ok_or_else(|| {
                    RetargetError::InvalidDemonstration(DemoError::new(
                        "glove_calibration",
                        "required when frames have glove data",
                    ))
                })?;
                map_glove(&g[k], calib, &GloveMap::glove14(), &neutral, &closed)
                    .map_err(preprocess_error)?
            } else {
                neutral
            };
            let q = match last {
                Some((t, r)) if t == q => r,
                _ => {
                    let r = robot.hand_within_contact(side, &q).q;
                    last = Some((q, r));
                    r
                }
            };
            out[k][6 * a..6 * a + 6].copy_from_slice(&q);
        }
    }
    Ok(out)
}

/// Step-1 targets: DMP reference positions with the demonstration's wrist orientations.
fn joint_targets(reference: &ArmPoints, paths: &HumanPaths, hands: &[[f64; 12]]) -> JointTargets {
    let arms = (0..reference.rw.len())
        .map(|k| {
            [
                ArmTarget {
                    wrist: reference.lw[k],
                    rotation: paths.left.wrist_rot[k],
                    elbow: reference.le[k],
                },
                ArmTarget {
                    wrist: reference.rw[k],
                    rotation: paths.right.wrist_rot[k],
                    elbow: reference.re[k],
                },
            ]
        })
        .collect();
    JointTargets {
        arms,
        hands: hands.to_vec(),
    }
}

/// Position trajectories with orientations, as the result document stores them.
pub fn arm_trajectories(
    points: &ArmPoints,
    left_rot: &[Matrix3<f64>],
    right_rot: &[Matrix3<f64>],
) -> ArmTrajectories {
    let v = |p: &[Vector3<f64>]| p.iter().map(|x| [x.x, x.y, x.z]).collect::<Vec<_>>();
    let q = |r: &[Matrix3<f64>]| {
        r.iter()
            .map(|m| quat_to_wxyz(&nalgebra::UnitQuaternion::from_matrix(m)))
            .collect::<Vec<_>>()
    };
    ArmTrajectories {
        lw: v(&points.lw),
        rw: v(&points.rw),
        le: v(&points.le),
        re: v(&points.re),
        lwo: q(left_rot),
        rwo: q(right_rot),
    }
}

/// The robot's wrist and elbow positions along `x`.
fn tracked_points(robot: &Robot, x: &[f64]) -> ArmPoints {
    let a = achieved_trajectories(robot, x);
    let v = |p: &[[f64; 3]]| {
        p.iter()
            .map(|x| Vector3::new(x[0], x[1], x[2]))
            .collect::<Vec<_>>()
    };
    ArmPoints {
        lw: v(&a.lw),
        rw: v(&a.rw),
        le: v(&a.le),
        re: v(&a.re),
    }
}

/// An initial guess by per-point IK: each path point solved alone (tracking, hands, limits and the
/// collision potential at the path point, no dense check: the segments between points are the
/// trajectory solve's job) from the previous point's solution, the first from the home pose. A
/// guess that already tracks every point leaves the trajectory solve little to do; warm-starting
/// each point from its predecessor keeps the redundancy's choice continuous along the path. The
/// potential stays in: without it the mirrored circle ended infeasible after 10 rounds (a guess
/// through self-collision that the trajectory solve could not undo), and the run was no faster.
fn initial_guess(
    robot: &Robot,
    targets: &JointTargets,
    settings: &JointSettings,
    control: &mut dyn Control,
) -> (Vec<f64>, StepProfile) {
    let dof = robot.dof();
    let n = targets.arms.len();
    let mut ws = LmWorkspace::new(1, dof);
    let s = JointSettings {
        dense_passes: 1,
        trust_region: false,
        lm: crate::optim::LmOptions {
            max_iterations: 10,
            cost_tolerance: 1e-3,
            ..settings.lm.clone()
        },
        ..settings.clone()
    };
    let mut profile = StepProfile::default();
    let mut x = Vec::with_capacity(n * dof);
    let mut q = robot.home();
    for k in 0..n {
        let one = JointTargets {
            arms: vec![targets.arms[k]],
            hands: vec![targets.hands[k]],
        };
        let sol = solve_joint_trajectory(robot, &one, &q, &s, &mut ws, control);
        profile.add(&sol.profile);
        q = sol.x;
        x.extend_from_slice(&q);
        if sol.termination == Termination::Cancelled {
            // Fill the rest with the last solution so the caller gets a whole trajectory.
            for _ in k + 1..n {
                x.extend_from_slice(&q);
            }
            break;
        }
    }
    (x, profile)
}

/// The observer seen from step 1: progress of the current round, and a stop request that sticks
/// (once asked, every later check says stop too).
struct RoundControl<'a> {
    observer: &'a mut dyn Observer,
    round: usize,
    stopped: bool,
}

impl RoundControl<'_> {
    fn stop(&mut self) -> bool {
        if !self.stopped {
            self.stopped = self.observer.should_stop();
        }
        self.stopped
    }

    fn report(&mut self, stage: Stage, cost: f64) {
        self.observer.progress(&Progress {
            round: self.round,
            stage,
            iteration: 0,
            cost,
        });
    }
}

impl Control for RoundControl<'_> {
    fn progress(&mut self, iteration: usize, cost: f64) {
        self.observer.progress(&Progress {
            round: self.round,
            stage: Stage::JointTrajectory,
            iteration,
            cost,
        });
    }
    fn should_stop(&mut self) -> bool {
        self.stop()
    }
}

/// Order of rounds: feasible first, then fewer colliding segments, then within limits, then cost.
fn better(a: &RoundReport, a_cost: f64, b: &RoundReport, b_cost: f64) -> bool {
    let key = |r: &RoundReport| (!r.feasible, r.colliding_segments, !r.within_position_limits);
    let (ka, kb) = (key(a), key(b));
    ka < kb || (ka == kb && a_cost < b_cost)
}

struct Best {
    report: RoundReport,
    cost: f64,
    x: Vec<f64>,
    times: Vec<f64>,
    reference: ArmPoints,
    sg: [StartGoal; 4],
    feasibility: super::Feasibility,
}

/// Runs the method on `demo`; [`super::retarget`] has validated the options and the demonstration.
pub(super) fn run(
    robot: &Robot,
    demo: &Demonstration,
    opts: &Options,
    observer: &mut dyn Observer,
) -> Result<Outcome, RetargetError> {
    let mut timings = BTreeMap::new();
    let t_all = Instant::now();
    let t = Instant::now();
    observer.progress(&Progress {
        round: 0,
        stage: Stage::Preprocess,
        iteration: 0,
        cost: 0.0,
    });
    let paths = preprocess(
        demo,
        opts.placement.as_ref(),
        &default_placement(robot),
        opts.points,
        &robot_hands(robot),
    )
    .map_err(preprocess_error)?;
    let hands = hand_targets(robot, demo, &paths)?;
    timings.insert("preprocess".to_string(), ms(t));

    let t = Instant::now();
    observer.progress(&Progress {
        round: 0,
        stage: Stage::LearnDmp,
        iteration: 0,
        cost: 0.0,
    });
    let t0 = paths.times[0];
    let rel: Vec<f64> = paths.times.iter().map(|t| t - t0).collect();
    let lf = LeaderFollower::learn(&rel, &paths.points(), &DmpConfig::default())
        .map_err(|e| RetargetError::Internal(format!("learning the DMPs: {e}")))?;
    let basis = lf.rollout_basis(&rel);
    let original = lf.demo_starts_goals();
    timings.insert("learn_dmp".to_string(), ms(t));

    let settings = opts.joint.settings(opts.safety_margin, paths.times.len());
    let dof = robot.dof();
    let mut ws = LmWorkspace::new(paths.times.len(), dof);
    let mut sg = original;
    let mut x: Option<Vec<f64>> = None;
    let mut history = Vec::new();
    let mut best: Option<Best> = None;
    let mut ctl = RoundControl {
        observer,
        round: 0,
        stopped: false,
    };
    let (mut t_step1, mut t_check, mut t_sg) = (0.0, 0.0, 0.0);
    let mut profile = StepProfile::default();
    let mut lm_iterations = 0usize;
    let mut t_guess = 0.0;
    for round in 1..=opts.max_rounds {
        ctl.round = round;
        let t = Instant::now();
        let reference = LeaderFollower::reproduce(&basis, &sg);
        let targets = joint_targets(&reference, &paths, &hands);
        let x0 = match x.take() {
            Some(prev) => prev,
            None => {
                let ti = Instant::now();
                let (x0, p) = initial_guess(robot, &targets, &settings, &mut ctl);
                t_guess += ms(ti);
                profile.add(&p);
                x0
            }
        };
        let sol: JointSolution =
            solve_joint_trajectory(robot, &targets, &x0, &settings, &mut ws, &mut ctl);
        t_step1 += ms(t);
        profile.add(&sol.profile);
        lm_iterations += sol.iterations;
        // A stop request cuts the round short: its trajectory is not densely checked.
        let cut_short = sol.termination == Termination::Cancelled || ctl.stop();

        let t = Instant::now();
        ctl.report(Stage::Check, sol.terms.total());
        let times =
            respect_velocity_limits(&paths.times, &sol.x, dof, robot.velocity_limits(), 1.0);
        // The dense check asks too: a stop during it cuts the round short all the same.
        let checked = if cut_short {
            None
        } else {
            assess_until(robot, &times, &sol.x, &mut || ctl.stop())
        };
        let cut_short = checked.is_none();
        let feasibility = checked.unwrap_or_else(|| assess_unchecked(robot, &times, &sol.x));
        t_check += ms(t);
        let report = RoundReport {
            round,
            tracking_cost: sol.terms.tracking,
            collision_cost: sol.terms.collision,
            smoothness_cost: sol.terms.smoothness,
            limit_cost: sol.terms.limits,
            iterations: sol.iterations,
            starts_goals_cost: None,
            min_distance: feasibility.min_distance,
            colliding_segments: feasibility.colliding_segments,
            within_position_limits: feasibility.within_position_limits,
            feasible: feasibility.feasible,
            termination: if cut_short {
                "cancelled: the observer asked to stop (trajectory not checked for collision)"
                    .to_string()
            } else {
                sol.termination.as_str().to_string()
            },
        };
        let cost = sol.terms.total();
        if best
            .as_ref()
            .is_none_or(|b| better(&report, cost, &b.report, b.cost))
        {
            best = Some(Best {
                report: report.clone(),
                cost,
                x: sol.x.clone(),
                times,
                reference: reference.clone(),
                sg,
                feasibility: feasibility.clone(),
            });
        }
        history.push(report);
        if feasibility.feasible || cut_short || round == opts.max_rounds || ctl.stop() {
            break;
        }
        // Step 2: move the references towards what the robot tracked.
        let t = Instant::now();
        ctl.report(Stage::ShiftStartsGoals, cost);
        let tracked = tracked_points(robot, &sol.x);
        let shifted = shift_starts_goals(&sg, &reference, &tracked);
        // Step 3: pull the starts and goals back towards the demonstration's shape (Eq. 5-7).
        ctl.report(Stage::OptimiseStartsGoals, cost);
        // Step 3 may not take back, along each relative DMP's step-2 increment, the separation a
        // colliding round just showed to be needed (see `optimise_starts_goals_keeping`); after a
        // round that failed on limits only it is free.
        let mut keep = [None; 4];
        if !feasibility.collision_free {
            for ((k, s), p) in keep.iter_mut().zip(&shifted).zip(&sg).skip(1) {
                *k = Some(s.start - p.start);
            }
        }
        let (next, c3) =
            optimise_starts_goals_keeping(&shifted, &original, &StartGoalOptions::default(), &keep);
        if c3.is_finite() {
            sg = next;
            if let Some(last) = history.last_mut() {
                last.starts_goals_cost = Some(c3);
            }
        } else {
            sg = shifted;
        }
        t_sg += ms(t);
        // Warm start only from a collision-free trajectory (see the module documentation).
        x = if feasibility.collision_free {
            Some(sol.x)
        } else {
            None
        };
        if ctl.stop() {
            break;
        }
    }
    let cancelled = ctl.stopped;
    timings.insert("joint_trajectory".to_string(), t_step1);
    timings.insert("check".to_string(), t_check);
    timings.insert("starts_goals".to_string(), t_sg);
    for (k, v) in [
        ("joint_trajectory.initial_guess", t_guess),
        ("joint_trajectory.cost", profile.cost_ms),
        ("joint_trajectory.linearize", profile.linearize_ms),
        ("joint_trajectory.distances", profile.distance_ms),
        ("joint_trajectory.factor_solve", profile.factor_ms),
        ("joint_trajectory.dense_check", profile.dense_ms),
    ] {
        timings.insert(k.to_string(), v);
    }
    let counters: BTreeMap<String, u64> = [
        ("lm_iterations", lm_iterations),
        ("cost_evaluations", profile.cost_evaluations),
        ("linearizations", profile.linearizations),
        ("factorizations", profile.factorizations),
        ("distance_queries", profile.distance_queries),
        ("dense_segments", profile.dense_segments),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v as u64))
    .collect();
    let best = best.expect("at least one round ran");
    // A run asked to stop is `Cancelled` even when its best round is feasible (the feasibility
    // block says so): the run did not go on as far as it would have.
    let status = if cancelled {
        Status::Cancelled
    } else if best.feasibility.feasible {
        Status::Feasible
    } else {
        Status::Infeasible
    };
    observer.progress(&Progress {
        round: history.len(),
        stage: Stage::Done,
        iteration: 0,
        cost: best.cost,
    });
    let reference = arm_trajectories(
        &best.reference,
        &paths.left.wrist_rot,
        &paths.right.wrist_rot,
    );
    let human = arm_trajectories(
        &paths.points(),
        &paths.left.wrist_rot,
        &paths.right.wrist_rot,
    );
    let dmps = lf.records(&best.sg);
    timings.insert("total".to_string(), ms(t_all));
    let mut outcome = build_outcome(
        robot,
        OutcomeParts {
            method: Method::Dmp,
            status,
            times: best.times,
            positions: best.x,
            reference,
            human,
            feasibility: best.feasibility,
            rounds_used: history.len(),
            history,
            timings_ms: timings,
            dmps,
        },
    );
    outcome.counters = counters;
    Ok(outcome)
}
