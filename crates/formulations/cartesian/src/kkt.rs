//! The mixed system of the paper's Eq. (2),
//!
//! ```text
//! [ M    Φ_Qᵀ ] [ Q̈ ]   [ f ]
//! [ Φ_Q  0    ] [ μ ] = [ γ ]        (μ = -λ)
//! ```
//!
//! solved two ways: [`Kkt::Dense`] assembles the whole matrix and factors
//! it by LU (the paper's way: 13 × 13 for its vehicle), [`Kkt::Tree`]
//! exploits its structure. Bodies and joints of a tree form a tree of
//! blocks (body, its joint, the parent body, ...): eliminated from the
//! leaves, the block LDLᵀ has no fill (Baraff 1996, "Linear-time dynamics
//! using Lagrange multipliers"), so the solve is O(n) in body blocks of
//! `B × B` and joint blocks of `J × J`, and `M` being diagonal makes the
//! leaf blocks trivial. Planar bodies have `B = 3` coordinates and planar
//! joints `J = 2` constraints; in 3-D `B = 6` velocities (`ṙ`, `ω'`) and
//! `J = 5` constraints. For the paper's vehicle it eliminates the wheels
//! and their joints by Schur complements and leaves the chassis' 3 × 3
//! system.

use nalgebra::{Cholesky, Matrix2, Matrix3, Matrix6, SMatrix, SVector};
use vehsim_linalg::{LuSolver, spd_inverse};

/// How Eq. (2) is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KktSolver {
    /// The structure-exploiting block LDLᵀ over the tree: O(n).
    #[default]
    Tree,
    /// The whole augmented matrix by LU with partial pivoting (the paper).
    Dense,
}

/// The inverse of a block the tree factorization pivots on: a body's
/// Schur complement (symmetric positive definite) or a joint's
/// (symmetric negative definite); `None` when singular.
pub(crate) trait Invert: Sized {
    fn invert(&self) -> Option<Self>;
}

/// The planar blocks by nalgebra's closed-form inverses.
impl Invert for Matrix2<f64> {
    #[inline]
    fn invert(&self) -> Option<Self> {
        self.try_inverse()
    }
}

impl Invert for Matrix3<f64> {
    #[inline]
    fn invert(&self) -> Option<Self> {
        self.try_inverse()
    }
}

/// A spatial body's Schur complement, by Cholesky.
impl Invert for Matrix6<f64> {
    #[inline]
    fn invert(&self) -> Option<Self> {
        Cholesky::new(*self).map(|c| c.inverse())
    }
}

/// A spatial joint's block `-H D⁻¹ Hᵀ` (negative definite), by the
/// `L D Lᵀ` of its negative ([`spd_inverse`]: five divisions, where
/// nalgebra's Cholesky inverse takes five square roots and 60 divisions).
impl Invert for SMatrix<f64, 5, 5> {
    #[inline]
    fn invert(&self) -> Option<Self> {
        spd_inverse(&-*self).map(|inverse| -inverse)
    }
}

/// The system's blocks: the mass diagonal per body (`B` entries), and per
/// joint `i` (joining body `i` to its parent, `J` constraint rows)
/// `∂Φ_i/∂Q_parent` and `∂Φ_i/∂Q_i`.
#[derive(Debug, Clone)]
pub(crate) struct Blocks<const B: usize, const J: usize> {
    pub(crate) parent: Vec<usize>,
    pub(crate) mass: Vec<SVector<f64, B>>,
    pub(crate) d_parent: Vec<SMatrix<f64, J, B>>,
    pub(crate) d_child: Vec<SMatrix<f64, J, B>>,
}

/// A solver of Eq. (2) with its workspace.
#[derive(Debug, Clone)]
pub(crate) enum Kkt<const B: usize, const J: usize> {
    Tree(TreeFactor<B, J>),
    Dense(DenseFactor<B, J>),
}

