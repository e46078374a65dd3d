//! The step-1 weights and solver settings in [`Options::joint`]: serde with defaults, validation
//! naming the field, and an effect on the result.

mod common;

use std::path::PathBuf;

use signmotion_core::optim::track::ElbowTerm;
use signmotion_core::retarget::{retarget, JointOptions, NoObserver, Options, RetargetError};
use signmotion_core::robot::Robot;

fn shared() -> Option<PathBuf> {
    common::shared_with("data/mocap")
}

#[test]
fn joint_options_default_round_trip_and_reject_unknown_fields() {
    let o: Options = serde_json::from_str(r#"{"joint": {"elbow": 0.5}}"#).unwrap();
    assert_eq!(o.joint.elbow, 0.5);
    assert_eq!(
        o.joint.wrist_position,
        JointOptions::default().wrist_position
    );
    let back: Options = serde_json::from_str(&serde_json::to_string(&o).unwrap()).unwrap();
    assert_eq!(back, o);
    let e = serde_json::from_str::<Options>(r#"{"joint": {"elbo": 0.5}}"#).unwrap_err();
    assert!(e.to_string().contains("elbo"), "{e}");
    assert!(JointOptions::default().validate().is_ok());
}

#[test]
fn bad_joint_options_name_the_field() {
    let cases: [(&str, JointOptions); 5] = [
        (
            "joint.elbow",
            JointOptions {
                elbow: -1.0,
                ..JointOptions::default()
            },
        ),
        (
            "joint.wrist_position",
            JointOptions {
                wrist_position: 0.0,
                ..JointOptions::default()
            },
        ),
        (
            "joint.collision",
            JointOptions {
                collision: f64::NAN,
                ..JointOptions::default()
            },
        ),
        (
            "joint.max_iterations",
            JointOptions {
                max_iterations: 0,
                ..JointOptions::default()
            },
        ),
        (
            "joint.cost_tolerance",
            JointOptions {
                cost_tolerance: 1.0,
                ..JointOptions::default()
            },
        ),
    ];
    for (field, joint) in cases {
        match joint.validate() {
            Err(RetargetError::InvalidOptions { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}

#[test]
fn a_heavier_elbow_weight_tracks_the_elbow_closer() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let demo = common::mirrored_mocap(&shared.join("data/mocap/left_arm_sweep_motion.csv"));
    let elbow_error = |elbow: f64| {
        let opts = Options {
            points: 30,
            // The elbow's position term, whose error this measures (the default term tracks the
            // wrist-to-elbow direction).
            joint: JointOptions {
                elbow,
                elbow_term: ElbowTerm::Position,
                ..JointOptions::default()
            },
            ..Options::default()
        };
        let o = retarget(&robot, &demo, &opts, &mut NoObserver).unwrap();
        let d = |a: &[f64; 3], b: &[f64; 3]| {
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        };
        let pairs = o.achieved.le.iter().zip(&o.reference.le);
        let pairs = pairs.chain(o.achieved.re.iter().zip(&o.reference.re));
        pairs.map(|(a, b)| d(a, b)).sum::<f64>() / (2 * o.achieved.le.len()) as f64
    };
    // retarget reports bad options as such.
    let opts = Options {
        joint: JointOptions {
            dense_passes: 0,
            ..JointOptions::default()
        },
        ..Options::default()
    };
    match retarget(&robot, &demo, &opts, &mut NoObserver) {
        Err(RetargetError::InvalidOptions { field, .. }) => assert_eq!(field, "joint.dense_passes"),
        other => panic!("{other:?}"),
    }
    let (light, heavy) = (elbow_error(0.1), elbow_error(1.0));
    eprintln!("mean elbow error: weight 0.1 -> {light:.4} m, weight 1 -> {heavy:.4} m");
    assert!(heavy < light, "weight 1: {heavy}, weight 0.1: {light}");
}

/// Guards the scaling of the smoothness weight with the number of path points: the same
/// demonstration, sampled at 50 or at 200 points, balances smoothness against tracking alike (the
/// ratio of the two costs; without the scaling it fell to less than half at 200 points) and tracks
/// its wrists as closely.
#[test]
fn smoothing_does_not_depend_on_the_number_of_path_points() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let demo = common::mirrored_mocap(&shared.join("data/mocap/left_arm_push_motion.csv"));
    // One round, the collision term all but off: what is compared is smoothing against tracking
    // (on the robot's meshes the mirrored push has the forearm in the body, and how far the
    // collision term bends the path there differs with the sampling).
    let run = |points: usize| {
        let mut opts = Options {
            points,
            max_rounds: 1,
            ..Options::default()
        };
        opts.joint.collision = 1e-6;
        retarget(&robot, &demo, &opts, &mut NoObserver).unwrap()
    };
    let (coarse, fine) = (run(50), run(200));
    let ratio = |o: &signmotion_core::retarget::Outcome| {
        let r = o.history.last().unwrap();
        r.smoothness_cost / r.tracking_cost
    };
    let (rc, rf) = (ratio(&coarse), ratio(&fine));
    eprintln!("smoothness / tracking: {rc:.3} at 50 points, {rf:.3} at 200");
    assert!(
        rf > 0.7 * rc && rf < 1.4 * rc,
        "50 points: {rc}, 200 points: {rf}"
    );
    let wrist_error = |o: &signmotion_core::retarget::Outcome| {
        let pairs = o.achieved.rw.iter().zip(&o.reference.rw);
        let pairs = pairs.chain(o.achieved.lw.iter().zip(&o.reference.lw));
        let d =
            |a: &[f64; 3], b: &[f64; 3]| (0..3).map(|c| (a[c] - b[c]).powi(2)).sum::<f64>().sqrt();
        pairs.map(|(a, b)| d(a, b)).sum::<f64>() / (2 * o.achieved.rw.len()) as f64
    };
    let (ec, ef) = (wrist_error(&coarse), wrist_error(&fine));
    eprintln!("mean wrist tracking error: {ec:.4} m at 50 points, {ef:.4} m at 200");
    assert!(
        (ef - ec).abs() < 0.25 * ec,
        "50 points: {ec}, 200 points: {ef}"
    );
}

/// Every method refuses out-of-bounds run options before any work, naming the field.
#[test]
fn out_of_bounds_run_options_name_their_field() {
    let d = Options::default;
    let cases = [
        ("points", Options { points: 2, ..d() }),
        (
            "points",
            Options {
                points: 1_000_000_000,
                ..d()
            },
        ),
        (
            "max_rounds",
            Options {
                max_rounds: 0,
                ..d()
            },
        ),
        (
            "max_rounds",
            Options {
                max_rounds: 101,
                ..d()
            },
        ),
        (
            "max_frames",
            Options {
                max_frames: 1,
                ..d()
            },
        ),
        (
            "safety_margin",
            Options {
                safety_margin: -1.0,
                ..d()
            },
        ),
        (
            "safety_margin",
            Options {
                safety_margin: f64::NAN,
                ..d()
            },
        ),
    ];
    assert!(d().validate().is_ok());
    for (field, o) in cases {
        match o.validate() {
            Err(RetargetError::InvalidOptions { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}
