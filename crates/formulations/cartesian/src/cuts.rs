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

use nalgebra::{DMatrix, SMatrix, SVector, Vector3};
use vehsim_kinematics::{Attachment, CutConstraint, Side};
use vehsim_linalg::{pivoted_cholesky_in_place, pivoted_cholesky_solve};
use vehsim_model::Model;

use crate::algebra::Algebra;
use crate::formulation::Stabilization;
use crate::kkt::{Blocks, Kkt};

/// The relative pivot below which a cut row counts as dependent.
const RANK_TOLERANCE: f64 = 1e-10;

/// The cut rows of one model, with their workspace; `P` is the algebra's
/// pose.
#[derive(Debug, Clone)]
pub(crate) struct Cuts<P, const B: usize, const J: usize> {
    /// Each cut in the algebra's body axes: its points from the bodies'
    /// mass centres, its directions in the axes of the bodies' poses.
    cuts: Vec<CutConstraint>,
    /// Rows of a coincidence (2 planar, 3 spatial).
    point_rows: usize,
    /// A held basebody's pose at the reference configuration (its rows
    /// are its displacement from it), or `None`.
    held: Option<P>,
    /// Each row's two bodies (`None` for the ground) and its Jacobian
    /// blocks on their velocities.
    bodies: Vec<(Option<usize>, Option<usize>)>,
    d_a: Vec<SVector<f64, B>>,
    d_b: Vec<SVector<f64, B>>,
    /// The right-hand side `t` of the rows (γ, −Φ or 0), then `μ`.
    target: Vec<f64>,
    /// `Φ` and `Φ̇` of the rows at the last [`evaluate`](Self::evaluate).
    phi: Vec<f64>,
    phi_dot: Vec<f64>,
    /// `Y`, a column of `B n` per row, and its part on the tree joints'
    /// multipliers, `J n` per row.
    y: DMatrix<f64>,
    y_joint: DMatrix<f64>,
    schur: DMatrix<f64>,
    perm: Vec<usize>,
    work: Vec<f64>,
    body: Vec<SVector<f64, B>>,
    joint: Vec<SVector<f64, J>>,
}

impl<P: Copy, const B: usize, const J: usize> Cuts<P, B, J> {
    /// The cut rows of `model` in `algebra`'s coordinates; `None` for a
    /// tree with a free basebody.
    pub(crate) fn new<A: Algebra<B, J, Pose = P>>(model: &Model, algebra: &A) -> Option<Self> {
        let loops = model.loops();
        if loops.is_empty() {
            return None;
        }
        let tree = model.tree();
        let frames = tree.reference_frames();
        let closure = loops.closure();
        // An attachment from its body's mass centre in the algebra's
        // axes, and a direction fixed on the body likewise.
        let local = |a: &Attachment| match a.body {
            Some(i) => {
                let centre = frames[i].transform_point(tree.mass_centre(i));
                let p = frames[i].transform_point(&a.point);
                Attachment { body: a.body, point: algebra.local_vector(i, &(p - centre)) }
            }
            None => *a,
        };
        let turn = |body: Option<usize>, d: &Vector3<f64>| match body {
            Some(i) => algebra.local_vector(i, &(frames[i].rotation * d)),
            None => *d,
        };
        let cuts: Vec<CutConstraint> = closure
            .cuts()
            .iter()
            .map(|c| CutConstraint {
                kind: c.kind.turned(|d| turn(c.a.body, d), |d| turn(c.b.body, d)),
                a: local(&c.a),
                b: local(&c.b),
            })
            .collect();
        let held = closure.held_rows();
        let mut bodies = vec![(Some(0), None); held];
        for (k, c) in cuts.iter().enumerate() {
            bodies.extend(std::iter::repeat_n((c.a.body, c.b.body), closure.cut_rows(k)));
        }
        let m = bodies.len();
        let n = tree.len();
        // A held basebody's rows are the identity on its velocities.
        let mut d_a = vec![SVector::zeros(); m];
        for (k, d) in d_a.iter_mut().take(held).enumerate() {
            d[k] = 1.0;
        }
        Some(Self {
            cuts,
            point_rows: closure.point_rows(),
            held: (held > 0).then(|| algebra.reference_pose(model, 0)),
            d_a,
            d_b: vec![SVector::zeros(); m],
            bodies,
            target: vec![0.0; m],
            phi: vec![0.0; m],
            phi_dot: vec![0.0; m],
            y: DMatrix::zeros(B * n, m),
            y_joint: DMatrix::zeros(J * n, m),
            schur: DMatrix::zeros(m, m),
            perm: vec![0; m],
            work: vec![0.0; m],
            body: vec![SVector::zeros(); n],
            joint: vec![SVector::zeros(); n],
        })
    }

    /// The rows that hold the basebody: `B`, or 0.
    fn held_rows(&self) -> usize {
        if self.held.is_some() { B } else { 0 }
    }

