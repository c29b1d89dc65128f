//! Allocation-free dense solves for the formulations of vehsim.
//!
//! Matrices are column-major `n × n` slices (the storage of nalgebra's
//! `DMatrix`), factored in place. Which code runs depends on the size, as
//! measured on this project's machines (`benches/linear_solvers.rs`,
//! `docs/performance.md`): below [`FAER_FROM`] unknowns the short loops of
//! this crate win (no dispatch, no blocking, everything in cache); from
//! there on faer's blocked, vectorized factorizations do.
//!
//! - [`SpdSolver`]: symmetric positive definite systems (`Tᵀ M T q̈ = b`,
//!   the Schur complement `Φ_Q M⁻¹ Φ_Qᵀ λ = c`) by Cholesky `L Lᵀ`;
//! - [`LuSolver`]: general square systems (the augmented matrix of the
//!   paper's Eq. 2) by LU with partial pivoting;
//! - [`Spd3`] and [`Spd6`]: a basebody's 3 × 3 or 6 × 6 symmetric positive
//!   definite equation without a square root (adjugates, 3 × 3 blocks), and
//!   [`BasebodyFactor`] choosing between them by the size;
//! - [`spd_inverse`]: a small fixed-size symmetric positive definite
//!   inverse by `L D Lᵀ` (`N` divisions, no square root);
//! - [`qr_in_place`] and [`qr_solve`]: tall consistent systems (a
//!   kinematic superelement's closure in its dependent coordinates) by
//!   Householder QR;
//! - [`pivoted_cholesky_in_place`]: semidefinite systems, to their rank
//!   (the loop closures' Schur complement).
//!
//! ```
//! use vehsim_linalg::SpdSolver;
//!
//! // [4 2; 2 3] x = [2; 1]  →  x = [0.5, 0]
//! let mut a = [4.0, 2.0, 2.0, 3.0];
//! let mut b = [2.0, 1.0];
//! SpdSolver::new(2).solve_in_place(&mut a, &mut b)?;
//! assert!((b[0] - 0.5).abs() < 1e-15 && b[1].abs() < 1e-15);
//! # Ok::<(), vehsim_linalg::SingularMatrix>(())
//! ```

mod basebody;
mod least_squares;
mod semidefinite;
mod small_spd;
pub use basebody::{BasebodyFactor, Spd3, Spd6};
pub use least_squares::{qr_in_place, qr_solve};
pub use semidefinite::{pivoted_cholesky_in_place, pivoted_cholesky_solve};
pub use small_spd::spd_inverse;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::linalg::lu::partial_pivoting as plu;
use faer::{MatMut, Par};

/// From this many unknowns on, faer factors the system; below, the loops of
/// this crate do. Measured (`benches/linear_solvers.rs`): at 35 unknowns
/// the loops take 5.7 µs and faer 7.1 µs, at 67 the loops 25.5 µs and faer
/// 21.9 µs (Cholesky and solve).
pub const FAER_FROM: usize = 64;

/// A matrix that cannot be factored: not positive definite (Cholesky) or
/// singular (LU).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the matrix is singular or not positive definite (pivot {pivot})")]
pub struct SingularMatrix {
    /// The first pivot that failed.
    pub pivot: usize,
}

