//! Where the robot can reach the human's wrists (#15): the per-point reach finds every pose the
//! robot itself took on a feasible trajectory, and reports the shortfall of poses moved out of its
//! reach.

use signmotion_core::demo::Demonstration;
use signmotion_core::retarget::reach::{wrist_reach, REACH_ANGLE, REACH_POSITION};
use signmotion_core::retarget::{retarget, NoObserver, Options};
use signmotion_core::robot::Robot;

fn sign(text: &str) -> Demonstration {
    let sign: serde_json::Value = serde_json::from_str(text).unwrap();
    serde_json::from_value(sign["demonstration"].clone()).unwrap()
}

#[test]
fn the_wrist_poses_of_a_feasible_result_are_reachable_and_poses_a_metre_away_fall_short() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let demo = sign(include_str!("../../../assets/signs/together.json"));
    let options = Options {
        points: 20,
        ..Options::default()
    };
    let out = retarget(&robot, &demo, &options, &mut NoObserver).unwrap();
    assert!(out.feasibility.feasible, "the sign retargets feasibly");
    // What the robot did is reachable by definition: the reach must find it at (nearly) every
    // point (a point solved alone may settle elsewhere only where the potential's margin, which
    // the trajectory may undercut between samples, pushes it).
    let own = wrist_reach(&robot, &out.achieved, options.safety_margin);
    assert_eq!(own.position.len(), 20);
    assert!(
        own.reachable_points() >= 18,
        "only {} of 20 of the robot's own wrist poses found reachable: {:?}",
        own.reachable_points(),
        own.position
    );
    for k in 0..20 {
        if own.reachable(k) {
            assert!(own.position[k].iter().all(|&d| d <= REACH_POSITION));
            assert!(own.angle[k].iter().all(|&a| a <= REACH_ANGLE));
            assert!(own.clear[k]);
        }
    }
    // The same poses a metre in front of the robot: out of reach by most of that metre.
    let mut far = out.achieved.clone();
    for p in far.lw.iter_mut().chain(far.rw.iter_mut()) {
        p[0] += 1.0;
    }
    let far_reach = wrist_reach(&robot, &far, options.safety_margin);
    assert_eq!(far_reach.reachable_points(), 0);
    for (k, d) in far_reach.position.iter().enumerate() {
        assert!(
            d.iter().all(|&d| d > 0.4 && d.is_finite()),
            "point {k}: shortfall {d:?} for a metre"
        );
    }
}
