//! The discrete Fréchet distance against its recursive definition and hand-computed values; the
//! similarity block on hand-made trajectories.

use proptest::prelude::*;
use signmotion_core::math::quat_from_wxyz;
use signmotion_core::metrics::{
    discrete_frechet, euclidean, normalise_minmax, quat_angle, FrechetDistances, HumanDeviation,
    Similarity, TrackingErrors,
};
use signmotion_core::retarget::ArmTrajectories;

/// Eiter and Mannila's recursive definition, verbatim (exponential without memo: small inputs only).
fn brute(a: &[[f64; 3]], b: &[[f64; 3]], i: usize, j: usize) -> f64 {
    let d = euclidean(&a[i], &b[j]);
    match (i, j) {
        (0, 0) => d,
        (0, _) => brute(a, b, 0, j - 1).max(d),
        (_, 0) => brute(a, b, i - 1, 0).max(d),
        _ => brute(a, b, i - 1, j)
            .min(brute(a, b, i - 1, j - 1))
            .min(brute(a, b, i, j - 1))
            .max(d),
    }
}

fn curve(max_len: usize) -> impl Strategy<Value = Vec<[f64; 3]>> {
    prop::collection::vec(prop::array::uniform3(-1.0f64..1.0), 1..=max_len)
}

proptest! {
    #[test]
    fn agrees_with_the_recursive_definition(a in curve(6), b in curve(6)) {
        let dp = discrete_frechet(&a, &b, euclidean).unwrap();
        let rec = brute(&a, &b, a.len() - 1, b.len() - 1);
        prop_assert!((dp - rec).abs() < 1e-12, "dp {} rec {}", dp, rec);
        // Symmetric, and bounded below by the end-point distances.
        let ba = discrete_frechet(&b, &a, euclidean).unwrap();
        prop_assert!((dp - ba).abs() < 1e-12);
        prop_assert!(dp >= euclidean(&a[0], &b[0]) - 1e-15);
        prop_assert!(dp >= euclidean(&a[a.len() - 1], &b[b.len() - 1]) - 1e-15);
    }
}

#[test]
fn hand_computed_values() {
    let p = |x: f64, y: f64| [x, y, 0.0];
    // Two parallel segments one apart: 1.
    assert_eq!(
        discrete_frechet(&[p(0., 0.), p(1., 0.)], &[p(0., 1.), p(1., 1.)], euclidean),
        Some(1.0)
    );
    // A curve against itself: 0.
    let c = [p(0., 0.), p(1., 2.), p(3., 1.)];
    assert_eq!(discrete_frechet(&c, &c, euclidean), Some(0.0));
    // A single point against a curve: the farthest point of the curve.
    assert_eq!(
        discrete_frechet(&[p(0., 0.)], &c, euclidean),
        Some(10f64.sqrt())
    );
    // Reversed direction: the couplings must pair start with start, so the distance is 2 (the
    // Hausdorff distance of these two point sets is 0).
    assert_eq!(
        discrete_frechet(&[p(0., 0.), p(2., 0.)], &[p(2., 0.), p(0., 0.)], euclidean),
        Some(2.0)
    );
    // a = 0, 1, 2 on x; b = 0, 2 on x: the middle point of a is 1 from either point of b.
    assert_eq!(
        discrete_frechet(
            &[p(0., 0.), p(1., 0.), p(2., 0.)],
            &[p(0., 0.), p(2., 0.)],
            euclidean
        ),
        Some(1.0)
    );
    // Empty curves have no distance.
    assert_eq!(discrete_frechet::<[f64; 3], _>(&[], &c, euclidean), None);
}

#[test]
fn large_curves_do_not_recurse() {
    // 3000 x 3000 points: a recursive implementation would overflow the stack.
    let a: Vec<[f64; 3]> = (0..3000).map(|i| [i as f64 * 1e-3, 0.0, 0.0]).collect();
    let b: Vec<[f64; 3]> = (0..3000).map(|i| [i as f64 * 1e-3, 0.5, 0.0]).collect();
    assert!((discrete_frechet(&a, &b, euclidean).unwrap() - 0.5).abs() < 1e-12);
}

