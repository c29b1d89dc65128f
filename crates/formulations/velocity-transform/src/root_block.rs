//! The `Lᵀ D L` of a joint-space mass matrix whose basebody block is
//! dense: `TᵀMT` of a tree on a moving basebody.
//!
//! The unknowns are the basebody's `N` velocities (3 in the plane, 6 in
//! 3-D) and the joints'. The
//! joints' coordinates form the tree of the bodies, so the joint-joint
//! block has branch-induced sparsity (an entry `(i, k)` is zero unless one
//! joint is an ancestor of the other, Featherstone 2005), while every joint
//! couples to the whole basebody block. Eliminating the joints from the
//! leaves creates no fill: each pivot `d_k` updates its ancestors' entries,
//! their couplings `c_i` and the basebody block `A` by rank-one terms,
//!
//! ```text
//! H_ij -= H_ik H_jk / d_k,   c_i -= H_ik c_k / d_k,   A -= c_k c_kᵀ / d_k,
//! ```
//!
//! and what is left of `A` is factored once ([`BasebodyFactor`]).

use nalgebra::{DMatrix, SMatrix, SVector};
use vehsim_linalg::BasebodyFactor;

/// The matrix and its factors, in place.
#[derive(Debug, Clone)]
pub(crate) struct RootBlock<const N: usize> {
    /// `A`: the basebody block (the basebody's `N` velocities).
    pub(crate) root: SMatrix<f64, N, N>,
    /// `c_k`: joint `k`'s coupling to the basebody.
    pub(crate) coupling: Vec<SVector<f64, N>>,
    /// Joint `k`'s entries with itself and its ancestors, `H_kk` first:
    /// `entries[k][a]` is with `ancestors[k][a - 1]`.
    pub(crate) entries: Vec<Vec<f64>>,
    /// Each joint's ancestor joints, nearest first.
    ancestors: Vec<Vec<usize>>,
    /// `A`'s factor, by blocks and adjugates ([`BasebodyFactor`]: no
    /// square root).
    factor: Option<BasebodyFactor<N>>,
}

impl<const N: usize> RootBlock<N> {
    /// The system of joints whose parents are `parent` (`None`: on the
    /// basebody; every parent before its child).
    pub(crate) fn new(parent: &[Option<usize>]) -> Self {
        let mut ancestors: Vec<Vec<usize>> = Vec::with_capacity(parent.len());
        for (k, p) in parent.iter().enumerate() {
            assert!(p.is_none_or(|p| p < k), "joint {k}: its parent comes after it");
            let chain = match p {
                Some(p) => std::iter::once(*p).chain(ancestors[*p].iter().copied()).collect(),
                None => Vec::new(),
            };
            ancestors.push(chain);
        }
        Self {
            root: SMatrix::zeros(),
            coupling: vec![SVector::zeros(); parent.len()],
            entries: ancestors.iter().map(|a| vec![0.0; a.len() + 1]).collect(),
            ancestors,
            factor: None,
        }
    }

    /// Each joint's ancestors, nearest first.
    #[cfg(test)]
    fn ancestors(&self, k: usize) -> &[usize] {
        &self.ancestors[k]
    }

    /// The whole symmetric matrix (before [`factor`](Self::factor)), the
    /// basebody's `N` rows and columns first.
    pub(crate) fn to_dense(&self) -> DMatrix<f64> {
        let n = N + self.entries.len();
        let mut m = DMatrix::zeros(n, n);
        m.view_mut((0, 0), (N, N)).copy_from(&self.root);
        for (k, (c, e)) in self.coupling.iter().zip(&self.entries).enumerate() {
            for r in 0..N {
                (m[(N + k, r)], m[(r, N + k)]) = (c[r], c[r]);
            }
            m[(N + k, N + k)] = e[0];
            for (a, &i) in self.ancestors[k].iter().enumerate() {
                (m[(N + k, N + i)], m[(N + i, N + k)]) = (e[a + 1], e[a + 1]);
            }
        }
        m
    }

    /// Sets every entry to zero.
    pub(crate) fn clear(&mut self) {
        self.root.fill(0.0);
        self.coupling.iter_mut().for_each(|c| c.fill(0.0));
        self.entries.iter_mut().for_each(|e| e.fill(0.0));
    }

