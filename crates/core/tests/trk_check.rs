//! TRK-N (`../shared/bench/TRK-N.md`): the check values, and the analytic Jacobians of its
//! residuals against central finite differences.

mod common;

use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};
use signmotion_core::demo::Side;
use signmotion_core::math::exp_so3;
use signmotion_core::optim::track::{
    arm_residuals, right_jacobian_inv, ArmTarget, ElbowTerm, TrackWeights,
};
use signmotion_core::optim::{NormalEquations, Problem};
use signmotion_core::robot::{ArmJacobians, Robot};
use signmotion_core::trk;

fn shared() -> Option<PathBuf> {
    common::shared_with("data/mocap")
}

const CHECK: [(&str, f64, f64); 4] = [
    ("circle", 28.63358832, 57.33509855),
    ("pull", 32.92188531, 65.95563141),
    ("push", 32.09959917, 64.38219479),
    ("sweep", 27.45373735, 54.94523757),
];

#[test]
fn initial_costs_match_the_check_values() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    for (demo, c50, c100) in CHECK {
        let text =
            std::fs::read_to_string(shared.join(format!("data/mocap/left_arm_{demo}_motion.csv")))
                .unwrap();
        let rows = trk::parse_rows(&text).unwrap();
        for (n, want) in [(50, c50), (100, c100)] {
            let t = trk::targets(&rows, n).unwrap();
            let mut p = trk::TrkProblem::new(&robot, &t);
            let got = p.cost(&trk::initial_guess(n));
            assert!(
                (got - want).abs() < 1e-6,
                "{demo} N={n}: cost {got:.10}, check value {want}"
            );
        }
    }
}

#[test]
fn right_jacobian_inverse_matches_finite_differences() {
    for phi in [
        Vector3::new(0.3, -0.2, 0.5),
        Vector3::new(1e-6, 0.0, 2e-6),
        Vector3::new(0.1, 2.0, -2.2),
    ] {
        let jr = right_jacobian_inv(&phi);
        let r = exp_so3(&phi);
        let h = 1e-6;
        for c in 0..3 {
            let mut d = Vector3::zeros();
            d[c] = h;
            let plus = signmotion_core::math::log_so3(&(r * exp_so3(&d)));
            let minus = signmotion_core::math::log_so3(&(r * exp_so3(&-d)));
            let fd = (plus - minus) / (2.0 * h);
            assert!(
                (fd - jr.column(c)).norm() < 1e-6,
                "phi {phi:?} column {c}: {fd:?} vs {:?}",
                jr.column(c)
            );
        }
    }
}

#[test]
fn arm_residual_jacobians_match_finite_differences() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    let mut aj = ArmJacobians::default();
    let mut q = robot.home();
    for (i, v) in q.iter_mut().enumerate() {
        *v += 0.1 * ((i as f64) * 1.3).sin();
    }
    let target = ArmTarget {
        wrist: Vector3::new(0.3, 0.2, 0.3),
        rotation: exp_so3(&Vector3::new(0.4, -1.0, 2.0)),
        elbow: Vector3::new(0.1, 0.3, 0.25),
    };
    for (side, elbow_term) in Side::BOTH
        .into_iter()
        .flat_map(|s| [(s, ElbowTerm::Position), (s, ElbowTerm::Direction)])
    {
        let w = TrackWeights {
            wrist_position: 1.0,
            wrist_orientation: 0.3,
            elbow: 0.3,
            elbow_term,
        };
        let mut r = [0.0; 9];
        let mut j = [0.0; 63];
        robot.fk(&q, &mut st);
        arm_residuals(
            &robot,
            &st,
            side,
            &target,
            &w,
            &mut r,
            Some((&mut aj, &mut j)),
        );
        let arm = robot.arm_joints(side);
        let h = 1e-6;
        for c in 0..7 {
            let mut qp = q.clone();
            qp[arm.start + c] += h;
            let mut rp = [0.0; 9];
            robot.fk(&qp, &mut st);
            arm_residuals(&robot, &st, side, &target, &w, &mut rp, None);
            let mut qm = q.clone();
            qm[arm.start + c] -= h;
            let mut rm = [0.0; 9];
            robot.fk(&qm, &mut st);
            arm_residuals(&robot, &st, side, &target, &w, &mut rm, None);
            for row in 0..9 {
                let fd = (rp[row] - rm[row]) / (2.0 * h);
                assert!(
                    (fd - j[row * 7 + c]).abs() < 1e-6,
                    "{side:?} {elbow_term:?} row {row} joint {c}: fd {fd} analytic {}",
                    j[row * 7 + c]
                );
            }
        }
    }
    let _ = Matrix3::<f64>::identity();
}

