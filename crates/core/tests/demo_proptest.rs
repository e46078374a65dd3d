//! Property tests: random valid demonstrations never produce NaN through validation, pre-processing,
//! DMP learning, rollout and the start/goal steps; random garbage is rejected without a panic.

use nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;
use signmotion_core::demo::validate::{validate, ValidationLimits};
use signmotion_core::demo::{ArmSample, DemoFrame, Demonstration, Frame, Placement};
use signmotion_core::dmp::{
    optimise_starts_goals, shift_starts_goals, DmpConfig, LeaderFollower, StartGoalOptions,
};
use signmotion_core::preprocess::{preprocess, RobotHand};

fn unit(v: [f64; 3]) -> Vector3<f64> {
    let v = Vector3::new(v[0], v[1], v[2]);
    if v.norm() < 1e-3 {
        Vector3::z()
    } else {
        v.normalize()
    }
}

/// Per frame: time step, elbow direction, wrist direction, quaternion (4 numbers), for each arm.
type FrameGen = (f64, [[f64; 3]; 2], [[f64; 3]; 2], [[f64; 4]; 2]);

fn frames() -> impl Strategy<Value = Vec<FrameGen>> {
    let v3 = || [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64];
    let q = || [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64];
    prop::collection::vec(
        (1e-3..0.5f64, [v3(), v3()], [v3(), v3()], [q(), q()]),
        2..40,
    )
}

fn build(gen: &[FrameGen], upper: f64, fore: f64, with_shoulders: bool) -> Demonstration {
    let mut t = 0.0;
    let frames = gen
        .iter()
        .map(|(dt, ed, wd, qs)| {
            t += dt;
            let arm = |i: usize| {
                let sh = Vector3::new(0.0, if i == 0 { 0.2 } else { -0.2 }, 0.4);
                let e = sh + unit(ed[i]) * upper;
                let w = e + unit(wd[i]) * fore;
                let q = qs[i];
                let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
                let q = if n < 1e-3 {
                    [1.0, 0.0, 0.0, 0.0]
                } else {
                    q.map(|v| v / n)
                };
                ArmSample {
                    wrist: w.into(),
                    wrist_quat: q,
                    elbow: e.into(),
                    shoulder: with_shoulders.then(|| sh.into()),
                    glove: None,
                    hand: None,
                }
            };
            Frame {
                t,
                left: arm(0),
                right: arm(1),
            }
        })
        .collect();
    Demonstration {
        format: None,
        name: None,
        frame: DemoFrame::Torso,
        placement: None,
        body: None,
        glove_calibration: None,
        source: None,
        frames,
        warnings: vec![],
    }
}

fn finite(v: &Vector3<f64>) -> bool {
    v.iter().all(|x| x.is_finite())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    #[test]
    fn random_valid_demonstrations_never_give_nan(
        gen in frames(),
        upper in 0.1..0.4f64,
        fore in 0.1..0.35f64,
        with_shoulders in any::<bool>(),
        points in 3usize..80,
        push in [-0.2..0.2f64, -0.2..0.2f64, -0.2..0.2f64],
    ) {
        let demo = build(&gen, upper, fore, with_shoulders);
        let demo = validate(&demo, &ValidationLimits::default()).expect("rigid random arms are valid");
        let hand = RobotHand {
            hand_length: 0.2,
            pointing_axis: Vector3::z(),
            fixed_rotation: Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2).into_inner(),
        };
        let origin = Placement { translation: [0.1, 0.0, 0.2], rotation: None };
        let p = preprocess(&demo, None, &origin, points, &[hand.clone(), hand]).unwrap();
        let t: Vec<f64> = p.times.iter().map(|s| s - p.times[0]).collect();
        let pts = p.points();
        prop_assert!(pts.lw.iter().chain(&pts.rw).chain(&pts.le).chain(&pts.re).all(finite));
        let lf = LeaderFollower::learn(&t, &pts, &DmpConfig::default()).unwrap();
        let basis = lf.rollout_basis(&t);
        let orig = lf.demo_starts_goals();
        let rep = LeaderFollower::reproduce(&basis, &orig);
        prop_assert!(rep.lw.iter().chain(&rep.rw).chain(&rep.le).chain(&rep.re).all(finite));
        // A tracked path off by a push: steps 2 and 3 stay finite.
        let d = Vector3::new(push[0], push[1], push[2]);
        let mut tracked = rep.clone();
        for v in tracked.lw.iter_mut().chain(tracked.re.iter_mut()) { *v += d; }
        let shifted = shift_starts_goals(&orig, &rep, &tracked);
        let (sg, cost) = optimise_starts_goals(&shifted, &orig, &StartGoalOptions::default());
        prop_assert!(cost.is_finite());
        prop_assert!(sg.iter().all(|s| finite(&s.start) && finite(&s.goal)));
        let again = LeaderFollower::reproduce(&basis, &sg);
        prop_assert!(again.lw.iter().chain(&again.re).all(finite));
    }

    #[test]
    fn garbage_is_rejected_without_panic(
        vals in prop::collection::vec(prop_oneof![Just(f64::NAN), Just(f64::INFINITY), -10.0..10.0f64], 2..200),
    ) {
        let n = vals.len() / 20 + 1;
        let v = |k: usize| vals[k % vals.len()];
        let frames = (0..n).map(|k| {
            let arm = |o: usize| ArmSample {
                wrist: [v(k + o), v(k + o + 1), v(k + o + 2)],
                wrist_quat: [v(k + o + 3), v(k + o + 4), v(k + o + 5), v(k + o + 6)],
                elbow: [v(k + o + 7), v(k + o + 8), v(k + o + 9)],
                shoulder: None, glove: None, hand: None,
            };
            Frame { t: v(k), left: arm(0), right: arm(10) }
        }).collect();
        let d = Demonstration { format: None, name: None, frame: DemoFrame::Torso, placement: None, body: None, glove_calibration: None, source: None, frames, warnings: vec![] };
        if let Ok(ok) = validate(&d, &ValidationLimits::default()) {
            prop_assert!(ok.frames.iter().all(|f| f.t.is_finite() && f.left.wrist_quat.iter().all(|q| q.is_finite())));
        }
    }
}
