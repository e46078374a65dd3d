//! Nullspace inverse kinematics of one robot arm (paper Section IV-A, "nullspace control for tracking
//! wrist pose and elbow position"): the wrist pose is the primary task, the elbow position is tracked in
//! the nullspace of the wrist task, both by damped least squares; joint positions are clamped to their
//! limits after every step (the robot cannot go beyond them; what remains infeasible is collision).
//!
//! Update (Siciliano and Slotine's task priority, damped):
//!
//! ```text
//! dq1 = J1^# e1,             J1 = [J_wrist_lin; w_o J_wrist_ang] (6 x 7), e1 = [p* - p; w_o Log(R* R^T)]
//! N1  = I - J1^# J1
//! dq  = dq1 + (J2 N1)^# (e2 - J2 dq1),   J2 = J_elbow (3 x 7), e2 = e* - e
//! ```
//!
//! with A^# = A^T (A A^T + lambda^2 I)^-1, and N1 the exact orthogonal projector onto the nullspace
//! of J1 (from the eigenvectors of J1^T J1), so the elbow step never disturbs the wrist to first order.

use nalgebra::{Isometry3, SMatrix, SVector, Vector3};

use crate::demo::Side;
use crate::math::log_so3;
use crate::robot::{ArmJacobians, KinState, Robot};

/// Settings of the arm IK.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSettings {
    /// Iterations per frame.
    pub max_iterations: usize,
    /// Damping of the least-squares inverses (lambda, in the tasks' units).
    pub damping: f64,
    /// Metres per radian of orientation error in the wrist task (balances position and orientation
    /// when the wrist pose cannot be met exactly).
    pub orientation_weight: f64,
    /// Largest joint change per iteration (rad): keeps the linearisation honest.
    pub max_step: f64,
    /// Stop when the wrist position error is below this (m) and the step is tiny.
    pub tolerance: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        IkSettings {
            max_iterations: 60,
            damping: 0.02,
            orientation_weight: 0.2,
            max_step: 0.2,
            tolerance: 1e-5,
        }
    }
}

/// A target for one arm at one path point.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmTarget {
    /// Wrist-link pose in the base frame.
    pub wrist: Isometry3<f64>,
    /// Elbow position in the base frame.
    pub elbow: Vector3<f64>,
}

/// How well one frame was met.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkReport {
    pub wrist_position_error: f64,
    pub wrist_angle_error: f64,
    pub elbow_error: f64,
    pub iterations: usize,
}

fn damped_pinv<const R: usize>(a: &SMatrix<f64, R, 7>, lambda: f64) -> SMatrix<f64, 7, R> {
    let mut aat = a * a.transpose();
    for i in 0..R {
        aat[(i, i)] += lambda * lambda;
    }
    // A A^T + lambda^2 I is symmetric positive definite for lambda > 0.
    match aat.cholesky() {
        Some(c) => a.transpose() * c.inverse(),
        None => SMatrix::zeros(),
    }
}

/// Orthogonal projector onto the (numerical) nullspace of the 6 x 7 wrist Jacobian: the eigenvectors
/// of J^T J whose eigenvalues are below 1e-6 of the largest. Exact, unlike I - J^# J with a damped
/// inverse, which would let the elbow task leak into the wrist task.
fn nullspace_projector(j: &SMatrix<f64, 6, 7>) -> SMatrix<f64, 7, 7> {
    let eig = (j.transpose() * j).symmetric_eigen();
    let max = eig.eigenvalues.max().max(1e-300);
    let mut n = SMatrix::<f64, 7, 7>::zeros();
    for i in 0..7 {
        if eig.eigenvalues[i] < 1e-6 * max {
            let v = eig.eigenvectors.column(i);
            n += v * v.transpose();
        }
    }
    n
}

