//! Dynamic movement primitives (paper Eq. 1-2) and the leader-follower set (Eq. 3).
//!
//! # Formulation
//!
//! One [`Dmp3`] encodes one 3-D position trajectory; its three axes share the phase, the gains and the
//! basis functions and have their own weights. With the scaled velocity `z = tau * dy/dt`:
//!
//! ```text
//! tau dz/dt = K (g - y) - D z - K (g - y0) x + K F(x)         (Eq. 1, transformation system)
//! tau dy/dt = z
//! tau dx/dt = -alpha x,  x(0) = 1                             (Eq. 2, canonical system)
//! F(x) = x * sum_i phi_i(x) w_i / sum_i phi_i(x),  phi_i(x) = exp(-h_i (x - c_i)^2)
//! ```
//!
//! **Forcing term: why not `(g - y0)` scaling.** The paper's (and the authors' code's) forcing term
//! is scaled per axis by `(g - y0)`. On an axis whose start and goal nearly coincide (a wrist that
//! returns to where it began, a relative trajectory that is constant at the ends) the learned weights
//! are divided by that tiny number: they blow up, amplify noise, and any new start/goal multiplies
//! them by a new tiny number — the reproduced shape is garbage and can flip sign. The alternatives:
//! scaling the whole 3-D forcing vector by a rotation and the ratio of `|g - y0|` norms keeps the
//! shape under moves, but is nonlinear in `(y0, g)` and still undefined when `|g~ - y0~| -> 0` (a
//! closed sign). We use the **start-goal-independent form** (Hoffmann et al., 2009): `F` is learned in
//! metres, not in units of `g - y0`, and the term `-K (g - y0) x` cancels the spring's pull at the
//! start, so a moved goal is blended in as the phase decays instead of kicking the motion at t = 0.
//! Its properties: (1) no division anywhere: well defined for every start and goal; (2) the learned
//! shape is kept exactly under a common translation of start and goal, and deforms smoothly and
//! boundedly (by `A(t) dy0 + B(t) dg`, see below) when they move apart; the *scale* of the shape does
//! not follow `|g - y0|`, which is what the paper's scaling cost (Eq. 5) keeps near 1 anyway;
//! (3) **the rollout is linear in (y0, g)**: `Y(t) = A(t) y0 + B(t) g + C(t)` with scalar `A`, `B`
//! (shared by the axes, `A + B = 1`) and a vector `C` (the forcing term's and the initial velocity's
//! response) — see [`Dmp3::rollout_basis`]. Steps 2-3 and the optimiser use this.
//!
//! **Gains.** Default `K = 400` with critical damping `D = 2 sqrt(K) = 40`. The authors used K = 64
//! with `D = sqrt(2K)`, a damping ratio of 0.71: when the goal is moved the trajectory overshoots it
//! (by about 4 %) and rings before settling; a critically damped system approaches the goal
//! monotonically (the blend weights A, B stay in [0, 1]), which is what a reference for a robot near
//! its limits should do. The stiffer spring lets the rollout follow a moved goal closely (the share
//! of a goal move reached at the demonstration's end, B(tau), is 0.97 with K = 400 and alpha = 4;
//! 0.95 with K = 100) and lets the forcing term reproduce signs that end abruptly.
//!
//! **Phase and bases.** Default `alpha = 4` (x = e^-4 = 0.018 at the end of the demonstration: the
//! forcing term has faded, and the system converges to g afterwards; the authors' alpha = 1 leaves
//! x = 0.37 and the system far from converged at the end; a larger alpha leaves the forcing term too
//! little authority near the end to reproduce a fast stop), 50 Gaussian bases with centres equally
//! spaced in *time* (`c_i = exp(-alpha t_i / tau)`), widths such that neighbouring bases cross at
//! [`DmpConfig::overlap`] of their peak (0.5).
//!
//! **Weights.** Locally weighted regression on the forcing targets (`w_i = sum_t psi_i x_t F_t /
//! sum_t psi_i x_t^2`, the targets from finite-difference velocities and accelerations) is computed
//! first ([`WeightFit::Lwr`]). By default ([`WeightFit::Trajectory`]) the weights are then refitted
//! by least squares on the reproduced positions, which the linearity of the rollout in the weights
//! makes one small linear solve (one response integration per basis). Why: on the authors' mocap
//! recordings (fast motions, 50 path points) the accelerations from finite differences are poor and
//! LWR's reproduction error is 10-37 mm; the trajectory fit reproduces them within 0.35 mm (see the
//! test `dmp_mocap`). A small ridge (1e-6 of the normal matrix's mean diagonal) keeps the solve
//! well-posed.
//!
//! **Initial velocity.** The rollout starts with the demonstration's initial velocity (estimated by
//! finite differences) instead of at rest: recordings start mid-motion, and starting at rest would
//! leave an error of order `v0 * tau / sqrt(K)` that the forcing term cannot remove. It is part of `C`.
//!
//! **Integration.** Classical Runge-Kutta (RK4) with a fixed step `tau / steps` (default 400 steps
//! over the demonstration's duration), continued past the end when later times are asked for; the
//! outputs at the requested times (e.g. the N path points) are cubic Hermite interpolants of the
//! step nodes (position and velocity), so their error is of the integrator's order.

