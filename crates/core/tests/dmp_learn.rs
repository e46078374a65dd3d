//! DMP learning and rollout (Eq. 1-2) and the leader-follower set (Eq. 3).

use nalgebra::Vector3;
use signmotion_core::dmp::{
    decompose, superpose, ArmPoints, Dmp3, DmpConfig, LeaderFollower, StartGoal,
};

/// A sign-like 3-D stroke over 2 s: a loop that starts and ends at rest, with one axis (z) that
/// returns to its start value (g - y0 = 0 on that axis).
fn stroke(n: usize) -> (Vec<f64>, Vec<Vector3<f64>>) {
    let t: Vec<f64> = (0..n).map(|i| 2.0 * i as f64 / (n - 1) as f64).collect();
    let y = t
        .iter()
        .map(|&t| {
            let s = 0.5 - 0.5 * (std::f64::consts::PI * t / 2.0).cos(); // 0 -> 1, at rest at both ends
            let loop_ = (2.0 * std::f64::consts::PI * s).sin();
            Vector3::new(
                0.3 + 0.15 * s,
                0.1 * loop_,
                0.2 + 0.08 * (1.0 - (2.0 * std::f64::consts::PI * s).cos()),
            )
        })
        .collect();
    (t, y)
}

fn max_err(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
}

/// Reproduction with the original start and goal, at the 50 path points: max error below 0.05 mm on
/// a fast 2-s, 15 x 20 x 16 cm loop (measured 0.004 mm with the defaults, trajectory fit).
#[test]
fn reproduces_its_demonstration_within_0_05mm() {
    let (t, y) = stroke(50);
    let dmp = Dmp3::learn(&t, &y, &DmpConfig::default()).unwrap();
    let out = dmp.rollout(&dmp.demo, &t);
    let e = max_err(&out, &y);
    println!("reproduction max error {:.3} mm", e * 1e3);
    assert!(e < 5e-5, "{e}");
}

/// Converges to its goal (a moved one): the distance to the goal is below 1e-5 m three durations
/// after the start and below 1e-9 m six durations after (the phase, hence the forcing term, decays as
/// exp(-alpha t / tau)).
#[test]
fn converges_to_its_goal() {
    let (t, y) = stroke(50);
    let dmp = Dmp3::learn(&t, &y, &DmpConfig::default()).unwrap();
    let sg = StartGoal {
        start: dmp.demo.start + Vector3::new(0.05, -0.02, 0.0),
        goal: dmp.demo.goal + Vector3::new(-0.1, 0.1, 0.05),
    };
    let out = dmp.rollout(&sg, &[0.0, dmp.tau, 3.0 * dmp.tau, 6.0 * dmp.tau]);
    assert!((out[0] - sg.start).norm() < 1e-15);
    println!(
        "distance to goal at tau {:.2e}, at 3 tau {:.2e}",
        (out[1] - sg.goal).norm(),
        (out[2] - sg.goal).norm()
    );
    assert!((out[2] - sg.goal).norm() < 1e-5);
    assert!(
        (out[3] - sg.goal).norm() < 1e-9,
        "{}",
        (out[3] - sg.goal).norm()
    );
}

/// Keeps the path's shape when start and goal move: (a) a common translation of start and goal
/// translates the whole path exactly (1e-12 m); (b) moving them apart by 5 cm changes the path by at
/// most the move (the deformation `A dS + B dG` is a convex blend of the two moves, A + B = 1,
/// A, B in [0, 1] for the critically damped system); (c) moves along x leave the path's y and z
/// (the loop) exactly as they were (1e-12 m).
#[test]
fn keeps_the_path_shape_when_start_and_goal_move() {
    let (t, y) = stroke(50);
    let dmp = Dmp3::learn(&t, &y, &DmpConfig::default()).unwrap();
    let base = dmp.rollout(&dmp.demo, &t);
    let shift = Vector3::new(0.1, -0.2, 0.05);
    let moved = dmp.rollout(
        &StartGoal {
            start: dmp.demo.start + shift,
            goal: dmp.demo.goal + shift,
        },
        &t,
    );
    for (a, b) in base.iter().zip(&moved) {
        assert!((b - a - shift).norm() < 1e-12);
    }
    let (ds, dg) = (Vector3::new(-0.05, 0.0, 0.0), Vector3::new(0.05, 0.0, 0.0));
    let sg = StartGoal {
        start: dmp.demo.start + ds,
        goal: dmp.demo.goal + dg,
    };
    let apart = dmp.rollout(&sg, &t);
    let basis = dmp.rollout_basis(&t);
    for n in 0..t.len() {
        assert!((apart[n] - base[n]).norm() <= ds.norm().max(dg.norm()) + 1e-12);
        assert!(
            (-1e-12..=1.0 + 1e-12).contains(&basis.a[n])
                && (basis.a[n] + basis.b[n] - 1.0).abs() < 1e-12
        );
        assert!((apart[n].y - base[n].y).abs() < 1e-12 && (apart[n].z - base[n].z).abs() < 1e-12);
    }
}

