//! The loop closures in the relative-coordinate formulations: the tree's
//! accelerations corrected by the cut constraints' multipliers, and the
//! projection of a step's end onto `Φ = 0`, `Φ_q v = 0`.
//!
//! A tree's forward dynamics gives `a_f = M⁻¹ (Q − C)`; with the cuts,
//!
//! ```text
//! M v̇ + Gᵀ λ = Q − C,    G v̇ + b = 0       (G = Φ_q, b = Ġ v)
//! ```
//!
//! whose solution through the Schur complement is
//!
//! ```text
//! Y = M⁻¹ Gᵀ,   (G Y) λ = G a_f + b,   v̇ = a_f − Y λ.
//! ```
//!
//! `M⁻¹` is whatever the formulation applies: the velocity
//! transformation's factored `Tᵀ M T`, the recursive formula's passes
//! (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 8). One extra solve
//! per constraint row, and an `m × m` system, solved by Cholesky with
//! diagonal pivoting so that redundant rows (a singular `G Y`) are found
//! and carry no multiplier instead of making NaNs.

use nalgebra::{DMatrix, DVector};
use vehsim_kinematics::{BodyAcceleration, KinematicState};
use vehsim_linalg::{pivoted_cholesky_in_place, pivoted_cholesky_solve};

use crate::{DynamicsError, Model};

/// The relative tolerance of the pivoted Cholesky: a pivot below this
/// fraction of the largest diagonal entry marks a dependent row.
const RANK_TOLERANCE: f64 = 1e-10;

/// Newton iterations of a projection onto `Φ = 0`.
const PROJECTION_ITERATIONS: usize = 20;

/// How the constraint drift of the index-3 DAE is controlled: by the
/// Cartesian method (its joints and cuts), and by the velocity
/// transformation and the recursive formula on a model with loops (their
/// cut constraints; `LoopDynamics`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stabilization {
    /// Baumgarte (the paper's choice, after Nikravesh 1988): the
    /// acceleration constraint becomes `Φ̈ + 2α Φ̇ + β² Φ = 0`.
    Baumgarte {
        /// α, 1/s.
        alpha: f64,
        /// β, 1/s.
        beta: f64,
    },
    /// Coordinate projection after every step in which the constraints
    /// drift beyond `tolerance`: positions onto `Φ = 0` by Newton
    /// (mass-weighted least change), then velocities onto `Φ_Q Q̇ = 0`
    /// (the relative-coordinate methods project to the model's own loop
    /// tolerance, 1e-12 of its size, whatever `tolerance` says).
    Projection {
        /// Positions (velocities) are projected when `|Φ|` (`|Φ_Q Q̇|`)
        /// exceeds it, and Newton stops below it.
        tolerance: f64,
    },
}

impl Stabilization {
    /// Baumgarte with α = β = 10 s⁻¹.
    pub const BAUMGARTE: Stabilization = Stabilization::Baumgarte { alpha: 10.0, beta: 10.0 };
    /// Projection whenever `|Φ|` or `|Φ_Q Q̇|` exceeds 1e-10.
    pub const PROJECTION: Stabilization = Stabilization::Projection { tolerance: 1e-10 };
}

impl Default for Stabilization {
    fn default() -> Self {
        Self::PROJECTION
    }
}

/// The buffers of the loop closures of one model, sized once.
#[derive(Debug, Clone)]
pub struct LoopDynamics {
    state: KinematicState,
    scratch: Vec<BodyAcceleration>,
    /// `G = Φ_q`, `m × n_v`.
    g: DMatrix<f64>,
    /// `Gᵀ`, then `Y = M⁻¹ Gᵀ`.
    y: DMatrix<f64>,
    /// `G Y` (or `G Gᵀ`), factored in place.
    schur: DMatrix<f64>,
    /// `b`, then the multipliers.
    rows: DVector<f64>,
    /// `Φ` or `G v` of a projection, then `(G Gᵀ)⁻¹` of it.
    phi: DVector<f64>,
    perm: Vec<usize>,
    work: Vec<f64>,
    column: Vec<f64>,
    positions: Vec<f64>,
    /// The rank of the last factored Schur complement.
    rank: usize,
    /// Projection after each step (the default) or Baumgarte's terms in
    /// the acceleration constraint.
    stabilization: Stabilization,
}

