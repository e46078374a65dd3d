//! Block-tridiagonal symmetric systems and their O(N) block Cholesky (block Thomas) solve.
//!
//! The normal equations `J^T J + lambda D` of a trajectory problem whose residuals couple only
//! consecutive path points `q_n`, `q_{n+1}` are block-tridiagonal: `N` diagonal blocks of size
//! `m x m` and `N - 1` off-diagonal blocks. Factoring them as `L L^T` with block-bidiagonal `L`
//! costs O(N m^3) instead of the O(N^3 m^3) of a dense solve. Blocks are stored row-major in flat
//! vectors so the factor and solve allocate nothing.

/// A symmetric block-tridiagonal matrix: `diag[n]` = A_{n,n}, `off[n]` = A_{n,n+1} (= A_{n+1,n}^T).
#[derive(Debug, Clone)]
pub struct BlockTridiag {
    /// Number of diagonal blocks (path points).
    pub n: usize,
    /// Block size (variables per path point).
    pub m: usize,
    /// `n` blocks of `m * m`, row-major.
    pub diag: Vec<f64>,
    /// `n - 1` blocks of `m * m`, row-major; block `k` couples point `k` (rows) with `k + 1` (columns).
    pub off: Vec<f64>,
}

impl BlockTridiag {
    pub fn zeros(n: usize, m: usize) -> Self {
        BlockTridiag {
            n,
            m,
            diag: vec![0.0; n * m * m],
            off: vec![0.0; n.saturating_sub(1) * m * m],
        }
    }

    pub fn clear(&mut self) {
        self.diag.iter_mut().for_each(|v| *v = 0.0);
        self.off.iter_mut().for_each(|v| *v = 0.0);
    }

    pub fn diag_block_mut(&mut self, k: usize) -> &mut [f64] {
        let s = self.m * self.m;
        &mut self.diag[k * s..(k + 1) * s]
    }

    pub fn off_block_mut(&mut self, k: usize) -> &mut [f64] {
        let s = self.m * self.m;
        &mut self.off[k * s..(k + 1) * s]
    }

    /// The diagonal entry of variable `i` (global index `n * m + j`).
    pub fn diagonal(&self, i: usize) -> f64 {
        let (k, j) = (i / self.m, i % self.m);
        self.diag[k * self.m * self.m + j * self.m + j]
    }

    /// The full matrix (tests and debugging only).
    pub fn to_dense(&self) -> nalgebra::DMatrix<f64> {
        let (n, m) = (self.n, self.m);
        let mut a = nalgebra::DMatrix::zeros(n * m, n * m);
        for k in 0..n {
            for i in 0..m {
                for j in 0..m {
                    a[(k * m + i, k * m + j)] = self.diag[k * m * m + i * m + j];
                    if k + 1 < n {
                        let v = self.off[k * m * m + i * m + j];
                        a[(k * m + i, (k + 1) * m + j)] = v;
                        a[((k + 1) * m + j, k * m + i)] = v;
                    }
                }
            }
        }
        a
    }

    /// `y = A x`.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        let (n, m) = (self.n, self.m);
        y.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..n {
            let d = &self.diag[k * m * m..(k + 1) * m * m];
            for i in 0..m {
                y[k * m + i] += dot(&d[i * m..(i + 1) * m], &x[k * m..(k + 1) * m]);
            }
            if k + 1 < n {
                let u = &self.off[k * m * m..(k + 1) * m * m];
                for i in 0..m {
                    y[k * m + i] += dot(&u[i * m..(i + 1) * m], &x[(k + 1) * m..(k + 2) * m]);
                    for j in 0..m {
                        y[(k + 1) * m + j] += u[i * m + j] * x[k * m + i];
                    }
                }
            }
        }
    }
}

/// The factor was not positive definite (a pivot was not positive or not finite).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("block {block} of the normal equations is not positive definite")]
pub struct NotPositiveDefinite {
    pub block: usize,
}

