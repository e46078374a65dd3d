//! The banded normal-equation machinery against dense linear algebra, and LM on known problems.

use nalgebra::{DMatrix, DVector};
use signmotion_core::optim::{
    solve, BlockCholesky, BlockTridiag, LmOptions, LmWorkspace, NormalEquations, Problem,
    Termination,
};

/// A small deterministic generator (tests must not depend on a crate's RNG stream).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// A random SPD block-tridiagonal matrix: J^T J of random unary and binary residual blocks + I.
fn random_spd(n: usize, m: usize, rng: &mut Lcg) -> NormalEquations {
    let mut ne = NormalEquations::new(n, m);
    for k in 0..n {
        let rows = 3;
        let r: Vec<f64> = (0..rows).map(|_| rng.next()).collect();
        let j: Vec<f64> = (0..rows * m).map(|_| rng.next()).collect();
        ne.add_unary(k, 0, m, &r, &j);
        for c in 0..m {
            ne.add_scalar(k, c, rng.next(), 1.0);
        }
        if k + 1 < n {
            let ja: Vec<f64> = (0..2 * m).map(|_| rng.next()).collect();
            let jb: Vec<f64> = (0..2 * m).map(|_| rng.next()).collect();
            ne.add_binary(k, &[rng.next(), rng.next()], &ja, &jb);
            ne.add_difference(k, k % m, 0.7, rng.next());
        }
    }
    ne
}

/// Largest deviation of the banded solution `x` from the dense solve of `(H + diag(shift)) x = b`,
/// and the dense solution's largest entry (for a relative bound).
fn deviation_from_dense(h: &BlockTridiag, shift: &[f64], b: &[f64], x: &[f64]) -> (f64, f64) {
    let xd = (h.to_dense() + DMatrix::from_diagonal(&DVector::from_vec(shift.to_vec())))
        .cholesky()
        .expect("dense SPD")
        .solve(&DVector::from_vec(b.to_vec()));
    ((DVector::from_vec(x.to_vec()) - &xd).amax(), xd.amax())
}

#[test]
fn banded_solve_equals_dense_solve() {
    let mut rng = Lcg(7);
    for &(n, m) in &[(1usize, 1usize), (2, 3), (5, 4), (9, 7), (6, 14)] {
        let ne = random_spd(n, m, &mut rng);
        let shift: Vec<f64> = (0..n * m).map(|_| 0.1 * rng.next().abs()).collect();
        let b: Vec<f64> = (0..n * m).map(|_| rng.next()).collect();
        let mut chol = BlockCholesky::new(n, m);
        chol.factor(&ne.h, &shift).expect("SPD");
        let mut x = vec![0.0; n * m];
        chol.solve(&b, &mut x);
        let (err, scale) = deviation_from_dense(&ne.h, &shift, &b, &x);
        assert!(err < 1e-9 * (1.0 + scale), "n={n} m={m}: max error {err}");
        // And the product routine agrees with the dense matrix.
        let mut y = vec![0.0; n * m];
        ne.h.mul_vec(&x, &mut y);
        let yd = ne.h.to_dense() * DVector::from_vec(x);
        assert!((DVector::from_vec(y) - yd).amax() < 1e-9);
    }
}

/// A block-tridiagonal SPD matrix whose variables fall into uncoupled groups (interleaved, so the
/// gather/scatter is exercised): residuals touch only variables of one group, like the two arms
/// of TRK-N or the hand joints of step 1.
fn grouped_spd(n: usize, groups: &[&[usize]], m: usize, rng: &mut Lcg) -> NormalEquations {
    let mut ne = NormalEquations::new(n, m);
    for k in 0..n {
        for g in groups {
            // A unary residual over the group's variables, as a row over all m with zeros elsewhere.
            let mut j = vec![0.0; 2 * m];
            for row in 0..2 {
                for &c in g.iter() {
                    j[row * m + c] = rng.next();
                }
            }
            ne.add_unary(k, 0, m, &[rng.next(), rng.next()], &j);
            if k + 1 < n {
                let (mut ja, mut jb) = (vec![0.0; m], vec![0.0; m]);
                for &c in g.iter() {
                    ja[c] = rng.next();
                    jb[c] = rng.next();
                }
                ne.add_binary(k, &[rng.next()], &ja, &jb);
            }
        }
        for c in 0..m {
            ne.add_scalar(k, c, rng.next(), 1.0);
            if k + 1 < n {
                ne.add_difference(k, c, 0.5, rng.next());
            }
        }
    }
    ne
}