impl LoopDynamics {
    /// Buffers for `model`'s loops.
    pub fn new(model: &Model) -> Self {
        let tree = model.tree();
        let m = model.loops().closure().rows();
        let nv = tree.nv();
        Self {
            state: tree.new_state(),
            scratch: vec![BodyAcceleration::zero(); tree.len()],
            g: DMatrix::zeros(m, nv),
            y: DMatrix::zeros(nv, m),
            schur: DMatrix::zeros(m, m),
            rows: DVector::zeros(m),
            phi: DVector::zeros(m),
            perm: vec![0; m],
            work: vec![0.0; m],
            column: vec![0.0; nv],
            positions: vec![0.0; tree.nq()],
            rank: 0,
            stabilization: Stabilization::default(),
        }
    }

    /// How the constraint drift is controlled: projection onto `Φ = 0`,
    /// `G v = 0` after each step (the default, [`project`](Self::project)),
    /// or Baumgarte's `Φ̈ + 2α Φ̇ + β² Φ = 0` in place of `Φ̈ = 0` in
    /// [`constrain`](Self::constrain), and no projection.
    pub fn set_stabilization(&mut self, stabilization: Stabilization) {
        self.stabilization = stabilization;
    }

    /// The stabilization in use.
    pub fn stabilization(&self) -> Stabilization {
        self.stabilization
    }

    /// The multipliers `λ` of the last [`constrain`](Self::constrain), one
    /// per row of `Φ` (zero on rows found redundant): the cut joints'
    /// reactions, `−Gᵀ λ` the generalized forces they apply.
    pub fn multipliers(&self) -> &[f64] {
        self.rows.as_slice()
    }

    /// The rank of the last Schur complement (the independent rows).
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Corrects the tree's accelerations `a` (in: `a_f`; out: `v̇`) at
    /// `(q, v)` by the cut constraints' multipliers, with `solve` applying
    /// the tree's `M⁻¹` to a vector in place.
    ///
    /// # Errors
    /// What `solve` returns.
    pub fn constrain(
        &mut self,
        model: &Model,
        q: &[f64],
        v: &[f64],
        a: &mut [f64],
        solve: impl FnMut(&mut [f64]) -> Result<(), DynamicsError>,
    ) -> Result<(), DynamicsError> {
        let tree = model.tree();
        let closure = model.loops().closure();
        tree.update(&mut self.state, q, v);
        closure.jacobian(tree, &self.state, &mut self.g);
        closure.velocity_product(tree, &self.state, &mut self.scratch, self.rows.as_mut_slice());
        if let Stabilization::Baumgarte { alpha, beta } = self.stabilization {
            // G v̇ + b + 2α G v + β² Φ = 0 (Φ into `phi`, then G v added).
            closure.residual(tree, &self.state, self.phi.as_mut_slice());
            let rate = nalgebra::DVectorView::from_slice(v, v.len());
            self.rows.axpy(beta * beta, &self.phi, 1.0);
            self.rows.gemv(2.0 * alpha, &self.g, &rate, 1.0);
        }
        self.schur_complement(solve)?;
        // (G Y) λ = G a_f + b, v̇ = a_f − Y λ.
        let a_f = nalgebra::DVectorView::from_slice(a, a.len());
        self.rows.gemv(1.0, &self.g, &a_f, 1.0);
        Self::solve_schur(&self.schur, &self.perm, self.rank, &mut self.rows, &mut self.work);
        let mut out = nalgebra::DVectorViewMut::from_slice(a, self.column.len());
        out.gemv(-1.0, &self.y, &self.rows, 1.0);
        Ok(())
    }

    /// `Y = M⁻¹ Gᵀ` (a column per row of `G`) and `G Y`, factored with
    /// pivoting, for the `G` in the workspace.
    fn schur_complement(
        &mut self,
        mut solve: impl FnMut(&mut [f64]) -> Result<(), DynamicsError>,
    ) -> Result<(), DynamicsError> {
        let m = self.g.nrows();
        for r in 0..m {
            for (c, x) in self.column.iter_mut().enumerate() {
                *x = self.g[(r, c)];
            }
            solve(&mut self.column)?;
            self.y.column_mut(r).copy_from_slice(&self.column);
        }
        // G Y by dot products: nalgebra's `mul_to` hands dynamic sizes to
        // matrixmultiply, whose packing buffers are allocated per call.
        let nv = self.g.ncols();
        for c in 0..m {
            for r in 0..m {
                self.schur[(r, c)] = (0..nv).map(|k| self.g[(r, k)] * self.y[(k, c)]).sum();
            }
        }
        self.rank =
            pivoted_cholesky_in_place(self.schur.as_mut_slice(), m, &mut self.perm, RANK_TOLERANCE);
        Ok(())
    }

