//! Behaviour on real data: two-arm demonstrations built from every mocap file (the recorded left
//! arm mirrored through the sagittal plane by the importer) retarget to feasible trajectories that
//! track their references; hands that pass through each other come out collision-free; same input,
//! same output.

mod common;

use std::path::PathBuf;

use signmotion_core::demo::Demonstration;
use signmotion_core::retarget::assess::assess;
use signmotion_core::retarget::{retarget, NoObserver, Options, Outcome, Status};
use signmotion_core::robot::Robot;

fn shared() -> Option<PathBuf> {
    common::shared_with("data/mocap")
}

fn mirrored(shared: &PathBuf, name: &str) -> Demonstration {
    common::mirrored_mocap(&shared.join(format!("data/mocap/left_arm_{name}_motion.csv")))
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Mean distance between the achieved and the reference wrist, over points and both arms.
fn mean_wrist_error(o: &Outcome) -> f64 {
    let e: Vec<f64> = o
        .achieved
        .lw
        .iter()
        .zip(&o.reference.lw)
        .chain(o.achieved.rw.iter().zip(&o.reference.rw))
        .map(|(a, b)| dist(a, b))
        .collect();
    e.iter().sum::<f64>() / e.len() as f64
}

/// The bound on the mean wrist tracking error (m). The authors' recordings are a small person's
/// arm already placed in YuMi's workspace; with the wrist orientation and the elbow tracked too the
/// wrists do not reach every reference point exactly (see the report's figures). On the robot's
/// meshes the mirrored recordings also bring the two hands through each other at the midline and
/// the forearms into the body (without the collision term the wrists track to 4-7 cm, and 4-23
/// segments collide); the collision-free results measured 0.06-0.16 m. Bringing that down is the
/// method-fidelity work (issue #15); this bound catches a solver that stops tracking.
const WRIST_BOUND: f64 = 0.20;

#[test]
fn every_mocap_file_retargets_feasibly() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    for name in ["circle", "pull", "push", "sweep"] {
        let demo = mirrored(&shared, name);
        let o = retarget(&robot, &demo, &Options::default(), &mut NoObserver).unwrap();
        assert_eq!(o.status, Status::Feasible, "{name}: {:?}", o.feasibility);
        // Re-check the returned trajectory independently of the run's own verdict.
        let flat: Vec<f64> = o.positions.iter().flatten().copied().collect();
        let f = assess(&robot, &o.times, &flat);
        assert!(f.feasible && f.colliding_segments == 0, "{name}: {f:?}");
        assert!(o.positions.iter().flatten().all(|v| v.is_finite()));
        let e = mean_wrist_error(&o);
        eprintln!(
            "{name}: mean wrist error {e:.4} m, rounds {}",
            o.rounds_used
        );
        assert!(e < WRIST_BOUND, "{name}: mean wrist error {e}");
        assert_eq!(o.times.len(), 50);
        assert_eq!(o.dmps.len(), 4);
        assert_eq!(o.history.len(), o.rounds_used);
    }
}

#[test]
fn hands_passing_through_each_other_come_out_collision_free() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut demo = mirrored(&shared, "sweep");
    // Move both arms towards the midline by their mean wrist offset: the two wrists now meet at
    // y = 0 and pass through each other as the motion sweeps.
    let dy = demo.frames.iter().map(|f| f.left.wrist[1]).sum::<f64>() / demo.frames.len() as f64;
    for f in &mut demo.frames {
        f.left.wrist[1] -= dy;
        f.left.elbow[1] -= dy;
        f.right.wrist[1] += dy;
        f.right.elbow[1] += dy;
    }
    let o = retarget(&robot, &demo, &Options::default(), &mut NoObserver).unwrap();
    let flat: Vec<f64> = o.positions.iter().flatten().copied().collect();
    let f = assess(&robot, &o.times, &flat);
    assert!(f.collision_free, "{f:?}; history {:?}", o.history);
    assert_eq!(o.status, Status::Feasible, "{:?}", o.feasibility);
    // The input makes the hands meet: the human wrists nearly coincide (the human's, not the best
    // round's references, which steps 2-3 may have moved apart).
    let closest = o
        .human
        .lw
        .iter()
        .zip(&o.human.rw)
        .map(|(a, b)| dist(a, b))
        .fold(f64::INFINITY, f64::min);
    assert!(
        closest < 0.05,
        "the test demonstration should make the hands meet (closest {closest})"
    );
}

#[test]
fn same_input_same_output() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let demo = mirrored(&shared, "push");
    let opts = Options {
        points: 30,
        ..Options::default()
    };
    let mut a = retarget(&robot, &demo, &opts, &mut NoObserver).unwrap();
    let mut b = retarget(&robot, &demo, &opts, &mut NoObserver).unwrap();
    a.timings_ms.clear();
    b.timings_ms.clear();
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
}

/// The mirrored circle brings one hand through the other between two path points (segment 12 of
/// 50). Step 1 resolves that itself now, in its first round, instead of leaving it to step 2,
/// which moves every reference point by the round's mean shortfall: its Gauss-Newton steps used
/// to walk other path points into new contacts, every trial was rejected, and the damping rose
/// until the steps were too short to separate the hands (the collision trust region,
/// `JointSettings::trust_region`, guards against that).
#[test]
fn a_hand_passing_through_the_other_between_two_points_is_resolved_in_the_first_round() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let demo = mirrored(&shared, "circle");
    let opts = Options {
        max_rounds: 1,
        ..Options::default()
    };
    let o = retarget(&robot, &demo, &opts, &mut NoObserver).unwrap();
    assert_eq!(o.status, Status::Feasible, "{:?}", o.feasibility);
    let flat: Vec<f64> = o.positions.iter().flatten().copied().collect();
    let f = assess(&robot, &o.times, &flat);
    assert!(f.feasible && f.colliding_segments == 0, "{f:?}");
}
