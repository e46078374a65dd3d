//! Forward kinematics and Jacobians of the built-in robot against an independent reference: the URDF
//! is read here with roxmltree (not urdf-rs) and its transforms composed plainly as 4x4 matrices.

mod common;

use common::Rng;
use nalgebra::{Matrix3, Matrix4, Vector3};
use signmotion_core::demo::Side;
use signmotion_core::math::log_so3;
use signmotion_core::robot::{ArmJacobians, Robot};
use std::collections::HashMap;

const URDF: &str = include_str!("../../../assets/robots/yumi-inspire/yumi_inspire.urdf");

struct RefJoint {
    parent: String,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
    movable: bool,
    mimic: Option<(String, f64, f64)>,
}

fn nums(s: &str) -> [f64; 3] {
    let v: Vec<f64> = s.split_whitespace().map(|x| x.parse().unwrap()).collect();
    [v[0], v[1], v[2]]
}

/// link name -> joint (whose child it is), parsed with roxmltree.
fn reference_joints() -> HashMap<String, (String, RefJoint)> {
    let doc = roxmltree::Document::parse(URDF).unwrap();
    let mut m = HashMap::new();
    for j in doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("joint"))
    {
        let child = |tag: &str| j.children().find(|n| n.has_tag_name(tag));
        let o = child("origin");
        let rj = RefJoint {
            parent: child("parent")
                .unwrap()
                .attribute("link")
                .unwrap()
                .to_string(),
            xyz: o.and_then(|o| o.attribute("xyz")).map_or([0.0; 3], nums),
            rpy: o.and_then(|o| o.attribute("rpy")).map_or([0.0; 3], nums),
            axis: child("axis")
                .and_then(|a| a.attribute("xyz"))
                .map_or([1.0, 0.0, 0.0], nums),
            movable: j.attribute("type") != Some("fixed"),
            mimic: child("mimic").map(|mm| {
                (
                    mm.attribute("joint").unwrap().to_string(),
                    mm.attribute("multiplier")
                        .map_or(1.0, |x| x.parse().unwrap()),
                    mm.attribute("offset").map_or(0.0, |x| x.parse().unwrap()),
                )
            }),
        };
        m.insert(
            child("child")
                .unwrap()
                .attribute("link")
                .unwrap()
                .to_string(),
            (j.attribute("name").unwrap().to_string(), rj),
        );
    }
    m
}

fn rot_x(a: f64) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, 0.0, a.cos(), -a.sin(), 0.0, a.sin(), a.cos())
}
fn rot_y(a: f64) -> Matrix3<f64> {
    Matrix3::new(a.cos(), 0.0, a.sin(), 0.0, 1.0, 0.0, -a.sin(), 0.0, a.cos())
}
fn rot_z(a: f64) -> Matrix3<f64> {
    Matrix3::new(a.cos(), -a.sin(), 0.0, a.sin(), a.cos(), 0.0, 0.0, 0.0, 1.0)
}
/// Rodrigues' formula.
fn rot_axis(k: &Vector3<f64>, a: f64) -> Matrix3<f64> {
    let k = k.normalize();
    let kx = Matrix3::new(0.0, -k.z, k.y, k.z, 0.0, -k.x, -k.y, k.x, 0.0);
    Matrix3::identity() + kx * a.sin() + kx * kx * (1.0 - a.cos())
}
fn hom(r: Matrix3<f64>, t: Vector3<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&t);
    m
}

/// Value of every URDF joint from the actuated configuration (mimic applied), by name.
fn joint_values(
    robot: &Robot,
    q: &[f64],
    joints: &HashMap<String, (String, RefJoint)>,
) -> HashMap<String, f64> {
    let mut v: HashMap<String, f64> = robot
        .joint_names()
        .iter()
        .cloned()
        .zip(q.iter().copied())
        .collect();
    for (name, j) in joints.values() {
        if let Some((src, m, o)) = &j.mimic {
            v.insert(name.clone(), m * v[src] + o);
        }
    }
    v
}

