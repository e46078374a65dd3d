//! The step-1 problem's analytic gradient (tracking with either elbow term and the hands' relative
//! placement, hands, limits, smoothness, collision at path points and at interpolated
//! configurations) against central finite differences of its cost.

use nalgebra::Vector3;
use signmotion_core::demo::Side;
use signmotion_core::math::exp_so3;
use signmotion_core::optim::joint::{JointProblem, JointSettings, JointTargets, JointWeights};
use signmotion_core::optim::track::{ArmTarget, ElbowTerm};
use signmotion_core::optim::{NormalEquations, Problem};
use signmotion_core::robot::Robot;

#[test]
fn joint_problem_gradient_matches_finite_differences() {
    gradient_matches_finite_differences(JointWeights::default());
}

#[test]
fn joint_problem_gradient_matches_finite_differences_with_elbow_position_and_no_lrw() {
    gradient_matches_finite_differences(JointWeights {
        elbow_term: ElbowTerm::Position,
        relative_wrists: 0.0,
        ..JointWeights::default()
    });
}

#[test]
fn joint_problem_gradient_matches_finite_differences_with_elbow_direction_and_lrw() {
    gradient_matches_finite_differences(JointWeights {
        elbow_term: ElbowTerm::Direction,
        elbow: 0.3,
        relative_wrists: 1.0,
        ..JointWeights::default()
    });
}

fn gradient_matches_finite_differences(weights: JointWeights) {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let dof = robot.dof();
    let n = 3;
    let mut x = Vec::new();
    for k in 0..n {
        let mut q = robot.home();
        for (j, v) in q.iter_mut().enumerate() {
            *v += 0.15 * ((j + 3 * k) as f64 * 0.9).sin();
        }
        x.extend(q);
    }
    // A hand joint beyond its limit, so the limit residual is active.
    x[dof + 14] = robot.upper()[14] + 0.05;
    let arms = (0..n)
        .map(|k| {
            let f = k as f64 * 0.02;
            [
                ArmTarget {
                    wrist: Vector3::new(0.35, 0.15 + f, 0.25),
                    rotation: exp_so3(&Vector3::new(0.3, 1.2, -0.4)),
                    elbow: Vector3::new(0.15, 0.3, 0.3),
                },
                ArmTarget {
                    wrist: Vector3::new(0.35, -0.15 - f, 0.25),
                    rotation: exp_so3(&Vector3::new(-0.3, 1.2, 0.4)),
                    elbow: Vector3::new(0.15, -0.3, 0.3),
                },
            ]
        })
        .collect();
    let targets = JointTargets {
        arms,
        hands: vec![[0.2; 12]; n],
    };
    // A wide margin so several link pairs (at positive distances: the configurations do not
    // penetrate) carry collision residuals.
    let margin = 0.08;
    let settings = JointSettings {
        margin,
        weights,
        ..JointSettings::default()
    };
    let mut p = JointProblem::new(&robot, &targets, settings);
    p.add_sample(0, 0.37);
    p.add_sample(1, 0.81);
    let mut ne = NormalEquations::new(n, dof);
    p.linearize(&x, &mut ne);
    let terms = p.evaluate(&x, None);
    assert!(
        terms.collision > 0.0,
        "the test needs active collision residuals: {terms:?}"
    );
    assert!(terms.limits > 0.0);
    assert!((ne.cost - terms.total()).abs() < 1e-12);
    let h = 1e-6;
    let mut worst = 0.0f64;
    for i in 0..x.len() {
        let mut xp = x.clone();
        xp[i] += h;
        let mut xm = x.clone();
        xm[i] -= h;
        let fd = (p.cost(&xp) - p.cost(&xm)) / (2.0 * h);
        let err = (fd - ne.g[i]).abs() / (1.0 + fd.abs());
        worst = worst.max(err);
        assert!(
            err < 1e-4,
            "variable {i} (joint {}): fd {fd} analytic {}",
            i % dof,
            ne.g[i]
        );
    }
    eprintln!("worst relative gradient error {worst:e}");
    let _ = Side::Left;
}
