//! Every baseline through the one entry point, on the shared mocap demonstrations (made two-armed by
//! mirroring the left arm through the sagittal plane, y -> -y): a complete result document each; and
//! on a demonstration whose hands cross in front of the body, `pure-ik` is infeasible and `dmp`
//! feasible.

mod common;

use std::path::PathBuf;

use signmotion_core::demo::Demonstration;
use signmotion_core::metrics::Similarity;
use signmotion_core::retarget::{retarget, Method, NoObserver, Options, Outcome};
use signmotion_core::robot::Robot;

fn shared() -> Option<PathBuf> {
    common::shared_with("data/mocap")
}

fn mocap(shared: &std::path::Path, file: &str) -> Demonstration {
    common::mirrored_mocap(&shared.join("data/mocap").join(file))
}

const BASELINES: [Method; 3] = [Method::PureIk, Method::PositionScaling, Method::Affine];

fn assert_complete(robot: &Robot, o: &Outcome, points: usize) {
    assert_eq!(o.positions.len(), points);
    assert_eq!(o.times.len(), points);
    assert_eq!(o.joint_names, robot.joint_names());
    assert!(o.times.windows(2).all(|w| w[1] > w[0]), "times increase");
    for row in &o.positions {
        assert_eq!(row.len(), robot.dof());
        assert!(row.iter().all(|v| v.is_finite()));
    }
    for t in [&o.achieved, &o.reference, &o.human] {
        for l in [
            t.lw.len(),
            t.rw.len(),
            t.le.len(),
            t.re.len(),
            t.lwo.len(),
            t.rwo.len(),
        ] {
            assert_eq!(l, points);
        }
    }
    assert!(o.feasibility.checked_configurations >= points - 1);
    assert!(o.feasibility.min_distance.is_finite());
    assert_eq!(o.history.len(), o.rounds_used);
    let sim: Similarity =
        serde_json::from_value(o.similarity.clone().expect("similarity is computed")).unwrap();
    let f = &sim.frechet;
    for v in [
        f.lw,
        f.rw,
        f.le,
        f.re,
        f.lrw,
        f.lew,
        f.rew,
        f.lwo,
        f.rwo,
        f.lwo_euler,
        f.rwo_euler,
    ] {
        assert!(v.is_finite() && v >= 0.0, "{f:?}");
    }
    // The document round-trips through JSON.
    let back: Outcome = serde_json::from_str(&serde_json::to_string(o).unwrap()).unwrap();
    assert_eq!(back.positions, o.positions);
}

#[test]
fn every_baseline_returns_a_complete_result_on_every_mocap_file() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut files: Vec<String> = std::fs::read_dir(shared.join("data/mocap"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".csv"))
        .collect();
    files.sort();
    assert!(!files.is_empty());
    for f in &files {
        let demo = mocap(&shared, f);
        for method in BASELINES {
            let options = Options {
                method,
                ..Options::default()
            };
            let o = retarget(&robot, &demo, &options, &mut NoObserver)
                .unwrap_or_else(|e| panic!("{f} {method:?}: {e}"));
            assert_eq!(o.method, method);
            assert_complete(&robot, &o, options.points);
            eprintln!(
                "{f} {}: feasible {} min distance {:.4} ({} / {}) colliding segments {}",
                method.as_str(),
                o.feasibility.feasible,
                o.feasibility.min_distance,
                o.feasibility.min_distance_pair[0],
                o.feasibility.min_distance_pair[1],
                o.feasibility.colliding_segments
            );
        }
    }
}

/// The mirrored sweep with both arms shifted towards the midline until each wrist passes 4 cm beyond
/// it at the sweep's extreme: the hands cross in front of the body.
fn crossing(shared: &std::path::Path) -> Demonstration {
    let mut demo = mocap(shared, "left_arm_sweep_motion.csv");
    let min_y = demo
        .frames
        .iter()
        .map(|f| f.left.wrist[1])
        .fold(f64::INFINITY, f64::min);
    let d = min_y + 0.04;
    for f in &mut demo.frames {
        for (arm, s) in [(&mut f.left, -1.0), (&mut f.right, 1.0)] {
            arm.wrist[1] += s * d;
            arm.elbow[1] += s * d;
            if let Some(sh) = arm.shoulder.as_mut() {
                sh[1] += s * d;
            }
        }
    }
    let crossed = demo
        .frames
        .iter()
        .any(|f| f.left.wrist[1] < f.right.wrist[1]);
    assert!(crossed, "the constructed demonstration must cross");
    demo
}

#[test]
fn crossing_hands_pure_ik_infeasible_dmp_feasible() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let demo = crossing(&shared);
    let run = |method| {
        retarget(
            &robot,
            &demo,
            &Options {
                method,
                ..Options::default()
            },
            &mut NoObserver,
        )
        .unwrap()
    };
    let pure = run(Method::PureIk);
    assert_complete(&robot, &pure, 50);
    assert!(
        !pure.feasibility.feasible && !pure.feasibility.collision_free,
        "pure-ik should collide on crossing hands: {:?}",
        pure.feasibility
    );
    let dmp = run(Method::Dmp);
    assert!(
        dmp.feasibility.feasible,
        "dmp should resolve the crossing: {:?}",
        dmp.feasibility
    );
}
