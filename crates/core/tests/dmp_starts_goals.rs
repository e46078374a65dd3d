//! Steps 2 and 3 of the loop: shifting and optimising the DMPs' starts and goals.

use nalgebra::Vector3;
use signmotion_core::dmp::{
    optimise_starts_goals, optimise_starts_goals_keeping, paper_costs, residuals,
    shift_starts_goals, superpose, ArmPoints, StartGoal, StartGoalOptions, NUM_RESIDUALS,
};

fn originals() -> [StartGoal; 4] {
    let v = Vector3::new;
    [
        StartGoal {
            start: v(0.35, -0.15, 0.25),
            goal: v(0.40, -0.05, 0.30),
        },
        StartGoal {
            start: v(0.0, 0.30, 0.0),
            goal: v(0.02, 0.25, 0.01),
        },
        StartGoal {
            start: v(-0.20, 0.05, -0.05),
            goal: v(-0.21, 0.06, -0.02),
        },
        // A relative DMP whose start and goal coincide (a closed motion).
        StartGoal {
            start: v(-0.20, -0.05, -0.05),
            goal: v(-0.20, -0.05, -0.05),
        },
    ]
}

fn perturbed(seed: f64) -> [StartGoal; 4] {
    let mut x = originals();
    for (i, sg) in x.iter_mut().enumerate() {
        let f = seed + i as f64;
        sg.start += Vector3::new((1.3 * f).sin(), (2.1 * f).cos(), (0.7 * f).sin()) * 0.03;
        sg.goal += Vector3::new((0.9 * f).cos(), (1.7 * f).sin(), (2.9 * f).cos()) * 0.04;
    }
    x
}

/// Every residual's analytic Jacobian agrees with central finite differences (h = 1e-6) to 1e-6
/// relative, at several points including a start-goal distance of 1e-4 m (inside the eps guard).
#[test]
fn jacobian_matches_central_differences() {
    let opts = StartGoalOptions::default();
    let orig = originals();
    let anchor = perturbed(0.3);
    let mut points = vec![perturbed(1.0), perturbed(2.5), perturbed(-4.0)];
    let mut close = perturbed(5.0);
    close[0].goal = close[0].start + Vector3::new(1e-4, -5e-5, 2e-5);
    points.push(close);
    for x in points {
        let (r0, j) = residuals(&x, &orig, &anchor, &opts);
        assert_eq!(r0.len(), NUM_RESIDUALS);
        let h = 1e-6;
        for c in 0..24 {
            let bump = |d: f64| {
                let mut y = x;
                let (i, k) = (c / 6, c % 6);
                if k < 3 {
                    y[i].start[k] += d;
                } else {
                    y[i].goal[k - 3] += d;
                }
                residuals(&y, &orig, &anchor, &opts).0
            };
            let fd = (bump(h) - bump(-h)) / (2.0 * h);
            for row in 0..NUM_RESIDUALS {
                let (a, n) = (j[(row, c)], fd[row]);
                assert!(
                    (a - n).abs() <= 1e-6 * (1.0 + a.abs()),
                    "row {row} col {c}: analytic {a} vs fd {n}"
                );
            }
        }
    }
}

/// Step 2 moves each DMP's start and goal by the mean tracking error of its (decomposed) trajectory.
#[test]
fn step2_shifts_by_the_mean_error() {
    let n = 20;
    let parts: [Vec<Vector3<f64>>; 4] = [0, 1, 2, 3].map(|i| {
        (0..n)
            .map(|k| Vector3::new(k as f64 * 0.01, i as f64 * 0.1, 0.0))
            .collect()
    });
    let reference = superpose(&parts);
    // Tracked: each decomposed trajectory off by a constant plus a zero-mean wiggle.
    let offsets = [
        Vector3::new(0.01, 0.0, 0.0),
        Vector3::new(0.0, -0.02, 0.0),
        Vector3::new(0.0, 0.0, 0.005),
        Vector3::new(-0.01, 0.01, 0.0),
    ];
    let tracked_parts: [Vec<Vector3<f64>>; 4] = [0, 1, 2, 3].map(|i| {
        parts[i]
            .iter()
            .enumerate()
            .map(|(k, p)| {
                p + offsets[i] + Vector3::new(0.0, 0.0, if k % 2 == 0 { 1e-3 } else { -1e-3 })
            })
            .collect()
    });
    let tracked: ArmPoints = superpose(&tracked_parts);
    let cur = originals();
    let out = shift_starts_goals(&cur, &reference, &tracked);
    for i in 0..4 {
        assert!((out[i].start - cur[i].start - offsets[i]).norm() < 1e-12);
        assert!((out[i].goal - cur[i].goal - offsets[i]).norm() < 1e-12);
    }
}

/// Step 3 at the original values returns them with zero cost; from perturbed values without the
/// proximity term it drives Eq. 5-7 to zero (cost below 1e-12); with the default proximity it lowers
/// the cost and never yields a non-finite value.
#[test]
fn step3_minimises_and_stays_finite() {
    let orig = originals();
    let (x, c) = optimise_starts_goals(&orig, &orig, &StartGoalOptions::default());
    assert_eq!(c, 0.0);
    assert_eq!(x, orig);

    let free = StartGoalOptions {
        w_proximity: 0.0,
        max_iterations: 200,
        ..Default::default()
    };
    let start = perturbed(1.0);
    let (x, c) = optimise_starts_goals(&start, &orig, &free);
    println!("without proximity: cost {c:.3e}");
    assert!(c < 1e-12, "{c}");
    let (scl, ori, rel) = paper_costs(&x, &orig, free.eps);
    assert!(
        scl.iter().all(|s| (s - 1.0).abs() < 1e-5)
            && ori.iter().all(|o| o.abs() < 1e-5)
            && rel.iter().all(|r| r.abs() < 1e-5)
    );

    let opts = StartGoalOptions::default();
    let (r0, _) = residuals(&start, &orig, &start, &opts);
    let (x, c) = optimise_starts_goals(&start, &orig, &opts);
    println!("with proximity: cost {:.4e} -> {c:.4e}", r0.norm_squared());
    assert!(c < r0.norm_squared());
    assert!(x
        .iter()
        .all(|s| s.start.iter().chain(s.goal.iter()).all(|v| v.is_finite())));
}

