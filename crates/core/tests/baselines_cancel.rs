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