/// Pose of a link in the frame of `yumi_base_link`, composed from the root.
fn reference_pose(
    link: &str,
    vals: &HashMap<String, f64>,
    joints: &HashMap<String, (String, RefJoint)>,
) -> Matrix4<f64> {
    fn in_root(
        link: &str,
        vals: &HashMap<String, f64>,
        joints: &HashMap<String, (String, RefJoint)>,
    ) -> Matrix4<f64> {
        let Some((name, j)) = joints.get(link) else {
            return Matrix4::identity();
        };
        let origin = hom(
            rot_z(j.rpy[2]) * rot_y(j.rpy[1]) * rot_x(j.rpy[0]),
            Vector3::from(j.xyz),
        );
        let motion = if j.movable {
            hom(
                rot_axis(&Vector3::from(j.axis), vals[name]),
                Vector3::zeros(),
            )
        } else {
            Matrix4::identity()
        };
        in_root(&j.parent, vals, joints) * origin * motion
    }
    in_root("yumi_base_link", vals, joints)
        .try_inverse()
        .unwrap()
        * in_root(link, vals, joints)
}

#[test]
fn fk_matches_plain_composition_of_urdf_transforms() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let joints = reference_joints();
    let mut st = robot.new_state();
    let mut rng = Rng(0x9E3779B97F4A7C15);
    let mut configs = vec![vec![0.0; robot.dof()], robot.home()];
    for _ in 0..20 {
        configs.push(rng.config(&robot));
    }
    for q in &configs {
        robot.fk(q, &mut st);
        let vals = joint_values(&robot, q, &joints);
        for (l, name) in robot.link_names().iter().enumerate() {
            let want = reference_pose(name, &vals, &joints);
            let got = robot.link_pose(&st, l).to_homogeneous();
            let err = (want - got).abs().max();
            assert!(
                err < 1e-12,
                "link {name}: FK differs from the reference by {err:e}"
            );
        }
    }
}

#[test]
fn builtin_model_has_the_api_shape() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    assert_eq!(robot.dof(), 26);
    assert_eq!(robot.arm_joints(Side::Right), 7..14);
    assert_eq!(robot.hand_joints(Side::Left), 14..20);
    let n = robot.joint_names();
    assert_eq!(
        &n[0..7],
        [
            "yumi_joint_1_l",
            "yumi_joint_2_l",
            "yumi_joint_7_l",
            "yumi_joint_3_l",
            "yumi_joint_4_l",
            "yumi_joint_5_l",
            "yumi_joint_6_l"
        ]
    );
    assert_eq!(
        &n[14..20],
        ["link4", "link3", "link2", "link1", "link51", "link5"]
    );
    assert_eq!(
        &n[20..26],
        ["Link4", "Link3", "Link2", "Link1", "Link51", "Link5"]
    );
    for (s, y) in [(Side::Left, 0.0725), (Side::Right, -0.0725)] {
        let sh = robot.shoulder(s);
        assert!(
            (sh - Vector3::new(0.05355, y, 0.41492)).norm() < 1e-12,
            "{sh:?}"
        );
    }
    assert_eq!(
        &robot.home()[0..14],
        [-1.5, -1.5, 1.5, 0.0, 0.0, 0.0, 0.0, 1.5, -1.5, -1.5, 0.0, 0.0, 0.0, 0.0]
    );
    assert_eq!(
        robot.link_names()[robot.wrist_link(Side::Left)],
        "yumi_link_7_l"
    );
    assert_eq!(
        robot.link_names()[robot.elbow_link(Side::Right)],
        "yumi_link_4_r"
    );
    // Limits straight from the URDF.
    assert_eq!(robot.lower()[3], -2.15548162621);
    assert_eq!(robot.upper()[4], 5.06145483078);
    assert_eq!(robot.velocity_limits()[6], 6.98131700798);
    assert_eq!((robot.lower()[18], robot.upper()[18]), (0.0, 0.4));
}

fn perturbed(q: &[f64], i: usize, h: f64) -> Vec<f64> {
    let mut p = q.to_vec();
    p[i] += h;
    p
}

