//! Nullspace IK of the robot arm: reachable targets are met (wrist pose first, elbow in the
//! nullspace), the wrist keeps priority over an unreachable elbow, and position scaling does what it
//! says.

use nalgebra::Vector3;
use signmotion_core::baselines::ik::{self, ArmTarget, IkSettings};
use signmotion_core::baselines::position_scaling::{human_lengths, robot_lengths, scale_arm};
use signmotion_core::demo::Side;
use signmotion_core::robot::Robot;

/// A reproducible pseudo-random configuration within the limits (shrunk towards home).
fn config(robot: &Robot, seed: u64, spread: f64) -> Vec<f64> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let home = robot.home();
    (0..robot.dof())
        .map(|i| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
            let (lo, hi) = (robot.lower()[i], robot.upper()[i]);
            (home[i] + u * spread * (hi - lo) * 0.5).clamp(lo, hi)
        })
        .collect()
}

fn targets_of(robot: &Robot, q: &[f64]) -> [ArmTarget; 2] {
    let mut st = robot.new_state();
    robot.fk(q, &mut st);
    Side::BOTH.map(|side| ArmTarget {
        wrist: robot.wrist_pose(&st, side),
        elbow: robot.elbow_position(&st, side),
    })
}

#[test]
fn reachable_targets_are_met_from_a_nearby_seed() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let settings = IkSettings::default();
    for seed in 0..30 {
        let truth = config(&robot, seed, 0.5);
        let t = targets_of(&robot, &truth);
        // Seed: the truth disturbed by up to 0.15 rad per joint.
        let mut q: Vec<f64> = truth
            .iter()
            .zip(config(&robot, seed + 1000, 1.0))
            .map(|(a, b)| a + 0.15 * (b - a).signum())
            .collect();
        for i in 0..q.len() {
            q[i] = q[i].clamp(robot.lower()[i], robot.upper()[i]);
        }
        let (rows, reports) = ik::track(&robot, std::slice::from_ref(&t), &q, &settings);
        for (k, rep) in reports[0].iter().enumerate() {
            assert!(
                rep.wrist_position_error < 1e-4,
                "seed {seed} arm {k}: {rep:?}"
            );
            assert!(rep.wrist_angle_error < 1e-3, "seed {seed} arm {k}: {rep:?}");
            assert!(rep.elbow_error < 5e-3, "seed {seed} arm {k}: {rep:?}");
        }
        for (i, v) in rows[0].iter().enumerate() {
            assert!(*v >= robot.lower()[i] && *v <= robot.upper()[i]);
        }
    }
}

#[test]
fn the_wrist_keeps_priority_over_an_unreachable_elbow() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let truth = config(&robot, 7, 0.4);
    let mut t = targets_of(&robot, &truth);
    // Ask for the elbow 0.3 m away from anywhere it can be with this wrist pose.
    t[0].elbow += Vector3::new(0.0, 0.3, 0.3);
    let (_, reports) = ik::track(&robot, &[t], &truth, &IkSettings::default());
    let rep = reports[0][0];
    assert!(
        rep.wrist_position_error < 1e-3 && rep.wrist_angle_error < 1e-2,
        "{rep:?}"
    );
    assert!(rep.elbow_error > 0.05, "{rep:?}");
}

#[test]
fn position_scaling_scales_links_and_moves_the_shoulder() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let rl = robot_lengths(&robot, Side::Left);
    assert!(
        rl.upper_arm > 0.1 && rl.upper_arm < 0.5 && rl.forearm > 0.1 && rl.forearm < 0.5,
        "{rl:?}"
    );
    let hs = Vector3::new(0.0, 0.2, 0.5);
    let elbows = [[0.0, 0.2, 0.2], [0.1, 0.25, 0.22]];
    let wrists = [[0.25, 0.2, 0.2], [0.3, 0.1, 0.3]];
    let hl = human_lengths(&hs, &elbows, &wrists);
    let rs = robot.shoulder(Side::Left);
    // Corrected wrists 1 cm further along x than the raw ones.
    let corrected: Vec<[f64; 3]> = wrists.iter().map(|w| [w[0] + 0.01, w[1], w[2]]).collect();
    let (w, e) = scale_arm(&hs, &rs, hl, rl, &wrists, &corrected, &elbows);
    for k in 0..2 {
        let e_h = Vector3::from(elbows[k]);
        let e_r = Vector3::from(e[k]);
        let w_raw = Vector3::from(wrists[k]);
        let w_r = Vector3::from(w[k]) - Vector3::new(0.01, 0.0, 0.0);
        // Directions kept, lengths scaled by the ratios.
        let up_h = e_h - hs;
        let up_r = e_r - rs;
        assert!((up_r.normalize() - up_h.normalize()).norm() < 1e-12);
        assert!((up_r.norm() / up_h.norm() - rl.upper_arm / hl.upper_arm).abs() < 1e-12);
        let fa_h = w_raw - e_h;
        let fa_r = w_r - e_r;
        assert!((fa_r.normalize() - fa_h.normalize()).norm() < 1e-12);
        assert!((fa_r.norm() / fa_h.norm() - rl.forearm / hl.forearm).abs() < 1e-12);
    }
}
