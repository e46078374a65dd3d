//! Levenberg-Marquardt on block-banded least-squares problems.
//!
//! A [`Problem`] over a trajectory of `N` path points with `m` variables each delivers its
//! residuals and their sparse block Jacobian to a [`NormalEquations`] accumulator, which forms the
//! cost `1/2 |r|^2`, the gradient `J^T r` and the block-tridiagonal Gauss-Newton matrix `J^T J`
//! directly (J itself is never stored). Residuals may touch one path point ([`NormalEquations::add_unary`],
//! [`NormalEquations::add_scalar`]) or two consecutive ones ([`NormalEquations::add_binary`],
//! [`NormalEquations::add_difference`]), which keeps the band. Each step solves
//! `(J^T J + lambda D) h = -J^T r` with the O(N) block Cholesky of [`super::banded`].
//!
//! Damping: `D = diag(J^T J)` floored at [`LmOptions::min_diagonal`] (Marquardt's scaling, so the
//! method is invariant to the units of each joint), with Nielsen's update of lambda from the gain
//! ratio. A trial step whose cost is not finite is rejected like an uphill step, and a problem whose
//! initial cost is not finite is reported, so no NaN ever leaves the solver.

use super::banded::{BlockCholesky, BlockTridiag};

/// Accumulates `1/2 |r|^2`, `J^T r` and `J^T J` of a problem's residual blocks.
#[derive(Debug, Clone)]
pub struct NormalEquations {
    /// `J^T J`, block-tridiagonal.
    pub h: BlockTridiag,
    /// `J^T r`, one entry per variable (`n * m`).
    pub g: Vec<f64>,
    /// `1/2 |r|^2` of the residuals added so far.
    pub cost: f64,
}

impl NormalEquations {
    pub fn new(n: usize, m: usize) -> Self {
        NormalEquations {
            h: BlockTridiag::zeros(n, m),
            g: vec![0.0; n * m],
            cost: 0.0,
        }
    }

    pub fn points(&self) -> usize {
        self.h.n
    }

    pub fn dim(&self) -> usize {
        self.h.m
    }

    pub fn clear(&mut self) {
        self.h.clear();
        self.g.iter_mut().for_each(|v| *v = 0.0);
        self.cost = 0.0;
    }

    /// Residuals `r` (length `rows`) of point `n` whose Jacobian `j` (row-major `rows x cols`) is
    /// with respect to the contiguous variables `col0 .. col0 + cols` of that point.
    pub fn add_unary(&mut self, n: usize, col0: usize, cols: usize, r: &[f64], j: &[f64]) {
        // Copies for the common shapes (an arm's 9 tracking rows over its 7 joints; one collision
        // row over YuMi with hands' 26 joints): constant sizes unroll the short loops.
        match (r.len(), cols) {
            (9, 7) => self.add_unary_sized(n, col0, r, j, || 9, || 7),
            (1, 26) => self.add_unary_sized(n, col0, r, j, || 1, || 26),
            (rows, cols) => self.add_unary_sized(n, col0, r, j, || rows, || cols),
        }
    }

    #[inline(always)]
    fn add_unary_sized(
        &mut self,
        n: usize,
        col0: usize,
        r: &[f64],
        j: &[f64],
        rows: impl Fn() -> usize,
        cols: impl Fn() -> usize,
    ) {
        let (rows, cols) = (rows(), cols());
        let m = self.h.m;
        debug_assert!(col0 + cols <= m && j.len() >= rows * cols && r.len() == rows);
        let j = &j[..rows * cols];
        let r = &r[..rows];
        for (row, &ri) in r.iter().enumerate() {
            self.cost += 0.5 * ri * ri;
            let jr = &j[row * cols..(row + 1) * cols];
            let g = &mut self.g[n * m + col0..n * m + col0 + cols];
            for (gv, &ja) in g.iter_mut().zip(jr) {
                *gv += ja * ri;
            }
        }
        let d = self.h.diag_block_mut(n);
        for a in 0..cols {
            for b in 0..=a {
                let mut s = 0.0;
                for row in 0..rows {
                    s += j[row * cols + a] * j[row * cols + b];
                }
                d[(col0 + a) * m + col0 + b] += s;
                if a != b {
                    d[(col0 + b) * m + col0 + a] += s;
                }
            }
        }
    }