use nalgebra::{DMatrix, DVector, Vector3};
use serde::{Deserialize, Serialize};

mod starts_goals;
pub use starts_goals::{
    optimise_starts_goals, optimise_starts_goals_keeping, paper_costs, residuals,
    shift_starts_goals, StartGoalOptions, NUM_RESIDUALS,
};

/// Configuration of a DMP. Every field has a documented default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DmpConfig {
    /// Spring gain K. Default 400.
    pub k: f64,
    /// Damper D; `None` = critically damped `2 sqrt(K)`.
    pub d: Option<f64>,
    /// Canonical-system decay alpha. Default 4.
    pub alpha: f64,
    /// Number of Gaussian bases. Default 50.
    pub basis: usize,
    /// Value of a basis at the midpoint to its neighbour's centre, relative to its peak (0, 1). Default 0.5.
    pub overlap: f64,
    /// RK4 steps over the demonstration's duration. Default 400.
    pub steps: usize,
    /// How the weights are fitted. Default [`WeightFit::Trajectory`].
    pub fit: WeightFit,
    /// Ridge of the trajectory fit, relative to the mean diagonal of its normal matrix. Default 1e-6.
    pub ridge: f64,
}

/// How the weights are fitted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WeightFit {
    /// Locally weighted regression on the forcing targets (finite-difference accelerations).
    Lwr,
    /// Least squares on the reproduced *positions*: the rollout is linear in the weights too, so the
    /// weights minimising `sum_t |Y(t) - y_demo(t)|^2` (plus a small ridge) come from one linear
    /// solve; no second derivatives of the (noisy) data are needed.
    #[default]
    Trajectory,
}

impl Default for DmpConfig {
    fn default() -> Self {
        DmpConfig {
            k: 400.0,
            d: None,
            alpha: 4.0,
            basis: 50,
            overlap: 0.5,
            steps: 400,
            fit: WeightFit::Trajectory,
            ridge: 1e-6,
        }
    }
}

impl DmpConfig {
    /// The damper D.
    pub fn damping(&self) -> f64 {
        self.d.unwrap_or(2.0 * self.k.sqrt())
    }

    fn check(&self) -> Result<(), DmpError> {
        let bad = |field: &'static str, message: String| Err(DmpError::Config { field, message });
        if !(self.k.is_finite() && self.k > 0.0) {
            return bad("k", format!("must be positive, got {}", self.k));
        }
        if !(self.damping().is_finite() && self.damping() >= 0.0) {
            return bad("d", format!("must be non-negative, got {}", self.damping()));
        }
        if !(self.alpha.is_finite() && self.alpha > 0.0) {
            return bad("alpha", format!("must be positive, got {}", self.alpha));
        }
        if !(1..=1000).contains(&self.basis) {
            return bad("basis", format!("must be 1..=1000, got {}", self.basis));
        }
        if !(self.overlap > 0.0 && self.overlap < 1.0) {
            return bad(
                "overlap",
                format!("must be in (0, 1), got {}", self.overlap),
            );
        }
        if !(self.ridge.is_finite() && self.ridge >= 0.0) {
            return bad("ridge", format!("must be non-negative, got {}", self.ridge));
        }
        if !(10..=1_000_000).contains(&self.steps) {
            return bad("steps", format!("must be 10..=1000000, got {}", self.steps));
        }
        Ok(())
    }
}

