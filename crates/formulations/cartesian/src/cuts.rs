//! The cut constraints of a model with loops, and a basebody held to the
//! ground, as more rows of the Cartesian method's `Φ(Q) = 0`
//! (`docs/loops.md`).
//!
//! The tree's joints stay in the structured solve of Eq. (2); the cut rows
//! `C` join it by the Schur complement over that solve. With `K⁻¹ f` the
//! accelerations Eq. (2) gives for body forces `f` and no joint
//! right-hand side (the tree's constrained inverse):
//!
//! ```text
//! Y = K⁻¹ Cᵀ,   (C Y) μ = C x − t,   x ← x − Y μ
//! ```
//!
//! takes the tree's solution `x` to one that also meets `C x = t`: the
//! accelerations (`t = γ_C`), a projection's mass-weighted displacement
//! (`t = −Φ_C`) and its velocities (`t = 0`). `C Y` is factored by
//! Cholesky with diagonal pivoting, so redundant cut rows carry no
//! multiplier.

use nalgebra::{DMatrix, SMatrix, SVector};
use vehsim_linalg::{pivoted_cholesky_in_place, pivoted_cholesky_solve};
use vehsim_model::Model;

use crate::algebra::{Algebra, Joint};
use crate::formulation::Stabilization;
use crate::kkt::{Blocks, Kkt};

/// The relative pivot below which a cut row counts as dependent.
const RANK_TOLERANCE: f64 = 1e-10;

/// The cut rows of one model, with their workspace.
#[derive(Debug, Clone)]
pub(crate) struct Cuts<L, const B: usize, const J: usize> {
    /// Each cut as a joint between its two bodies (`parent` = body A).
    joints: Vec<Joint<L>>,
    /// Rows that hold the basebody: `B`, or 0.
    held: usize,
    d_a: Vec<SMatrix<f64, J, B>>,
    d_b: Vec<SMatrix<f64, J, B>>,
    /// The right-hand side `t` of the rows (γ, −Φ or 0), then `μ`.
    target: Vec<f64>,
    /// `Φ` and `Φ̇` of the rows at the last [`evaluate`](Self::evaluate).
    phi: Vec<f64>,
    phi_dot: Vec<f64>,
    /// `Y`, a column of `B n` per row.
    y: DMatrix<f64>,
    schur: DMatrix<f64>,
    perm: Vec<usize>,
    work: Vec<f64>,
    body: Vec<SVector<f64, B>>,
    joint: Vec<SVector<f64, J>>,
}

impl<L: Copy, const B: usize, const J: usize> Cuts<L, B, J> {
    /// The cut rows of `model`, each cut's geometry by `local(a, point_a,
    /// b, point_b)` (bodies and points at the reference configuration,
    /// global); `None` for a tree with a free basebody.
    pub(crate) fn new(
        model: &Model,
        mut local: impl FnMut(usize, &nalgebra::Vector3<f64>, usize, &nalgebra::Vector3<f64>) -> L,
    ) -> Option<Self> {
        let loops = model.loops();
        if loops.is_empty() {
            return None;
        }
        let tree = model.tree();
        let frames = tree.reference_frames();
        let closure = loops.closure();
        // A ground point is a point of the held basebody, which sits at the
        // origin unrotated.
        let at = |a: &vehsim_kinematics::Attachment| match a.body {
            Some(i) => (i, frames[i].transform_point(&a.point)),
            None => (0, a.point),
        };
        let joints: Vec<Joint<L>> = closure
            .cuts()
            .iter()
            .map(|c| {
                let ((a, pa), (b, pb)) = (at(&c.a), at(&c.b));
                Joint {
                    kind: vehsim_kinematics::JointKind::Revolute,
                    parent: a,
                    child: b,
                    local: local(a, &pa, b, &pb),
                }
            })
            .collect();
        let held = if closure.held_rows() > 0 { B } else { 0 };
        let m = held + J * joints.len();
        let n = tree.len();
        Some(Self {
            d_a: vec![SMatrix::zeros(); joints.len()],
            d_b: vec![SMatrix::zeros(); joints.len()],
            joints,
            held,
            target: vec![0.0; m],
            phi: vec![0.0; m],
            phi_dot: vec![0.0; m],
            y: DMatrix::zeros(B * n, m),
            schur: DMatrix::zeros(m, m),
            perm: vec![0; m],
            work: vec![0.0; m],
            body: vec![SVector::zeros(); n],
            joint: vec![SVector::zeros(); n],
        })
    }

    /// The number of rows.
    fn rows(&self) -> usize {
        self.target.len()
    }