/// Solves one arm's IK for one target, updating `q` (the full configuration, `robot.dof()` values)
/// in place from its current value (the seed). `st` and `jac` are scratch.
pub fn solve_arm(
    robot: &Robot,
    side: Side,
    target: &ArmTarget,
    q: &mut [f64],
    st: &mut KinState,
    jac: &mut ArmJacobians,
    settings: &IkSettings,
) -> IkReport {
    let range = robot.arm_joints(side);
    let (lo, hi) = (robot.lower(), robot.upper());
    let w_o = settings.orientation_weight;
    let mut iterations = 0;
    // The last POLISH iterations (or all remaining ones once converged) track the wrist alone: a
    // large elbow step moves the wrist at second order, and these restore it exactly.
    let polish_from = settings.max_iterations.saturating_sub(POLISH);
    let mut polishing = false;
    loop {
        robot.fk(q, st);
        let pose = robot.wrist_pose(st, side);
        let elbow = robot.elbow_position(st, side);
        let e_p = target.wrist.translation.vector - pose.translation.vector;
        let r_err = target.wrist.rotation.to_rotation_matrix().into_inner()
            * pose.rotation.to_rotation_matrix().into_inner().transpose();
        let e_o = log_so3(&r_err);
        let e_e = target.elbow - elbow;
        if iterations >= settings.max_iterations {
            return IkReport {
                wrist_position_error: e_p.norm(),
                wrist_angle_error: e_o.norm(),
                elbow_error: e_e.norm(),
                iterations,
            };
        }
        iterations += 1;
        polishing |= iterations > polish_from;
        robot.arm_jacobians(st, side, jac);
        let mut j1 = SMatrix::<f64, 6, 7>::zeros();
        j1.fixed_rows_mut::<3>(0).copy_from(&jac.wrist_lin);
        j1.fixed_rows_mut::<3>(3).copy_from(&(jac.wrist_ang * w_o));
        let mut e1 = SVector::<f64, 6>::zeros();
        e1.fixed_rows_mut::<3>(0).copy_from(&e_p);
        e1.fixed_rows_mut::<3>(3).copy_from(&(e_o * w_o));
        let j1p = damped_pinv(&j1, settings.damping);
        let dq1 = j1p * e1;
        let dq = if polishing {
            dq1
        } else {
            let n1 = nullspace_projector(&j1);
            let j2 = jac.elbow_lin;
            dq1 + n1 * damped_pinv(&(j2 * n1), settings.damping) * (e_e - j2 * dq1)
        };
        let scale = (settings.max_step / dq.amax().max(1e-300)).min(1.0);
        let mut moved: f64 = 0.0;
        for (k, i) in range.clone().enumerate() {
            let new = (q[i] + scale * dq[k]).clamp(lo[i], hi[i]);
            moved = moved.max((new - q[i]).abs());
            q[i] = new;
        }
        let converged =
            moved < 1e-9 || (e_p.norm() < settings.tolerance && moved < settings.tolerance);
        if converged {
            if polishing {
                iterations = settings.max_iterations;
            } else {
                polishing = true;
            }
        }
    }
}

/// Wrist-only iterations at the end of every frame.
const POLISH: usize = 10;

/// Tracks a sequence of targets for both arms, each frame seeded by the previous one (the first by
/// `seed`, e.g. the robot's home). Returns the configurations (one row per target) and the reports.
pub fn track(
    robot: &Robot,
    targets: &[[ArmTarget; 2]],
    seed: &[f64],
    settings: &IkSettings,
) -> (Vec<Vec<f64>>, Vec<[IkReport; 2]>) {
    let t = track_until(robot, targets, seed, settings, &mut || false);
    (t.rows, t.reports)
}

/// What [`track_until`] did.
#[derive(Debug, Clone)]
pub struct Tracked {
    /// One configuration per target; after a stop, the last one solved repeated to the end.
    pub rows: Vec<Vec<f64>>,
    /// One report per target solved (fewer than the targets after a stop).
    pub reports: Vec<[IkReport; 2]>,
    /// A stop request ended it before the last target.
    pub stopped: bool,
}

/// [`track`], asking `stop` before every target: a stop ends it at once (the configurations
/// solved so far, the last one held for the rest).
pub fn track_until(
    robot: &Robot,
    targets: &[[ArmTarget; 2]],
    seed: &[f64],
    settings: &IkSettings,
    stop: &mut dyn FnMut() -> bool,
) -> Tracked {
    let mut st = robot.new_state();
    let mut jac = ArmJacobians::default();
    let mut q = seed.to_vec();
    let mut rows = Vec::with_capacity(targets.len());
    let mut reports = Vec::with_capacity(targets.len());
    let mut stopped = false;
    for (n, t) in targets.iter().enumerate() {
        if stop() {
            stopped = true;
            break;
        }
        // The first frame may start far from the seed: give it more iterations.
        let s = if n == 0 {
            IkSettings {
                max_iterations: settings.max_iterations * 10,
                ..*settings
            }
        } else {
            *settings
        };
        let l = solve_arm(robot, Side::Left, &t[0], &mut q, &mut st, &mut jac, &s);
        let r = solve_arm(robot, Side::Right, &t[1], &mut q, &mut st, &mut jac, &s);
        rows.push(q.clone());
        reports.push([l, r]);
    }
    rows.resize(targets.len(), q);
    Tracked {
        rows,
        reports,
        stopped,
    }
}