/// Why a DMP could not be learned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DmpError {
    #[error("dmp config {field}: {message}")]
    Config {
        field: &'static str,
        message: String,
    },
    #[error("a DMP needs at least 3 samples, got {0}")]
    TooFewSamples(usize),
    #[error("{times} times but {points} points")]
    LengthMismatch { times: usize, points: usize },
    #[error("sample {0}: time does not increase")]
    TimeNotIncreasing(usize),
    #[error("sample {0}: not a finite number")]
    NonFinite(usize),
}

/// A start and a goal of one DMP (the S_i, G_i of the paper's Section III-C).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StartGoal {
    pub start: Vector3<f64>,
    pub goal: Vector3<f64>,
}

/// A DMP for a 3-D trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Dmp3 {
    /// Gains, phase decay, basis count, integration steps.
    pub config: DmpConfig,
    /// Temporal scaling: the demonstration's duration (s).
    pub tau: f64,
    /// Basis centres c_i in the phase.
    pub centres: Vec<f64>,
    /// Basis widths h_i.
    pub widths: Vec<f64>,
    /// Weights per axis, `weights[axis][basis]` (m).
    pub weights: [Vec<f64>; 3],
    /// Start and goal of the demonstration (S~, G~).
    pub demo: StartGoal,
    /// Initial velocity of the demonstration (m/s), kept in every rollout.
    pub v0: Vector3<f64>,
}

/// The normalised bases on the RK4 half-step grid of phases (see [`Dmp3::phase_grid`]).
struct PhaseGrid {
    /// `j = round(-ln(x) * scale)` is the grid index of phase `x`.
    scale: f64,
    /// Phase of each grid point.
    xs: Vec<f64>,
    /// `xs.len() x basis` values, row-major.
    basis: Vec<f64>,
    /// What the grid was made for.
    tau: f64,
    config: DmpConfig,
    centres: Vec<f64>,
    widths: Vec<f64>,
}

impl PhaseGrid {
    /// The nearest grid index of phase `x` (clamped into the grid).
    fn index(&self, x: f64) -> usize {
        let j = (-(x.max(1e-300)).ln() * self.scale).round();
        (j.max(0.0) as usize).min(self.xs.len() - 1)
    }
}

/// What the trajectory fit of the weights needs besides the data: it depends on the sample times and
/// the configuration only, so DMPs learned at the same times share it.
struct FitDesign {
    /// Sample times (from 0), duration and configuration it was made for.
    t: Vec<f64>,
    tau: f64,
    config: DmpConfig,
    /// Response of the positions (one axis) to each basis weight, `n x basis`.
    phi: DMatrix<f64>,
    /// Factor of `phi^T phi + ridge`; `None` when not positive definite (the LWR weights are kept).
    chol: Option<nalgebra::linalg::Cholesky<f64, nalgebra::Dyn>>,
}

/// The linear form of a rollout at fixed times: `Y(n) = a[n] y0 + b[n] g + c[n]`.
#[derive(Debug, Clone, PartialEq)]
pub struct RolloutBasis {
    /// Response to the start (scalar, shared by the axes).
    pub a: Vec<f64>,
    /// Response to the goal (scalar, shared by the axes); `a[n] + b[n] = 1`.
    pub b: Vec<f64>,
    /// Response to the forcing term and the initial velocity.
    pub c: Vec<Vector3<f64>>,
}

impl RolloutBasis {
    /// The rollout for a start and a goal.
    pub fn eval(&self, sg: &StartGoal) -> Vec<Vector3<f64>> {
        (0..self.a.len()).map(|n| self.point(n, sg)).collect()
    }