/// The block Cholesky factor of one group of variables (see [`BlockCholesky`]): `L` of a [`BlockTridiag`]: `diag[k]` = L_{k,k} (lower
/// triangular, row-major), `sub_t[k]` = the *transpose* of L_{k+1,k} (row `p` = column `p` of
/// L_{k+1,k}), so that both the triangular solve that forms it and the Schur update that uses it run
/// over contiguous rows (vectorisable axpys, no division in the dependency chain).
#[derive(Debug, Clone)]
struct DenseBlockCholesky {
    n: usize,
    m: usize,
    diag: Vec<f64>,
    sub_t: Vec<f64>,
    /// Scratch vector of length `n * m` for the solve.
    y: Vec<f64>,
    /// Reciprocals of the diagonal of every L_{k,k} (`n * m`): the solves multiply.
    inv: Vec<f64>,
}

#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut s = [0.0f64; 4];
    let (ac, bc) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ar, br) = (ac.remainder(), bc.remainder());
    for (x, y) in ac.zip(bc) {
        s[0] += x[0] * y[0];
        s[1] += x[1] * y[1];
        s[2] += x[2] * y[2];
        s[3] += x[3] * y[3];
    }
    let mut t = (s[0] + s[2]) + (s[1] + s[3]);
    for (x, y) in ar.iter().zip(br) {
        t += x * y;
    }
    t
}

/// In-place dense Cholesky of the lower triangle of a row-major `m x m` block.
#[inline(always)]
fn chol_in_place(a: &mut [f64], m: usize) -> bool {
    for j in 0..m {
        let (head, rest) = a.split_at_mut(j * m);
        let _ = head;
        let row_j = &rest[..m];
        let s = row_j[j] - dot(&row_j[..j], &row_j[..j]);
        if !(s > 0.0) || !s.is_finite() {
            return false;
        }
        let ljj = s.sqrt();
        rest[j] = ljj;
        let inv = 1.0 / ljj;
        for i in j + 1..m {
            let (rj, ri) = rest.split_at_mut((i - j) * m);
            let v = (ri[j] - dot(&ri[..j], &rj[..j])) * inv;
            ri[j] = v;
        }
    }
    // Zero the strict upper triangle so the block is exactly L.
    for i in 0..m {
        for j in i + 1..m {
            a[i * m + j] = 0.0;
        }
    }
    true
}

/// Solve `L z = c` in place (L lower, row-major).
#[inline(always)]
fn forward(l: &[f64], inv: &[f64], m: usize, z: &mut [f64]) {
    for i in 0..m {
        let s = z[i] - dot(&l[i * m..i * m + i], &z[..i]);
        z[i] = s * inv[i];
    }
}

/// Solve `L^T z = c` in place.
/// Column-oriented: once `z[i]` is final, its multiples of row `i` of L (contiguous) leave the
/// entries before it.
#[inline(always)]
fn backward(l: &[f64], inv: &[f64], m: usize, z: &mut [f64]) {
    for i in (0..m).rev() {
        let zi = z[i] * inv[i];
        z[i] = zi;
        for (zk, &lik) in z[..i].iter_mut().zip(&l[i * m..i * m + i]) {
            *zk -= lik * zi;
        }
    }
}

impl DenseBlockCholesky {
    fn new(n: usize, m: usize) -> Self {
        DenseBlockCholesky {
            n,
            m,
            diag: vec![0.0; n * m * m],
            sub_t: vec![0.0; n.saturating_sub(1) * m * m],
            y: vec![0.0; n * m],
            inv: vec![0.0; n * m],
        }
    }

    /// Dispatches to a copy of [`DenseBlockCholesky::factor_m`] compiled for the block size when
    /// it is a common one (the arms' 7, TRK-N's 14, YuMi with hands' 26): with `m` a constant the
    /// short inner loops are unrolled and their bounds checks vanish.
    fn factor(&mut self, a: &BlockTridiag, shift: &[f64]) -> Result<(), NotPositiveDefinite> {
        match self.m {
            7 => self.factor_m(a, shift, || 7),
            14 => self.factor_m(a, shift, || 14),
            26 => self.factor_m(a, shift, || 26),
            m => self.factor_m(a, shift, || m),
        }
    }

    fn solve(&mut self, b: &[f64], x: &mut [f64]) {
        match self.m {
            7 => self.solve_m(b, x, || 7),
            14 => self.solve_m(b, x, || 14),
            26 => self.solve_m(b, x, || 26),
            m => self.solve_m(b, x, || m),
        }
    }

