//! The JSON view of the model and of a configuration's link poses.

use signmotion_core::demo::Side;
use signmotion_core::robot::Robot;

#[test]
fn view_lists_links_primitives_joints_and_pairs() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let v = robot.view();
    assert_eq!(v.links.len(), robot.link_names().len());
    assert_eq!(v.actuated.len(), 26);
    assert_eq!(v.pairs.len(), robot.pairs().len());
    assert_eq!(v.base_link, "yumi_base_link");
    for (a, name) in v.actuated.iter().zip(robot.joint_names()) {
        assert_eq!(&a.name, name);
        assert!(a.lower < a.upper && a.velocity > 0.0, "{name}");
    }
    let json: serde_json::Value = serde_json::to_value(&v).unwrap();
    let links = json["links"].as_array().unwrap();
    let shapes: usize = links
        .iter()
        .map(|l| l["shapes"].as_array().unwrap().len())
        .sum();
    assert!(shapes >= 40, "{shapes}");
    for l in links {
        for s in l["shapes"].as_array().unwrap() {
            let t = s["type"].as_str().unwrap();
            assert!(["capsule", "sphere", "box", "cylinder"].contains(&t), "{t}");
            assert_eq!(s["pose"].as_array().unwrap().len(), 7);
        }
    }
    // Every link below the base has its parent named; the hand's coupled joints say so.
    let link11 = json["joints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|j| j["name"] == "link11")
        .unwrap();
    assert_eq!(link11["multiplier"], 1.06);
    assert_eq!(link11["variable"], 17);
    let j1 = json["joints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|j| j["name"] == "yumi_joint_1_l")
        .unwrap();
    assert_eq!(j1["type"], "revolute");
    assert!(j1.get("multiplier").is_none());
}

#[test]
fn link_poses_view_matches_fk() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    robot.fk(&robot.home(), &mut st);
    let poses = robot.link_poses_view(&st);
    assert_eq!(poses.len(), robot.link_names().len());
    let w = robot.wrist_link(Side::Right);
    let p = robot.link_pose(&st, w);
    assert_eq!(
        poses[w][0..3],
        [p.translation.x, p.translation.y, p.translation.z]
    );
    assert_eq!(
        poses[w][3..7],
        [p.rotation.w, p.rotation.i, p.rotation.j, p.rotation.k]
    );
    let base = robot.base_link();
    assert_eq!(poses[base], [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
}

#[test]
fn fk_arms_poses_the_arms_like_fk() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let (mut a, mut b) = (robot.new_state(), robot.new_state());
    let mut q = robot.home();
    q[3] = 0.4;
    q[12] = -0.7;
    robot.fk(&q, &mut a);
    robot.fk_arms(&q, &mut b);
    for side in Side::BOTH {
        assert_eq!(robot.wrist_pose(&a, side), robot.wrist_pose(&b, side));
        assert_eq!(
            robot.elbow_position(&a, side),
            robot.elbow_position(&b, side)
        );
    }
}

#[test]
#[should_panic(expected = "without a full Robot::fk")]
fn collision_after_fk_arms_only_is_refused() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    robot.fk_arms(&robot.home(), &mut st);
    let _ = robot.min_distance(&st);
}