    /// One point of the rollout.
    pub fn point(&self, n: usize, sg: &StartGoal) -> Vector3<f64> {
        sg.start * self.a[n] + sg.goal * self.b[n] + self.c[n]
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.a.len()
    }

    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }
}

/// Finite-difference first and second derivatives on a non-uniform grid (second order inside,
/// one-sided second order at the ends).
fn derivatives(t: &[f64], y: &[Vector3<f64>]) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
    let n = t.len();
    let mut d1 = vec![Vector3::zeros(); n];
    let mut d2 = vec![Vector3::zeros(); n];
    // Three-point Lagrange derivatives on (t[i-1], t[i], t[i+1]) evaluated at node `at`.
    let three = |i0: usize, at: f64| {
        let (a, b, c) = (t[i0], t[i0 + 1], t[i0 + 2]);
        let (ya, yb, yc) = (y[i0], y[i0 + 1], y[i0 + 2]);
        let da = ya / ((a - b) * (a - c));
        let db = yb / ((b - a) * (b - c));
        let dc = yc / ((c - a) * (c - b));
        let first =
            da * ((at - b) + (at - c)) + db * ((at - a) + (at - c)) + dc * ((at - a) + (at - b));
        let second = (da + db + dc) * 2.0;
        (first, second)
    };
    for i in 0..n {
        let i0 = i.saturating_sub(1).min(n - 3);
        let (f, s) = three(i0, t[i]);
        d1[i] = f;
        d2[i] = s;
    }
    (d1, d2)
}

impl Dmp3 {
    /// Learns a DMP from samples `y` at times `times` (any start; at least 3 samples).
    pub fn learn(times: &[f64], y: &[Vector3<f64>], config: &DmpConfig) -> Result<Dmp3, DmpError> {
        Self::learn_shared(times, y, config, &mut None)
    }

    /// [`Dmp3::learn`] with the trajectory fit's design (the basis responses and their factored
    /// normal matrix, which depend on the times and the configuration only) kept in `design` for
    /// the next DMP learned at the same times: the four leader-follower DMPs share it.
    fn learn_shared(
        times: &[f64],
        y: &[Vector3<f64>],
        config: &DmpConfig,
        design: &mut Option<FitDesign>,
    ) -> Result<Dmp3, DmpError> {
        config.check()?;
        if times.len() != y.len() {
            return Err(DmpError::LengthMismatch {
                times: times.len(),
                points: y.len(),
            });
        }
        let n = y.len();
        if n < 3 {
            return Err(DmpError::TooFewSamples(n));
        }
        for i in 0..n {
            if !times[i].is_finite() || !y[i].iter().all(|v| v.is_finite()) {
                return Err(DmpError::NonFinite(i));
            }
            if i > 0 && !(times[i] > times[i - 1]) {
                return Err(DmpError::TimeNotIncreasing(i));
            }
        }
        let t: Vec<f64> = times.iter().map(|s| s - times[0]).collect();
        let tau = t[n - 1];
        let (k, d, alpha) = (config.k, config.damping(), config.alpha);
        let (centres, widths) = bases(config, tau);
        let demo = StartGoal {
            start: y[0],
            goal: y[n - 1],
        };
        let (yd, ydd) = derivatives(&t, y);
        let mut weights: [Vec<f64>; 3] = Default::default();
        let xs: Vec<f64> = t.iter().map(|ti| (-alpha * ti / tau).exp()).collect();
        // Forcing targets F_t (Eq. 1 solved for F).
        let targets: Vec<Vector3<f64>> = (0..n)
            .map(|i| {
                (ydd[i] * (tau * tau) - (demo.goal - y[i]) * k + yd[i] * (d * tau)) / k
                    + (demo.goal - demo.start) * xs[i]
            })
            .collect();
        for (axis, w) in weights.iter_mut().enumerate() {
            *w = centres
                .iter()
                .zip(&widths)
                .map(|(&c, &h)| {
                    let (mut num, mut den) = (0.0, 0.0);
                    for (x, f) in xs.iter().zip(&targets) {
                        let psi = (-h * (x - c) * (x - c)).exp();
                        num += psi * x * f[axis];
                        den += psi * x * x;
                    }
                    // A basis without support (far outside the samples) gets weight 0, not NaN.
                    if den > 1e-300 {
                        num / den
                    } else {
                        0.0
                    }
                })
                .collect();
        }
        let mut dmp = Dmp3 {
            config: config.clone(),
            tau,
            centres,
            widths,
            weights,
            demo,
            v0: yd[0],
        };
        if config.fit == WeightFit::Trajectory {
            let fits = design
                .as_ref()
                .is_some_and(|d| d.t == t && d.tau == dmp.tau && d.config == *config);
            if !fits {
                *design = Some(dmp.fit_design(&t));
            }
            if let Some(d) = design {
                dmp.fit_trajectory(&t, y, d);
            }
        }
        Ok(dmp)
    }