/// After a step-2 shift (the same vector added to S and G) the start-goal vectors are unchanged, so
/// step 3 leaves the base DMP (RW, which has no relative-change cost) where it is (1e-9 m) and pulls the
/// relative DMPs back toward the originals, part way (the proximity term holds them).
#[test]
fn step3_after_a_step2_shift() {
    let orig = originals();
    let mut cur = orig;
    for (i, sg) in cur.iter_mut().enumerate() {
        let d = Vector3::new(0.06, -0.04 * i as f64, 0.03);
        sg.start += d;
        sg.goal += d;
    }
    let (x, _) = optimise_starts_goals(&cur, &orig, &StartGoalOptions::default());
    assert!((x[0].start - cur[0].start).norm() < 1e-9 && (x[0].goal - cur[0].goal).norm() < 1e-9);
    for i in 1..4 {
        let before = (cur[i].start - orig[i].start).norm() + (cur[i].goal - orig[i].goal).norm();
        let after = (x[i].start - orig[i].start).norm() + (x[i].goal - orig[i].goal).norm();
        println!("dmp {i}: distance to the original {before:.4} -> {after:.4} m");
        assert!(
            after < before && after > 0.2 * before,
            "{before} -> {after}"
        );
    }
}

/// The ratchet of a colliding round: after a step-2 shift of the relative DMPs (S and G moved by the
/// same increment), step 3 with the increments as ratchets keeps every relative start and goal's
/// component along its increment exactly (1e-12 m) and reshapes across it only (the pull-back across
/// the increment is still there), while the free step 3 takes back more than a third of the increment
/// along it. No ratchet is the free step 3 bit for bit; a zero or non-finite ratchet leaves its DMP
/// free.
#[test]
fn step3_keeps_the_separation_step2_found_in_a_colliding_round() {
    let orig = originals();
    let opts = StartGoalOptions::default();
    let mut cur = orig;
    let mut keep = [None; 4];
    for i in 1..4 {
        // An increment with a component across the accumulated shift, so step 3 has room to move.
        let d = Vector3::new(0.02, 0.09 - 0.02 * i as f64, 0.03);
        cur[i].start += d + Vector3::new(0.0, 0.0, 0.04);
        cur[i].goal += d + Vector3::new(0.04, 0.0, 0.0);
        keep[i] = Some(d);
    }
    let (free, _) = optimise_starts_goals(&cur, &orig, &opts);
    let (same, _) = optimise_starts_goals_keeping(&cur, &orig, &opts, &[None; 4]);
    assert_eq!(free, same);
    let (kept, c) = optimise_starts_goals_keeping(&cur, &orig, &opts, &keep);
    assert!(c.is_finite());
    assert_eq!(kept[0], free[0]);
    for i in 1..4 {
        let u = keep[i].unwrap().normalize();
        for (x, y, z) in [
            (kept[i].start, free[i].start, cur[i].start),
            (kept[i].goal, free[i].goal, cur[i].goal),
        ] {
            let along = (x - z).dot(&u);
            let free_along = (y - z).dot(&u);
            let across = (x - z) - u * along;
            println!(
                "dmp {i}: along the increment {along:.2e} m (free {free_along:.4} m), across {:.4} m",
                across.norm()
            );
            assert!(along.abs() < 1e-12, "{along}");
            assert!(free_along < -0.35 * keep[i].unwrap().norm(), "{free_along}");
            assert!(across.norm() > 1e-3);
        }
    }
    // Degenerate ratchets are ignored.
    let mut degenerate = keep;
    degenerate[1] = Some(Vector3::zeros());
    degenerate[2] = Some(Vector3::new(f64::NAN, 0.0, 0.0));
    let (x, _) = optimise_starts_goals_keeping(&cur, &orig, &opts, &degenerate);
    let (y, _) = optimise_starts_goals_keeping(&cur, &orig, &opts, &[None, None, None, keep[3]]);
    assert_eq!(x, y);
}

/// The guard: start = goal (now and in the demonstration), far apart points, NaN input: no NaN out.
#[test]
fn no_nan_when_start_meets_goal() {
    let orig = originals();
    let mut x = orig;
    for sg in &mut x {
        sg.goal = sg.start;
    }
    let (y, c) = optimise_starts_goals(&x, &orig, &StartGoalOptions::default());
    assert!(c.is_finite());
    assert!(y
        .iter()
        .all(|s| s.start.iter().chain(s.goal.iter()).all(|v| v.is_finite())));
    let (r, j) = residuals(&x, &x, &x, &StartGoalOptions::default());
    assert!(r.iter().chain(j.iter()).all(|v| v.is_finite()));
    let mut bad = orig;
    bad[2].goal.x = f64::NAN;
    let (y, c) = optimise_starts_goals(&bad, &orig, &StartGoalOptions::default());
    assert!(c.is_infinite());
    assert_eq!(y[0], bad[0]);
}
