//! Pre-processing: placement, resampling, the wrist translation (Eq. 4) and the finger mapping (Eq. 8).

use nalgebra::{Matrix3, Rotation3, Vector3};
use signmotion_core::demo::{
    ArmSample, DemoFrame, Demonstration, Frame, GloveCalibration, Placement,
};
use signmotion_core::math::{quat_from_wxyz, rotation_angle};
use signmotion_core::preprocess::{
    map_glove, map_hand_closure, paths, place, preprocess, resample, robot_wrist, GloveMap,
    RobotHand,
};

fn arm(x: f64, yaw: f64) -> ArmSample {
    let q = quat_from_wxyz([(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()]);
    ArmSample {
        wrist: [x, 0.2, 0.1],
        wrist_quat: [q.w, q.i, q.j, q.k],
        elbow: [x - 0.25, 0.2, 0.1],
        shoulder: None,
        glove: None,
        hand: Some([x, 0.0, 0.0, 0.0, 0.0, 1.0 - x]),
    }
}

/// Three frames at t = 0, 1, 3 moving linearly in x (0, 0.1, 0.3) and turning about z (0, 0.5, 1.5).
fn demo() -> Demonstration {
    let f = |t: f64| Frame {
        t,
        left: arm(0.1 * t, 0.5 * t),
        right: arm(0.1 * t, -0.5 * t),
    };
    Demonstration {
        format: None,
        name: None,
        frame: DemoFrame::Torso,
        placement: None,
        body: None,
        glove_calibration: None,
        source: None,
        frames: vec![f(0.0), f(1.0), f(3.0)],
        warnings: vec![],
    }
}

fn yaw(r: &Matrix3<f64>) -> f64 {
    r[(1, 0)].atan2(r[(0, 0)])
}

/// Resampling is uniform in time, exact at the ends, linear for positions and geodesic for
/// orientations (a constant-rate turn is reproduced to 1e-12).
#[test]
fn resample_uniform_in_time() {
    let p = resample(&paths(&demo()), 7).unwrap();
    assert_eq!(p.times, vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]);
    for (k, &t) in p.times.iter().enumerate() {
        assert!((p.left.wrist[k].x - 0.1 * t).abs() < 1e-12);
        assert!((yaw(&p.left.wrist_rot[k]) - 0.5 * t).abs() < 1e-12);
        assert!((yaw(&p.right.wrist_rot[k]) + 0.5 * t).abs() < 1e-12);
        assert!((p.left.hand.as_ref().unwrap()[k][0] - 0.1 * t).abs() < 1e-12);
    }
    assert!(resample(&paths(&demo()), 1).is_err());
}

/// Placement priority: a request's override, then the demonstration's own, then the robot's default.
#[test]
fn placement_priority_and_transform() {
    let d = demo();
    let robot_default = Placement {
        translation: [1.0, 0.0, 0.0],
        rotation: None,
    };
    let own = Placement {
        translation: [0.0, 2.0, 0.0],
        rotation: None,
    };
    let half_turn = Placement {
        translation: [0.0, 0.0, 3.0],
        rotation: Some([0.0, 0.0, 0.0, 1.0]),
    };
    let p = place(&d, None, &robot_default).unwrap();
    assert_eq!(p.frame, DemoFrame::RobotBase);
    assert_eq!(p.frames[0].left.wrist, [1.0, 0.2, 0.1]);
    let mut d2 = d.clone();
    d2.placement = Some(own);
    assert_eq!(
        place(&d2, None, &robot_default).unwrap().frames[0]
            .left
            .wrist,
        [0.0, 2.2, 0.1]
    );
    let p = place(&d2, Some(&half_turn), &robot_default).unwrap();
    let w = p.frames[2].left.wrist;
    assert!(
        (w[0] + 0.3).abs() < 1e-12 && (w[1] + 0.2).abs() < 1e-12 && (w[2] - 3.1).abs() < 1e-12,
        "{w:?}"
    );
    let r = quat_from_wxyz(p.frames[2].left.wrist_quat)
        .to_rotation_matrix()
        .into_inner();
    assert!((yaw(&r) - (1.5 - std::f64::consts::PI)).abs() < 1e-12);
    let mut rb = d;
    rb.frame = DemoFrame::RobotBase;
    assert_eq!(place(&rb, Some(&half_turn), &robot_default).unwrap(), rb);
}

/// Eq. 4: the robot's hand tip lands on the human's virtual hand tip (1e-12 m) for any hand pose;
/// with the YuMi-like numbers (L_H = 0.145, L_R = 0.2, link z along the fingers) the wrist moves back
/// 5.5 cm along the fingers.
#[test]
fn wrist_translation_puts_robot_tip_on_virtual_tip() {
    let yumi = RobotHand {
        hand_length: 0.2,
        pointing_axis: Vector3::z(),
        fixed_rotation: Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2)
            .into_inner(),
    };
    let (pw, rw) = robot_wrist(&Vector3::zeros(), &Matrix3::identity(), 0.145, &yumi);
    assert!((pw - Vector3::new(-0.055, 0.0, 0.0)).norm() < 1e-12);
    assert!((rw * Vector3::z() - Vector3::x()).norm() < 1e-12);
    for k in 0..10 {
        let r = Rotation3::from_euler_angles(0.3 * k as f64, -0.2 * k as f64, 0.7 * k as f64)
            .into_inner();
        let p = Vector3::new(0.1 * k as f64, 0.3, -0.2);
        let (pw, rw) = robot_wrist(&p, &r, 0.145, &yumi);
        let human_tip = p + r * Vector3::x() * 0.145;
        let robot_tip = pw + rw * yumi.pointing_axis * yumi.hand_length;
        assert!((human_tip - robot_tip).norm() < 1e-12);
        assert!(rotation_angle(&rw, &(r * yumi.fixed_rotation)) < 1e-12);
    }
    // The whole pipeline applies it to every path point.
    let p = preprocess(
        &demo(),
        None,
        &Placement {
            translation: [0.0; 3],
            rotation: None,
        },
        4,
        &[yumi.clone(), yumi],
    )
    .unwrap();
    assert_eq!(p.len(), 4);
    assert!((p.left.wrist[0] - Vector3::new(-0.055, 0.2, 0.1)).norm() < 1e-12);
}