    /// The normalised bases `x phi_i(x) / sum phi(x)` on the RK4 half-step grid of phases (the only
    /// phases [`Dmp3::integrate`] asks the forcing term for, up to tau), so that integrations need
    /// no exponentials.
    fn phase_grid(&self) -> PhaseGrid {
        let (alpha, tau) = (self.config.alpha, self.tau);
        let points = 2 * self.config.steps + 1;
        let half = tau / (2 * self.config.steps) as f64;
        let nb = self.centres.len();
        let mut xs = Vec::with_capacity(points);
        let mut basis = Vec::with_capacity(points * nb);
        let mut phi = vec![0.0; nb];
        for j in 0..points {
            let x = (-alpha * (j as f64 * half) / tau).exp();
            for ((p, c), h) in phi.iter_mut().zip(&self.centres).zip(&self.widths) {
                *p = (-h * (x - c) * (x - c)).exp();
            }
            let sum: f64 = phi.iter().sum();
            basis.extend(
                phi.iter()
                    .map(|p| if sum > 1e-300 { x * p / sum } else { 0.0 }),
            );
            xs.push(x);
        }
        PhaseGrid {
            scale: tau / alpha / half,
            xs,
            basis,
            tau,
            config: self.config.clone(),
            centres: self.centres.clone(),
            widths: self.widths.clone(),
        }
    }

    /// The design of the trajectory fit at times `t` (see [`WeightFit::Trajectory`]): the response
    /// of the positions to each basis weight, and the Cholesky factor of its ridged normal matrix.
    fn fit_design(&self, t: &[f64]) -> FitDesign {
        let (nb, n) = (self.centres.len(), t.len());
        let zero = Vector3::zeros();
        let pg = self.phase_grid();
        let mut phi = DMatrix::zeros(n, nb);
        for i in 0..nb {
            let f = |x: f64| Vector3::new(pg.basis[pg.index(x) * nb + i], 0.0, 0.0);
            let r = self.integrate(t, zero, zero, zero, &f);
            for k in 0..n {
                phi[(k, i)] = r[k].x;
            }
        }
        let mut ata = phi.transpose() * &phi;
        let lambda = self.config.ridge * ata.trace() / nb as f64 + 1e-300;
        for d in 0..nb {
            ata[(d, d)] += lambda;
        }
        FitDesign {
            t: t.to_vec(),
            tau: self.tau,
            config: self.config.clone(),
            chol: ata.cholesky(),
            phi,
        }
    }

    /// Refits the weights by least squares on the positions (see [`WeightFit::Trajectory`]); keeps
    /// the locally weighted regression's weights if the solve fails.
    fn fit_trajectory(&mut self, t: &[f64], y: &[Vector3<f64>], design: &FitDesign) {
        let n = t.len();
        let none = |_: f64| Vector3::zeros();
        let fixed = self.integrate(t, self.demo.start, self.demo.goal, self.v0, &none);
        let Some(chol) = &design.chol else { return };
        let phi = &design.phi;
        for axis in 0..3 {
            let b = DVector::from_iterator(n, (0..n).map(|k| y[k][axis] - fixed[k][axis]));
            let w = chol.solve(&(phi.transpose() * b));
            if w.iter().all(|v| v.is_finite()) {
                self.weights[axis] = w.iter().copied().collect();
            }
        }
    }