    /// The factorisation with the block size given by `size` (a constant after inlining).
    #[inline(always)]
    fn factor_m(
        &mut self,
        a: &BlockTridiag,
        shift: &[f64],
        size: impl Fn() -> usize,
    ) -> Result<(), NotPositiveDefinite> {
        let (n, m) = (self.n, size());
        assert!(
            a.n == n && a.m == m && shift.len() == n * m,
            "dimension mismatch"
        );
        let s = m * m;
        self.diag.copy_from_slice(&a.diag);
        for k in 0..n {
            {
                let d = &mut self.diag[k * s..(k + 1) * s];
                for j in 0..m {
                    d[j * m + j] += shift[k * m + j];
                }
            }
            if k > 0 {
                // S_k = A_kk - X X^T with X = L_{k,k-1}: a sum of rank-one updates, one per
                // column p of X (row p of its stored transpose); lower triangle only.
                let xt = &self.sub_t[(k - 1) * s..k * s];
                let d = &mut self.diag[k * s..(k + 1) * s];
                for p in 0..m {
                    let xp = &xt[p * m..(p + 1) * m];
                    for i in 0..m {
                        let v = xp[i];
                        if v == 0.0 {
                            continue;
                        }
                        let row = &mut d[i * m..i * m + i + 1];
                        for (r, &x) in row.iter_mut().zip(&xp[..=i]) {
                            *r -= v * x;
                        }
                    }
                }
            }
            if !chol_in_place(&mut self.diag[k * s..(k + 1) * s], m) {
                return Err(NotPositiveDefinite { block: k });
            }
            for j in 0..m {
                self.inv[k * m + j] = 1.0 / self.diag[k * s + j * m + j];
            }
            if k + 1 < n {
                // X = L_{k+1,k} solves X L_kk^T = U_k^T. Column j of X (row j of X^T):
                // (row j of U_k - sum_{p<j} L_kk[j][p] * column p of X) / L_kk[j][j].
                let l = &self.diag[k * s..(k + 1) * s];
                let u = &a.off[k * s..(k + 1) * s];
                let xt = &mut self.sub_t[k * s..(k + 1) * s];
                for j in 0..m {
                    let (done, rest) = xt.split_at_mut(j * m);
                    let cj = &mut rest[..m];
                    cj.copy_from_slice(&u[j * m..(j + 1) * m]);
                    for p in 0..j {
                        let c = l[j * m + p];
                        if c == 0.0 {
                            continue;
                        }
                        for (v, &x) in cj.iter_mut().zip(&done[p * m..(p + 1) * m]) {
                            *v -= c * x;
                        }
                    }
                    let inv = self.inv[k * m + j];
                    cj.iter_mut().for_each(|v| *v *= inv);
                }
            }
        }
        Ok(())
    }

    #[inline(always)]
    fn solve_m(&mut self, b: &[f64], x: &mut [f64], size: impl Fn() -> usize) {
        let (n, m) = (self.n, size());
        let s = m * m;
        let y = &mut self.y;
        y.copy_from_slice(b);
        for k in 0..n {
            if k > 0 {
                // y_k -= L_{k,k-1} y_{k-1} = sum_p (column p) * y_{k-1}[p].
                let xt = &self.sub_t[(k - 1) * s..k * s];
                let (prev, cur) = y.split_at_mut(k * m);
                let yp = &prev[(k - 1) * m..];
                let cur = &mut cur[..m];
                for p in 0..m {
                    let v = yp[p];
                    for (c, &x) in cur.iter_mut().zip(&xt[p * m..(p + 1) * m]) {
                        *c -= v * x;
                    }
                }
            }
            forward(
                &self.diag[k * s..(k + 1) * s],
                &self.inv[k * m..(k + 1) * m],
                m,
                &mut y[k * m..(k + 1) * m],
            );
        }
        x.copy_from_slice(y);
        for k in (0..n).rev() {
            if k + 1 < n {
                // x_k -= L_{k+1,k}^T x_{k+1}: entry j is (column j of L_{k+1,k}) . x_{k+1}.
                let xt = &self.sub_t[k * s..(k + 1) * s];
                let (cur, next) = x.split_at_mut((k + 1) * m);
                let xn = &next[..m];
                let c = &mut cur[k * m..];
                for j in 0..m {
                    c[j] -= dot(&xt[j * m..(j + 1) * m], xn);
                }
            }
            backward(
                &self.diag[k * s..(k + 1) * s],
                &self.inv[k * m..(k + 1) * m],
                m,
                &mut x[k * m..(k + 1) * m],
            );
        }
    }
}

