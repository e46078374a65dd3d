//! The affine baseline's least-squares problem: analytic Jacobian against central differences, and
//! the fit recovers a motion that is an affine image of the human angles.

use nalgebra::{DVector, SMatrix};
use signmotion_core::baselines::affine::{AffineProblem, AffineSettings, PARAMS};
use signmotion_core::baselines::ik::ArmTarget;
use signmotion_core::demo::Side;
use signmotion_core::robot::Robot;

fn human_angles(n: usize) -> Vec<[f64; 7]> {
    (0..n)
        .map(|k| {
            let s = k as f64 / (n - 1) as f64;
            [
                0.6 * s,
                0.3 * (3.0 * s).sin(),
                -0.4 * s,
                1.0 - 0.5 * s * s,
                0.3 * (2.0 * s).cos(),
                0.2 * s,
                0.1 * s,
            ]
        })
        .collect()
}

/// Targets made by the robot itself from q = q0 + M d.
fn targets(
    robot: &Robot,
    side: Side,
    q0: &[f64; 7],
    m: &SMatrix<f64, 7, 7>,
    hq: &[[f64; 7]],
) -> Vec<ArmTarget> {
    let mut st = robot.new_state();
    let mut q = robot.home();
    let range = robot.arm_joints(side);
    hq.iter()
        .map(|h| {
            let d = nalgebra::SVector::<f64, 7>::from_fn(|j, _| h[j] - hq[0][j]);
            let qa = nalgebra::SVector::<f64, 7>::from_column_slice(q0) + m * d;
            for (i, gi) in range.clone().enumerate() {
                q[gi] = qa[i];
            }
            robot.fk(&q, &mut st);
            ArmTarget {
                wrist: robot.wrist_pose(&st, side),
                elbow: robot.elbow_position(&st, side),
            }
        })
        .collect()
}

#[test]
fn jacobian_matches_central_differences() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let side = Side::Right;
    let home = robot.home();
    let q0: [f64; 7] = std::array::from_fn(|i| home[robot.arm_joints(side).start + i]);
    let hq = human_angles(8);
    let mut m_true = SMatrix::<f64, 7, 7>::identity();
    m_true[(0, 1)] = 0.3;
    let t = targets(&robot, side, &q0, &m_true, &hq);
    // Limits active: a q0 beyond the upper limit of joint 3 exercises the penalty rows too.
    let mut q0_start = q0;
    q0_start[3] = robot.upper()[robot.arm_joints(side).start + 3] + 0.05;
    let p = AffineProblem::new(
        &robot,
        side,
        &home,
        q0_start,
        SMatrix::identity() * 0.8,
        &hq,
        &t,
        AffineSettings::default(),
    );
    let mut x = p.start();
    for k in 0..PARAMS {
        x[k] += 0.01 * ((k * 7 % 11) as f64 - 5.0) / 5.0;
    }
    let (_, j) = p.eval(&x, true);
    let j = j.unwrap();
    let h = 1e-6;
    for k in 0..PARAMS {
        let mut xp = x.clone();
        let mut xm = x.clone();
        xp[k] += h;
        xm[k] -= h;
        let fd: DVector<f64> = (p.eval(&xp, false).0 - p.eval(&xm, false).0) / (2.0 * h);
        let err = (&fd - j.column(k)).amax();
        assert!(err < 1e-5, "unknown {k}: error {err}");
    }
}

#[test]
fn fit_recovers_an_affine_image_of_the_human_angles() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let side = Side::Left;
    let home = robot.home();
    let q0: [f64; 7] = std::array::from_fn(|i| home[robot.arm_joints(side).start + i]);
    let hq = human_angles(30);
    let mut m_true = SMatrix::<f64, 7, 7>::identity() * 0.7;
    m_true[(1, 0)] = -0.4;
    m_true[(3, 3)] = -0.5;
    let t = targets(&robot, side, &q0, &m_true, &hq);
    let p = AffineProblem::new(
        &robot,
        side,
        &home,
        q0,
        SMatrix::identity(),
        &hq,
        &t,
        AffineSettings::default(),
    );
    let fit = p.solve();
    // The motion is met (the M itself need not be unique: the wrist roll does not move the wrist).
    let (r, _) = p.eval(
        &{
            let mut x = DVector::zeros(PARAMS);
            for i in 0..7 {
                x[i] = fit.q0[i];
                for j in 0..7 {
                    x[7 + 7 * i + j] = fit.m[(i, j)];
                }
            }
            x
        },
        false,
    );
    let worst = (0..30)
        .map(|k| r.fixed_rows::<3>(13 * k).norm())
        .fold(0.0, f64::max);
    assert!(
        worst < 2e-3,
        "worst wrist error {worst} m; {:?}",
        fit.report
    );
    assert!(fit.report.cost < fit.report.initial_cost);
}
