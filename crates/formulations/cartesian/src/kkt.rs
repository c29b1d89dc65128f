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
//! using Lagrange multipliers"), so the solve is O(n) in 3 × 3 and 2 × 2
//! blocks, and `M` being diagonal makes the leaf blocks trivial. For the
//! paper's vehicle it eliminates the wheels and their joints by Schur
//! complements and leaves the chassis' 3 × 3 system.

use nalgebra::{Matrix2, Matrix2x3, Matrix3, Matrix3x2, Vector2, Vector3};
use vehsim_linalg::LuSolver;

/// How Eq. (2) is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KktSolver {
    /// The structure-exploiting block LDLᵀ over the tree: O(n).
    #[default]
    Tree,
    /// The whole augmented matrix by LU with partial pivoting (the paper).
    Dense,
}

/// The system's blocks: the mass diagonal per body, and per joint `i`
/// (joining body `i` to its parent) `∂Φ_i/∂Q_parent` and `∂Φ_i/∂Q_i`.
#[derive(Debug, Clone)]
pub(crate) struct Blocks {
    pub(crate) parent: Vec<usize>,
    pub(crate) mass: Vec<Vector3<f64>>,
    pub(crate) d_parent: Vec<Matrix2x3<f64>>,
    pub(crate) d_child: Vec<Matrix2x3<f64>>,
}

/// A solver of Eq. (2) with its workspace.
#[derive(Debug, Clone)]
pub(crate) enum Kkt {
    Tree(TreeFactor),
    Dense(DenseFactor),
}

impl Kkt {
    /// The solver's workspace for the system of `blocks` (its tree and
    /// masses; the Jacobian blocks are read at each solve).
    pub(crate) fn new(solver: KktSolver, blocks: &Blocks) -> Self {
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
        b: &Blocks,
        body: &mut [Vector3<f64>],
        joint: &mut [Vector2<f64>],
    ) -> bool {
        match self {
            Self::Tree(t) => {
                t.factor(b) && {
                    t.solve(b, body, joint);
                    true
                }
            }
            Self::Dense(d) => d.solve(b, body, joint),
        }
    }
}

/// The block LDLᵀ over the tree of bodies and joints.
#[derive(Debug, Clone)]
pub(crate) struct TreeFactor {
    body_schur: Vec<Matrix3<f64>>,
    /// `D_b⁻¹`; constant, `M_b⁻¹`, for a leaf body (no child joints: its
    /// Schur complement is its diagonal mass).
    body_inv: Vec<Matrix3<f64>>,
    leaf: Vec<bool>,
    /// `D_b⁻¹ H_{b,joint}` of body `i` toward its joint.
    body_link: Vec<Matrix3x2<f64>>,
    joint_inv: Vec<Matrix2<f64>>,
    /// `D_j⁻¹ H_{joint,parent}` of joint `i` toward the parent body.
    joint_link: Vec<Matrix2x3<f64>>,
}

impl TreeFactor {
    fn new(b: &Blocks) -> Self {
        let n = b.mass.len();
        let mut leaf = vec![true; n];
        for &p in b.parent.iter().skip(1) {
            leaf[p] = false;
        }
        Self {
            body_schur: vec![Matrix3::zeros(); n],
            body_inv: b.mass.iter().map(|m| Matrix3::from_diagonal(&m.map(|x| 1.0 / x))).collect(),
            leaf,
            body_link: vec![Matrix3x2::zeros(); n],
            joint_inv: vec![Matrix2::zeros(); n],
            joint_link: vec![Matrix2x3::zeros(); n],
        }
    }