    /// `x ← (G Y)⁻¹ x` with the factor of
    /// [`schur_complement`](Self::schur_complement) (dependent rows zero).
    fn solve_schur(
        schur: &DMatrix<f64>,
        perm: &[usize],
        rank: usize,
        x: &mut DVector<f64>,
        work: &mut [f64],
    ) {
        let m = x.len();
        pivoted_cholesky_solve(schur.as_slice(), m, perm, rank, x.as_mut_slice(), work);
    }

    /// Projects the end of a step onto the constraints, mass-weighted:
    /// Newton steps `Δv = −M⁻¹ Gᵀ (G M⁻¹ Gᵀ)⁻¹ Φ` on the positions (moved
    /// along `Δv`, so a spatial basebody's Euler parameters stay unit)
    /// until `|Φ|` is within the model's tolerance, then
    /// `v ← v − M⁻¹ Gᵀ (G M⁻¹ Gᵀ)⁻¹ G v`: the closest consistent state in
    /// the kinetic-energy metric, `M⁻¹` applied by `solve` (the method's
    /// own, as factored at its last evaluation, in the step).
    ///
    /// The metric matters at singular positions: on the 40-loop four-bar
    /// chain the Euclidean projection in `v` lost 1.1e-3 m of B_0 over
    /// 20 s where this one keeps it to a few 1e-6 m (`docs/loops.md`).
    ///
    /// # Errors
    /// [`DynamicsError::Projection`] when Newton's method does not reach
    /// the tolerance; what `solve` returns.
    pub fn project(
        &mut self,
        model: &Model,
        q: &mut [f64],
        v: &mut [f64],
        mut solve: impl FnMut(&mut [f64]) -> Result<(), DynamicsError>,
    ) -> Result<(), DynamicsError> {
        if matches!(self.stabilization, Stabilization::Baumgarte { .. }) {
            return Ok(()); // the drift is held by the acceleration constraint
        }
        let tree = model.tree();
        let loops = model.loops();
        let closure = loops.closure();
        let mut residual = f64::INFINITY;
        for _ in 0..PROJECTION_ITERATIONS {
            tree.update_positions(&mut self.state, q);
            closure.residual(tree, &self.state, self.phi.as_mut_slice());
            residual = self.phi.amax();
            if residual <= loops.tolerance() {
                break;
            }
            closure.jacobian(tree, &self.state, &mut self.g);
            self.schur_complement(&mut solve)?;
            Self::solve_schur(&self.schur, &self.perm, self.rank, &mut self.phi, &mut self.work);
            // Δv = −Y μ into `column`, then q moved along it.
            let mut step = nalgebra::DVectorViewMut::from_slice(&mut self.column, tree.nv());
            step.gemv(-1.0, &self.y, &self.phi, 0.0);
            self.positions.copy_from_slice(q);
            tree.integrate_configuration(&self.positions, &self.column, 1.0, q);
        }
        if residual.is_nan() || residual > loops.tolerance() {
            std::hint::cold_path();
            return Err(DynamicsError::Projection { residual });
        }
        // The velocities onto G v = 0, at the projected positions.
        closure.jacobian(tree, &self.state, &mut self.g);
        self.schur_complement(&mut solve)?;
        let vv = nalgebra::DVectorView::from_slice(v, tree.nv());
        self.phi.gemv(1.0, &self.g, &vv, 0.0);
        Self::solve_schur(&self.schur, &self.perm, self.rank, &mut self.phi, &mut self.work);
        let mut out = nalgebra::DVectorViewMut::from_slice(v, tree.nv());
        out.gemv(-1.0, &self.y, &self.phi, 1.0);
        Ok(())
    }

    /// `max |Φ(q)|` and `max |Φ_q v|`: the constraint violation of a state.
    pub fn violation(&mut self, model: &Model, q: &[f64], v: &[f64]) -> [f64; 2] {
        let tree = model.tree();
        let closure = model.loops().closure();
        tree.update_positions(&mut self.state, q);
        closure.residual(tree, &self.state, self.phi.as_mut_slice());
        let position = self.phi.amax();
        closure.jacobian(tree, &self.state, &mut self.g);
        let vv = nalgebra::DVectorView::from_slice(v, tree.nv());
        self.phi.gemv(1.0, &self.g, &vv, 0.0);
        [position, self.phi.amax()]
    }
}