#[test]
fn arm_jacobians_match_central_differences() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    let mut sp = robot.new_state();
    let mut sm = robot.new_state();
    let mut rng = Rng(42);
    let h = 1e-6;
    let mut jac = ArmJacobians::default();
    for k in 0..10 {
        let q = if k == 0 {
            robot.home()
        } else {
            rng.config(&robot)
        };
        robot.fk(&q, &mut st);
        for side in Side::BOTH {
            robot.arm_jacobians(&st, side, &mut jac);
            for (col, i) in robot.arm_joints(side).enumerate() {
                robot.fk(&perturbed(&q, i, h), &mut sp);
                robot.fk(&perturbed(&q, i, -h), &mut sm);
                let (wp, wm) = (robot.wrist_pose(&sp, side), robot.wrist_pose(&sm, side));
                let dw = (wp.translation.vector - wm.translation.vector) / (2.0 * h);
                let de =
                    (robot.elbow_position(&sp, side) - robot.elbow_position(&sm, side)) / (2.0 * h);
                // World-frame angular velocity: R+ = Exp(w 2h) R-.
                let rp = wp.rotation.to_rotation_matrix().into_inner();
                let rm = wm.rotation.to_rotation_matrix().into_inner();
                let dr = log_so3(&(rp * rm.transpose())) / (2.0 * h);
                for (name, a, b) in [
                    ("wrist_lin", jac.wrist_lin.column(col).into_owned(), dw),
                    ("wrist_ang", jac.wrist_ang.column(col).into_owned(), dr),
                    ("elbow_lin", jac.elbow_lin.column(col).into_owned(), de),
                ] {
                    let err = (a - b).norm();
                    assert!(
                        err < 1e-6,
                        "{side:?} {name} column {col}: analytic {a:?} vs FD {b:?} (err {err:e})"
                    );
                }
            }
        }
    }
}

#[test]
fn point_and_angular_jacobians_match_central_differences_with_couplings() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let (mut st, mut sp, mut sm) = (robot.new_state(), robot.new_state(), robot.new_state());
    let mut rng = Rng(7);
    let h = 1e-6;
    let mut jp = vec![Vector3::zeros(); robot.dof()];
    let mut ja = vec![Vector3::zeros(); robot.dof()];
    let links: Vec<&str> = vec![
        "link11",
        "Link53",
        "link52",
        "yumi_link_5_r",
        "Link111",
        "yumi_link_4_l",
        "yumi_body",
    ];
    for _ in 0..5 {
        let q = rng.config(&robot);
        robot.fk(&q, &mut st);
        for name in &links {
            let l = robot.link_id(name).unwrap();
            let local = Vector3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 0.1;
            let p = robot.link_pose(&st, l) * nalgebra::Point3::from(local);
            robot.point_jacobian(&st, l, &p.coords, &mut jp);
            robot.angular_jacobian(&st, l, &mut ja);
            for i in 0..robot.dof() {
                robot.fk(&perturbed(&q, i, h), &mut sp);
                robot.fk(&perturbed(&q, i, -h), &mut sm);
                let pp = robot.link_pose(&sp, l) * nalgebra::Point3::from(local);
                let pm = robot.link_pose(&sm, l) * nalgebra::Point3::from(local);
                let fd = (pp - pm) / (2.0 * h);
                assert!(
                    (jp[i] - fd).norm() < 1e-6,
                    "{name} var {i}: {:?} vs {fd:?}",
                    jp[i]
                );
                let rp = robot
                    .link_pose(&sp, l)
                    .rotation
                    .to_rotation_matrix()
                    .into_inner();
                let rm = robot
                    .link_pose(&sm, l)
                    .rotation
                    .to_rotation_matrix()
                    .into_inner();
                let fw = log_so3(&(rp * rm.transpose())) / (2.0 * h);
                assert!(
                    (ja[i] - fw).norm() < 1e-6,
                    "{name} var {i} angular: {:?} vs {fw:?}",
                    ja[i]
                );
            }
        }
    }
}

