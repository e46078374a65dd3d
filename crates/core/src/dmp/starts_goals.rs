//! Steps 2 and 3 of the paper's loop (Section III-C): moving the DMPs' starts and goals.
//!
//! **Step 2** ([`shift_starts_goals`]): each DMP's start and goal move by the mean error between the
//! tracked and the reference trajectory of that DMP (`dY_i = mean_n (Y_i(n) - Yhat_i(n))`,
//! `S_i += dY_i`, `G_i += dY_i`), with the trajectories decomposed as in Eq. 3.
//!
//! **Step 3** ([`optimise_starts_goals`]): the 24 numbers (S_i, G_i for RW, LRW, LEW, REW) minimise
//! the scaling (Eq. 5), orientation (Eq. 6) and relative-change (Eq. 7) costs.
//!
//! *Why a proximity term.* The three costs are all zero at the original values (S~, G~): a pure
//! minimisation would undo step 2 and every round would restart from the demonstration. Note also
//! that step 2 moves S and G by the same vector, which leaves Eq. 5 and 6 unchanged: what step 3 is for
//! is pulling the shifted values back toward shape-preserving ones where they drifted too far (large
//! relative changes, Eq. 7) while keeping the start-to-goal vector's length and direction. So step 3
//! starts from the step-2 values and adds a **proximity term** `w_prox |x - x_step2|^2 / l_prox^2`
//! (defaults `w_prox = 1`, `l_prox = 0.05 m`: moving a start or goal by 5 cm costs as much as doubling a
//! start-goal distance or turning it by about 1 rad). With the relative-change cost quartic in the
//! shift, small shifts (those step 2 made to help the robot) are kept and large drifts are pulled back.
//!
//! *Ratchet after a collision* ([`optimise_starts_goals_keeping`]). That balance fails when the loop
//! needs a large shift: Eq. 7's residual is quartic in the shift accumulated over the rounds while the
//! proximity term is quadratic in this round's increment, so the pull-back grows like the cube of
//! the accumulated shift and the rounds settle where step 3 removes what step 2 adds. After a round
//! whose trajectory collided, the loop therefore holds each relative DMP's start and goal at their
//! step-2 values along that DMP's step-2 increment, and step 3 reshapes them across it only.
//!
//! *Residuals* (sum of squares, each weighted by `sqrt(w)`):
//! - scaling, one per DMP: `max(r, 1/r) - 1` with `r = n(G - S) / n(G~ - S~)` (Eq. 5 minus its
//!   minimum 1: the same minimiser, and a residual that is 0 there);
//! - orientation, three per DMP: `u(G - S) - u(G~ - S~)`, the chord between the two directions
//!   (norm `2 sin(theta / 2)`, equal to Eq. 6's angle theta to second order; the `acos` of Eq. 6 has an
//!   infinite slope at theta = 0, where Gauss-Newton needs a derivative);
//! - relative change, nine per relative DMP: the entries of `(S - S~)(G - G~)^T / l_rel^2`, whose sum of
//!   squares is exactly Eq. 7 squared (`|S - S~|^2 |G - G~|^2`), but smooth where `S = S~` (the norm
//!   is not); `l_rel = 0.05 m` makes it dimensionless;
//! - proximity, 24 (see above).
//!
//! *Guard for `|S - G| -> 0`.* `n(v) = sqrt(|v|^2 + eps^2)` and `u(v) = v / n(v)` with
//! `eps = 0.01 m` (default): never a division by zero, and when a start and goal (or the
//! demonstration's S~, G~, e.g. a sign that returns to where it started) come within about `eps`
//! of each other, their "direction" is noise: there the scaling term tends to a ratio of `eps`-sized
//! numbers and the orientation term smoothly becomes `(d - d~) / eps`, a plain "keep the start-to-goal
//! displacement" residual. No NaN can appear; non-finite trial steps are rejected.
//!
//! *Solver.* Levenberg-Marquardt on the 24 unknowns (dense 24 x 24 normal equations), analytic
//! Jacobian (checked against central differences in the tests), at most `max_iterations` (30).

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use super::{decompose, ArmPoints, StartGoal};