    /// Residuals coupling points `n` and `n + 1`: Jacobians `ja`, `jb` (row-major `rows x m`).
    pub fn add_binary(&mut self, n: usize, r: &[f64], ja: &[f64], jb: &[f64]) {
        let m = self.h.m;
        let rows = r.len();
        for (row, &ri) in r.iter().enumerate() {
            self.cost += 0.5 * ri * ri;
            for c in 0..m {
                self.g[n * m + c] += ja[row * m + c] * ri;
                self.g[(n + 1) * m + c] += jb[row * m + c] * ri;
            }
        }
        for (blk, (x, y)) in [(n, (ja, ja)), (n + 1, (jb, jb))] {
            let d = self.h.diag_block_mut(blk);
            for a in 0..m {
                for b in 0..m {
                    let mut s = 0.0;
                    for row in 0..rows {
                        s += x[row * m + a] * y[row * m + b];
                    }
                    d[a * m + b] += s;
                }
            }
        }
        let u = self.h.off_block_mut(n);
        for a in 0..m {
            for b in 0..m {
                let mut s = 0.0;
                for row in 0..rows {
                    s += ja[row * m + a] * jb[row * m + b];
                }
                u[a * m + b] += s;
            }
        }
    }

    /// One residual `r` depending on the single variable `j` of point `n` with derivative `d`.
    pub fn add_scalar(&mut self, n: usize, j: usize, r: f64, d: f64) {
        let m = self.h.m;
        self.cost += 0.5 * r * r;
        self.g[n * m + j] += d * r;
        self.h.diag_block_mut(n)[j * m + j] += d * d;
    }

    /// The residual `r = w (x_{n+1,j} - x_{n,j})` (smoothness), given its value.
    pub fn add_difference(&mut self, n: usize, j: usize, w: f64, r: f64) {
        let m = self.h.m;
        self.cost += 0.5 * r * r;
        self.g[n * m + j] -= w * r;
        self.g[(n + 1) * m + j] += w * r;
        let w2 = w * w;
        self.h.diag_block_mut(n)[j * m + j] += w2;
        self.h.diag_block_mut(n + 1)[j * m + j] += w2;
        self.h.off_block_mut(n)[j * m + j] -= w2;
    }
}

/// A least-squares problem over `points()` path points of `dim()` variables each, stored
/// point-major: `x[n * dim + j]`. Residuals may couple only consecutive points.
pub trait Problem {
    fn points(&self) -> usize;
    fn dim(&self) -> usize;
    /// `1/2 |r(x)|^2`. May be non-finite; the solver then rejects `x`.
    fn cost(&mut self, x: &[f64]) -> f64;
    /// Add every residual at `x` with its Jacobian to `ne` (already cleared by the solver).
    fn linearize(&mut self, x: &[f64], ne: &mut NormalEquations);
    /// Shorten the trial step `step` from `x` where the linearisation cannot vouch for it (a
    /// trust region of the problem's own); `true` when `step` was changed. The solver then
    /// measures the gain ratio against the model's decrease for the shortened step, and a
    /// shortened step's small decrease is not taken for convergence.
    fn limit_step(&mut self, _x: &[f64], _step: &mut [f64]) -> bool {
        false
    }
}

/// Settings of the Levenberg-Marquardt solver.
#[derive(Debug, Clone, PartialEq)]
pub struct LmOptions {
    /// Iteration cap (one iteration = one linearisation, with any number of rejected trials).
    pub max_iterations: usize,
    /// Stop when the infinity norm of the gradient `J^T r` falls below this.
    pub gradient_tolerance: f64,
    /// Stop when `|h| <= step_tolerance * (|x| + step_tolerance)`.
    pub step_tolerance: f64,
    /// Stop when an accepted step lowers the cost by less than this fraction.
    pub cost_tolerance: f64,
    /// Initial lambda (dimensionless: the damping is `lambda * D` with `D = diag(J^T J)`).
    pub initial_lambda: f64,
    /// Floor of the damping diagonal D, so variables no residual touches stay well posed.
    pub min_diagonal: f64,
    /// Give up when lambda exceeds this (no downhill step exists at machine precision).
    pub max_lambda: f64,
    /// Most an accepted step divides lambda by: lambda is multiplied by
    /// `max(min_lambda_factor, 1 - (2 rho - 1)^3)` (Nielsen's update; he used 1/3, Marquardt's
    /// original rule divides by 10). A smaller factor reaches Gauss-Newton steps sooner on a
    /// problem whose model is good once near the solution (TRK-N), but can overshoot on a
    /// problem whose curvature changes with the active collision pairs (step 1 keeps 1/3).
    pub min_lambda_factor: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions {
            max_iterations: 100,
            gradient_tolerance: 1e-9,
            step_tolerance: 1e-10,
            cost_tolerance: 1e-9,
            initial_lambda: 1e-4,
            min_diagonal: 1e-6,
            max_lambda: 1e16,
            min_lambda_factor: 1.0 / 3.0,
        }
    }
}