    /// Factors in place; `false` when a pivot is not positive.
    pub(crate) fn factor(&mut self) -> bool {
        for k in (0..self.entries.len()).rev() {
            let d = self.entries[k][0];
            if d.is_nan() || d <= 0.0 {
                std::hint::cold_path();
                return false;
            }
            let inv = 1.0 / d;
            let c = self.coupling[k];
            self.root -= c * c.transpose() * inv;
            for a in 0..self.ancestors[k].len() {
                let i = self.ancestors[k][a];
                let h_ik = self.entries[k][a + 1];
                // Row i's entries with itself and its ancestors (the
                // ancestors of i are k's beyond i).
                // i's ancestors are k's beyond i: ancestor b of k is i's
                // entry b - a (0: i itself).
                for b in a..self.ancestors[k].len() {
                    let h_jk = self.entries[k][b + 1];
                    self.entries[i][b - a] -= h_ik * h_jk * inv;
                }
                self.coupling[i] -= c * (h_ik * inv);
                self.entries[k][a + 1] = h_ik * inv;
            }
            self.coupling[k] = c * inv;
        }
        self.factor = BasebodyFactor::new(&self.root);
        self.factor.is_some()
    }

    /// Solves in place after [`factor`](Self::factor): `root` holds the
    /// basebody's right-hand side, `joints` the joints'.
    pub(crate) fn solve(&self, root: &mut SVector<f64, N>, joints: &mut [f64]) {
        // Lᵀ y = b, leaves first.
        for k in (0..joints.len()).rev() {
            let bk = joints[k];
            for (a, &i) in self.ancestors[k].iter().enumerate() {
                joints[i] -= self.entries[k][a + 1] * bk;
            }
            *root -= self.coupling[k] * bk;
        }
        for (b, e) in joints.iter_mut().zip(&self.entries) {
            *b /= e[0];
        }
        if let Some(f) = &self.factor {
            *root = f.solve(root);
        }
        // L x = z, roots first.
        for k in 0..joints.len() {
            let mut x = joints[k] - self.coupling[k].dot(root);
            for (a, &i) in self.ancestors[k].iter().enumerate() {
                x -= self.entries[k][a + 1] * joints[i];
            }
            joints[k] = x;
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{DVector, Vector6};

    use super::*;

    /// A random tree-sparse SPD matrix: `Tᵀ T + 1` over the tree's pattern.
    #[test]
    fn solves_tree_sparse_systems() {
        let parent = [None, Some(0), None, Some(1), Some(0), None];
        let nj = parent.len();
        let n = 6 + nj;
        // Each joint's column reaches its subtree's rows; the root's all.
        let mut t = DMatrix::<f64>::zeros(n + 3, n);
        let mut seed = 1u64;
        let mut random = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for r in 0..n + 3 {
            for c in 0..6 {
                t[(r, c)] = random();
            }
        }
        // Row block of joint k: itself and its ancestors.
        for k in 0..nj {
            let mut j = Some(k);
            while let Some(i) = j {
                t[(6 + k, 6 + i)] = random();
                j = parent[i];
            }
        }
        let h = t.transpose() * &t + DMatrix::identity(n, n);
        let b = DVector::from_fn(n, |i, _| (i as f64).sin());
        let expected = h.clone().cholesky().unwrap().solve(&b);
        let mut f = RootBlock::<6>::new(&parent);
        f.root.copy_from(&h.view((0, 0), (6, 6)));
        for k in 0..nj {
            f.coupling[k] = Vector6::from_fn(|r, _| h[(6 + k, r)]);
            f.entries[k][0] = h[(6 + k, 6 + k)];
            for (a, &i) in f.ancestors(k).to_vec().iter().enumerate() {
                f.entries[k][a + 1] = h[(6 + k, 6 + i)];
            }
            // The pattern holds: non-ancestors are zero.
            for i in 0..nj {
                if i != k && !f.ancestors(k).contains(&i) && !f.ancestors(i).contains(&k) {
                    assert_eq!(h[(6 + k, 6 + i)], 0.0);
                }
            }
        }
        assert_eq!(f.to_dense(), h);
        assert!(f.factor());
        let mut root = Vector6::from_fn(|r, _| b[r]);
        let mut joints: Vec<f64> = (0..nj).map(|k| b[6 + k]).collect();
        f.solve(&mut root, &mut joints);
        for r in 0..6 {
            assert!((root[r] - expected[r]).abs() < 1e-12);
        }
        for k in 0..nj {
            assert!((joints[k] - expected[6 + k]).abs() < 1e-12);
        }
    }
}