/// Options of step 3. Every field has a documented default.
#[derive(Debug, Clone, PartialEq)]
pub struct StartGoalOptions {
    /// Weight of the scaling cost (Eq. 5). Default 1.
    pub w_scale: f64,
    /// Weight of the orientation cost (Eq. 6). Default 1.
    pub w_orientation: f64,
    /// Weight of the relative-change cost (Eq. 7). Default 1.
    pub w_relative: f64,
    /// Length that makes Eq. 7 dimensionless (m). Default 0.05.
    pub relative_length: f64,
    /// Weight of the proximity to the starting (step-2) values. Default 1.
    pub w_proximity: f64,
    /// Length of the proximity term (m). Default 0.05.
    pub proximity_length: f64,
    /// Regularisation length of the start-to-goal norms (m). Default 0.01.
    pub eps: f64,
    /// Levenberg-Marquardt iterations at most. Default 30.
    pub max_iterations: usize,
}

impl Default for StartGoalOptions {
    fn default() -> Self {
        StartGoalOptions {
            w_scale: 1.0,
            w_orientation: 1.0,
            w_relative: 1.0,
            relative_length: 0.05,
            w_proximity: 1.0,
            proximity_length: 0.05,
            eps: 0.01,
            max_iterations: 30,
        }
    }
}

/// Number of residuals of step 3: 4 scaling + 4 x 3 orientation + 3 x 9 relative + 24 proximity.
pub const NUM_RESIDUALS: usize = 4 + 12 + 27 + 24;

/// Step 2: shift each DMP's start and goal by the mean error between the tracked and the reference
/// trajectories (both as wrist/elbow positions; decomposed as in Eq. 3 here).
pub fn shift_starts_goals(
    current: &[StartGoal; 4],
    reference: &ArmPoints,
    tracked: &ArmPoints,
) -> [StartGoal; 4] {
    let (r, t) = (decompose(reference), decompose(tracked));
    let mut out = *current;
    for i in 0..4 {
        let n = r[i].len().min(t[i].len());
        if n == 0 {
            continue;
        }
        let delta = (0..n).map(|k| t[i][k] - r[i][k]).sum::<Vector3<f64>>() / n as f64;
        out[i].start += delta;
        out[i].goal += delta;
    }
    out
}

fn to_vec(sg: &[StartGoal; 4]) -> DVector<f64> {
    DVector::from_iterator(
        24,
        sg.iter().flat_map(|s| {
            s.start
                .iter()
                .chain(s.goal.iter())
                .copied()
                .collect::<Vec<_>>()
        }),
    )
}

fn from_vec(x: &DVector<f64>) -> [StartGoal; 4] {
    let v = |i: usize| Vector3::new(x[i], x[i + 1], x[i + 2]);
    [0, 1, 2, 3].map(|i| StartGoal {
        start: v(6 * i),
        goal: v(6 * i + 3),
    })
}

/// The residuals of step 3 and their Jacobian (`NUM_RESIDUALS x 24`, columns `[S_0, G_0, S_1, ...]`)
/// at `x`, for the original values `original` and the proximity reference `anchor`.
pub fn residuals(
    x: &[StartGoal; 4],
    original: &[StartGoal; 4],
    anchor: &[StartGoal; 4],
    opts: &StartGoalOptions,
) -> (DVector<f64>, DMatrix<f64>) {
    let mut r = DVector::zeros(NUM_RESIDUALS);
    let mut j = DMatrix::zeros(NUM_RESIDUALS, 24);
    let eps2 = opts.eps * opts.eps;
    let mut row = 0;
    for i in 0..4 {
        let (d, dt) = (x[i].goal - x[i].start, original[i].goal - original[i].start);
        let n = (d.norm_squared() + eps2).sqrt();
        let nt = (dt.norm_squared() + eps2).sqrt();
        // Scaling (Eq. 5).
        let ws = opts.w_scale.sqrt();
        let ratio = n / nt;
        let dr_dd = d / (n * nt);
        let (e, de_dr) = if ratio >= 1.0 {
            (ratio - 1.0, 1.0)
        } else {
            (1.0 / ratio - 1.0, -1.0 / (ratio * ratio))
        };
        r[row] = ws * e;
        let g = dr_dd * (ws * de_dr);
        for c in 0..3 {
            j[(row, 6 * i + c)] = -g[c];
            j[(row, 6 * i + 3 + c)] = g[c];
        }
        row += 1;
        // Orientation (Eq. 6), chord of the regularised directions.
        let wo = opts.w_orientation.sqrt();
        let u = d / n;
        let ut = dt / nt;
        let du_dd = (Matrix3::identity() / n - d * d.transpose() / (n * n * n)) * wo;
        for a in 0..3 {
            r[row + a] = wo * (u[a] - ut[a]);
            for c in 0..3 {
                j[(row + a, 6 * i + c)] = -du_dd[(a, c)];
                j[(row + a, 6 * i + 3 + c)] = du_dd[(a, c)];
            }
        }
        row += 3;
    }
    // Relative change (Eq. 7), relative DMPs only.
    let wr = opts.w_relative.sqrt() / (opts.relative_length * opts.relative_length);
    for i in 1..4 {
        let a = x[i].start - original[i].start;
        let b = x[i].goal - original[i].goal;
        for p in 0..3 {
            for q in 0..3 {
                r[row] = wr * a[p] * b[q];
                j[(row, 6 * i + p)] = wr * b[q];
                j[(row, 6 * i + 3 + q)] = wr * a[p];
                row += 1;
            }
        }
    }
    // Proximity to the anchor.
    let wp = opts.w_proximity.sqrt() / opts.proximity_length;
    let (xv, av) = (to_vec(x), to_vec(anchor));
    for c in 0..24 {
        r[row] = wp * (xv[c] - av[c]);
        j[(row, c)] = wp;
        row += 1;
    }
    debug_assert_eq!(row, NUM_RESIDUALS);
    (r, j)
}

