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

/// Frames `range` of a clip, as a clip of its own.
fn cut(f: &signmotion_core::pose::format::PoseFile, range: std::ops::Range<usize>) -> Vec<u8> {
    let mut out = f.clone();
    let b = &f.body;
    let per = b.people * b.points;
    out.body.frames = range.len();
    out.body.data = b.data[range.start * per * b.dims..range.end * per * b.dims].to_vec();
    out.body.confidence = b.confidence[range.start * per..range.end * per].to_vec();
    out.to_v0_2_bytes().unwrap()
}

/// Real clips are short, or lose a hand for a while: a 5-frame clip and a clip whose right hand is
/// not tracked for 40 frames still import and retarget (issue #14: keep it so).
#[test]
fn a_five_frame_clip_and_a_clip_losing_a_hand_for_a_stretch_still_retarget() {
    let Some(dir) = shared_pose_dir() else { return };
    let bytes = std::fs::read(dir.join("sign_example_97f.pose")).unwrap();
    let file = signmotion_core::pose::format::read_pose(&bytes).unwrap();
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let run = |bytes: &[u8], what: &str| {
        let demo = import_pose(bytes, &PoseImportOptions::default())
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        let o = retarget(&robot, &demo, &Options::default(), &mut NoObserver)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(
            o.positions.iter().flatten().all(|v| v.is_finite()),
            "{what}: finite joints"
        );
        eprintln!("{what}: {:?} in {} rounds", o.status, o.rounds_used);
        assert_ne!(o.status, Status::Cancelled, "{what}");
        (demo, o)
    };
    let (demo, _) = run(&cut(&file, 40..45), "5 frames");
    assert_eq!(demo.frames.len(), 5);

    // The right hand's landmarks unseen in frames 30..70.
    let mut lost = file.clone();
    let (offset, c) = lost.header.component("RIGHT_HAND_LANDMARKS").unwrap();
    let (n, points) = (c.points.len(), lost.body.points);
    for fr in 30..70 {
        for pt in offset..offset + n {
            lost.body.confidence[fr * points + pt] = 0.0;
        }
    }
    let (_, o) = run(
        &lost.to_v0_2_bytes().unwrap(),
        "right hand lost for 40 frames",
    );
    assert_eq!(o.status, Status::Feasible, "{:?}", o.feasibility);
}