/// One group of variables that no entry of the matrix couples with another group.
#[derive(Debug, Clone)]
struct Group {
    /// The group's variables (indices within a point's block), increasing.
    idx: Vec<usize>,
    /// The matrix restricted to them, its shift and the right-hand side, gathered.
    sub: BlockTridiag,
    shift: Vec<f64>,
    b: Vec<f64>,
    x: Vec<f64>,
    chol: DenseBlockCholesky,
}

/// Preallocated block Cholesky factorisation of a symmetric block-tridiagonal matrix.
///
/// Before factoring, the variables of a point are split into groups that no entry of any block
/// couples (the connected components of the sparsity pattern, the same for every point): the two
/// arms of TRK-N, or the hand joints of step 1 that no collision pair currently involves. Each group
/// is factored on its own, which costs the sum of the cubes of the group sizes instead of the cube
/// of their sum; a single group is factored in place without gathering.
#[derive(Debug, Clone)]
pub struct BlockCholesky {
    n: usize,
    m: usize,
    /// The factor when every variable is in one group.
    whole: DenseBlockCholesky,
    /// The groups, when there are several (empty otherwise).
    groups: Vec<Group>,
    /// Union-find parents and group labels of the `m` variables (scratch).
    parent: Vec<usize>,
    label: Vec<usize>,
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

impl BlockCholesky {
    pub fn new(n: usize, m: usize) -> Self {
        BlockCholesky {
            n,
            m,
            whole: DenseBlockCholesky::new(n, m),
            groups: Vec::new(),
            parent: (0..m).collect(),
            label: vec![0; m],
        }
    }