fn cost_of(r: &DVector<f64>) -> f64 {
    r.norm_squared()
}

fn options_valid(o: &StartGoalOptions) -> bool {
    [o.w_scale, o.w_orientation, o.w_relative, o.w_proximity]
        .iter()
        .all(|w| w.is_finite() && *w >= 0.0)
        && [o.relative_length, o.proximity_length, o.eps]
            .iter()
            .all(|l| l.is_finite() && *l > 0.0)
}

/// Step 3: starting from `current` (the step-2 values), minimise the scaling, orientation and
/// relative-change costs against `original` (S~, G~) plus the proximity to `current`. Returns the new
/// values and their cost (the sum of squared residuals; see the module documentation). With invalid
/// options or non-finite input, returns `current` and its cost (possibly infinite) unchanged.
pub fn optimise_starts_goals(
    current: &[StartGoal; 4],
    original: &[StartGoal; 4],
    opts: &StartGoalOptions,
) -> ([StartGoal; 4], f64) {
    optimise_starts_goals_keeping(current, original, opts, &[None; 4])
}

/// Orthonormal basis (3 x 2) of the plane orthogonal to the unit vector `u`.
fn orthogonal_plane(u: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let a = if u.x.abs() <= u.y.abs() && u.x.abs() <= u.z.abs() {
        Vector3::x()
    } else if u.y.abs() <= u.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let e1 = u.cross(&a).normalize();
    let e2 = u.cross(&e1);
    [e1, e2]
}

/// Step 3 with a **ratchet** on the DMPs `i` with `keep[i] = Some(delta)` (a finite, non-zero vector,
/// in the loop step 2's increment of this round): the components of `S_i - current_i.start` and
/// `G_i - current_i.goal` along `delta` are held at 0, so step 3 reshapes that start and goal only
/// across `delta` (the LM runs over the coordinates orthogonal to it; the costs are unchanged). The
/// loop passes step 2's increments of the relative DMPs after a round whose trajectory collided:
/// there the separation step 2 just found necessary is not taken back. Without the ratchet it is,
/// mostly: Eq. 7 is quartic in the shift accumulated over the rounds while the proximity term is
/// quadratic in this round's increment only, so the pull-back grows like the cube of the accumulated
/// shift and the rounds reach an equilibrium in which step 3 removes what step 2 adds (a mirrored
/// sweep crossing the midline kept 6 cm of LRW shift for 5 colliding rounds). `None` (or a zero or
/// non-finite vector) leaves DMP `i` free; with `[None; 4]` this is [`optimise_starts_goals`],
/// bit for bit.
pub fn optimise_starts_goals_keeping(
    current: &[StartGoal; 4],
    original: &[StartGoal; 4],
    opts: &StartGoalOptions,
    keep: &[Option<Vector3<f64>>; 4],
) -> ([StartGoal; 4], f64) {
    let finite = |s: &[StartGoal; 4]| {
        s.iter()
            .all(|v| v.start.iter().chain(v.goal.iter()).all(|x| x.is_finite()))
    };
    if !options_valid(opts) || !finite(current) || !finite(original) {
        return (*current, f64::INFINITY);
    }
    // The free directions: x = current + B y, three columns per start or goal, or two across the
    // ratchet's direction.
    let mut cols: Vec<DVector<f64>> = Vec::with_capacity(24);
    for (i, k) in keep.iter().enumerate() {
        let dir = k
            .filter(|d| d.iter().all(|v| v.is_finite()) && d.norm() > 0.0)
            .map(|d| d.normalize());
        let basis: Vec<Vector3<f64>> = match dir {
            Some(u) => orthogonal_plane(&u).to_vec(),
            None => vec![Vector3::x(), Vector3::y(), Vector3::z()],
        };
        for block in [6 * i, 6 * i + 3] {
            for e in &basis {
                let mut c = DVector::zeros(24);
                c.rows_mut(block, 3).copy_from(e);
                cols.push(c);
            }
        }
    }
    levenberg_marquardt(current, original, opts, &DMatrix::from_columns(&cols))
}

