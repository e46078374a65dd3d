//! The fixed TRK-N benchmark problem of `../shared/bench/TRK-N.md`.
//!
//! Step 1 of the method without collision and DMPs: both YuMi arms track a wrist pose and an elbow
//! position at each of `N` frames resampled from a left-arm mocap file (right arm = its mirror
//! through the x-z plane), with smoothness and limit residuals. Unknowns per frame: the 14 arm
//! joints in the robot's actuated order (`yumi_joint_{1,2,7,3,4,5,6}_l`, then `_r`); the hands stay
//! at 0. Solved with the same banded Levenberg-Marquardt as the joint-trajectory problem, by
//! default after frame-by-frame solves that warm-start it ([`TrkSolver`]).

use nalgebra::{Matrix3, Vector3};

use crate::demo::Side;
use crate::math::{project_so3, slerp_so3};
use crate::optim::track::{arm_residuals, ArmTarget, ElbowTerm, TrackWeights};
use crate::optim::{solve, LmOptions, LmReport, LmWorkspace, NormalEquations, Problem};
use crate::robot::{ArmJacobians, KinState, Robot};

/// Weights of TRK-N: w_p, w_o, w_e, w_s, w_l.
pub const W_P: f64 = 1.0;
pub const W_O: f64 = 0.3;
pub const W_E: f64 = 0.3;
pub const W_S: f64 = 0.5;
pub const W_L: f64 = 10.0;

/// Unknowns per frame.
pub const DIM: usize = 14;

/// Initial guess of each arm (degrees, joints 1, 2, 7, 3, 4, 5, 6).
pub const INITIAL_LEFT_DEG: [f64; 7] = [0.0, -130.0, 135.0, 30.0, 0.0, 40.0, 0.0];
pub const INITIAL_RIGHT_DEG: [f64; 7] = [0.0, -130.0, -135.0, 30.0, 0.0, 40.0, 0.0];

/// A problem with the CSV.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrkError {
    #[error("line {line}: {message}")]
    Csv { line: usize, message: String },
    #[error("the TRK-N file needs at least 2 rows, found {0}")]
    TooFewRows(usize),
    #[error("N must be at least 2, got {0}")]
    TooFewPoints(usize),
}

/// The raw rows of a left-arm mocap file (rotations projected onto SO(3)).
#[derive(Debug, Clone, PartialEq)]
pub struct TrkRows {
    pub wrist: Vec<Vector3<f64>>,
    pub rotation: Vec<Matrix3<f64>>,
    pub elbow: Vec<Vector3<f64>>,
}

const COLUMNS: [&str; 15] = [
    "l_wrist_x",
    "l_wrist_y",
    "l_wrist_z",
    "l_wrist_R00",
    "l_wrist_R01",
    "l_wrist_R02",
    "l_wrist_R10",
    "l_wrist_R11",
    "l_wrist_R12",
    "l_wrist_R20",
    "l_wrist_R21",
    "l_wrist_R22",
    "l_elbow_x",
    "l_elbow_y",
    "l_elbow_z",
];

/// Parse a `left_arm_*_motion.csv` file as TRK-N reads it.
pub fn parse_rows(csv: &str) -> Result<TrkRows, TrkError> {
    let mut lines = csv
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or(TrkError::Csv {
        line: 1,
        message: "empty file".into(),
    })?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut idx = [0usize; 15];
    for (k, c) in COLUMNS.iter().enumerate() {
        idx[k] = names
            .iter()
            .position(|n| n == c)
            .ok_or_else(|| TrkError::Csv {
                line: 1,
                message: format!("missing column {c}"),
            })?;
    }
    let mut rows = TrkRows {
        wrist: vec![],
        rotation: vec![],
        elbow: vec![],
    };
    for (ln, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let mut v = [0.0; 15];
        for k in 0..15 {
            let cell = cells.get(idx[k]).ok_or_else(|| TrkError::Csv {
                line: ln + 1,
                message: format!("missing value for column {}", COLUMNS[k]),
            })?;
            v[k] = cell
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| TrkError::Csv {
                    line: ln + 1,
                    message: format!("column {}: {cell:?} is not a finite number", COLUMNS[k]),
                })?;
        }
        rows.wrist.push(Vector3::new(v[0], v[1], v[2]));
        let r = Matrix3::new(v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11]);
        rows.rotation.push(project_so3(&r));
        rows.elbow.push(Vector3::new(v[12], v[13], v[14]));
    }
    if rows.wrist.len() < 2 {
        return Err(TrkError::TooFewRows(rows.wrist.len()));
    }
    Ok(rows)
}