#[test]
fn grouped_banded_solve_equals_dense_solve() {
    let mut rng = Lcg(11);
    let groups: [&[usize]; 3] = [&[0, 3, 4], &[1, 5], &[2]];
    for n in [1usize, 2, 7] {
        let m = 6;
        let ne = grouped_spd(n, &groups, m, &mut rng);
        let shift: Vec<f64> = (0..n * m).map(|_| 0.1 * rng.next().abs()).collect();
        let b: Vec<f64> = (0..n * m).map(|_| rng.next()).collect();
        let mut chol = BlockCholesky::new(n, m);
        let mut x = vec![0.0; n * m];
        // Twice: the second factorisation reuses the groups of the first.
        for _ in 0..2 {
            chol.factor(&ne.h, &shift).expect("SPD");
            chol.solve(&b, &mut x);
        }
        let (err, scale) = deviation_from_dense(&ne.h, &shift, &b, &x);
        assert!(err < 1e-9 * (1.0 + scale), "n={n}: max error {err}");
        // Analysed once, factored with another shift (as LM's trials do).
        let shift2: Vec<f64> = shift.iter().map(|v| 3.0 * v + 0.01).collect();
        chol.analyse(&ne.h);
        chol.factor_analysed(&ne.h, &shift2).expect("SPD");
        chol.solve(&b, &mut x);
        let (err, scale) = deviation_from_dense(&ne.h, &shift2, &b, &x);
        assert!(
            err < 1e-9 * (1.0 + scale),
            "n={n} second shift: max error {err}"
        );
        // A coupled matrix after a grouped one: the factor must notice and solve it whole.
        let full = random_spd(n, m, &mut rng);
        chol.factor(&full.h, &shift).expect("SPD");
        chol.solve(&b, &mut x);
        let (err, scale) = deviation_from_dense(&full.h, &shift, &b, &x);
        assert!(err < 1e-9 * (1.0 + scale), "n={n} coupled: max error {err}");
    }
}

#[test]
fn accumulated_normal_equations_equal_dense_jtj() {
    // Build J explicitly alongside the accumulator and compare J^T J, J^T r and the cost.
    let (n, m) = (4, 3);
    let mut rng = Lcg(3);
    let mut ne = NormalEquations::new(n, m);
    let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
    for k in 0..n {
        let r = [rng.next(), rng.next()];
        let j: Vec<f64> = (0..4).map(|_| rng.next()).collect(); // 2 rows x 2 cols at col0 = 1
        ne.add_unary(k, 1, 2, &r, &j);
        for row in 0..2 {
            let mut full = vec![0.0; n * m];
            full[k * m + 1] = j[row * 2];
            full[k * m + 2] = j[row * 2 + 1];
            rows.push((full, r[row]));
        }
        if k + 1 < n {
            let ja: Vec<f64> = (0..m).map(|_| rng.next()).collect();
            let jb: Vec<f64> = (0..m).map(|_| rng.next()).collect();
            let r = rng.next();
            ne.add_binary(k, &[r], &ja, &jb);
            let mut full = vec![0.0; n * m];
            full[k * m..(k + 1) * m].copy_from_slice(&ja);
            full[(k + 1) * m..(k + 2) * m].copy_from_slice(&jb);
            rows.push((full, r));
            let r = rng.next();
            ne.add_difference(k, 2, 0.5, r);
            let mut full = vec![0.0; n * m];
            full[k * m + 2] = -0.5;
            full[(k + 1) * m + 2] = 0.5;
            rows.push((full, r));
        }
    }
    let jm = DMatrix::from_fn(rows.len(), n * m, |i, j| rows[i].0[j]);
    let r = DVector::from_fn(rows.len(), |i, _| rows[i].1);
    assert!((ne.h.to_dense() - jm.transpose() * &jm).amax() < 1e-12);
    assert!((DVector::from_vec(ne.g.clone()) - jm.transpose() * &r).amax() < 1e-12);
    assert!((ne.cost - 0.5 * r.norm_squared()).abs() < 1e-12);
}

/// Rosenbrock chains: r = (10 (x_{k+1} - x_k^2), 1 - x_k), minimum at all ones, cost 0.
struct Chain {
    n: usize,
}
impl Chain {
    fn residuals(&self, x: &[f64], ne: Option<&mut NormalEquations>) -> f64 {
        let mut cost = 0.0;
        let mut ne = ne;
        for k in 0..self.n {
            let r = 1.0 - x[k];
            cost += 0.5 * r * r;
            if let Some(ne) = ne.as_deref_mut() {
                ne.add_scalar(k, 0, r, -1.0);
            }
            if k + 1 < self.n {
                let r = 10.0 * (x[k + 1] - x[k] * x[k]);
                cost += 0.5 * r * r;
                if let Some(ne) = ne.as_deref_mut() {
                    ne.add_binary(k, &[r], &[-20.0 * x[k]], &[10.0]);
                }
            }
        }
        cost
    }
}
impl Problem for Chain {
    fn points(&self) -> usize {
        self.n
    }
    fn dim(&self) -> usize {
        1
    }
    fn cost(&mut self, x: &[f64]) -> f64 {
        self.residuals(x, None)
    }
    fn linearize(&mut self, x: &[f64], ne: &mut NormalEquations) {
        let c = self.residuals(x, Some(ne));
        assert!((c - ne.cost).abs() < 1e-12);
    }
}