    /// F(x) of Eq. 1 (in metres), per axis.
    pub fn forcing(&self, x: f64) -> Vector3<f64> {
        let (mut s, mut f) = (0.0, Vector3::zeros());
        for (i, (&c, &h)) in self.centres.iter().zip(&self.widths).enumerate() {
            let phi = (-h * (x - c) * (x - c)).exp();
            s += phi;
            f += Vector3::new(self.weights[0][i], self.weights[1][i], self.weights[2][i]) * phi;
        }
        if s > 1e-300 {
            f * (x / s)
        } else {
            Vector3::zeros()
        }
    }

    /// Rolls out from `y0` to `g` by integrating Eq. 1-2; `times` are measured from the start (0 =
    /// start, `tau` = the demonstration's end), non-decreasing and non-negative.
    pub fn rollout(&self, sg: &StartGoal, times: &[f64]) -> Vec<Vector3<f64>> {
        self.integrate(times, sg.start, sg.goal, self.v0, &|x| self.forcing(x))
    }

    /// The linear form `Y(n) = a[n] y0 + b[n] g + c[n]` of [`Dmp3::rollout`] at `times`, computed
    /// once by three integrations (start only, goal only, forcing and initial velocity only).
    pub fn rollout_basis(&self, times: &[f64]) -> RolloutBasis {
        self.rollout_basis_on(times, &self.phase_grid())
    }

    /// [`Dmp3::rollout_basis`] with the forcing term read from a phase grid (made for this DMP's
    /// configuration, duration and bases) wherever the integrator asks for a phase on it.
    fn rollout_basis_on(&self, times: &[f64], pg: &PhaseGrid) -> RolloutBasis {
        let nb = self.centres.len();
        let usable = pg.tau == self.tau
            && pg.config == self.config
            && pg.centres == self.centres
            && pg.widths == self.widths;
        let table: Vec<Vector3<f64>> = if usable {
            (0..pg.xs.len())
                .map(|j| {
                    let b = &pg.basis[j * nb..(j + 1) * nb];
                    Vector3::new(
                        b.iter().zip(&self.weights[0]).map(|(p, w)| p * w).sum(),
                        b.iter().zip(&self.weights[1]).map(|(p, w)| p * w).sum(),
                        b.iter().zip(&self.weights[2]).map(|(p, w)| p * w).sum(),
                    )
                })
                .collect()
        } else {
            Vec::new()
        };
        let forcing = |x: f64| {
            if usable {
                let j = pg.index(x);
                if (pg.xs[j] - x).abs() <= 1e-12 * x {
                    return table[j];
                }
            }
            self.forcing(x)
        };
        let one = Vector3::new(1.0, 0.0, 0.0);
        let z = Vector3::zeros();
        let none = |_: f64| Vector3::zeros();
        let a = self
            .integrate(times, one, z, z, &none)
            .iter()
            .map(|v| v.x)
            .collect();
        let b = self
            .integrate(times, z, one, z, &none)
            .iter()
            .map(|v| v.x)
            .collect();
        let c = self.integrate(times, z, z, self.v0, &forcing);
        RolloutBasis { a, b, c }
    }

    /// `times` = `n` points spaced uniformly over the demonstration's duration.
    pub fn uniform_times(&self, n: usize) -> Vec<f64> {
        uniform_times(self.tau, n)
    }