/// Targets of both arms at `n` frames: `[left, right]` per frame.
pub fn targets(rows: &TrkRows, n: usize) -> Result<Vec<[ArmTarget; 2]>, TrkError> {
    if n < 2 {
        return Err(TrkError::TooFewPoints(n));
    }
    let f = rows.wrist.len();
    let s = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
    Ok((0..n)
        .map(|k| {
            let sk = k as f64 * (f - 1) as f64 / (n - 1) as f64;
            let i = (sk.floor() as usize).min(f - 2);
            let u = sk - i as f64;
            let p = rows.wrist[i] * (1.0 - u) + rows.wrist[i + 1] * u;
            let e = rows.elbow[i] * (1.0 - u) + rows.elbow[i + 1] * u;
            let r = slerp_so3(&rows.rotation[i], &rows.rotation[i + 1], u);
            let left = ArmTarget {
                wrist: p,
                rotation: r,
                elbow: e,
            };
            let right = ArmTarget {
                wrist: s * p,
                rotation: s * r * s,
                elbow: s * e,
            };
            [left, right]
        })
        .collect())
}

/// The initial guess for `n` frames (radians, point-major).
pub fn initial_guess(n: usize) -> Vec<f64> {
    let mut one = [0.0; DIM];
    for j in 0..7 {
        one[j] = INITIAL_LEFT_DEG[j].to_radians();
        one[7 + j] = INITIAL_RIGHT_DEG[j].to_radians();
    }
    (0..n).flat_map(|_| one).collect()
}

/// The TRK-N least-squares problem.
pub struct TrkProblem<'a> {
    robot: &'a Robot,
    targets: &'a [[ArmTarget; 2]],
    lower: [f64; DIM],
    upper: [f64; DIM],
    st: KinState,
    aj: ArmJacobians,
    q: Vec<f64>,
    /// Kinematic state of every frame and the configuration it was computed for: an accepted
    /// trial point is linearised without running FK again.
    states: Vec<KinState>,
    cached: Vec<f64>,
}

const WEIGHTS: TrackWeights = TrackWeights {
    wrist_position: W_P,
    wrist_orientation: W_O,
    elbow: W_E,
    elbow_term: ElbowTerm::Position,
};

impl<'a> TrkProblem<'a> {
    pub fn new(robot: &'a Robot, targets: &'a [[ArmTarget; 2]]) -> Self {
        let mut lower = [0.0; DIM];
        let mut upper = [0.0; DIM];
        lower.copy_from_slice(&robot.lower()[..DIM]);
        upper.copy_from_slice(&robot.upper()[..DIM]);
        TrkProblem {
            robot,
            targets,
            lower,
            upper,
            st: robot.new_state(),
            aj: ArmJacobians::default(),
            q: vec![0.0; robot.dof()],
            states: (0..targets.len()).map(|_| robot.new_state()).collect(),
            cached: vec![f64::NAN; targets.len() * DIM],
        }
    }

    fn evaluate(&mut self, x: &[f64], mut ne: Option<&mut NormalEquations>) -> f64 {
        let n = self.targets.len();
        let mut cost = 0.0;
        let mut r = [0.0; 9];
        let mut j = [0.0; 63];
        for k in 0..n {
            let qk = &x[k * DIM..(k + 1) * DIM];
            let st = &mut self.states[k];
            if self.cached[k * DIM..(k + 1) * DIM] != *qk {
                self.q[..DIM].copy_from_slice(qk);
                self.robot.fk_arms(&self.q, st);
                self.cached[k * DIM..(k + 1) * DIM].copy_from_slice(qk);
            }
            for (a, side) in Side::BOTH.into_iter().enumerate() {
                let t = &self.targets[k][a];
                match ne.as_deref_mut() {
                    Some(ne) => {
                        arm_residuals(
                            self.robot,
                            st,
                            side,
                            t,
                            &WEIGHTS,
                            &mut r,
                            Some((&mut self.aj, &mut j)),
                        );
                        ne.add_unary(k, 7 * a, 7, &r, &j);
                    }
                    None => arm_residuals(self.robot, st, side, t, &WEIGHTS, &mut r, None),
                }
                cost += 0.5 * r.iter().map(|v| v * v).sum::<f64>();
            }
            for jn in 0..DIM {
                let v = qk[jn];
                let (res, d) = if v > self.upper[jn] {
                    (W_L * (v - self.upper[jn]), W_L)
                } else if v < self.lower[jn] {
                    (W_L * (self.lower[jn] - v), -W_L)
                } else {
                    continue;
                };
                cost += 0.5 * res * res;
                if let Some(ne) = ne.as_deref_mut() {
                    ne.add_scalar(k, jn, res, d);
                }
            }
            if k + 1 < n {
                for jn in 0..DIM {
                    let res = W_S * (x[(k + 1) * DIM + jn] - qk[jn]);
                    cost += 0.5 * res * res;
                    if let Some(ne) = ne.as_deref_mut() {
                        ne.add_difference(k, jn, W_S, res);
                    }
                }
            }
        }
        cost
    }