    /// The rows at the poses of `Q, Q̇` (`q0`, `qd0` the basebody's), their
    /// acceleration right-hand side `γ` into the target (stabilized as
    /// Eq. (2)'s tree rows are); returns the largest `|Φ|` and `|Φ̇|`.
    pub(crate) fn evaluate<A: Algebra<B, J, Local = L>>(
        &mut self,
        poses: &[A::Pose],
        q0: &[f64],
        qd0: &[f64],
        stabilization: Stabilization,
    ) -> (f64, f64) {
        let held = self.held;
        for k in 0..held {
            (self.phi[k], self.phi_dot[k]) = (q0[k], qd0[k]);
            self.target[k] = 0.0;
        }
        for (k, j) in self.joints.iter().enumerate() {
            let rows =
                A::rows(j, &poses[j.parent], &poses[j.child], &mut self.d_a[k], &mut self.d_b[k]);
            for r in 0..J {
                let row = held + J * k + r;
                (self.phi[row], self.phi_dot[row]) = (rows.phi[r], rows.phi_dot[r]);
                self.target[row] = rows.gamma[r];
            }
        }
        if let Stabilization::Baumgarte { alpha, beta } = stabilization {
            for ((t, p), pd) in self.target.iter_mut().zip(&self.phi).zip(&self.phi_dot) {
                *t -= 2.0 * alpha * pd + beta * beta * p;
            }
        }
        (amax(&self.phi), amax(&self.phi_dot))
    }

    /// The largest `|Φ|` and `|Φ̇|` of the rows at poses, without their
    /// Jacobian (a state's diagnostics).
    pub(crate) fn residual<A: Algebra<B, J, Local = L>>(
        &self,
        poses: &[A::Pose],
        q0: &[f64],
        qd0: &[f64],
    ) -> (f64, f64) {
        let (mut phi, mut phi_dot) = (amax(&q0[..self.held]), amax(&qd0[..self.held]));
        for j in &self.joints {
            let (r, r_dot) = A::residual(j, &poses[j.parent], &poses[j.child]);
            phi = phi.max(r);
            phi_dot = phi_dot.max(r_dot);
        }
        (phi, phi_dot)
    }

    /// The target of a projection's displacement, `−Φ`.
    pub(crate) fn target_positions(&mut self) {
        for (t, p) in self.target.iter_mut().zip(&self.phi) {
            *t = -p;
        }
    }

    /// The target of a projection's velocities, `0`.
    pub(crate) fn target_velocities(&mut self) {
        self.target.fill(0.0);
    }

    /// `Cᵀ e_r` into `body` (zeroed first).
    fn row_force(&mut self, r: usize) {
        self.body.iter_mut().for_each(|b| *b = SVector::zeros());
        if r < self.held {
            self.body[0][r] = 1.0;
            return;
        }
        let (k, i) = ((r - self.held) / J, (r - self.held) % J);
        let j = &self.joints[k];
        self.body[j.parent] += self.d_a[k].row(i).transpose();
        self.body[j.child] += self.d_b[k].row(i).transpose();
    }

    /// `C_r x` for `x` given body by body (`B` numbers each).
    fn row_dot(&self, r: usize, x: impl Fn(usize) -> SVector<f64, B>) -> f64 {
        if r < self.held {
            return x(0)[r];
        }
        let (k, i) = ((r - self.held) / J, (r - self.held) % J);
        let j = &self.joints[k];
        self.d_a[k].row(i).transpose().dot(&x(j.parent))
            + self.d_b[k].row(i).transpose().dot(&x(j.child))
    }

    /// Takes the tree's solution `x` (body by body) to one that meets the
    /// rows' target too: `Y = K⁻¹ Cᵀ` by `m` more solves of Eq. (2) with
    /// `kkt`, `(C Y) μ = C x − t`, `x ← x − Y μ`. False when a solve of
    /// Eq. (2) is singular.
    pub(crate) fn correct(
        &mut self,
        kkt: &mut Kkt<B, J>,
        blocks: &Blocks<B, J>,
        x: &mut [SVector<f64, B>],
    ) -> bool
    where
        SMatrix<f64, B, B>: crate::kkt::Invert,
        SMatrix<f64, J, J>: crate::kkt::Invert,
    {
        let m = self.rows();
        for r in 0..m {
            self.row_force(r);
            self.joint.iter_mut().for_each(|j| *j = SVector::zeros());
            if !kkt.solve(blocks, &mut self.body, &mut self.joint) {
                return false;
            }
            for (i, b) in self.body.iter().enumerate() {
                self.y.view_mut((B * i, r), (B, 1)).copy_from(b);
            }
        }
        for s in 0..m {
            for r in 0..m {
                let value = self.row_dot(r, |i| self.y.fixed_view::<B, 1>(B * i, s).into_owned());
                self.schur[(r, s)] = value;
            }
        }
        for r in 0..m {
            let value = self.row_dot(r, |i| x[i]);
            self.target[r] = value - self.target[r];
        }
        let rank =
            pivoted_cholesky_in_place(self.schur.as_mut_slice(), m, &mut self.perm, RANK_TOLERANCE);
        pivoted_cholesky_solve(
            self.schur.as_slice(),
            m,
            &self.perm,
            rank,
            &mut self.target,
            &mut self.work,
        );
        for (i, xi) in x.iter_mut().enumerate() {
            for (r, mu) in self.target.iter().enumerate() {
                *xi -= self.y.fixed_view::<B, 1>(B * i, r) * *mu;
            }
        }
        true
    }
}

fn amax(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}
