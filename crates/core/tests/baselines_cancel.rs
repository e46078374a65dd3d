//! A stop request reaches every baseline through the one entry point: the run ends with a `cancelled`
//! outcome (an outcome, not an error, so the service can tell a cancelled job from a failed one).

use signmotion_core::demo::Demonstration;
use signmotion_core::retarget::{retarget, Method, Observer, Options, Status};
use signmotion_core::robot::Robot;

/// Asks every run to stop and counts how often it was asked.
struct StopAtOnce {
    asked: usize,
}

impl Observer for StopAtOnce {
    fn should_stop(&mut self) -> bool {
        self.asked += 1;
        true
    }
}

fn hello() -> Demonstration {
    let sign: serde_json::Value =
        serde_json::from_str(include_str!("../../../assets/signs/hello.json")).unwrap();
    serde_json::from_value(sign["demonstration"].clone()).unwrap()
}

#[test]
fn a_stopped_baseline_ends_cancelled_not_failed() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let demo = hello();
    for method in [Method::PureIk, Method::PositionScaling, Method::Affine] {
        let mut obs = StopAtOnce { asked: 0 };
        let options = Options {
            method,
            points: 20,
            ..Options::default()
        };
        let out = retarget(&robot, &demo, &options, &mut obs)
            .unwrap_or_else(|e| panic!("{method:?}: a stop request gave an error: {e}"));
        assert!(obs.asked > 0, "{method:?} never asked the observer");
        assert_eq!(out.status, Status::Cancelled, "{method:?}");
        assert!(
            out.positions.iter().flatten().all(|v| v.is_finite()),
            "{method:?}: no NaN leaves a cancelled run"
        );
    }
}

/// Says stop from its `after`-th question on.
struct StopAfter {
    after: usize,
    asked: usize,
}

impl Observer for StopAfter {
    fn should_stop(&mut self) -> bool {
        self.asked += 1;
        self.asked > self.after
    }
}

/// A stop is honoured inside the baselines' solves, not only at their ends (issue #16: a long
/// baseline job ignored cancel): the per-point IK asks before every path point and the affine fit
/// before every frame of its human arm fit (and inside its LM, `cancel.rs`), so a stop asked for
/// after a few questions leaves the rest undone.
#[test]
fn a_stop_is_honoured_within_a_path_point_or_an_lm_iteration() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let demo = hello();
    for method in [Method::PureIk, Method::PositionScaling, Method::Affine] {
        let options = Options {
            method,
            points: 200,
            ..Options::default()
        };
        let mut obs = StopAfter { after: 3, asked: 0 };
        let out = retarget(&robot, &demo, &options, &mut obs).unwrap();
        assert_eq!(out.status, Status::Cancelled, "{method:?}");
        let report = &out.history[0];
        match method {
            // Three frames solved of 200.
            Method::PureIk | Method::PositionScaling => assert!(
                report
                    .termination
                    .starts_with("stopped after 3 of 200 path points"),
                "{method:?}: {}",
                report.termination
            ),
            // Three frames of the first arm's human fit, which asks before every frame; no LM
            // iteration, and the second arm is not fitted after the stop.
            _ => assert!(
                report.iterations == 0 && report.termination.contains("stopped in the human fit"),
                "{method:?}: {} iterations, {}",
                report.iterations,
                report.termination
            ),
        }
        assert_eq!(
            out.positions.len(),
            200,
            "{method:?}: every path point has a row"
        );
        assert!(
            out.positions.iter().flatten().all(|v| v.is_finite()),
            "{method:?}"
        );
        assert!(!out.feasibility.feasible, "{method:?}: not proven free");
    }
}
