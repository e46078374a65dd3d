//! The 7-DOF human arm model: FK of random angles, then IK recovers the pose.

use nalgebra::Vector3;
use proptest::prelude::*;
use signmotion_core::baselines::human_arm::{ArmPose, FitWeights, HumanArm, DOF};
use signmotion_core::demo::Side;
use signmotion_core::math::rotation_angle;

fn arm(side: Side) -> HumanArm {
    let y = if side == Side::Left { 0.18 } else { -0.18 };
    HumanArm {
        side,
        shoulder: Vector3::new(0.0, y, 0.4),
        upper_arm: 0.29,
        forearm: 0.26,
    }
}

/// Angles in a human range (the elbow kept away from straight, where humeral rotation and pronation
/// become one axis and the angles are not unique).
fn angles() -> impl Strategy<Value = [f64; DOF]> {
    (
        (-0.5f64..2.0, -0.3f64..1.2, -1.0f64..1.0, 0.3f64..2.3),
        (-1.2f64..1.2, -0.8f64..0.8, -0.4f64..0.4),
    )
        .prop_map(|((a, b, c, d), (e, f, g))| [a, b, c, d, e, f, g])
}

fn assert_pose_close(a: &ArmPose, b: &ArmPose, tol: f64) -> Result<(), TestCaseError> {
    prop_assert!(
        (a.elbow - b.elbow).norm() < tol,
        "elbow {} vs {}",
        a.elbow,
        b.elbow
    );
    prop_assert!(
        (a.wrist - b.wrist).norm() < tol,
        "wrist {} vs {}",
        a.wrist,
        b.wrist
    );
    prop_assert!(
        rotation_angle(&a.hand, &b.hand) < tol,
        "hand {} vs {}",
        a.hand,
        b.hand
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn ik_recovers_the_pose_of_random_angles(q in angles(), left in any::<bool>()) {
        let a = arm(if left { Side::Left } else { Side::Right });
        let target = a.fk(&q);
        let fit = a.fit_motion(std::slice::from_ref(&target), &FitWeights::default());
        assert_pose_close(&a.fk(&fit[0].q), &target, 1e-6)?;
    }

    #[test]
    fn a_smooth_motion_gives_continuous_angles(q0 in angles(), q1 in angles()) {
        // Angles interpolated from q0 to q1 in 40 steps; the fit follows them, step by step.
        let a = arm(Side::Left);
        let qs: Vec<[f64; DOF]> = (0..40)
            .map(|n| std::array::from_fn(|i| q0[i] + (q1[i] - q0[i]) * n as f64 / 39.0))
            .collect();
        let targets: Vec<ArmPose> = qs.iter().map(|q| a.fk(q)).collect();
        let fit = a.fit_motion(&targets, &FitWeights::default());
        let max_true_step = (1..40).map(|n| (0..DOF).map(|i| (qs[n][i] - qs[n - 1][i]).abs()).fold(0.0, f64::max)).fold(0.0, f64::max);
        for n in 0..40 {
            assert_pose_close(&a.fk(&fit[n].q), &targets[n], 1e-6)?;
            if n > 0 {
                let step = (0..DOF).map(|i| (fit[n].q[i] - fit[n - 1].q[i]).abs()).fold(0.0, f64::max);
                prop_assert!(step < 10.0 * max_true_step + 1e-6, "frame {}: step {} (true steps up to {})", n, step, max_true_step);
            }
        }
    }
}

#[test]
fn mirrored_arms_give_identical_angles() {
    let l = arm(Side::Left);
    let r = arm(Side::Right);
    let q = [0.8, 0.4, -0.3, 1.2, 0.5, -0.2, 0.1];
    let pl = l.fk(&q);
    let s = nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
    let pr = r.fk(&q);
    assert!((pr.elbow - s * pl.elbow).norm() < 1e-12);
    assert!((pr.wrist - s * pl.wrist).norm() < 1e-12);
    assert!((pr.hand - s * pl.hand * s).norm() < 1e-12);
}

#[test]
fn fit_with_wrong_lengths_prefers_the_elbow() {
    // Data with a forearm 3 cm longer than the model's: the elbow is met, the wrist misses by ~3 cm.
    let a = arm(Side::Left);
    let q = [0.8, 0.4, -0.3, 1.2, 0.5, -0.2, 0.1];
    let longer = HumanArm {
        forearm: a.forearm + 0.03,
        ..a.clone()
    };
    let target = longer.fk(&q);
    let fit = &a.fit_motion(std::slice::from_ref(&target), &FitWeights::default())[0];
    assert!(
        fit.elbow_error < 0.01 && fit.elbow_error < fit.wrist_error,
        "{fit:?}"
    );
    assert!(fit.wrist_error < 0.035, "{fit:?}");
}