/// Why the solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// Gradient below tolerance.
    Gradient,
    /// Step below tolerance.
    Step,
    /// Relative cost decrease below tolerance.
    Cost,
    /// Iteration cap reached.
    MaxIterations,
    /// Lambda grew past its cap without finding a downhill step.
    NoProgress,
    /// The callback asked to stop.
    Cancelled,
    /// The cost at the initial guess is not finite; `x` was left unchanged.
    NonFiniteStart,
}

impl Termination {
    pub fn as_str(self) -> &'static str {
        match self {
            Termination::Gradient => "gradient below tolerance",
            Termination::Step => "step below tolerance",
            Termination::Cost => "cost decrease below tolerance",
            Termination::MaxIterations => "iteration limit",
            Termination::NoProgress => "no downhill step (damping limit)",
            Termination::Cancelled => "cancelled",
            Termination::NonFiniteStart => "cost at the initial guess is not finite",
        }
    }

    /// Whether this is a convergence criterion (as opposed to a limit or an abort).
    pub fn converged(self) -> bool {
        matches!(
            self,
            Termination::Gradient | Termination::Step | Termination::Cost
        )
    }
}

/// What happened in a solve.
#[derive(Debug, Clone, PartialEq)]
pub struct LmReport {
    pub termination: Termination,
    /// Linearisations performed.
    pub iterations: usize,
    /// Cost evaluations of trial points (accepted or not).
    pub evaluations: usize,
    pub initial_cost: f64,
    pub final_cost: f64,
    /// Cost after each iteration (the first entry is the initial cost).
    pub cost_history: Vec<f64>,
    /// Factorisations of the damped normal equations (one per trial) and their time with the
    /// solves (ms; profiling only).
    pub factorizations: usize,
    pub factor_ms: f64,
}

/// Per-iteration information given to the callback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterationInfo {
    /// Linearisations so far.
    pub iteration: usize,
    /// Cost at the current (best) point.
    pub cost: f64,
    pub lambda: f64,
    /// Whether this trial step was accepted (a new point); `false` after a rejected trial, so a
    /// caller can be asked to stop even while the damping is being raised.
    pub accepted: bool,
}

/// Buffers of one solve, reusable across solves of the same size.
#[derive(Debug, Clone)]
pub struct LmWorkspace {
    ne: NormalEquations,
    chol: BlockCholesky,
    shift: Vec<f64>,
    rhs: Vec<f64>,
    step: Vec<f64>,
    trial: Vec<f64>,
    /// `J^T J h` of a step the problem shortened (its model decrease).
    hh: Vec<f64>,
}

impl LmWorkspace {
    pub fn new(n: usize, m: usize) -> Self {
        LmWorkspace {
            ne: NormalEquations::new(n, m),
            chol: BlockCholesky::new(n, m),
            shift: vec![0.0; n * m],
            rhs: vec![0.0; n * m],
            step: vec![0.0; n * m],
            trial: vec![0.0; n * m],
            hh: vec![0.0; n * m],
        }
    }