    /// The rows at `poses` (`qd0` the basebody's velocities), their
    /// Jacobian blocks, and their acceleration right-hand side `γ` into
    /// the target (stabilized as Eq. (2)'s tree rows are); returns the
    /// largest `|Φ|` and `|Φ̇|`.
    pub(crate) fn evaluate<A: Algebra<B, J, Pose = P>>(
        &mut self,
        poses: &[P],
        qd0: &[f64],
        stabilization: Stabilization,
    ) -> (f64, f64) {
        let held = self.held_rows();
        if let Some(reference) = &self.held {
            let phi = A::held(reference, &poses[0]);
            for k in 0..held {
                (self.phi[k], self.phi_dot[k], self.target[k]) = (phi[k], qd0[k], 0.0);
            }
        }
        let mut row = held;
        for cut in &self.cuts {
            let (a, b) = (side::<A, B, J>(poses, &cut.a), side::<A, B, J>(poses, &cut.b));
            let r = cut.rows(self.point_rows, &a, &b);
            for k in 0..r.len {
                let d = &r.direction[k];
                self.phi[row] = r.phi[k];
                self.phi_dot[row] = d.rate(&a, &b);
                self.target[row] = -r.bias[k];
                if let Some(i) = cut.a.body {
                    self.d_a[row] = -A::row_block(&poses[i], &a.point, d);
                }
                if let Some(i) = cut.b.body {
                    self.d_b[row] = A::row_block(&poses[i], &b.point, d);
                }
                row += 1;
            }
        }
        if let Stabilization::Baumgarte { alpha, beta } = stabilization {
            for ((t, p), pd) in self.target.iter_mut().zip(&self.phi).zip(&self.phi_dot) {
                *t -= 2.0 * alpha * pd + beta * beta * p;
            }
        }
        (amax(&self.phi), amax(&self.phi_dot))
    }

    /// The largest `|Φ|` and `|Φ̇|` of the rows at `poses`, without their
    /// Jacobian (a state's diagnostics).
    pub(crate) fn residual<A: Algebra<B, J, Pose = P>>(
        &self,
        poses: &[P],
        qd0: &[f64],
    ) -> (f64, f64) {
        let (mut phi, mut phi_dot) = match &self.held {
            Some(reference) => (A::held(reference, &poses[0]).amax(), amax(&qd0[..B])),
            None => (0.0f64, 0.0f64),
        };
        for cut in &self.cuts {
            let (a, b) = (side::<A, B, J>(poses, &cut.a), side::<A, B, J>(poses, &cut.b));
            let r = cut.rows(self.point_rows, &a, &b);
            for k in 0..r.len {
                let d = &r.direction[k];
                phi = phi.max(r.phi[k].abs());
                phi_dot = phi_dot.max(d.rate(&a, &b).abs());
            }
        }
        (phi, phi_dot)
    }

    /// The number of rows.
    fn rows(&self) -> usize {
        self.target.len()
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
        let (a, b) = self.bodies[r];
        if let Some(i) = a {
            self.body[i] += self.d_a[r];
        }
        if let Some(i) = b {
            self.body[i] += self.d_b[r];
        }
    }

    /// `C_r x` for `x` given body by body (`B` numbers each).
    fn row_dot(&self, r: usize, x: impl Fn(usize) -> SVector<f64, B>) -> f64 {
        let (a, b) = self.bodies[r];
        a.map_or(0.0, |i| self.d_a[r].dot(&x(i))) + b.map_or(0.0, |i| self.d_b[r].dot(&x(i)))
    }

    /// Takes the tree's solution `(x, λ)` (body by body and joint by
    /// joint, just solved by `kkt` with `blocks`) to one that meets the
    /// rows' target too: `Y = K⁻¹ Cᵀ` by `m` more solves of Eq. (2) with
    /// its factor, `(C Y) μ = C x − t`, `(x, λ) ← (x, λ) − Y μ`, so the
    /// tree joints' multipliers carry the cuts' share. False when a solve
    /// of Eq. (2) is singular.
    pub(crate) fn correct(
        &mut self,
        kkt: &mut Kkt<B, J>,
        blocks: &Blocks<B, J>,
        x: &mut [SVector<f64, B>],
        lambda: &mut [SVector<f64, J>],
    ) -> bool
    where
        SMatrix<f64, B, B>: crate::kkt::Invert,
        SMatrix<f64, J, J>: crate::kkt::Invert,
    {
        let m = self.rows();
        for r in 0..m {
            self.row_force(r);
            self.joint.iter_mut().for_each(|j| *j = SVector::zeros());
            if !kkt.solve_again(blocks, &mut self.body, &mut self.joint) {
                return false;
            }
            for (i, b) in self.body.iter().enumerate() {
                self.y.view_mut((B * i, r), (B, 1)).copy_from(b);
            }
            for (i, j) in self.joint.iter().enumerate() {
                self.y_joint.view_mut((J * i, r), (J, 1)).copy_from(j);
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
        for (i, li) in lambda.iter_mut().enumerate() {
            for (r, mu) in self.target.iter().enumerate() {
                *li -= self.y_joint.fixed_view::<J, 1>(J * i, r) * *mu;
            }
        }
        true
    }
}

/// An attachment's side of its cut at `poses`.
fn side<A: Algebra<B, J>, const B: usize, const J: usize>(
    poses: &[A::Pose],
    a: &Attachment,
) -> Side {
    match a.body {
        Some(i) => A::side(&poses[i], &a.point),
        None => Side::ground(a.point),
    }
}

fn amax(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}