#[test]
fn normalisation_maps_each_axis_to_the_unit_interval_and_guards_still_axes() {
    let c = [[1.0, 5.0, 2.0], [3.0, 5.0, 4.0], [2.0, 5.0, 3.0]];
    let n = normalise_minmax(&c);
    assert_eq!(n, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.5, 0.0, 0.5]]);
}

fn quat_z(angle: f64) -> [f64; 4] {
    [(angle / 2.0).cos(), 0.0, 0.0, (angle / 2.0).sin()]
}

/// A small two-armed motion: wrists on a line, elbows behind them, hands turning about z.
fn motion(offset: [f64; 3], scale: f64, turn: f64) -> ArmTrajectories {
    let n = 11;
    let mut t = ArmTrajectories::default();
    for i in 0..n {
        let s = i as f64 / (n - 1) as f64;
        let lw = [offset[0] + scale * s, offset[1] + 0.2, offset[2] + 0.1 * s];
        let rw = [offset[0] + scale * s, offset[1] - 0.2, offset[2] - 0.1 * s];
        t.lw.push(lw);
        t.rw.push(rw);
        t.le.push([lw[0] - 0.2, lw[1], lw[2] - 0.1]);
        t.re.push([rw[0] - 0.2, rw[1], rw[2] - 0.1]);
        t.lwo.push(quat_z(turn * s));
        t.rwo.push(quat_z(-turn * s));
    }
    t
}

#[test]
fn similarity_of_a_translated_and_scaled_copy() {
    let human = motion([0.0; 3], 0.3, 1.0);
    // Translated and stretched along x: normalised absolute curves coincide, and so do the relative
    // ones (the offsets between the points do not depend on the translation or the x scale).
    let robot = motion([0.1, 0.0, 0.05], 0.6, 1.0);
    let f = FrechetDistances::compute(&human, &robot).unwrap();
    for v in [
        f.lw,
        f.rw,
        f.le,
        f.re,
        f.lrw,
        f.lew,
        f.rew,
        f.lwo,
        f.rwo,
        f.lwo_euler,
        f.rwo_euler,
    ] {
        assert!(v.abs() < 1e-12, "{f:?}");
    }
    // The robot's hands turn 0.5 rad less by the end: geodesic Fréchet = 0.5 on each wrist.
    let robot = motion([0.0; 3], 0.3, 0.5);
    let f = FrechetDistances::compute(&human, &robot).unwrap();
    assert!(
        (f.lwo - 0.5).abs() < 1e-9 && (f.rwo - 0.5).abs() < 1e-9,
        "{f:?}"
    );
    // A relative change shows in metres: the left elbow 3 cm lower throughout.
    let mut robot = human.clone();
    for e in robot.le.iter_mut() {
        e[2] -= 0.03;
    }
    let f = FrechetDistances::compute(&human, &robot).unwrap();
    assert!(
        (f.lew - 0.03).abs() < 1e-12 && f.rew.abs() < 1e-12 && f.le.abs() < 1e-12,
        "{f:?}"
    );
}

#[test]
fn euler_figure_wraps_where_the_geodesic_one_does_not() {
    // A hand turned 3.1 rad about z against one turned -3.1 rad: 0.083 rad apart as rotations, but
    // 6.2 apart in Euler angles (the paper's affine values near 6).
    let mut human = motion([0.0; 3], 0.3, 0.0);
    let mut robot = human.clone();
    human.lwo.iter_mut().for_each(|q| *q = quat_z(3.1));
    robot.lwo.iter_mut().for_each(|q| *q = quat_z(-3.1));
    let f = FrechetDistances::compute(&human, &robot).unwrap();
    let expected = 2.0 * std::f64::consts::PI - 6.2;
    assert!((f.lwo - expected).abs() < 1e-9, "{f:?}");
    assert!((f.lwo_euler - 6.2).abs() < 1e-9, "{f:?}");
    let a = quat_from_wxyz(quat_z(3.1));
    let b = quat_from_wxyz(quat_z(-3.1));
    assert!((quat_angle(&a, &b) - expected).abs() < 1e-9);
}

