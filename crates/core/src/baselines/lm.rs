//! A small dense Levenberg-Marquardt solver for the baselines' little problems (the human-arm fit:
//! 7 unknowns; the affine fit: 56 unknowns per arm). The joint-trajectory problem of the `dmp`
//! method is banded and has its own solver in [`crate::optim`].

use nalgebra::{DMatrix, DVector};

/// Settings of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LmSettings {
    /// Iterations (accepted or rejected steps) before giving up.
    pub max_iterations: usize,
    /// Stop when a step is shorter than this (in the unknowns' units).
    pub step_tolerance: f64,
    /// Stop when the relative decrease of the cost of an accepted step is below this.
    pub cost_tolerance: f64,
    /// Initial damping relative to the largest diagonal entry of J^T J.
    pub initial_damping: f64,
}

impl Default for LmSettings {
    fn default() -> Self {
        LmSettings {
            max_iterations: 100,
            step_tolerance: 1e-10,
            cost_tolerance: 1e-12,
            initial_damping: 1e-4,
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct LmReport {
    /// Final cost, 0.5 |r|^2.
    pub cost: f64,
    pub initial_cost: f64,
    pub iterations: usize,
    pub termination: &'static str,
}

/// Minimises 0.5 |r(x)|^2 from `x`. `eval(x, jac)` returns r(x) and, when `jac` is true, the Jacobian
/// dr/dx. A non-finite residual counts as a rejected step (so no NaN is ever accepted).
pub fn minimise<F>(x: &mut DVector<f64>, settings: &LmSettings, eval: F) -> LmReport
where
    F: FnMut(&DVector<f64>, bool) -> (DVector<f64>, Option<DMatrix<f64>>),
{
    minimise_until(x, settings, eval, &mut || false)
}

/// Rows of the Jacobian per block of `J^T J` ([`normal_equations`]).
const BLOCK_ROWS: usize = 2048;

/// `J^T J` and `J^T r`, the former summed over blocks of [`BLOCK_ROWS`] rows with `stop` asked
/// between them: `None` when it said stop. The affine fit's Jacobian at 3000 path points has 39000
/// rows, and its product took most of an iteration (0.3-0.9 s on a loaded machine). A Jacobian of
/// one block gives `J^T J` as a single product, bit for bit.
fn normal_equations(
    jac: &DMatrix<f64>,
    r: &DVector<f64>,
    stop: &mut dyn FnMut() -> bool,
) -> Option<(DMatrix<f64>, DVector<f64>)> {
    let n = jac.ncols();
    let mut jtj = DMatrix::zeros(n, n);
    let mut start = 0;
    while start < jac.nrows() {
        if start > 0 && stop() {
            return None;
        }
        let len = BLOCK_ROWS.min(jac.nrows() - start);
        let b = jac.rows(start, len);
        jtj += b.tr_mul(&b);
        start += len;
    }
    Some((jtj, jac.tr_mul(r)))
}

/// [`minimise`], asking `stop` before every iteration, and within one after the trial's residuals,
/// after the accepted point's Jacobian and between the blocks of its normal equations (at 3000
/// path points of the affine fit an iteration took 0.3-0.9 s): a stop ends it at once with the
/// best `x` so far and the termination "stopped".
pub fn minimise_until<F>(
    x: &mut DVector<f64>,
    settings: &LmSettings,
    mut eval: F,
    stop: &mut dyn FnMut() -> bool,
) -> LmReport
where
    F: FnMut(&DVector<f64>, bool) -> (DVector<f64>, Option<DMatrix<f64>>),
{
    let (mut r, j) = eval(x, true);
    let mut jac = j.expect("eval must return a Jacobian when asked");
    let mut cost = 0.5 * r.norm_squared();
    let initial_cost = cost;
    if !cost.is_finite() {
        return LmReport {
            cost,
            initial_cost,
            iterations: 0,
            termination: "non-finite initial residual",
        };
    }
    let n = x.len();
    let Some((mut jtj, mut g)) = normal_equations(&jac, &r, stop) else {
        return LmReport {
            cost,
            initial_cost,
            iterations: 0,
            termination: "stopped",
        };
    };
    let mut lambda = settings.initial_damping * (0..n).map(|i| jtj[(i, i)]).fold(1e-12, f64::max);
    let mut termination = "iteration limit";
    let mut iterations = 0;
    while iterations < settings.max_iterations {
        if stop() {
            termination = "stopped";
            break;
        }
        iterations += 1;
        if g.amax() < 1e-14 {
            termination = "gradient vanished";
            break;
        }
        let mut a = jtj.clone();
        for i in 0..n {
            a[(i, i)] += lambda * (1.0 + jtj[(i, i)]);
        }
        let Some(chol) = a.cholesky() else {
            lambda *= 10.0;
            continue;
        };
        let step = -chol.solve(&g);
        let candidate = &*x + &step;
        let (rc, _) = eval(&candidate, false);
        let cc = 0.5 * rc.norm_squared();
        if stop() {
            termination = "stopped";
            if cc.is_finite() && cc < cost {
                *x = candidate;
                cost = cc;
            }
            break;
        }
        if cc.is_finite() && cc < cost {
            let decrease = (cost - cc) / cost.max(1e-300);
            *x = candidate;
            let (r2, j2) = eval(x, true);
            r = r2;
            jac = j2.expect("eval must return a Jacobian when asked");
            cost = 0.5 * r.norm_squared();
            if stop() {
                termination = "stopped";
                break;
            }
            let Some((a, b)) = normal_equations(&jac, &r, stop) else {
                termination = "stopped";
                break;
            };
            (jtj, g) = (a, b);
            lambda = (lambda / 3.0).max(1e-15);
            if step.norm() < settings.step_tolerance {
                termination = "step below tolerance";
                break;
            }
            if decrease < settings.cost_tolerance {
                termination = "cost decrease below tolerance";
                break;
            }
        } else {
            lambda *= 4.0;
            if lambda > 1e12 {
                termination = "damping limit (no descent)";
                break;
            }
        }
    }
    LmReport {
        cost,
        initial_cost,
        iterations,
        termination,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_rosenbrock() {
        let mut x = DVector::from_vec(vec![-1.2, 1.0]);
        let settings = LmSettings {
            max_iterations: 500,
            ..Default::default()
        };
        let rep = minimise(&mut x, &settings, |x, jac| {
            let r = DVector::from_vec(vec![10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]]);
            let j = jac.then(|| DMatrix::from_row_slice(2, 2, &[-20.0 * x[0], 10.0, -1.0, 0.0]));
            (r, j)
        });
        assert!(
            (x[0] - 1.0).abs() < 1e-6 && (x[1] - 1.0).abs() < 1e-6,
            "{x:?} {rep:?}"
        );
        assert!(rep.cost < 1e-12);
    }
}
