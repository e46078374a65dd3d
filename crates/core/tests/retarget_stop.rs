//! A stop request is honoured promptly: an observer that asks to stop after k progress reports
//! makes `retarget` end soon after, with [`Status::Cancelled`], finite numbers and a round report
//! that says why.

mod common;

use std::path::PathBuf;

use signmotion_core::retarget::{retarget, Observer, Options, Progress, Stage, Status};
use signmotion_core::robot::Robot;

fn shared() -> Option<PathBuf> {
    common::shared_with("data/mocap")
}

/// Asks to stop once it has received `after` progress reports; counts what arrives afterwards.
struct StopAfter {
    after: usize,
    reports: usize,
    /// Joint-trajectory iterations reported after the first stop request was answered `true`.
    iterations_after_stop: usize,
    asked_true: bool,
    stages: Vec<Stage>,
}

impl Observer for StopAfter {
    fn progress(&mut self, p: &Progress) {
        self.reports += 1;
        self.stages.push(p.stage);
        if self.asked_true && p.stage == Stage::JointTrajectory {
            self.iterations_after_stop += 1;
        }
    }
    fn should_stop(&mut self) -> bool {
        let stop = self.reports >= self.after;
        self.asked_true |= stop;
        stop
    }
}

#[test]
fn stop_request_ends_the_run_promptly_with_cancelled() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let demo = common::mirrored_mocap(&shared.join("data/mocap/left_arm_push_motion.csv"));
    // 0: before the first iteration; then inside the initial guess and inside step 1 of round 1.
    for k in [0usize, 1, 3, 6, 20, 40] {
        let mut obs = StopAfter {
            after: k,
            reports: 0,
            iterations_after_stop: 0,
            asked_true: false,
            stages: Vec::new(),
        };
        let o = retarget(&robot, &demo, &Options::default(), &mut obs).unwrap();
        assert_eq!(o.status, Status::Cancelled, "k = {k}");
        assert_eq!(
            obs.iterations_after_stop, 0,
            "k = {k}: step 1 went on after the stop request"
        );
        assert_eq!(o.rounds_used, 1, "k = {k}: a round began after the stop");
        let last = o.history.last().expect("a round report");
        assert!(
            last.termination.contains("cancelled"),
            "k = {k}: {}",
            last.termination
        );
        assert!(
            !o.feasibility.feasible,
            "k = {k}: a cut-short round is not proven free"
        );
        assert!(
            o.positions.iter().flatten().all(|v| v.is_finite()),
            "k = {k}"
        );
        assert!(o.times.iter().all(|v| v.is_finite()), "k = {k}");
        assert!(o.feasibility.min_distance.is_finite(), "k = {k}");
        assert!(
            [
                last.tracking_cost,
                last.collision_cost,
                last.smoothness_cost,
                last.limit_cost
            ]
            .iter()
            .all(|c| c.is_finite()),
            "k = {k}"
        );
        assert_eq!(obs.stages.last(), Some(&Stage::Done), "k = {k}");
        // The JSON document carries no NaN (serde_json would write null).
        let json = serde_json::to_string(&o).unwrap();
        assert!(!json.contains("null"), "k = {k}: {json:.200}");
    }
}