/// Cholesky `A = L Lᵀ` of a symmetric positive definite column-major
/// `n × n` matrix, in place: the lower triangle becomes `L` (the strict
/// upper triangle is not read).
///
/// # Errors
/// At the first pivot that is not positive (or not finite).
pub fn cholesky_in_place(a: &mut [f64], n: usize) -> Result<(), SingularMatrix> {
    assert_eq!(a.len(), n * n, "matrix storage");
    // Left-looking by columns ("jki"): column j of L is column j of A minus
    // l_jk times column k of L for every k < j; the inner loops run down
    // contiguous columns.
    for j in 0..n {
        let (done, rest) = a.split_at_mut(j * n);
        let column = &mut rest[j..n];
        for k in 0..j {
            let lk = &done[k * n + j..k * n + n];
            let ljk = lk[0];
            for (c, l) in column.iter_mut().zip(lk) {
                *c -= l * ljk;
            }
        }
        let d = column[0];
        if d.is_nan() || d <= 0.0 {
            std::hint::cold_path();
            return Err(SingularMatrix { pivot: j });
        }
        let d = d.sqrt();
        let inv = 1.0 / d;
        column[0] = d;
        for c in &mut column[1..] {
            *c *= inv;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place, with `L` from [`cholesky_in_place`].
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    assert_eq!(b.len(), n, "right-hand side");
    // L y = b, by columns: once y_k is known, subtract it times column k.
    for k in 0..n {
        let column = &l[k * n + k..k * n + n];
        let yk = b[k] / column[0];
        b[k] = yk;
        for (bi, lik) in b[k + 1..].iter_mut().zip(&column[1..]) {
            *bi -= lik * yk;
        }
    }
    // Lᵀ x = y: row i of Lᵀ is column i of L.
    for i in (0..n).rev() {
        let column = &l[i * n + i..i * n + n];
        let s: f64 = column[1..].iter().zip(&b[i + 1..]).map(|(l, x)| l * x).sum();
        b[i] = (b[i] - s) / column[0];
    }
}

/// LU with partial pivoting `P A = L U` of a column-major `n × n` matrix,
/// in place (`L` unit lower, below the diagonal; `U` on and above it);
/// `pivots[k]` is the row swapped with row `k` at step `k`.
///
/// # Errors
/// At the first zero (or non-finite) pivot.
pub fn lu_in_place(a: &mut [f64], n: usize, pivots: &mut [usize]) -> Result<(), SingularMatrix> {
    assert_eq!(a.len(), n * n, "matrix storage");
    assert_eq!(pivots.len(), n, "pivots");
    for k in 0..n {
        let column = &a[k * n..k * n + n];
        let p = (k..n).fold(k, |p, i| if column[i].abs() > column[p].abs() { i } else { p });
        pivots[k] = p;
        let pivot = column[p];
        if pivot == 0.0 || !pivot.is_finite() {
            std::hint::cold_path();
            return Err(SingularMatrix { pivot: k });
        }
        if p != k {
            for j in 0..n {
                a.swap(j * n + k, j * n + p);
            }
        }
        let inv = 1.0 / pivot;
        for x in &mut a[k * n + k + 1..k * n + n] {
            *x *= inv;
        }
        // Right-looking update of the trailing columns, contiguous in i.
        let (left, right) = a.split_at_mut((k + 1) * n);
        let multipliers = &left[k * n + k + 1..k * n + n];
        for column in right.chunks_exact_mut(n) {
            let akj = column[k];
            if akj != 0.0 {
                for (x, m) in column[k + 1..].iter_mut().zip(multipliers) {
                    *x -= m * akj;
                }
            }
        }
    }
    Ok(())
}

/// Solves `A x = b` in place with the factors of [`lu_in_place`].
pub fn lu_solve(lu: &[f64], n: usize, pivots: &[usize], b: &mut [f64]) {
    for (k, &p) in pivots.iter().enumerate() {
        b.swap(k, p);
    }
    // L y = P b (unit diagonal), by columns.
    for k in 0..n {
        let yk = b[k];
        for (bi, lik) in b[k + 1..].iter_mut().zip(&lu[k * n + k + 1..k * n + n]) {
            *bi -= lik * yk;
        }
    }
    // U x = y, by columns from the last.
    for k in (0..n).rev() {
        let xk = b[k] / lu[k * n + k];
        b[k] = xk;
        for (bi, uik) in b[..k].iter_mut().zip(&lu[k * n..k * n + k]) {
            *bi -= uik * xk;
        }
    }
}

/// Solves symmetric positive definite systems of one size, allocation-free
/// after construction: this crate's Cholesky below [`FAER_FROM`] unknowns,
/// faer's blocked `L Lᵀ` (sequential) from there on.
pub struct SpdSolver {
    n: usize,
    faer: Option<MemBuffer>,
}

impl SpdSolver {
    /// A solver for `n × n` systems (faer's scratch space allocated here).
    pub fn new(n: usize) -> Self {
        let faer = (n >= FAER_FROM).then(|| {
            MemBuffer::new(llt::factor::cholesky_in_place_scratch::<f64>(
                n,
                Par::Seq,
                Default::default(),
            ))
        });
        Self { n, faer }
    }

    /// The system size.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True for the 0 × 0 system.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Factors the column-major `a` in place and overwrites `b` with the
    /// solution of `a x = b`.
    ///
    /// # Errors
    /// When `a` is not positive definite.
    pub fn solve_in_place(&mut self, a: &mut [f64], b: &mut [f64]) -> Result<(), SingularMatrix> {
        self.factor_in_place(a)?;
        self.solve_factored(a, b)
    }

    /// Factors the column-major `a` in place (`L Lᵀ`), for
    /// [`solve_factored`](Self::solve_factored) with as many right-hand
    /// sides as needed.
    ///
    /// # Errors
    /// When `a` is not positive definite.
    pub fn factor_in_place(&mut self, a: &mut [f64]) -> Result<(), SingularMatrix> {
        let n = self.n;
        match &mut self.faer {
            None => cholesky_in_place(a, n),
            Some(buffer) => {
                let stack = MemStack::new(buffer);
                let m = MatMut::from_column_major_slice_mut(a, n, n);
                llt::factor::cholesky_in_place(
                    m,
                    Default::default(),
                    Par::Seq,
                    stack,
                    Default::default(),
                )
                .map(|_| ())
                .map_err(|e| match e {
                    llt::factor::LltError::NonPositivePivot { index } => {
                        SingularMatrix { pivot: index }
                    }
                })
            }
        }
    }

    /// Overwrites `b` with the solution of `a x = b`, `a` factored by
    /// [`factor_in_place`](Self::factor_in_place).
    ///
    /// # Errors
    /// When the solution is not finite.
    pub fn solve_factored(&mut self, l: &[f64], b: &mut [f64]) -> Result<(), SingularMatrix> {
        let n = self.n;
        match &mut self.faer {
            None => cholesky_solve(l, n, b),
            Some(buffer) => {
                let stack = MemStack::new(buffer);
                let m = faer::MatRef::from_column_major_slice(l, n, n);
                let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
                llt::solve::solve_in_place(m, rhs, Par::Seq, stack);
            }
        }
        if b.iter().all(|x| x.is_finite()) { Ok(()) } else { Err(SingularMatrix { pivot: n }) }
    }
}

/// The `Lᵀ D L` factorization of a symmetric positive definite matrix with
/// *branch-induced sparsity* (Featherstone 2005): the joint-space mass
/// matrix of a tree, whose entry `(i, j)` is zero unless one of the two
/// coordinates is an ancestor of the other in the tree of coordinates
/// (`parent[k] < k`). Factoring from the leaves creates no fill, so only
/// those entries are touched: O(n d²) for depth `d`, against O(n³) dense.
///
/// The matrix is column-major `n × n`; only its lower triangle's entries
/// `(k, i)` with `i` an ancestor of (or equal to) `k` are read and written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BranchFactor {
    parent: Vec<usize>,
}

/// No parent, in [`BranchFactor`]'s parent array.
const ROOT: usize = usize::MAX;

impl BranchFactor {
    /// The factorization for coordinates whose parents are `parent`
    /// (`None` for a root; every parent smaller than its child).
    ///
    /// # Panics
    /// If a parent is not smaller than its child.
    pub fn new(parent: &[Option<usize>]) -> Self {
        for (k, p) in parent.iter().enumerate() {
            assert!(p.is_none_or(|p| p < k), "coordinate {k}: parent {p:?} is not before it");
        }
        Self { parent: parent.iter().map(|p| p.unwrap_or(ROOT)).collect() }
    }

    /// The system size.
    pub fn len(&self) -> usize {
        self.parent.len()
    }

    /// True for the empty system.
    pub fn is_empty(&self) -> bool {
        self.parent.is_empty()
    }

    /// Factors `h = Lᵀ D L` in place: `D` on the diagonal, the unit lower
    /// `L`'s entries `(k, i)` below it (Featherstone's LTDL).
    ///
    /// # Errors
    /// At the first pivot that is not positive.
    pub fn factor(&self, h: &mut [f64]) -> Result<(), SingularMatrix> {
        let n = self.parent.len();
        assert_eq!(h.len(), n * n, "matrix storage");
        for k in (0..n).rev() {
            let d = h[k * n + k];
            if d.is_nan() || d <= 0.0 {
                std::hint::cold_path();
                return Err(SingularMatrix { pivot: k });
            }
            let mut i = self.parent[k];
            while i != ROOT {
                let a = h[i * n + k] / d;
                let mut j = i;
                while j != ROOT {
                    h[j * n + i] -= a * h[j * n + k];
                    j = self.parent[j];
                }
                h[i * n + k] = a;
                i = self.parent[i];
            }
        }
        Ok(())
    }

    /// Solves `h x = b` in place with the factors of [`factor`](Self::factor).
    pub fn solve(&self, h: &[f64], b: &mut [f64]) {
        let n = self.parent.len();
        // Lᵀ y = b, leaves first.
        for i in (0..n).rev() {
            let mut j = self.parent[i];
            while j != ROOT {
                b[j] -= h[j * n + i] * b[i];
                j = self.parent[j];
            }
        }
        for i in 0..n {
            b[i] /= h[i * n + i];
        }
        // L x = z, roots first.
        for i in 0..n {
            let mut j = self.parent[i];
            while j != ROOT {
                b[i] -= h[j * n + i] * b[j];
                j = self.parent[j];
            }
        }
    }
}

impl BranchFactor {
    /// Factors a general (unsymmetric) `a` of the same pattern in place,
    /// from the leaves without pivoting: eliminating coordinate `k` once
    /// its descendants are updates only the entries among its ancestors,
    /// which are in the pattern, so again no fill and O(n d²). `L`'s
    /// multipliers go into `k`'s column above the diagonal (rows of its
    /// ancestors), `U` stays in `k`'s row; the diagonal holds the pivots.
    /// An equilibrium's stiffness on a tree has this pattern
    /// (`vehsim-model`).
    ///
    /// # Errors
    /// At the first pivot of magnitude `smallest_pivot` or below (or not a
    /// number): without pivoting, the caller's dense LU should take it.
    pub fn factor_unsymmetric(
        &self,
        a: &mut [f64],
        smallest_pivot: f64,
    ) -> Result<(), SingularMatrix> {
        let n = self.parent.len();
        assert_eq!(a.len(), n * n, "matrix storage");
        for k in (0..n).rev() {
            let d = a[k * n + k];
            if d.is_nan() || d.abs() <= smallest_pivot {
                std::hint::cold_path();
                return Err(SingularMatrix { pivot: k });
            }
            for i in self.ancestors(k) {
                let l = a[k * n + i] / d;
                a[k * n + i] = l;
                for j in self.ancestors(k) {
                    a[j * n + i] -= l * a[j * n + k];
                }
            }
        }
        Ok(())
    }

    /// Solves `a x = b` in place with the factors of
    /// [`factor_unsymmetric`](Self::factor_unsymmetric).
    pub fn solve_unsymmetric(&self, a: &[f64], b: &mut [f64]) {
        let n = self.parent.len();
        // The multipliers, leaves first.
        for k in (0..n).rev() {
            for i in self.ancestors(k) {
                b[i] -= a[k * n + i] * b[k];
            }
        }
        // U, roots first.
        for k in 0..n {
            let known: f64 = self.ancestors(k).map(|j| a[j * n + k] * b[j]).sum();
            b[k] = (b[k] - known) / a[k * n + k];
        }
    }

    /// The ancestors of coordinate `k`, nearest first.
    fn ancestors(&self, k: usize) -> impl Iterator<Item = usize> + '_ {
        let up = move |j: usize| (j != ROOT).then_some(j);
        std::iter::successors(up(self.parent[k]), move |&j| up(self.parent[j]))
    }
}

