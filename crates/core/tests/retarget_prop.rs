//! Property: random valid demonstrations never produce NaN and always terminate with an outcome.

use proptest::prelude::*;
use signmotion_core::demo::{ArmSample, DemoFrame, Demonstration, Frame};
use signmotion_core::math::{exp_so3, quat_to_wxyz};
use signmotion_core::retarget::{retarget, NoObserver, Options};
use signmotion_core::robot::Robot;

/// A two-arm demonstration in the robot's base frame: each wrist moves on a random ellipse around a
/// point in front of its shoulder, the elbow follows it rigidly with a small sway, the hand rotates
/// by a random small rotation; the right arm is the mirror image of the left with its own phase.
fn demo(
    c: [f64; 3],
    amp: [f64; 3],
    rot: [f64; 3],
    phase: f64,
    duration: f64,
    frames: usize,
) -> Demonstration {
    let arm = |t: f64, s: f64, ph: f64| {
        let w = [
            c[0] + amp[0] * (t + ph).sin(),
            s * (c[1] + amp[1] * (t + ph).cos()),
            c[2] + amp[2] * (2.0 * t + ph).sin(),
        ];
        // Elbow where a two-link arm (0.3 m + 0.3 m) from the shoulder reaches the wrist, bent
        // downwards: both link lengths stay constant, as the validation demands.
        let sh = nalgebra::Vector3::new(0.05, s * 0.2, 0.42);
        let wv = nalgebra::Vector3::new(w[0], w[1], w[2]);
        let d = wv - sh;
        let half = 0.5 * d.norm();
        let h = (0.09 - half * half).max(0.0).sqrt();
        let down = nalgebra::Vector3::new(0.0, 0.0, -1.0);
        let perp = (down - d * (down.dot(&d) / d.norm_squared())).normalize();
        let ev = sh + d * 0.5 + perp * h;
        let e = [ev.x, ev.y, ev.z];
        let r = exp_so3(&nalgebra::Vector3::new(
            rot[0] * t.sin(),
            s * rot[1] * t.cos(),
            s * rot[2],
        ));
        let q = nalgebra::UnitQuaternion::from_matrix(&r);
        ArmSample {
            wrist: w,
            wrist_quat: quat_to_wxyz(&q),
            elbow: e,
            shoulder: Some([0.05, s * 0.2, 0.42]),
            glove: None,
            hand: None,
        }
    };
    Demonstration {
        format: None,
        name: Some("random".into()),
        frame: DemoFrame::RobotBase,
        placement: None,
        body: None,
        glove_calibration: None,
        source: Some("synthetic".into()),
        warnings: vec![],
        frames: (0..frames)
            .map(|k| {
                let u = k as f64 / (frames - 1) as f64;
                let t = u * std::f64::consts::TAU;
                Frame {
                    t: u * duration,
                    left: arm(t, 1.0, 0.0),
                    right: arm(t, -1.0, phase),
                }
            })
            .collect(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]
    #[test]
    fn random_demonstrations_give_finite_outcomes(
        cx in 0.25f64..0.4, cy in 0.1f64..0.25, cz in 0.15f64..0.35,
        ax in 0.0f64..0.08, ay in 0.0f64..0.08, az in 0.0f64..0.08,
        rx in -0.5f64..0.5, ry in -0.5f64..0.5, rz in -0.5f64..0.5,
        phase in 0.0f64..std::f64::consts::TAU, duration in 0.5f64..5.0,
    ) {
        let robot = Robot::builtin("yumi-inspire").unwrap();
        let d = demo([cx, cy, cz], [ax, ay, az], [rx, ry, rz], phase, duration, 40);
        let opts = Options { points: 20, max_rounds: 2, ..Options::default() };
        let o = retarget(&robot, &d, &opts, &mut NoObserver);
        prop_assert!(o.is_ok(), "valid demonstration rejected: {:?}", o.err());
        let o = o.unwrap();
        prop_assert!(o.positions.iter().flatten().all(|v| v.is_finite()));
        prop_assert!(o.times.iter().all(|v| v.is_finite()));
        prop_assert!(o.times.windows(2).all(|w| w[1] > w[0]));
        prop_assert!(!o.feasibility.min_distance.is_nan());
        prop_assert!(o.history.iter().all(|h| h.tracking_cost.is_finite() && h.collision_cost.is_finite()));
        prop_assert!(o.rounds_used >= 1 && o.rounds_used <= 2);
        prop_assert!(o.achieved.lw.iter().flatten().all(|v| v.is_finite()));
    }
}