    /// Mean over frames and arms of the unweighted wrist position (m), wrist orientation (rad) and
    /// elbow (m) errors at `x`.
    pub fn errors(&mut self, x: &[f64]) -> [f64; 3] {
        let n = self.targets.len();
        let unit = TrackWeights {
            wrist_position: 1.0,
            wrist_orientation: 1.0,
            elbow: 1.0,
            elbow_term: ElbowTerm::Position,
        };
        let mut sum = [0.0; 3];
        let mut r = [0.0; 9];
        for k in 0..n {
            self.q[..DIM].copy_from_slice(&x[k * DIM..(k + 1) * DIM]);
            self.robot.fk_arms(&self.q, &mut self.st);
            for (a, side) in Side::BOTH.into_iter().enumerate() {
                arm_residuals(
                    self.robot,
                    &self.st,
                    side,
                    &self.targets[k][a],
                    &unit,
                    &mut r,
                    None,
                );
                for (t, s) in sum.iter_mut().enumerate() {
                    *s += (r[3 * t].powi(2) + r[3 * t + 1].powi(2) + r[3 * t + 2].powi(2)).sqrt();
                }
            }
        }
        sum.map(|s| s / (2 * n) as f64)
    }
}

impl Problem for TrkProblem<'_> {
    fn points(&self) -> usize {
        self.targets.len()
    }
    fn dim(&self) -> usize {
        DIM
    }
    fn cost(&mut self, x: &[f64]) -> f64 {
        self.evaluate(x, None)
    }
    fn linearize(&mut self, x: &[f64], ne: &mut NormalEquations) {
        self.evaluate(x, Some(ne));
    }
}

/// How TRK-N is solved (both from the problem's initial guess, both ending with the same banded LM
/// over all frames).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrkSolver {
    /// Frame by frame first: each frame's 14 joints alone (its wrist, elbow and limit residuals;
    /// smoothness couples frames and has no term within one), the first frame from the initial
    /// guess, every later one from its predecessor's solution; then the banded LM over all frames
    /// from there. The frames' small solves take the initial guess's large rotations (up to 3 rad)
    /// each with its own damping, so the banded LM starts near a minimum and only refines.
    WarmStart,
    /// The banded LM over all frames straight from the initial guess.
    Direct,
}

/// One TRK-N solve's figures.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TrkRun {
    pub n: usize,
    pub solver: TrkSolver,
    pub initial_cost: f64,
    pub final_cost: f64,
    /// Mean unweighted errors at the solution: wrist position (m), orientation (rad), elbow (m).
    pub wrist_position_error: f64,
    pub wrist_orientation_error: f64,
    pub elbow_error: f64,
    /// Iterations of the banded LM over all frames.
    pub iterations: usize,
    /// Iterations of the frame-by-frame solves ([`TrkSolver::WarmStart`]; 0 for `Direct`), summed
    /// over the frames (each costs one frame's work, a banded iteration costs N frames').
    pub frame_iterations: usize,
    pub termination: String,
}

/// LM settings used for TRK-N.
pub fn lm_options() -> LmOptions {
    LmOptions {
        max_iterations: 200,
        cost_tolerance: 1e-6,
        // From far-off initial guesses to a well-modelled tail: lambda may fall by 10x a step.
        min_lambda_factor: 0.1,
        ..LmOptions::default()
    }
}

/// Settings of [`TrkSolver::WarmStart`]'s frame-by-frame solves: only a start, so a looser
/// tolerance.
fn frame_lm_options() -> LmOptions {
    LmOptions {
        max_iterations: 50,
        cost_tolerance: 1e-3,
        ..lm_options()
    }
}

/// Build the problem from the rows and solve it from the initial guess with `solver`. Returns the
/// figures, the banded LM's report and the solution.
pub fn solve_trk(
    robot: &Robot,
    rows: &TrkRows,
    n: usize,
    solver: TrkSolver,
) -> Result<(TrkRun, LmReport, Vec<f64>), TrkError> {
    let t = targets(rows, n)?;
    let mut p = TrkProblem::new(robot, &t);
    let mut x = initial_guess(n);
    // The reported cost at the initial guess; the direct solve's first evaluation then finds the
    // kinematics of every frame cached.
    let initial_cost = p.cost(&x);
    let mut frame_iterations = 0;
    if solver == TrkSolver::WarmStart {
        let mut ws = LmWorkspace::new(1, DIM);
        let opts = frame_lm_options();
        // One frame problem, its target moved along (its cached kinematics depend on the joints
        // only, so they stay valid).
        let mut frame = TrkProblem::new(robot, &t[..1]);
        for k in 0..n {
            if k > 0 {
                let (done, rest) = x.split_at_mut(k * DIM);
                rest[..DIM].copy_from_slice(&done[(k - 1) * DIM..]);
            }
            frame.targets = &t[k..k + 1];
            let rep = solve(
                &mut frame,
                &mut x[k * DIM..(k + 1) * DIM],
                &opts,
                &mut ws,
                &mut |_| true,
            );
            frame_iterations += rep.iterations;
        }
    }
    let mut ws = LmWorkspace::new(n, DIM);
    let rep = solve(&mut p, &mut x, &lm_options(), &mut ws, &mut |_| true);
    let [ep, eo, ee] = p.errors(&x);
    let run = TrkRun {
        n,
        solver,
        initial_cost,
        final_cost: rep.final_cost,
        wrist_position_error: ep,
        wrist_orientation_error: eo,
        elbow_error: ee,
        iterations: rep.iterations,
        frame_iterations,
        termination: rep.termination.as_str().to_string(),
    };
    Ok((run, rep, x))
}