/// The linear-basis rollout equals the integrated rollout (1e-12 m) for several starts and goals,
/// at non-uniform times including past the end.
#[test]
fn linear_basis_rollout_equals_integrated_rollout() {
    let (t, y) = stroke(37);
    let dmp = Dmp3::learn(&t, &y, &DmpConfig::default()).unwrap();
    let times: Vec<f64> = (0..60).map(|i| 2.5 * (i as f64 / 59.0).powf(1.3)).collect();
    let basis = dmp.rollout_basis(&times);
    for k in 0..5 {
        let o = Vector3::new(0.1 * k as f64, -0.03 * k as f64, 0.2);
        let sg = StartGoal {
            start: dmp.demo.start + o,
            goal: dmp.demo.goal - o * 0.5,
        };
        let direct = dmp.rollout(&sg, &times);
        let lin = basis.eval(&sg);
        assert!(max_err(&direct, &lin) < 1e-12, "{}", max_err(&direct, &lin));
    }
}

/// An axis that barely moves (start = goal on z) is learned and reproduced as well as the others:
/// no blow-up (the per-axis `(g - y0)` scaling would divide by zero here).
#[test]
fn an_axis_with_equal_start_and_goal_is_fine() {
    let (t, y) = stroke(50);
    assert!((y[0].z - y[49].z).abs() < 1e-12);
    let dmp = Dmp3::learn(&t, &y, &DmpConfig::default()).unwrap();
    assert!(dmp.weights[2]
        .iter()
        .all(|w| w.is_finite() && w.abs() < 10.0));
    let out = dmp.rollout(&dmp.demo, &t);
    let ez = out
        .iter()
        .zip(&y)
        .map(|(a, b)| (a.z - b.z).abs())
        .fold(0.0, f64::max);
    assert!(ez < 5e-5, "{ez}");
}

/// Leader-follower decomposition and superposition return the original trajectories (1e-12 m), and
/// the four learned DMPs reproduce the two arms' wrists and elbows.
#[test]
fn leader_follower_superposition_is_exact_and_reproduces() {
    let (t, y) = stroke(50);
    let p = ArmPoints {
        rw: y
            .iter()
            .map(|v| Vector3::new(v.x, -v.y - 0.2, v.z))
            .collect(),
        lw: y.iter().map(|v| v + Vector3::new(0.0, 0.2, 0.0)).collect(),
        le: y
            .iter()
            .map(|v| Vector3::new(v.x - 0.2, 0.3, v.z - 0.1 * v.y))
            .collect(),
        re: y
            .iter()
            .map(|v| Vector3::new(v.x - 0.22, -0.3, v.z - 0.1))
            .collect(),
    };
    let back = superpose(&decompose(&p));
    for (a, b) in [
        (&back.lw, &p.lw),
        (&back.rw, &p.rw),
        (&back.le, &p.le),
        (&back.re, &p.re),
    ] {
        assert!(max_err(a, b) < 1e-12);
    }
    let lf = LeaderFollower::learn(&t, &p, &DmpConfig::default()).unwrap();
    let basis = lf.rollout_basis(&t);
    let rep = LeaderFollower::reproduce(&basis, &lf.demo_starts_goals());
    let e = [
        max_err(&rep.lw, &p.lw),
        max_err(&rep.rw, &p.rw),
        max_err(&rep.le, &p.le),
        max_err(&rep.re, &p.re),
    ];
    println!(
        "leader-follower reproduction max errors (mm): {:?}",
        e.map(|v| v * 1e3)
    );
    assert!(e.iter().all(|&v| v < 5e-5), "{e:?}");
    assert_eq!(lf.records(&lf.demo_starts_goals()).len(), 4);
}

#[test]
fn bad_input_is_an_error() {
    let cfg = DmpConfig::default();
    let v = Vector3::zeros();
    assert!(Dmp3::learn(&[0.0, 1.0], &[v, v], &cfg).is_err());
    assert!(Dmp3::learn(&[0.0, 1.0, 1.0], &[v, v, v], &cfg).is_err());
    assert!(Dmp3::learn(
        &[0.0, 1.0, 2.0],
        &[v, v, Vector3::new(f64::NAN, 0.0, 0.0)],
        &cfg
    )
    .is_err());
    assert!(Dmp3::learn(&[0.0, 1.0, 2.0], &[v, v, v], &DmpConfig { basis: 0, ..cfg }).is_err());
}
