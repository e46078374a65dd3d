//! Affine deformation of the human joint trajectories (the paper's third baseline, Section IV-A):
//!
//! ```text
//! q(t) = q0 + M (q_h(t) - q_h(0))        one 7 x 7 M and one q0 per arm
//! ```
//!
//! `q_h` are the human arm's joint angles from the 7-DOF model fit ([`super::human_arm`]). M and q0
//! (49 + 7 numbers per arm) are fitted by Levenberg-Marquardt so the robot's wrist and elbow follow the
//! demonstration's positions at every path point, with the joint position limits as a penalty and no
//! collision term (as the authors). The residual Jacobians are analytic: dq_n/dq0 = I and
//! dq_n/dM_ij = d_n[j] e_i, chained with the arm Jacobians.
//!
//! The fixed joint correspondence for YuMi (robot joints in chain order 1, 2, 7, 3, 4, 5, 6):
//!
//! | robot joint | human joint |
//! |-------------|-------------|
//! | yumi_joint_1 (shoulder, about the tilted mounting axis) | shoulder abduction |
//! | yumi_joint_2 (shoulder pitch) | shoulder flexion |
//! | yumi_joint_7 (upper-arm roll) | humeral rotation |
//! | yumi_joint_3 (elbow) | elbow flexion |
//! | yumi_joint_4 (forearm roll) | forearm pronation |
//! | yumi_joint_5 (wrist pitch) | wrist flexion |
//! | yumi_joint_6 (wrist roll) | none: YuMi's wrist turns in pitch and roll where the human's turns in pitch and yaw, so its row of M starts at 0 and q0 at 0, left free (the paper); human wrist deviation maps to nothing |
//!
//! The sign of each pair is that of the dot product of the two joints' axes (world frame) at the
//! start: the human model at its fitted first frame, the robot at the IK solution of the first path
//! point. q0 starts at that IK solution (with the wrist roll set to 0).

use nalgebra::{DMatrix, DVector, SMatrix, Vector3};

use super::human_arm::DOF as HDOF;
use super::ik::ArmTarget;
use super::lm::{self, LmReport, LmSettings};
use crate::demo::Side;
use crate::robot::{ArmJacobians, Robot};

/// Robot arm joints (chain order) matched to human joints (see the module table).
pub const CORRESPONDENCE: [(usize, Option<usize>); 7] = [
    (0, Some(1)),
    (1, Some(0)),
    (2, Some(2)),
    (3, Some(3)),
    (4, Some(4)),
    (5, Some(5)),
    (6, None),
];

/// Index of the unmatched robot joint (YuMi's wrist roll) in chain order.
pub const FREE_JOINT: usize = 6;

/// Weights and settings of the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AffineSettings {
    /// Per metre of wrist position error.
    pub wrist_weight: f64,
    /// Per metre of elbow position error.
    pub elbow_weight: f64,
    /// Per radian beyond a position limit.
    pub limit_weight: f64,
    /// Pull of M and q0 toward their start (per unit): keeps unobservable entries (a human joint that
    /// does not move, the free wrist roll) where they started.
    pub regularisation: f64,
    pub lm: LmSettings,
}

impl Default for AffineSettings {
    fn default() -> Self {
        AffineSettings {
            wrist_weight: 1.0,
            elbow_weight: 0.5,
            limit_weight: 10.0,
            regularisation: 1e-3,
            // The fit runs until it has converged: an accepted step lowering the cost by less than
            // 1e-6 (relative). It used to stop at 60 iterations, every time, with its similarity
            // understated (push's mean wrist error 54.8 mm there, 44.7 mm converged). The 5000 is a
            // guard against a fit that never settles; the shared inputs stop at 259-3279.
            lm: LmSettings {
                max_iterations: 5000,
                cost_tolerance: 1e-6,
                ..Default::default()
            },
        }
    }
}

/// A fitted arm.
#[derive(Debug, Clone, PartialEq)]
pub struct AffineFit {
    pub q0: [f64; 7],
    /// Row-major 7 x 7.
    pub m: SMatrix<f64, 7, 7>,
    /// The arm's joint positions at every path point.
    pub rows: Vec<[f64; 7]>,
    pub report: LmReport,
}

/// The initial M: the correspondence with signs from the axes (`robot_axes[k]` the world axis of
/// robot chain joint k, `human_axes[h]` that of human joint h, both at the start).
pub fn initial_map(
    robot_axes: &[Vector3<f64>; 7],
    human_axes: &[Vector3<f64>; HDOF],
) -> SMatrix<f64, 7, 7> {
    let mut m = SMatrix::<f64, 7, 7>::zeros();
    for (r, h) in CORRESPONDENCE {
        if let Some(h) = h {
            m[(r, h)] = if robot_axes[r].dot(&human_axes[h]) >= 0.0 {
                1.0
            } else {
                -1.0
            };
        }
    }
    m
}

/// The least-squares problem of one arm: residuals of the wrist and elbow positions, the position
/// limits and the regularisation, as a function of x = [q0 (7); M row-major (49)].
pub struct AffineProblem<'a> {
    robot: &'a Robot,
    side: Side,
    full_start: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// q_h(n) - q_h(0) per path point.
    d: Vec<[f64; 7]>,
    targets: &'a [ArmTarget],
    x_start: DVector<f64>,
    settings: AffineSettings,
}

/// Number of unknowns per arm.
pub const PARAMS: usize = 7 + 49;