#[test]
fn lm_minimises_a_rosenbrock_chain() {
    let n = 10;
    let mut p = Chain { n };
    let mut x: Vec<f64> = (0..n)
        .map(|k| if k % 2 == 0 { -1.2 } else { 1.0 })
        .collect();
    let mut ws = LmWorkspace::new(n, 1);
    let rep = solve(
        &mut p,
        &mut x,
        &LmOptions {
            max_iterations: 500,
            ..Default::default()
        },
        &mut ws,
        &mut |_| true,
    );
    assert!(rep.termination.converged(), "{:?}", rep);
    assert!(rep.final_cost < 1e-12, "{:?}", rep);
    for v in &x {
        assert!((v - 1.0).abs() < 1e-5, "{x:?}");
    }
    // Accepted steps never raise the cost.
    for w in rep.cost_history.windows(2) {
        assert!(w[1] <= w[0]);
    }
}

/// A problem whose cost is NaN away from a region: the solver must reject those steps.
struct Walled;
impl Problem for Walled {
    fn points(&self) -> usize {
        1
    }
    fn dim(&self) -> usize {
        1
    }
    fn cost(&mut self, x: &[f64]) -> f64 {
        if x[0] > 2.5 {
            f64::NAN
        } else {
            0.5 * (x[0] - 3.0).powi(2)
        }
    }
    fn linearize(&mut self, x: &[f64], ne: &mut NormalEquations) {
        ne.add_scalar(0, 0, x[0] - 3.0, 1.0);
    }
}

#[test]
fn non_finite_trial_costs_are_rejected() {
    let mut x = vec![0.0];
    let rep = solve(
        &mut Walled,
        &mut x,
        &LmOptions::default(),
        &mut LmWorkspace::new(1, 1),
        &mut |_| true,
    );
    assert!(x[0].is_finite() && x[0] <= 2.5, "{x:?}");
    assert!(rep.final_cost.is_finite());
    assert!(rep.final_cost < 0.5 * 9.0);
    let mut x = vec![4.0];
    let rep = solve(
        &mut Walled,
        &mut x,
        &LmOptions::default(),
        &mut LmWorkspace::new(1, 1),
        &mut |_| true,
    );
    assert_eq!(rep.termination, Termination::NonFiniteStart);
    assert_eq!(x, vec![4.0]);
}

#[test]
fn the_callback_cancels() {
    let n = 10;
    let mut x: Vec<f64> = vec![-1.2; n];
    let rep = solve(
        &mut Chain { n },
        &mut x,
        &LmOptions::default(),
        &mut LmWorkspace::new(n, 1),
        &mut |i| i.iteration < 2,
    );
    assert_eq!(rep.termination, Termination::Cancelled);
    assert_eq!(rep.iterations, 2);
}

/// The Rosenbrock chain with a trust region of the problem's own: no variable may move more than
/// `cap` in one step (what step 1's collision trust region does per path point).
struct Capped {
    chain: Chain,
    cap: f64,
    limited: usize,
}
impl Problem for Capped {
    fn points(&self) -> usize {
        self.chain.n
    }
    fn dim(&self) -> usize {
        1
    }
    fn cost(&mut self, x: &[f64]) -> f64 {
        self.chain.residuals(x, None)
    }
    fn linearize(&mut self, x: &[f64], ne: &mut NormalEquations) {
        self.chain.residuals(x, Some(ne));
    }
    fn limit_step(&mut self, _x: &[f64], step: &mut [f64]) -> bool {
        let mut changed = false;
        for v in step.iter_mut() {
            if v.abs() > self.cap {
                *v = v.signum() * self.cap;
                changed = true;
            }
        }
        self.limited += changed as usize;
        changed
    }
}

/// A shortened step is judged by the model's decrease for the step actually taken (the damped
/// solution's formula would misjudge it): with every step cut to 0.05 the chain still reaches its
/// minimum, the cost falling at every accepted step.
#[test]
fn steps_shortened_by_the_problem_still_converge_to_the_minimum() {
    let n = 10;
    let mut p = Capped {
        chain: Chain { n },
        cap: 0.05,
        limited: 0,
    };
    let mut x: Vec<f64> = (0..n)
        .map(|k| if k % 2 == 0 { -1.2 } else { 1.0 })
        .collect();
    let rep = solve(
        &mut p,
        &mut x,
        &LmOptions {
            max_iterations: 2000,
            ..Default::default()
        },
        &mut LmWorkspace::new(n, 1),
        &mut |_| true,
    );
    assert!(
        p.limited > 10,
        "the cap must bite: {} limited steps",
        p.limited
    );
    assert!(rep.final_cost < 1e-12, "{rep:?}");
    for v in &x {
        assert!((v - 1.0).abs() < 1e-5, "{x:?}");
    }
    for w in rep.cost_history.windows(2) {
        assert!(w[1] <= w[0]);
    }
}