impl<const B: usize, const J: usize> Kkt<B, J>
where
    SMatrix<f64, B, B>: Invert,
    SMatrix<f64, J, J>: Invert,
{
    /// The solver's workspace for the system of `blocks` (its tree and
    /// masses; the Jacobian blocks are read at each solve).
    pub(crate) fn new(solver: KktSolver, blocks: &Blocks<B, J>) -> Self {
        match solver {
            KktSolver::Tree => Self::Tree(TreeFactor::new(blocks)),
            KktSolver::Dense => Self::Dense(DenseFactor::new(blocks.mass.len())),
        }
    }

    /// Solves for `x = (Q̈ per body, μ per joint)` in place of the
    /// right-hand side `(f per body, γ per joint)` (`joint[0]` unused).
    /// Returns `false` when the system is singular.
    pub(crate) fn solve(
        &mut self,
        b: &Blocks<B, J>,
        body: &mut [SVector<f64, B>],
        joint: &mut [SVector<f64, J>],
    ) -> bool {
        if let Self::Tree(t) = self
            && !t.factor(b)
        {
            return false;
        }
        self.solve_again(b, body, joint)
    }

    /// As [`solve`](Self::solve) for another right-hand side of the system
    /// the last successful `solve` factored (the same `b`): the tree
    /// solver reuses its factor, the dense one factors again.
    pub(crate) fn solve_again(
        &mut self,
        b: &Blocks<B, J>,
        body: &mut [SVector<f64, B>],
        joint: &mut [SVector<f64, J>],
    ) -> bool {
        match self {
            Self::Tree(t) => {
                t.solve(b, body, joint);
                true
            }
            Self::Dense(d) => d.solve(b, body, joint),
        }
    }
}

/// The block LDLᵀ over the tree of bodies and joints.
///
/// A massless body (a link of a joint of several coordinates) has a
/// singular Schur complement `S` of its own: its child joint leaves it
/// free in the direction that joint allows. It is pivoted together with
/// its parent joint, whose rows `H` block that direction, through the
/// equivalent system with `S_ρ = S + ρ HᵀH` (positive definite): for the
/// pair's block `K = [S Hᵀ; H 0]` and right-hand side `(f, g)`,
///
/// ```text
/// μ = D⁻¹ (g − H S_ρ⁻¹ f) + ρ g,    x = S_ρ⁻¹ (f − Hᵀ (μ − ρ g)),
/// D = −H S_ρ⁻¹ Hᵀ,                  (K⁻¹)_μμ = D⁻¹ + ρ 1,
/// ```
///
/// exactly (any ρ > 0; chosen to balance the two terms' scales): the
/// ordinary body-then-joint steps on `S_ρ`, with `ρ g` added to the
/// multipliers. The tree keeps its O(n) factorization with massless links.
#[derive(Debug, Clone)]
pub(crate) struct TreeFactor<const B: usize, const J: usize> {
    body_schur: Vec<SMatrix<f64, B, B>>,
    /// `D_b⁻¹`; constant, `M_b⁻¹`, for a leaf body (no child joints: its
    /// Schur complement is its diagonal mass).
    body_inv: Vec<SMatrix<f64, B, B>>,
    leaf: Vec<bool>,
    /// `D_b⁻¹ H_{b,joint}` of body `i` toward its joint.
    body_link: Vec<SMatrix<f64, B, J>>,
    joint_inv: Vec<SMatrix<f64, J, J>>,
    /// `D_j⁻¹ H_{joint,parent}` of joint `i` toward the parent body.
    joint_link: Vec<SMatrix<f64, J, B>>,
    /// Whether each body is massless (pivoted with its parent joint), and
    /// each one's `ρ` of the last factorization (0 for the others).
    massless: Vec<bool>,
    /// Whether any body is (a tree without links takes the plain steps).
    links: bool,
    rho: Vec<f64>,
    /// The merged pivots' `g` (the joint's right-hand side as the solve
    /// reaches it), for their `ρ g` terms.
    held: Vec<SVector<f64, J>>,
}