fn pack(q0: &[f64; 7], m: &SMatrix<f64, 7, 7>) -> DVector<f64> {
    let mut x = DVector::zeros(PARAMS);
    for i in 0..7 {
        x[i] = q0[i];
        for j in 0..7 {
            x[7 + 7 * i + j] = m[(i, j)];
        }
    }
    x
}

impl<'a> AffineProblem<'a> {
    /// `full_start` is a full robot configuration (the other arm's joints are held there), `q0_start`
    /// and `m_start` the initial guess, `human_q` the human angles per path point, `targets` the
    /// wrist and elbow targets per path point (the wrist orientation is not tracked).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: &'a Robot,
        side: Side,
        full_start: &[f64],
        q0_start: [f64; 7],
        m_start: SMatrix<f64, 7, 7>,
        human_q: &[[f64; HDOF]],
        targets: &'a [ArmTarget],
        settings: AffineSettings,
    ) -> Self {
        let range = robot.arm_joints(side);
        let n = targets.len().min(human_q.len());
        AffineProblem {
            robot,
            side,
            full_start: full_start.to_vec(),
            lo: robot.lower()[range.clone()].to_vec(),
            hi: robot.upper()[range].to_vec(),
            d: (0..n)
                .map(|k| std::array::from_fn(|j| human_q[k][j] - human_q[0][j]))
                .collect(),
            targets: &targets[..n],
            x_start: pack(&q0_start, &m_start),
            settings,
        }
    }

    /// The starting point x.
    pub fn start(&self) -> DVector<f64> {
        self.x_start.clone()
    }

    /// The arm's joint positions at path point k for unknowns x.
    pub fn arm_q(&self, x: &DVector<f64>, k: usize) -> [f64; 7] {
        std::array::from_fn(|i| x[i] + (0..7).map(|j| x[7 + 7 * i + j] * self.d[k][j]).sum::<f64>())
    }

    /// Residuals and, when asked, their Jacobian.
    pub fn eval(&self, x: &DVector<f64>, want_j: bool) -> (DVector<f64>, Option<DMatrix<f64>>) {
        let (robot, side, s) = (self.robot, self.side, &self.settings);
        let range = robot.arm_joints(side);
        let n = self.d.len();
        let nr = n * 13 + PARAMS;
        let mut st = robot.new_state();
        let mut jac = ArmJacobians::default();
        let mut q = self.full_start.clone();
        let (lo, hi) = (&self.lo, &self.hi);
        let mut r = DVector::zeros(nr);
        let mut jm = want_j.then(|| DMatrix::zeros(nr, PARAMS));
        for k in 0..n {
            let qa = self.arm_q(x, k);
            for (i, gi) in range.clone().enumerate() {
                q[gi] = qa[i];
            }
            robot.fk(&q, &mut st);
            let w = robot.wrist_pose(&st, side).translation.vector;
            let e = robot.elbow_position(&st, side);
            let row = 13 * k;
            let t = &self.targets[k];
            r.fixed_rows_mut::<3>(row)
                .copy_from(&((w - t.wrist.translation.vector) * s.wrist_weight));
            r.fixed_rows_mut::<3>(row + 3)
                .copy_from(&((e - t.elbow) * s.elbow_weight));
            for i in 0..7 {
                r[row + 6 + i] =
                    s.limit_weight * ((qa[i] - hi[i]).max(0.0) + (qa[i] - lo[i]).min(0.0));
            }
            if let Some(jm) = jm.as_mut() {
                robot.arm_jacobians(&st, side, &mut jac);
                // d residual / d q_arm, chained through q = q0 + M d.
                for i in 0..7 {
                    let cw = jac.wrist_lin.column(i) * s.wrist_weight;
                    let ce = jac.elbow_lin.column(i) * s.elbow_weight;
                    let lim = if qa[i] > hi[i] || qa[i] < lo[i] {
                        s.limit_weight
                    } else {
                        0.0
                    };
                    jm.fixed_view_mut::<3, 1>(row, i).copy_from(&cw);
                    jm.fixed_view_mut::<3, 1>(row + 3, i).copy_from(&ce);
                    jm[(row + 6 + i, i)] = lim;
                    for j in 0..7 {
                        let c = 7 + 7 * i + j;
                        let dj = self.d[k][j];
                        jm.fixed_view_mut::<3, 1>(row, c).copy_from(&(cw * dj));
                        jm.fixed_view_mut::<3, 1>(row + 3, c).copy_from(&(ce * dj));
                        jm[(row + 6 + i, c)] = lim * dj;
                    }
                }
            }
        }
        for p in 0..PARAMS {
            r[13 * n + p] = s.regularisation * (x[p] - self.x_start[p]);
            if let Some(jm) = jm.as_mut() {
                jm[(13 * n + p, p)] = s.regularisation;
            }
        }
        (r, jm)
    }

    /// Fits q0 and M from the start.
    pub fn solve(&self) -> AffineFit {
        self.solve_until(&mut || false)
    }

    /// [`Self::solve`], asking `stop` before every LM iteration (see [`lm::minimise_until`]).
    pub fn solve_until(&self, stop: &mut dyn FnMut() -> bool) -> AffineFit {
        let mut x = self.start();
        let report = lm::minimise_until(&mut x, &self.settings.lm, |x, j| self.eval(x, j), stop);
        let rows = (0..self.d.len()).map(|k| self.arm_q(&x, k)).collect();
        let mut m = SMatrix::<f64, 7, 7>::zeros();
        for i in 0..7 {
            for j in 0..7 {
                m[(i, j)] = x[7 + 7 * i + j];
            }
        }
        AffineFit {
            q0: std::array::from_fn(|i| x[i]),
            m,
            rows,
            report,
        }
    }
}