    /// Factors leaves first: body `i` (its child joints done), then joint `i`.
    fn factor(&mut self, b: &Blocks) -> bool {
        let n = b.mass.len();
        for (s, m) in self.body_schur.iter_mut().zip(&b.mass) {
            *s = Matrix3::from_diagonal(m);
        }
        for i in (1..n).rev() {
            if self.leaf[i] {
                // D_b = M_b: its inverse is the constant diagonal, so
                // D_b⁻¹ H_{b,j} scales the rows of H_{b,j}.
                let (inv, h) = (&self.body_inv[i], b.d_child[i].transpose());
                self.body_link[i] = Matrix3x2::from_fn(|r, c| inv[(r, r)] * h[(r, c)]);
            } else {
                let Some(inv) = self.body_schur[i].try_inverse() else { return false };
                self.body_inv[i] = inv;
                self.body_link[i] = inv * b.d_child[i].transpose();
            }
            // D_joint = 0 - H_{b,j}ᵀ D_b⁻¹ H_{b,j}
            let d_joint = -(b.d_child[i] * self.body_link[i]);
            let Some(jinv) = d_joint.try_inverse() else { return false };
            self.joint_inv[i] = jinv;
            self.joint_link[i] = jinv * b.d_parent[i];
            let p = b.parent[i];
            self.body_schur[p] -= b.d_parent[i].transpose() * self.joint_link[i];
        }
        match self.body_schur[0].try_inverse() {
            Some(inv) => {
                self.body_inv[0] = inv;
                true
            }
            None => false,
        }
    }

    fn solve(&self, b: &Blocks, body: &mut [Vector3<f64>], joint: &mut [Vector2<f64>]) {
        let n = b.mass.len();
        // Forward (leaves first): subtract what the children pass up.
        for i in (1..n).rev() {
            joint[i] -= self.body_link[i].transpose() * body[i];
            let up = self.joint_link[i].transpose() * joint[i];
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
            joint[i] -= self.joint_link[i] * body[b.parent[i]];
            body[i] -= self.body_link[i] * joint[i];
        }
    }
}

/// The whole augmented matrix, factored by LU.
#[derive(Debug, Clone)]
pub(crate) struct DenseFactor {
    n: usize,
    matrix: Vec<f64>,
    rhs: Vec<f64>,
    lu: LuSolver,
}

impl DenseFactor {
    fn new(bodies: usize) -> Self {
        let n = 3 * bodies + 2 * (bodies - 1);
        Self { n, matrix: vec![0.0; n * n], rhs: vec![0.0; n], lu: LuSolver::new(n) }
    }

    fn solve(&mut self, b: &Blocks, body: &mut [Vector3<f64>], joint: &mut [Vector2<f64>]) -> bool {
        let (n, bodies) = (self.n, b.mass.len());
        let row_of_joint = |i: usize| 3 * bodies + 2 * (i - 1);
        self.matrix.fill(0.0);
        let set = |r: usize, c: usize, v: f64, m: &mut Vec<f64>| m[c * n + r] = v;
        for (i, m) in b.mass.iter().enumerate() {
            for k in 0..3 {
                set(3 * i + k, 3 * i + k, m[k], &mut self.matrix);
            }
        }
        for i in 1..bodies {
            let jr = row_of_joint(i);
            for (blk, body_index) in [(&b.d_parent[i], b.parent[i]), (&b.d_child[i], i)] {
                for r in 0..2 {
                    for k in 0..3 {
                        let v = blk[(r, k)];
                        set(jr + r, 3 * body_index + k, v, &mut self.matrix);
                        set(3 * body_index + k, jr + r, v, &mut self.matrix);
                    }
                }
            }
        }
        for (i, f) in body.iter().enumerate() {
            self.rhs[3 * i..3 * i + 3].copy_from_slice(f.as_slice());
        }
        for (i, g) in joint.iter().enumerate().skip(1) {
            let jr = row_of_joint(i);
            self.rhs[jr..jr + 2].copy_from_slice(g.as_slice());
        }
        if self.lu.solve_in_place(&mut self.matrix, &mut self.rhs).is_err() {
            return false;
        }
        for (i, x) in body.iter_mut().enumerate() {
            *x = Vector3::from_column_slice(&self.rhs[3 * i..3 * i + 3]);
        }
        for (i, x) in joint.iter_mut().enumerate().skip(1) {
            let jr = row_of_joint(i);
            *x = Vector2::from_column_slice(&self.rhs[jr..jr + 2]);
        }
        true
    }
}