#[test]
fn elbow_direction_term_ignores_the_forearm_length_and_sees_the_angle() {
    // A target elbow on the robot's own wrist-to-elbow line, at twice the robot's forearm length,
    // costs nothing in direction (the position term sees the length); tilted by 0.2 rad, the rows
    // are the chord of that angle.
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    let q = robot.home();
    robot.fk(&q, &mut st);
    for side in Side::BOTH {
        let wrist = robot.wrist_pose(&st, side);
        let p = wrist.translation.vector;
        let v = robot.elbow_position(&st, side) - p;
        let rotation = wrist.rotation.to_rotation_matrix().into_inner();
        let target = |elbow| ArmTarget {
            wrist: p,
            rotation,
            elbow,
        };
        let w = |elbow_term| TrackWeights {
            wrist_position: 1.0,
            wrist_orientation: 1.0,
            elbow: 1.0,
            elbow_term,
        };
        let elbow_rows = |t: &ArmTarget, term| {
            let mut r = [0.0; 9];
            arm_residuals(&robot, &st, side, t, &w(term), &mut r, None);
            Vector3::new(r[6], r[7], r[8]).norm()
        };
        let far = target(p + 2.0 * v);
        assert!(elbow_rows(&far, ElbowTerm::Direction) < 1e-12);
        assert!((elbow_rows(&far, ElbowTerm::Position) - v.norm()).abs() < 1e-12);
        let axis = v.cross(&Vector3::z()).normalize();
        let tilted = target(p + exp_so3(&(axis * 0.2)) * v);
        let chord = 2.0 * (0.1f64).sin();
        assert!((elbow_rows(&tilted, ElbowTerm::Direction) - chord).abs() < 1e-12);
    }
}

#[test]
fn trk_gradient_matches_finite_differences_of_the_cost() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let text =
        std::fs::read_to_string(shared.join("data/mocap/left_arm_circle_motion.csv")).unwrap();
    let rows = trk::parse_rows(&text).unwrap();
    let n = 4;
    let t = trk::targets(&rows, n).unwrap();
    let mut p = trk::TrkProblem::new(&robot, &t);
    // Perturbed guess, with some joints pushed outside their limits so the limit residuals count.
    let mut x = trk::initial_guess(n);
    for (i, v) in x.iter_mut().enumerate() {
        *v += 0.2 * ((i as f64) * 0.7).cos();
    }
    x[1] = robot.lower()[1] - 0.05;
    x[14 + 3] = robot.upper()[3] + 0.07;
    let mut ne = NormalEquations::new(n, trk::DIM);
    p.linearize(&x, &mut ne);
    assert!((ne.cost - p.cost(&x)).abs() < 1e-12);
    let h = 1e-6;
    for i in 0..x.len() {
        let mut xp = x.clone();
        xp[i] += h;
        let mut xm = x.clone();
        xm[i] -= h;
        let fd = (p.cost(&xp) - p.cost(&xm)) / (2.0 * h);
        assert!(
            (fd - ne.g[i]).abs() < 1e-5 * (1.0 + fd.abs()),
            "variable {i}: fd {fd} analytic {}",
            ne.g[i]
        );
    }
}

#[test]
fn trk_solve_lowers_the_cost() {
    let Some(shared) = shared() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let text = std::fs::read_to_string(shared.join("data/mocap/left_arm_push_motion.csv")).unwrap();
    let rows = trk::parse_rows(&text).unwrap();
    let mut finals = Vec::new();
    for solver in [trk::TrkSolver::WarmStart, trk::TrkSolver::Direct] {
        let (run, rep, x) = trk::solve_trk(&robot, &rows, 50, solver).unwrap();
        assert!(x.iter().all(|v| v.is_finite()));
        assert!(run.final_cost < 0.2 * run.initial_cost, "{run:?}");
        assert!(
            rep.termination.converged() || rep.iterations >= trk::lm_options().max_iterations,
            "{rep:?}"
        );
        // Wrist position is the heaviest term: it should be tracked to within a few centimetres.
        assert!(run.wrist_position_error < 0.05, "{run:?}");
        assert_eq!(
            run.frame_iterations > 0,
            solver == trk::TrkSolver::WarmStart,
            "{run:?}"
        );
        finals.push(run.final_cost);
    }
    // The frame-by-frame start leads the banded LM to the same minimum as the direct solve.
    assert!(
        (finals[0] - finals[1]).abs() <= 1e-4 * finals[1],
        "warm start {}, direct {}",
        finals[0],
        finals[1]
    );
}
