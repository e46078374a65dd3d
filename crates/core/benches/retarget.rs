//! End-to-end retargeting time per demonstration at 50, 100, 200 and 400 path points (the mirrored
//! `push` mocap recording), one step-1 optimiser iteration (linearisation + banded solve) at 50
//! points, the mesh verdict of a 50-point trajectory, and a TRK-N solve at 400 frames. Needs `../shared` (or `SIGNMOTION_SHARED`).

use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use signmotion_core::demo::mocap::{import_csv, MocapOptions};
use signmotion_core::optim::joint::{
    solve_joint_trajectory, JointSettings, JointTargets, Unstoppable,
};
use signmotion_core::optim::track::ArmTarget;
use signmotion_core::optim::{LmOptions, LmWorkspace};
use signmotion_core::retarget::{retarget, NoObserver, Options};
use signmotion_core::robot::Robot;
use signmotion_core::trk;

fn shared() -> Option<PathBuf> {
    let p = std::env::var_os("SIGNMOTION_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared")));
    if p.join("data/mocap").is_dir() {
        Some(p)
    } else {
        eprintln!("skipped: shared data not found at {}", p.display());
        None
    }
}

fn benches(c: &mut Criterion) {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let text = std::fs::read_to_string(shared.join("data/mocap/left_arm_push_motion.csv")).unwrap();
    let demo = import_csv(
        &text,
        &MocapOptions {
            mirror: true,
            ..MocapOptions::default()
        },
    )
    .unwrap()
    .demo;
    let mut g = c.benchmark_group("retarget_end_to_end");
    g.sample_size(10);
    for n in [50usize, 100, 200, 400] {
        let opts = Options {
            points: n,
            ..Options::default()
        };
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| retarget(&robot, &demo, &opts, &mut NoObserver).unwrap())
        });
    }
    g.finish();

    // One LM iteration of step 1 at 50 points: a solve capped at one iteration from a solved
    // trajectory's neighbourhood (linearisation, banded factor and solve, one trial evaluation).
    let o = retarget(&robot, &demo, &Options::default(), &mut NoObserver).unwrap();
    let x: Vec<f64> = o.positions.iter().flatten().copied().collect();

    // The verdict on the meshes of that 50-point trajectory (every path point and enough
    // configurations between them that no link moves more than 5 mm).
    let mut g = c.benchmark_group("mesh_verdict");
    g.sample_size(10);
    g.bench_function("push_50", |b| {
        b.iter(|| robot.check_path(&x, signmotion_core::robot::verdict::DEFAULT_MAX_STEP))
    });
    g.finish();
    let rot = |q: &[f64; 4]| {
        signmotion_core::math::quat_from_wxyz(*q)
            .to_rotation_matrix()
            .into_inner()
    };
    let v = |p: &[f64; 3]| nalgebra::Vector3::new(p[0], p[1], p[2]);
    let r = &o.reference;
    let targets = JointTargets {
        arms: (0..r.lw.len())
            .map(|k| {
                [
                    ArmTarget {
                        wrist: v(&r.lw[k]),
                        rotation: rot(&r.lwo[k]),
                        elbow: v(&r.le[k]),
                    },
                    ArmTarget {
                        wrist: v(&r.rw[k]),
                        rotation: rot(&r.rwo[k]),
                        elbow: v(&r.re[k]),
                    },
                ]
            })
            .collect(),
        hands: o
            .positions
            .iter()
            .map(|q| std::array::from_fn(|j| q[14 + j]))
            .collect(),
    };
    let settings = JointSettings {
        dense_passes: 1,
        lm: LmOptions {
            max_iterations: 1,
            ..LmOptions::default()
        },
        ..JointSettings::default()
    };
    let mut ws = LmWorkspace::new(targets.arms.len(), robot.dof());
    c.bench_function("step1_one_iteration_50", |b| {
        b.iter(|| {
            solve_joint_trajectory(&robot, &targets, &x, &settings, &mut ws, &mut Unstoppable)
        })
    });

    let rows = trk::parse_rows(
        &std::fs::read_to_string(shared.join("data/mocap/left_arm_pull_motion.csv")).unwrap(),
    )
    .unwrap();
    let mut g = c.benchmark_group("trk");
    g.sample_size(10);
    g.bench_function("pull_400", |b| {
        b.iter(|| trk::solve_trk(&robot, &rows, 400, trk::TrkSolver::WarmStart).unwrap())
    });
    g.bench_function("pull_400_direct", |b| {
        b.iter(|| trk::solve_trk(&robot, &rows, 400, trk::TrkSolver::Direct).unwrap())
    });
    g.finish();
}

criterion_group!(group, benches);
criterion_main!(group);