/// The angle of a revolute joint recovered from the FK poses of its parent and child links.
fn joint_angle(
    robot: &Robot,
    st: &signmotion_core::robot::KinState,
    link: &str,
    j: &RefJoint,
) -> f64 {
    let parent = robot
        .link_pose(st, robot.link_id(&j.parent).unwrap())
        .rotation
        .to_rotation_matrix()
        .into_inner();
    let child = robot
        .link_pose(st, robot.link_id(link).unwrap())
        .rotation
        .to_rotation_matrix()
        .into_inner();
    let origin = rot_z(j.rpy[2]) * rot_y(j.rpy[1]) * rot_x(j.rpy[0]);
    let w = log_so3(&(origin.transpose() * parent.transpose() * child));
    w.dot(&Vector3::from(j.axis).normalize())
}

#[test]
fn coupled_joints_move_as_configured() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let joints = reference_joints();
    let mut st = robot.new_state();
    // The documented multipliers are in the URDF.
    let mult = |link: &str| joints[link].1.mimic.as_ref().map(|m| (m.0.clone(), m.1));
    for (pre, side) in [("link", Side::Left), ("Link", Side::Right)] {
        for f in 1..=4 {
            assert_eq!(
                mult(&format!("{pre}{f}{f}")),
                Some((format!("{pre}{f}"), 1.06))
            );
        }
        assert_eq!(mult(&format!("{pre}52")), Some((format!("{pre}51"), -1.0)));
        assert_eq!(mult(&format!("{pre}53")), Some((format!("{pre}51"), -1.1)));
        // Close the hand part way: every one of the 12 joints takes its configured value.
        let mut q = robot.home();
        let closed = robot.hand_closed(side);
        for (k, v) in robot.hand_joints(side).enumerate() {
            q[v] = 0.7 * closed[k];
        }
        robot.fk(&q, &mut st);
        let vals = joint_values(&robot, &q, &joints);
        let mut moved = 0;
        for (link, (name, j)) in joints
            .iter()
            .filter(|(l, _)| l.starts_with(pre) && !l.ends_with("111"))
        {
            let got = joint_angle(&robot, &st, link, j);
            assert!(
                (got - vals[name]).abs() < 1e-9,
                "{name}: angle {got} vs configured {}",
                vals[name]
            );
            if got.abs() > 0.1 {
                moved += 1;
            }
        }
        assert_eq!(
            moved, 12,
            "all 12 joints of the {side:?} hand move with its 6 variables"
        );
    }
}

#[test]
fn hand_frame_offset_agrees_with_the_hand_geometry() {
    // R_wristlink = R_canonical * R_c: canonical axes in the wrist frame are the rows of R_c.
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    robot.fk(&robot.home(), &mut st);
    for (side, pre) in [(Side::Left, "link"), (Side::Right, "Link")] {
        let w = robot.wrist_pose(&st, side);
        let local = |name: &str| {
            w.inverse()
                * nalgebra::Point3::from(
                    robot
                        .link_pose(&st, robot.link_id(name).unwrap())
                        .translation
                        .vector,
                )
        };
        let rc = robot
            .hand_frame_offset(side)
            .to_rotation_matrix()
            .into_inner();
        let (xc, yc, zc): (Vector3<f64>, Vector3<f64>, Vector3<f64>) = (
            rc.row(0).transpose(),
            rc.row(1).transpose(),
            rc.row(2).transpose(),
        );
        // x along the fingers: wrist to the middle finger's base.
        let middle: nalgebra::Point3<f64> = local(&format!("{pre}2"));
        assert!(
            middle.coords.normalize().dot(&xc) > 0.95,
            "{side:?}: fingers not along x_c"
        );
        assert!(robot.hand_axis().dot(&xc) > 0.999);
        // The thumb (in front of the palm) is on the palm side: -z_c.
        let thumb: nalgebra::Point3<f64> = local(&format!("{pre}53"));
        assert!(
            thumb.coords.dot(&zc) < -0.01,
            "{side:?}: thumb not on the palm side"
        );
        // y: thumb side for the right hand, little-finger side for the left hand.
        let index: nalgebra::Point3<f64> = local(&format!("{pre}1"));
        let little: nalgebra::Point3<f64> = local(&format!("{pre}4"));
        let toward_little = (little - index).dot(&yc);
        match side {
            Side::Left => assert!(
                toward_little > 0.04,
                "left: y_c should point to the little finger"
            ),
            Side::Right => assert!(
                toward_little < -0.04,
                "right: y_c should point to the thumb side"
            ),
        }
    }
}