/// Eq. 8: calibration extremes map to the open and the closed hand, midpoints to the middle,
/// readings beyond the calibration are clamped; the 14-angle map reads the documented sensors; a
/// short glove is an error.
#[test]
fn finger_mapping() {
    let cal = GloveCalibration {
        min: vec![0.0; 14],
        max: (0..14).map(|i| 10.0 + i as f64).collect(),
    };
    // (The Inspire's fingers close towards their open limits: open above closed, as here.)
    let open = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5];
    let closed = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
    let map = GloveMap::glove14();
    assert_eq!(
        map_glove(&[0.0; 14], &cal, &map, &open, &closed).unwrap(),
        open
    );
    assert_eq!(
        map_glove(&cal.max, &cal, &map, &open, &closed).unwrap(),
        closed
    );
    let mut g = vec![0.0; 14];
    g[12] = 22.0; // little MCP at its max
    g[13] = 50.0; // little PIP beyond its max: clamped
    g[2] = 6.0; // thumb-index abduction at half its range
    let q = map_glove(&g, &cal, &map, &open, &closed).unwrap();
    assert!(q[0].abs() < 1e-12, "little fully closed: {q:?}");
    assert!((q[5] - 1.0).abs() < 1e-12, "thumb rotation at half: {q:?}");
    assert_eq!(&q[1..5], &open[1..5]);
    assert!(map_glove(&[0.0; 13], &cal, &map, &open, &closed).is_err());
    let q = map_hand_closure(&[0.5; 6], &open, &closed);
    assert!(
        q.iter()
            .zip([0.5, 0.6, 0.7, 0.8, 0.9, 1.0])
            .all(|(a, b)| (a - b).abs() < 1e-12),
        "{q:?}"
    );
}

/// Guards the direction of the finger mapping: a flat human hand (closures 0) opens the robot's
/// hand (its neutral pose) and a fist (closures 1) closes it (towards its closed pose, until its
/// links touch), which on the built-in Inspire hands brings every fingertip nearer the palm (the
/// thumb, which closes last, finds the curled index finger in its way); a hand without finger
/// data stays neutral. (The map once ran from the joints' lower to upper limits,
/// and the Inspire's fingers curl towards their lower limits: a flat hand made a fist.)
#[test]
fn a_flat_hand_opens_the_robot_hand_and_a_fist_closes_it() {
    use signmotion_core::demo::Side;
    use signmotion_core::preprocess::{ArmPath, HumanPaths};
    use signmotion_core::retarget::dmp_method::hand_targets;
    use signmotion_core::robot::Robot;
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let still = |hand| ArmPath {
        wrist: vec![Vector3::zeros(); 2],
        wrist_rot: vec![Matrix3::identity(); 2],
        elbow: vec![Vector3::zeros(); 2],
        shoulder: None,
        glove: None,
        hand,
    };
    let paths = HumanPaths {
        times: vec![0.0, 1.0],
        left: still(Some(vec![[0.0; 6], [1.0; 6]])),
        right: still(None),
    };
    let q = hand_targets(&robot, &demo(), &paths).unwrap();
    assert_eq!(q[0][..6], robot.hand_neutral(Side::Left));
    // The fist, as far as the hand's own links let it close (its fingers meet its palm).
    assert_eq!(
        q[1][..6],
        robot
            .hand_within_contact(Side::Left, &robot.hand_closed(Side::Left))
            .q
    );
    assert_eq!(q[1][6..], robot.hand_neutral(Side::Right));
    // Each finger's last link nearer the palm in the fist.
    let names = robot.link_names();
    let id = |n: &str| names.iter().position(|x| x == n).unwrap();
    let palm = id("link111");
    let hand = robot.hand_joints(Side::Left);
    let mut st = robot.new_state();
    let mut tips_from_palm = |h: &[f64]| {
        let mut c = robot.home();
        c[hand.clone()].copy_from_slice(h);
        robot.fk(&c, &mut st);
        ["link11", "link22", "link33", "link44"].map(|tip| {
            let m = robot.link_mesh(id(tip)).unwrap();
            let centroid = m
                .vertices
                .iter()
                .fold(Vector3::zeros(), |a, p| a + p.coords)
                / m.vertices.len() as f64;
            let w = robot.link_pose(&st, id(tip)) * nalgebra::Point3::from(centroid);
            (robot.link_pose(&st, palm).inverse() * w).coords.norm()
        })
    };
    let (open, fist) = (tips_from_palm(&q[0][..6]), tips_from_palm(&q[1][..6]));
    for (k, (o, f)) in open.iter().zip(&fist).enumerate() {
        assert!(
            f + 0.01 < *o,
            "tip {k}: {o} m from the palm open, {f} m in the fist"
        );
    }
}