impl<const B: usize, const J: usize> TreeFactor<B, J>
where
    SMatrix<f64, B, B>: Invert,
    SMatrix<f64, J, J>: Invert,
{
    fn new(b: &Blocks<B, J>) -> Self {
        let n = b.mass.len();
        let mut leaf = vec![true; n];
        for &p in b.parent.iter().skip(1) {
            leaf[p] = false;
        }
        let massless: Vec<bool> =
            (0..n).map(|i| i > 0 && b.mass[i].iter().all(|m| *m == 0.0)).collect();
        Self {
            body_schur: vec![SMatrix::zeros(); n],
            body_inv: b
                .mass
                .iter()
                .map(|m| SMatrix::from_diagonal(&m.map(|x| if x == 0.0 { 0.0 } else { 1.0 / x })))
                .collect(),
            leaf,
            body_link: vec![SMatrix::zeros(); n],
            joint_inv: vec![SMatrix::zeros(); n],
            joint_link: vec![SMatrix::zeros(); n],
            links: massless.iter().any(|m| *m),
            massless,
            rho: vec![0.0; n],
            held: vec![SVector::zeros(); n],
        }
    }

    /// Factors leaves first: body `i` (its child joints done), then joint `i`.
    #[inline]
    fn factor(&mut self, b: &Blocks<B, J>) -> bool {
        if self.links { self.factor_linked(b) } else { self.factor_with::<false>(b) }
    }

    /// The factorization with massless links, out of line: the tree
    /// without them keeps its own code as it was.
    #[inline(never)]
    fn factor_linked(&mut self, b: &Blocks<B, J>) -> bool {
        self.factor_with::<true>(b)
    }

    /// [`factor`](Self::factor), compiled once for trees with massless
    /// links (`LINKS`) and once without, which then carries none of their
    /// steps.
    #[inline(always)]
    fn factor_with<const LINKS: bool>(&mut self, b: &Blocks<B, J>) -> bool {
        let n = b.mass.len();
        for (s, m) in self.body_schur.iter_mut().zip(&b.mass) {
            *s = SMatrix::from_diagonal(m);
        }
        for i in (1..n).rev() {
            let merged = LINKS && self.massless[i];
            if merged {
                // S_ρ = S + ρ HᵀH, ρ balancing the traces of the two.
                let h = &b.d_child[i];
                let hth = h.transpose() * h;
                let rho = self.body_schur[i].trace() / hth.trace();
                if !(rho.is_finite() && rho > 0.0) {
                    return false;
                }
                self.rho[i] = rho;
                self.body_schur[i] += hth * rho;
            }
            if self.leaf[i] && !merged {
                // D_b = M_b: its inverse is the constant diagonal, so
                // D_b⁻¹ H_{b,j} scales the rows of H_{b,j}.
                let (inv, h) = (&self.body_inv[i], b.d_child[i].transpose());
                self.body_link[i] = SMatrix::from_fn(|r, c| inv[(r, r)] * h[(r, c)]);
            } else {
                // (With links, by LU: the tree's own Cholesky then keeps one
                // call site and stays inlined there.)
                let inv = if LINKS {
                    self.body_schur[i].try_inverse()
                } else {
                    self.body_schur[i].invert()
                };
                let Some(inv) = inv else { return false };
                self.body_inv[i] = inv;
                self.body_link[i] = inv * b.d_child[i].transpose();
            }
            // D_joint = 0 - H_{b,j}ᵀ D_b⁻¹ H_{b,j}
            let d_joint = -(b.d_child[i] * self.body_link[i]);
            let jinv = if LINKS { d_joint.try_inverse() } else { d_joint.invert() };
            let Some(jinv) = jinv else { return false };
            self.joint_inv[i] = jinv;
            self.joint_link[i] = jinv * b.d_parent[i];
            let p = b.parent[i];
            self.body_schur[p] -= b.d_parent[i].transpose() * self.joint_link[i];
            if merged {
                // (K⁻¹)_μμ = D⁻¹ + ρ 1.
                let hp = &b.d_parent[i];
                self.body_schur[p] -= hp.transpose() * hp * self.rho[i];
            }
        }
        match self.body_schur[0].invert() {
            Some(inv) => {
                self.body_inv[0] = inv;
                true
            }
            None => false,
        }
    }

    #[inline]
    fn solve(
        &mut self,
        b: &Blocks<B, J>,
        body: &mut [SVector<f64, B>],
        joint: &mut [SVector<f64, J>],
    ) {
        if self.links {
            self.solve_linked(b, body, joint);
        } else {
            self.solve_with::<false>(b, body, joint);
        }
    }

    /// The solve with massless links, out of line.
    #[inline(never)]
    fn solve_linked(
        &mut self,
        b: &Blocks<B, J>,
        body: &mut [SVector<f64, B>],
        joint: &mut [SVector<f64, J>],
    ) {
        self.solve_with::<true>(b, body, joint);
    }

    /// [`solve`](Self::solve), compiled with and without massless links.
    #[inline(always)]
    fn solve_with<const LINKS: bool>(
        &mut self,
        b: &Blocks<B, J>,
        body: &mut [SVector<f64, B>],
        joint: &mut [SVector<f64, J>],
    ) {
        let n = b.mass.len();
        // Forward (leaves first): subtract what the children pass up.
        for i in (1..n).rev() {
            let rho = if LINKS { self.rho[i] } else { 0.0 };
            if LINKS && rho > 0.0 {
                // The merged pivot: the parent sees (K⁻¹ r)_μ = D⁻¹ g̃ + ρ g.
                self.held[i] = joint[i];
            }
            joint[i] -= self.body_link[i].transpose() * body[i];
            let mut up = self.joint_link[i].transpose() * joint[i];
            if LINKS && rho > 0.0 {
                up += b.d_parent[i].transpose() * self.held[i] * rho;
            }
            body[b.parent[i]] -= up;
        }
        // Diagonal.
        for (x, inv) in body.iter_mut().zip(&self.body_inv) {
            *x = inv * *x;
        }
        for (x, inv) in joint.iter_mut().zip(&self.joint_inv).skip(1) {
            *x = inv * *x;
        }
        // Backward (root first).
        for i in 1..n {
            let p = b.parent[i];
            joint[i] -= self.joint_link[i] * body[p];
            body[i] -= self.body_link[i] * joint[i];
            if LINKS && self.rho[i] > 0.0 {
                let rho = self.rho[i];
                // μ = μ' + ρ (g − H_p x_p).
                joint[i] += (self.held[i] - b.d_parent[i] * body[p]) * rho;
            }
        }
    }
}