    fn fits(&self, n: usize, m: usize) -> bool {
        self.ne.points() == n && self.ne.dim() == m
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Minimise `problem` from `x` (overwritten with the best point found).
///
/// `callback` is called after every trial step, accepted or not ([`IterationInfo::accepted`]);
/// returning `false` stops the solve ([`Termination::Cancelled`]), keeping the best point so far.
pub fn solve(
    problem: &mut dyn Problem,
    x: &mut [f64],
    opts: &LmOptions,
    ws: &mut LmWorkspace,
    callback: &mut dyn FnMut(&IterationInfo) -> bool,
) -> LmReport {
    let (n, m) = (problem.points(), problem.dim());
    assert_eq!(x.len(), n * m, "x has the wrong length");
    if !ws.fits(n, m) {
        *ws = LmWorkspace::new(n, m);
    }
    let mut cost = problem.cost(x);
    let mut report = LmReport {
        termination: Termination::MaxIterations,
        iterations: 0,
        evaluations: 1,
        initial_cost: cost,
        final_cost: cost,
        cost_history: vec![cost],
        factorizations: 0,
        factor_ms: 0.0,
    };
    if !cost.is_finite() {
        report.termination = Termination::NonFiniteStart;
        return report;
    }
    let mut lambda = opts.initial_lambda;
    let mut nu = 2.0;
    let mut relinearize = true;
    while report.iterations < opts.max_iterations {
        if relinearize {
            ws.ne.clear();
            problem.linearize(x, &mut ws.ne);
            report.iterations += 1;
            let gnorm = ws.ne.g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if !gnorm.is_finite() {
                // A non-finite Jacobian at an accepted point: nothing sane can be done from here.
                report.termination = Termination::NoProgress;
                break;
            }
            if gnorm <= opts.gradient_tolerance {
                report.termination = Termination::Gradient;
                break;
            }
            for i in 0..n * m {
                ws.rhs[i] = -ws.ne.g[i];
            }
            ws.chol.analyse(&ws.ne.h);
            relinearize = false;
        }
        for i in 0..n * m {
            ws.shift[i] = lambda * ws.ne.h.diagonal(i).max(opts.min_diagonal);
        }
        let t_factor = std::time::Instant::now();
        let solved = ws.chol.factor_analysed(&ws.ne.h, &ws.shift).is_ok();
        if solved {
            ws.chol.solve(&ws.rhs, &mut ws.step);
        }
        report.factorizations += 1;
        report.factor_ms += t_factor.elapsed().as_secs_f64() * 1e3;
        let mut accepted = false;
        if solved {
            let hn = norm(&ws.step);
            if hn.is_finite() {
                if hn <= opts.step_tolerance * (norm(x) + opts.step_tolerance) {
                    report.termination = Termination::Step;
                    break;
                }
                let limited = problem.limit_step(x, &mut ws.step);
                for i in 0..n * m {
                    ws.trial[i] = x[i] + ws.step[i];
                }
                let new_cost = problem.cost(&ws.trial);
                report.evaluations += 1;
                let mut pred = 0.0;
                if limited {
                    // L(0) - L(h) = -g^T h - 1/2 h^T J^T J h for any h.
                    ws.ne.h.mul_vec(&ws.step, &mut ws.hh);
                    for i in 0..n * m {
                        pred -= ws.step[i] * (ws.ne.g[i] + 0.5 * ws.hh[i]);
                    }
                } else {
                    // For the damped solution h: L(0) - L(h) = 1/2 h^T (lambda D h - g).
                    for i in 0..n * m {
                        pred += ws.step[i] * (ws.shift[i] * ws.step[i] - ws.ne.g[i]);
                    }
                    pred *= 0.5;
                }
                let rho = if new_cost.is_finite() && pred > 0.0 {
                    (cost - new_cost) / pred
                } else {
                    -1.0
                };
                if rho > 0.0 {
                    accepted = true;
                    x.copy_from_slice(&ws.trial);
                    let old = cost;
                    cost = new_cost;
                    lambda *= opts.min_lambda_factor.max(1.0 - (2.0 * rho - 1.0).powi(3));
                    nu = 2.0;
                    relinearize = true;
                    report.cost_history.push(cost);
                    if !callback(&IterationInfo {
                        iteration: report.iterations,
                        cost,
                        lambda,
                        accepted: true,
                    }) {
                        report.termination = Termination::Cancelled;
                        break;
                    }
                    if !limited && old - cost <= opts.cost_tolerance * old {
                        report.termination = Termination::Cost;
                        break;
                    }
                }
            }
        }
        if !accepted {
            lambda *= nu;
            nu *= 2.0;
            if lambda > opts.max_lambda || !lambda.is_finite() {
                report.termination = Termination::NoProgress;
                break;
            }
            if !callback(&IterationInfo {
                iteration: report.iterations,
                cost,
                lambda,
                accepted: false,
            }) {
                report.termination = Termination::Cancelled;
                break;
            }
        }
    }
    report.final_cost = cost;
    report
}