    /// RK4 integration of the linear system; `forcing` switches F on.
    fn integrate(
        &self,
        times: &[f64],
        y0: Vector3<f64>,
        g: Vector3<f64>,
        v0: Vector3<f64>,
        forcing: &dyn Fn(f64) -> Vector3<f64>,
    ) -> Vec<Vector3<f64>> {
        let (k, d, alpha, tau) = (
            self.config.k,
            self.config.damping(),
            self.config.alpha,
            self.tau,
        );
        let h = tau / self.config.steps as f64;
        // State (y, z); the phase is exact: x(t) = exp(-alpha t / tau).
        let accel = |t: f64, y: &Vector3<f64>, z: &Vector3<f64>| -> Vector3<f64> {
            let x = (-alpha * t / tau).exp();
            let mut a = (g - y) * k - z * d - (g - y0) * (k * x);
            a += forcing(x) * k;
            a / tau
        };
        let mut out = Vec::with_capacity(times.len());
        let (mut t, mut y, mut z) = (0.0, y0, v0 * tau);
        let mut ti = 0;
        let mut step = 0usize;
        loop {
            // Emit the requested times in [t, t + h] by Hermite interpolation (or exactly at t).
            let t_next = (step + 1) as f64 * h;
            let (y1, z1) = {
                let k1y = z / tau;
                let k1z = accel(t, &y, &z);
                let (y2, z2) = (y + k1y * (h / 2.0), z + k1z * (h / 2.0));
                let k2y = z2 / tau;
                let k2z = accel(t + h / 2.0, &y2, &z2);
                let (y3, z3) = (y + k2y * (h / 2.0), z + k2z * (h / 2.0));
                let k3y = z3 / tau;
                let k3z = accel(t + h / 2.0, &y3, &z3);
                let (y4, z4) = (y + k3y * h, z + k3z * h);
                let k4y = z4 / tau;
                let k4z = accel(t + h, &y4, &z4);
                (
                    y + (k1y + k2y * 2.0 + k3y * 2.0 + k4y) * (h / 6.0),
                    z + (k1z + k2z * 2.0 + k3z * 2.0 + k4z) * (h / 6.0),
                )
            };
            while ti < times.len() && times[ti] <= t_next {
                let s = ((times[ti] - t) / h).clamp(0.0, 1.0);
                out.push(hermite(s, h, &y, &(z / tau), &y1, &(z1 / tau)));
                ti += 1;
            }
            if ti >= times.len() {
                return out;
            }
            t = t_next;
            y = y1;
            z = z1;
            step += 1;
        }
    }

    /// The record of the result document.
    pub fn to_record(&self, name: &str, current: &StartGoal) -> crate::retarget::DmpRecord {
        let a = |v: Vector3<f64>| [v.x, v.y, v.z];
        crate::retarget::DmpRecord {
            name: name.to_string(),
            start: a(current.start),
            goal: a(current.goal),
            demo_start: a(self.demo.start),
            demo_goal: a(self.demo.goal),
            weights: self.weights.to_vec(),
            centres: self.centres.clone(),
            widths: self.widths.clone(),
            k: self.config.k,
            d: self.config.damping(),
            alpha: self.config.alpha,
            tau: self.tau,
        }
    }
}

/// `n` times spaced uniformly over [0, tau].
pub fn uniform_times(tau: f64, n: usize) -> Vec<f64> {
    match n {
        0 => vec![],
        1 => vec![0.0],
        _ => (0..n).map(|i| tau * i as f64 / (n - 1) as f64).collect(),
    }
}

/// Cubic Hermite interpolation on a step of length h at fraction s.
fn hermite(
    s: f64,
    h: f64,
    y0: &Vector3<f64>,
    v0: &Vector3<f64>,
    y1: &Vector3<f64>,
    v1: &Vector3<f64>,
) -> Vector3<f64> {
    let (s2, s3) = (s * s, s * s * s);
    y0 * (2.0 * s3 - 3.0 * s2 + 1.0)
        + v0 * (h * (s3 - 2.0 * s2 + s))
        + y1 * (-2.0 * s3 + 3.0 * s2)
        + v1 * (h * (s3 - s2))
}

/// Basis centres (equally spaced in time) and widths (neighbours cross at `overlap`).
fn bases(config: &DmpConfig, tau: f64) -> (Vec<f64>, Vec<f64>) {
    let nb = config.basis;
    let centres: Vec<f64> = (0..nb)
        .map(|i| {
            let ti = if nb == 1 {
                0.0
            } else {
                tau * i as f64 / (nb - 1) as f64
            };
            (-config.alpha * ti / tau).exp()
        })
        .collect();
    let ln = -config.overlap.ln() * 4.0;
    let widths = (0..nb)
        .map(|i| {
            let delta = if nb == 1 {
                1.0
            } else if i + 1 < nb {
                centres[i] - centres[i + 1]
            } else {
                centres[i - 1] - centres[i]
            };
            ln / (delta * delta)
        })
        .collect();
    (centres, widths)
}