/// Levenberg-Marquardt from `start` over `x = start + basis y` (columns of `basis`: directions in the
/// 24 unknowns), the proximity term anchored at `start`.
fn levenberg_marquardt(
    start: &[StartGoal; 4],
    original: &[StartGoal; 4],
    opts: &StartGoalOptions,
    b: &DMatrix<f64>,
) -> ([StartGoal; 4], f64) {
    let m = b.ncols();
    let mut x = *start;
    let (mut r, j) = residuals(&x, original, start, opts);
    let mut j = j * b;
    let mut cost = cost_of(&r);
    let mut lambda = {
        let jtj = j.transpose() * &j;
        1e-3 * (0..m).map(|i| jtj[(i, i)]).fold(0.0, f64::max).max(1e-12)
    };
    for _ in 0..opts.max_iterations {
        let jt = j.transpose();
        let grad = &jt * &r;
        if grad.amax() < 1e-14 {
            break;
        }
        let jtj = &jt * &j;
        let mut improved = false;
        for _ in 0..20 {
            let mut a = jtj.clone();
            for d in 0..m {
                a[(d, d)] += lambda * (1.0 + jtj[(d, d)]);
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&(-&grad))) else {
                lambda *= 10.0;
                continue;
            };
            if !step.iter().all(|v| v.is_finite()) {
                lambda *= 10.0;
                continue;
            }
            let trial = from_vec(&(to_vec(&x) + b * &step));
            let (rt, jt_) = residuals(&trial, original, start, opts);
            let ct = cost_of(&rt);
            if ct.is_finite() && ct < cost {
                let rel = (cost - ct) / cost.max(1e-300);
                x = trial;
                r = rt;
                j = jt_ * b;
                cost = ct;
                lambda = (lambda / 3.0).max(1e-15);
                improved = rel > 1e-12 && step.amax() > 1e-13;
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
    (x, cost)
}

/// The paper's own costs at `x` (for reports): Eq. 5 (`max(r, 1/r)`, minimum 1), Eq. 6 (the angle,
/// rad) per DMP and Eq. 7 per relative DMP, with the start-to-goal norms regularised by `eps` as in
/// the optimisation so that they are always finite.
pub fn paper_costs(
    x: &[StartGoal; 4],
    original: &[StartGoal; 4],
    eps: f64,
) -> ([f64; 4], [f64; 4], [f64; 3]) {
    let eps2 = eps * eps;
    let mut scl = [0.0; 4];
    let mut ori = [0.0; 4];
    let mut rel = [0.0; 3];
    for i in 0..4 {
        let (d, dt) = (x[i].goal - x[i].start, original[i].goal - original[i].start);
        let n = (d.norm_squared() + eps2).sqrt();
        let nt = (dt.norm_squared() + eps2).sqrt();
        scl[i] = (n / nt).max(nt / n);
        ori[i] = d.cross(&dt).norm().atan2(d.dot(&dt));
        if i > 0 {
            rel[i - 1] =
                (x[i].start - original[i].start).norm() * (x[i].goal - original[i].goal).norm();
        }
    }
    (scl, ori, rel)
}