/// The whole augmented matrix, factored by LU.
#[derive(Debug, Clone)]
pub(crate) struct DenseFactor<const B: usize, const J: usize> {
    n: usize,
    matrix: Vec<f64>,
    rhs: Vec<f64>,
    lu: LuSolver,
}

impl<const B: usize, const J: usize> DenseFactor<B, J> {
    fn new(bodies: usize) -> Self {
        let n = B * bodies + J * (bodies - 1);
        Self { n, matrix: vec![0.0; n * n], rhs: vec![0.0; n], lu: LuSolver::new(n) }
    }

    fn solve(
        &mut self,
        b: &Blocks<B, J>,
        body: &mut [SVector<f64, B>],
        joint: &mut [SVector<f64, J>],
    ) -> bool {
        let (n, bodies) = (self.n, b.mass.len());
        let row_of_joint = |i: usize| B * bodies + J * (i - 1);
        self.matrix.fill(0.0);
        let set = |r: usize, c: usize, v: f64, m: &mut Vec<f64>| m[c * n + r] = v;
        for (i, m) in b.mass.iter().enumerate() {
            for k in 0..B {
                set(B * i + k, B * i + k, m[k], &mut self.matrix);
            }
        }
        for i in 1..bodies {
            let jr = row_of_joint(i);
            for (blk, body_index) in [(&b.d_parent[i], b.parent[i]), (&b.d_child[i], i)] {
                for r in 0..J {
                    for k in 0..B {
                        let v = blk[(r, k)];
                        set(jr + r, B * body_index + k, v, &mut self.matrix);
                        set(B * body_index + k, jr + r, v, &mut self.matrix);
                    }
                }
            }
        }
        for (i, f) in body.iter().enumerate() {
            self.rhs[B * i..B * i + B].copy_from_slice(f.as_slice());
        }
        for (i, g) in joint.iter().enumerate().skip(1) {
            let jr = row_of_joint(i);
            self.rhs[jr..jr + J].copy_from_slice(g.as_slice());
        }
        if self.lu.solve_in_place(&mut self.matrix, &mut self.rhs).is_err() {
            return false;
        }
        for (i, x) in body.iter_mut().enumerate() {
            *x = SVector::from_column_slice(&self.rhs[B * i..B * i + B]);
        }
        for (i, x) in joint.iter_mut().enumerate().skip(1) {
            let jr = row_of_joint(i);
            *x = SVector::from_column_slice(&self.rhs[jr..jr + J]);
        }
        true
    }
}