impl std::fmt::Debug for SpdSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpdSolver").field("n", &self.n).field("faer", &self.faer.is_some()).finish()
    }
}

impl Clone for SpdSolver {
    fn clone(&self) -> Self {
        Self::new(self.n)
    }
}

/// Solves general square systems of one size by LU with partial pivoting,
/// allocation-free after construction: this crate's loops below
/// [`FAER_FROM`] unknowns, faer's blocked LU from there on.
pub struct LuSolver {
    n: usize,
    pivots: Vec<usize>,
    faer: Option<(MemBuffer, Vec<usize>, Vec<usize>)>,
}

impl LuSolver {
    /// A solver for `n × n` systems.
    pub fn new(n: usize) -> Self {
        let faer = (n >= FAER_FROM).then(|| {
            let req =
                plu::factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default())
                    .or(plu::solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq));
            (MemBuffer::new(req), vec![0; n], vec![0; n])
        });
        Self { n, pivots: vec![0; n], faer }
    }

    /// Factors the column-major `a` in place and overwrites `b` with the
    /// solution of `a x = b`.
    ///
    /// # Errors
    /// When `a` is singular.
    pub fn solve_in_place(&mut self, a: &mut [f64], b: &mut [f64]) -> Result<(), SingularMatrix> {
        let n = self.n;
        match &mut self.faer {
            None => {
                lu_in_place(a, n, &mut self.pivots)?;
                lu_solve(a, n, &self.pivots, b);
            }
            Some((buffer, perm, perm_inv)) => {
                let stack = MemStack::new(buffer);
                let mut m = MatMut::from_column_major_slice_mut(a, n, n);
                let (_, p) = plu::factor::lu_in_place(
                    m.as_mut(),
                    perm,
                    perm_inv,
                    Par::Seq,
                    stack,
                    Default::default(),
                );
                let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
                plu::solve::solve_in_place(m.as_ref(), m.as_ref(), p, rhs, Par::Seq, stack);
            }
        }
        if b.iter().all(|x| x.is_finite()) { Ok(()) } else { Err(SingularMatrix { pivot: n }) }
    }
}