    /// Whether the current groups are still uncoupled in `a` (no nonzero entry between two
    /// groups): then they are kept without a new search (they may be coarser than needed, which is
    /// still exact).
    fn groups_still_hold(&self, a: &BlockTridiag) -> bool {
        let (n, m) = (self.n, self.m);
        let label = &self.label;
        for k in 0..n {
            let d = &a.diag[k * m * m..(k + 1) * m * m];
            let u = (k + 1 < n).then(|| &a.off[k * m * m..(k + 1) * m * m]);
            for i in 0..m {
                let (li, row) = (label[i], i * m);
                for j in 0..m {
                    if label[j] != li && (d[row + j] != 0.0 || u.is_some_and(|u| u[row + j] != 0.0))
                    {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// Splits the variables into uncoupled groups (see the type's documentation); `true` when
    /// there are several.
    fn split(&mut self, a: &BlockTridiag) -> bool {
        let (n, m) = (self.n, self.m);
        if !self.groups.is_empty() && self.groups_still_hold(a) {
            return true;
        }
        let parent = &mut self.parent;
        parent.iter_mut().enumerate().for_each(|(i, p)| *p = i);
        // Unions made; at m - 1 every variable is in one group and the scan stops.
        let mut unions = 0;
        let mut union = |parent: &mut [usize], i: usize, j: usize| {
            let (ri, rj) = (find(parent, i), find(parent, j));
            if ri != rj {
                parent[ri.max(rj)] = ri.min(rj);
                unions += 1;
            }
            unions + 1 == m
        };
        'scan: for k in 0..n {
            let d = &a.diag[k * m * m..(k + 1) * m * m];
            for i in 0..m {
                for j in 0..i {
                    if d[i * m + j] != 0.0 && union(parent, i, j) {
                        break 'scan;
                    }
                }
            }
            if k + 1 < n {
                let u = &a.off[k * m * m..(k + 1) * m * m];
                for i in 0..m {
                    for j in 0..m {
                        if i != j && u[i * m + j] != 0.0 && union(parent, i, j) {
                            break 'scan;
                        }
                    }
                }
            }
        }
        // Label groups by their smallest variable, in increasing order.
        let mut roots: Vec<usize> = Vec::new();
        for i in 0..m {
            let r = find(parent, i);
            let g = match roots.iter().position(|&x| x == r) {
                Some(g) => g,
                None => {
                    roots.push(r);
                    roots.len() - 1
                }
            };
            self.label[i] = g;
        }
        let count = roots.len();
        if count == 1 {
            self.groups.clear();
            return false;
        }
        let same = self.groups.len() == count
            && self
                .groups
                .iter()
                .enumerate()
                .all(|(g, gr)| gr.idx.iter().all(|&i| self.label[i] == g))
            && self.groups.iter().map(|g| g.idx.len()).sum::<usize>() == m;
        if !same {
            self.groups = (0..count)
                .map(|g| {
                    let idx: Vec<usize> = (0..m).filter(|&i| self.label[i] == g).collect();
                    let mg = idx.len();
                    Group {
                        sub: BlockTridiag::zeros(n, mg),
                        shift: vec![0.0; n * mg],
                        b: vec![0.0; n * mg],
                        x: vec![0.0; n * mg],
                        chol: DenseBlockCholesky::new(n, mg),
                        idx,
                    }
                })
                .collect();
        }
        true
    }

    /// Finds the groups of `a` and gathers each group's blocks, for any number of
    /// [`BlockCholesky::factor_analysed`] calls with different shifts (the LM trials of one
    /// linearisation).
    pub fn analyse(&mut self, a: &BlockTridiag) {
        let (n, m) = (self.n, self.m);
        assert!(a.n == n && a.m == m, "dimension mismatch");
        if !self.split(a) {
            return;
        }
        for g in &mut self.groups {
            let mg = g.idx.len();
            // A group of consecutive variables (an arm) is gathered row by row.
            let first = g.idx[0];
            let contiguous = g.idx[mg - 1] - first + 1 == mg;
            let gather = |src: &[f64], dst: &mut [f64]| {
                for (r, &i) in g.idx.iter().enumerate() {
                    let row = &mut dst[r * mg..(r + 1) * mg];
                    if contiguous {
                        row.copy_from_slice(&src[i * m + first..i * m + first + mg]);
                    } else {
                        for (v, &j) in row.iter_mut().zip(&g.idx) {
                            *v = src[i * m + j];
                        }
                    }
                }
            };
            for k in 0..n {
                gather(
                    &a.diag[k * m * m..(k + 1) * m * m],
                    &mut g.sub.diag[k * mg * mg..(k + 1) * mg * mg],
                );
                if k + 1 < n {
                    gather(
                        &a.off[k * m * m..(k + 1) * m * m],
                        &mut g.sub.off[k * mg * mg..(k + 1) * mg * mg],
                    );
                }
            }
        }
    }

    /// Factor `A + diag(shift)` where `a` is the matrix last given to [`BlockCholesky::analyse`]
    /// (unchanged since).
    pub fn factor_analysed(
        &mut self,
        a: &BlockTridiag,
        shift: &[f64],
    ) -> Result<(), NotPositiveDefinite> {
        let (n, m) = (self.n, self.m);
        assert!(
            a.n == n && a.m == m && shift.len() == n * m,
            "dimension mismatch"
        );
        if self.groups.is_empty() {
            return self.whole.factor(a, shift);
        }
        for g in &mut self.groups {
            let mg = g.idx.len();
            for k in 0..n {
                for (r, &i) in g.idx.iter().enumerate() {
                    g.shift[k * mg + r] = shift[k * m + i];
                }
            }
            g.chol.factor(&g.sub, &g.shift)?;
        }
        Ok(())
    }

    /// Factor `A + diag(shift)` (shift has one entry per variable, e.g. lambda * D).
    pub fn factor(&mut self, a: &BlockTridiag, shift: &[f64]) -> Result<(), NotPositiveDefinite> {
        self.analyse(a);
        self.factor_analysed(a, shift)
    }

    /// Solve `(A + diag(shift)) x = b` with the last factorisation.
    pub fn solve(&mut self, b: &[f64], x: &mut [f64]) {
        if self.groups.is_empty() {
            return self.whole.solve(b, x);
        }
        let (n, m) = (self.n, self.m);
        for g in &mut self.groups {
            let mg = g.idx.len();
            for k in 0..n {
                for (r, &i) in g.idx.iter().enumerate() {
                    g.b[k * mg + r] = b[k * m + i];
                }
            }
            g.chol.solve(&g.b, &mut g.x);
            for k in 0..n {
                for (r, &i) in g.idx.iter().enumerate() {
                    x[k * m + i] = g.x[k * mg + r];
                }
            }
        }
    }
}
