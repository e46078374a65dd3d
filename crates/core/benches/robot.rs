//! Robot-model benchmarks. Run: `cargo bench -p signmotion-core --bench robot`.
//!
//! Targets on the 2-core dev machine:
//! - FK + both wrist and elbow Jacobians of both arms < 1 us: `fk_arms_and_arm_jacobians_both_arms`
//!   is the figure for this target. It uses `Robot::fk_arms` (base and both arm chains only), which
//!   is all the wrist and elbow Jacobians need: the hand links are not on those chains.
//!   `fk_and_arm_jacobians_both_arms` is the same with the FK of all 45 links.
//! - all pair distances < 20 us: `all_pair_distances` = FK of all links + `Robot::distances` with an
//!   infinite cutoff, i.e. the exact signed distance, witness points and normal of every one of the
//!   checked pairs (no pruning). `pair_distances_cutoff_0.05` prunes by bounding spheres.
//! - `check_segment`: the dense check of one segment between two configurations (the optimiser calls
//!   it for every consecutive pair of path points); the number of configurations it evaluates is
//!   printed.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use signmotion_core::demo::Side;
use signmotion_core::robot::{ArmJacobians, Robot};

fn bench(c: &mut Criterion) {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    let home = robot.home();
    // A working configuration: both hands in front of the chest, fingers half closed.
    let mut q = home.clone();
    for (i, v) in [-1.0, -1.2, 1.0, -0.6, 0.5, 0.8, 0.3].iter().enumerate() {
        q[i] = *v;
        q[7 + i] = if i % 2 == 0 { -v } else { *v };
    }
    for side in Side::BOTH {
        let closed = robot.hand_closed(side);
        for (k, v) in robot.hand_joints(side).enumerate() {
            q[v] = 0.5 * closed[k];
        }
    }
    let mut ja = ArmJacobians::default();
    let mut jb = ArmJacobians::default();
    c.bench_function("fk_all_links", |b| {
        b.iter(|| robot.fk(black_box(&q), &mut st))
    });
    c.bench_function("fk_and_arm_jacobians_both_arms", |b| {
        b.iter(|| {
            robot.fk(black_box(&q), &mut st);
            robot.arm_jacobians(&st, Side::Left, &mut ja);
            robot.arm_jacobians(&st, Side::Right, &mut jb);
            black_box((&ja, &jb));
        })
    });
    c.bench_function("fk_arms_and_arm_jacobians_both_arms", |b| {
        b.iter(|| {
            robot.fk_arms(black_box(&q), &mut st);
            robot.arm_jacobians(&st, Side::Left, &mut ja);
            robot.arm_jacobians(&st, Side::Right, &mut jb);
            black_box((&ja, &jb));
        })
    });
    let mut out = Vec::with_capacity(robot.pairs().len());
    for (name, cutoff) in [
        ("all_pair_distances", f64::INFINITY),
        ("pair_distances_cutoff_0.05", 0.05),
    ] {
        c.bench_function(name, |b| {
            b.iter(|| {
                robot.fk(black_box(&q), &mut st);
                robot.distances(&st, cutoff, &mut out);
                black_box(out.len());
            })
        });
    }
    c.bench_function("min_distance", |b| {
        b.iter(|| {
            robot.fk(black_box(&q), &mut st);
            black_box(robot.min_distance(&st).distance);
        })
    });
    let mut qb = q.clone();
    for (i, x) in qb.iter_mut().enumerate().take(14) {
        *x += if i < 7 { 0.3 } else { -0.3 };
    }
    c.bench_function("check_segment", |b| {
        b.iter(|| black_box(robot.check_segment(black_box(&q), &qb, &mut st, 1e-3)))
    });
    let r = robot.check_segment(&q, &qb, &mut st, 1e-3);
    eprintln!(
        "check_segment: {} configurations, min distance {:.4}, collides {}",
        r.configurations, r.min_distance, r.collides
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