impl std::fmt::Debug for LuSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LuSolver").field("n", &self.n).field("faer", &self.faer.is_some()).finish()
    }
}

impl Clone for LuSolver {
    fn clone(&self) -> Self {
        Self::new(self.n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A random SPD matrix `BᵀB + I` and a random general matrix, column-major.
    fn matrices(n: usize, seed: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let b: Vec<f64> =
            (0..n * n).map(|k| seed[k % seed.len()] + 0.01 * (k as f64).sin()).collect();
        let mut spd = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                spd[j * n + i] = (0..n).map(|k| b[i * n + k] * b[j * n + k]).sum::<f64>()
                    + if i == j { 1.0 } else { 0.0 };
            }
        }
        (spd, b)
    }

    fn residual(a: &[f64], n: usize, x: &[f64], rhs: &[f64]) -> f64 {
        (0..n)
            .map(|i| ((0..n).map(|j| a[j * n + i] * x[j]).sum::<f64>() - rhs[i]).abs())
            .fold(0.0, f64::max)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn solvers_solve_small_and_large(n in prop_oneof![1usize..12, Just(FAER_FROM), Just(FAER_FROM + 7)],
                                         seed in prop::collection::vec(-1.0..1.0f64, 16)) {
            let (spd, general) = matrices(n, &seed);
            let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos()).collect();
            let (mut a, mut x) = (spd.clone(), rhs.clone());
            SpdSolver::new(n).solve_in_place(&mut a, &mut x).unwrap();
            prop_assert!(residual(&spd, n, &x, &rhs) < 1e-9 * (1.0 + n as f64));
            let general: Vec<f64> = general.iter().zip(&spd).map(|(g, s)| g + s).collect();
            let (mut a, mut x) = (general.clone(), rhs.clone());
            LuSolver::new(n).solve_in_place(&mut a, &mut x).unwrap();
            prop_assert!(residual(&general, n, &x, &rhs) < 1e-9 * (1.0 + n as f64));
        }
    }

    /// A random SPD matrix with branch-induced sparsity: `Σ Jᵀ J` over the
    /// paths of a random tree, plus the identity.
    fn branch_matrix(parent: &[Option<usize>], seed: &[f64]) -> Vec<f64> {
        let n = parent.len();
        let mut h = vec![0.0; n * n];
        for leaf in 0..n {
            let mut path = vec![leaf];
            while let Some(p) = parent[*path.last().unwrap()] {
                path.push(p);
            }
            for &a in &path {
                for &b in &path {
                    h[b * n + a] += seed[(a * 7 + b * 3 + leaf) % seed.len()]
                        * seed[(b * 7 + a * 3 + leaf) % seed.len()]
                        + 0.1;
                }
            }
        }
        for i in 0..n {
            for j in 0..i {
                let v = 0.5 * (h[j * n + i] + h[i * n + j]);
                h[j * n + i] = v;
                h[i * n + j] = v;
            }
            h[i * n + i] += n as f64;
        }
        h
    }

    /// Random forests of up to `n` coordinates, as parent arrays (each
    /// parent before its child).
    fn forest(n: usize) -> impl Strategy<Value = Vec<Option<usize>>> {
        prop::collection::vec((any::<prop::sample::Index>(), any::<bool>()), 1..n).prop_map(
            |picks| {
                picks
                    .iter()
                    .enumerate()
                    .map(|(k, (i, root))| if k == 0 || *root { None } else { Some(i.index(k)) })
                    .collect()
            },
        )
    }

    proptest! {
        #[test]
        fn branch_factor_solves_tree_sparse_systems(
            parent in forest(30),
            seed in prop::collection::vec(-1.0..1.0f64, 16),
        ) {
            let n = parent.len();
            let h = branch_matrix(&parent, &seed);
            let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
            let f = BranchFactor::new(&parent);
            let (mut a, mut x) = (h.clone(), rhs.clone());
            f.factor(&mut a).unwrap();
            f.solve(&a, &mut x);
            prop_assert!(residual(&h, n, &x, &rhs) < 1e-9 * (1.0 + n as f64));
        }

        /// The unsymmetric factorization of the same pattern: the branch
        /// matrix with each pattern entry above the diagonal scaled apart
        /// from its mirror (the diagonal stays dominant).
        #[test]
        fn unsymmetric_branch_factor_solves_tree_sparse_systems(
            parent in forest(30),
            seed in prop::collection::vec(-1.0..1.0f64, 16),
        ) {
            let n = parent.len();
            let mut h = branch_matrix(&parent, &seed);
            for c in 0..n {
                for r in 0..c {
                    h[c * n + r] *= 1.0 + seed[(r + 5 * c) % seed.len()];
                }
            }
            let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
            let f = BranchFactor::new(&parent);
            let (mut a, mut x) = (h.clone(), rhs.clone());
            f.factor_unsymmetric(&mut a, 0.0).unwrap();
            f.solve_unsymmetric(&a, &mut x);
            prop_assert!(residual(&h, n, &x, &rhs) < 1e-9 * (1.0 + n as f64));
        }
    }

    #[test]
    fn singular_and_indefinite_matrices_are_errors() {
        let mut a = [1.0, 2.0, 2.0, 1.0]; // eigenvalues 3 and -1
        assert_eq!(
            SpdSolver::new(2).solve_in_place(&mut a, &mut [1.0, 1.0]),
            Err(SingularMatrix { pivot: 1 })
        );
        let mut a = [1.0, 2.0, 2.0, 4.0];
        assert!(LuSolver::new(2).solve_in_place(&mut a, &mut [1.0, 1.0]).is_err());
        // An indefinite but regular matrix is fine for LU: [0 1; 1 0].
        let mut a = [0.0, 1.0, 1.0, 0.0];
        let mut b = [2.0, 3.0];
        LuSolver::new(2).solve_in_place(&mut a, &mut b).unwrap();
        assert_eq!(b, [3.0, 2.0]);
    }
}