/// The four leader-follower DMPs of Eq. 3, in this order.
pub const DMP_NAMES: [&str; 4] = ["rw", "lrw", "lew", "rew"];

/// Wrist and elbow position trajectories of both arms.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ArmPoints {
    pub lw: Vec<Vector3<f64>>,
    pub rw: Vec<Vector3<f64>>,
    pub le: Vec<Vector3<f64>>,
    pub re: Vec<Vector3<f64>>,
}

/// Eq. 3: `[RW, LRW = LW - RW, LEW = LE - LW, REW = RE - RW]`.
pub fn decompose(p: &ArmPoints) -> [Vec<Vector3<f64>>; 4] {
    let sub = |a: &[Vector3<f64>], b: &[Vector3<f64>]| {
        a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<_>>()
    };
    [
        p.rw.clone(),
        sub(&p.lw, &p.rw),
        sub(&p.le, &p.lw),
        sub(&p.re, &p.rw),
    ]
}

/// The superposition of Section III-C: `RW; LW = LRW + RW; LE = LEW + LW; RE = REW + RW`.
pub fn superpose(parts: &[Vec<Vector3<f64>>; 4]) -> ArmPoints {
    let add = |a: &[Vector3<f64>], b: &[Vector3<f64>]| {
        a.iter().zip(b).map(|(x, y)| x + y).collect::<Vec<_>>()
    };
    let rw = parts[0].clone();
    let lw = add(&parts[1], &rw);
    let le = add(&parts[2], &lw);
    let re = add(&parts[3], &rw);
    ArmPoints { lw, rw, le, re }
}

/// The four DMPs learned leader-follower (Eq. 3).
#[derive(Debug, Clone, PartialEq)]
pub struct LeaderFollower {
    /// `[RW, LRW, LEW, REW]`.
    pub dmps: [Dmp3; 4],
}

impl LeaderFollower {
    /// Learns the four DMPs from the human trajectories sampled at `times`.
    pub fn learn(times: &[f64], points: &ArmPoints, config: &DmpConfig) -> Result<Self, DmpError> {
        let [a, b, c, d] = decompose(points);
        let mut design = None;
        Ok(LeaderFollower {
            dmps: [
                Dmp3::learn_shared(times, &a, config, &mut design)?,
                Dmp3::learn_shared(times, &b, config, &mut design)?,
                Dmp3::learn_shared(times, &c, config, &mut design)?,
                Dmp3::learn_shared(times, &d, config, &mut design)?,
            ],
        })
    }

    /// The demonstration's starts and goals (S~, G~).
    pub fn demo_starts_goals(&self) -> [StartGoal; 4] {
        [
            self.dmps[0].demo,
            self.dmps[1].demo,
            self.dmps[2].demo,
            self.dmps[3].demo,
        ]
    }

    /// The linear rollout forms of the four DMPs at `times` (measured from the start).
    /// The four DMPs share their phase grid when they share the configuration and duration (they
    /// do when learned together); each checks that the grid fits it.
    pub fn rollout_basis(&self, times: &[f64]) -> [RolloutBasis; 4] {
        let pg = self.dmps[0].phase_grid();
        [
            self.dmps[0].rollout_basis_on(times, &pg),
            self.dmps[1].rollout_basis_on(times, &pg),
            self.dmps[2].rollout_basis_on(times, &pg),
            self.dmps[3].rollout_basis_on(times, &pg),
        ]
    }

    /// The reference trajectories for starts and goals `sg`, from precomputed bases.
    pub fn reproduce(basis: &[RolloutBasis; 4], sg: &[StartGoal; 4]) -> ArmPoints {
        superpose(&[
            basis[0].eval(&sg[0]),
            basis[1].eval(&sg[1]),
            basis[2].eval(&sg[2]),
            basis[3].eval(&sg[3]),
        ])
    }

    /// The records of the result document.
    pub fn records(&self, current: &[StartGoal; 4]) -> Vec<crate::retarget::DmpRecord> {
        (0..4)
            .map(|i| self.dmps[i].to_record(DMP_NAMES[i], &current[i]))
            .collect()
    }
}
