//! The imported video clips retarget to feasible trajectories (default method, built-in robot).

mod common;

use signmotion_core::pose::{import_pose, PoseImportOptions};
use signmotion_core::retarget::assess::assess;
use signmotion_core::retarget::{retarget, NoObserver, Options, Status};
use signmotion_core::robot::Robot;

fn shared_pose_dir() -> Option<std::path::PathBuf> {
    common::shared_with("data/pose").map(|root| root.join("data/pose"))
}

#[test]
fn both_imported_clips_retarget_feasibly() {
    let Some(dir) = shared_pose_dir() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    for name in ["sign_example_97f.pose", "sign_7bd6dd_91f.pose"] {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        let demo = import_pose(&bytes, &PoseImportOptions::default()).unwrap();
        let o = retarget(&robot, &demo, &Options::default(), &mut NoObserver)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        eprintln!("{name}: status {:?}, rounds {}", o.status, o.rounds_used);
        assert_eq!(o.status, Status::Feasible, "{name}: {:?}", o.feasibility);
        let flat: Vec<f64> = o.positions.iter().flatten().copied().collect();
        let f = assess(&robot, &o.times, &flat);
        assert!(f.feasible && f.colliding_segments == 0, "{name}: {f:?}");
    }
}