#[test]
fn tracking_errors_and_bad_input() {
    let reference = motion([0.0; 3], 0.3, 1.0);
    let mut achieved = reference.clone();
    achieved.lw[3][2] += 0.02;
    achieved.re[5][0] -= 0.01;
    let t = TrackingErrors::compute(&achieved, &reference).unwrap();
    assert!((t.wrist_position_max - 0.02).abs() < 1e-12);
    assert!((t.wrist_position_mean - 0.02 / 22.0).abs() < 1e-12);
    assert!((t.elbow_max - 0.01).abs() < 1e-12);
    assert!(t.wrist_angle_max < 1e-7);
    achieved.rw.pop();
    assert!(TrackingErrors::compute(&achieved, &reference).is_err());
    let mut bad = reference.clone();
    bad.le[2][1] = f64::NAN;
    let e = FrechetDistances::compute(&reference, &bad).unwrap_err();
    assert!(
        e.to_string().contains("achieved.le") && e.to_string().contains("point 2"),
        "{e}"
    );
}

#[test]
fn similarity_serialises_with_every_figure() {
    let h = motion([0.0; 3], 0.3, 1.0);
    let times: Vec<f64> = (0..11).map(|i| i as f64 * 0.1).collect();
    let positions: Vec<Vec<f64>> = times.iter().map(|t| vec![t * t * t, 0.0]).collect();
    let s = Similarity::compute(&h, &h, &h, &times, &positions).unwrap();
    assert!((s.smoothness.mean_squared_jerk - 36.0).abs() < 1e-6);
    let v = serde_json::to_value(&s).unwrap();
    for k in [
        "lw",
        "rw",
        "le",
        "re",
        "lrw",
        "lew",
        "rew",
        "lwo",
        "rwo",
        "lwo_euler",
        "rwo_euler",
    ] {
        assert!(v["frechet"][k].is_number(), "{k}");
    }
    let back: Similarity = serde_json::from_value(v).unwrap();
    assert_eq!(back, s);
}

/// The deviation from the human, by hand: the left arm moved 2 cm along x as a whole (wrist error
/// 2 cm, elbow direction unchanged); the right elbow turned about its wrist by 0.3 rad in the
/// vertical plane (elbow direction 0.3 rad, wrist where the human's was).
#[test]
fn deviation_from_the_human_by_hand() {
    let human = motion([0.0; 3], 0.3, 1.0);
    let mut robot = human.clone();
    for k in 0..robot.lw.len() {
        robot.lw[k][0] += 0.02;
        robot.le[k][0] += 0.02;
        let (w, e) = (robot.rw[k], robot.re[k]);
        let (dx, dz) = (e[0] - w[0], e[2] - w[2]);
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        robot.re[k] = [w[0] + c * dx - s * dz, e[1], w[2] + s * dx + c * dz];
    }
    let d = HumanDeviation::compute(&robot, &human).unwrap();
    assert!((d.wrist_position_max - 0.02).abs() < 1e-12, "{d:?}");
    assert!((d.wrist_position_mean - 0.01).abs() < 1e-12, "{d:?}");
    assert!(d.wrist_angle_max < 1e-9, "{d:?}");
    assert!((d.elbow_direction_max - 0.3).abs() < 1e-9, "{d:?}");
    assert!((d.elbow_direction_mean - 0.15).abs() < 1e-9, "{d:?}");
    let mut short = robot.clone();
    short.re.pop();
    assert!(HumanDeviation::compute(&short, &human).is_err());
}
