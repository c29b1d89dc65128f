//! Eq. (14) for any tree, in 3-D: the dense velocity transformation of
//! models the planar special case does not cover (spatial basebody or
//! joint axes), so always in the spatial Cartesian layout (six rows per
//! body).

use nalgebra::{DMatrix, DVector, Matrix3};
use vehsim_kinematics::{BodyAcceleration, CartesianLayout, KinematicState};
use vehsim_linalg::SpdSolver;
use vehsim_model::{AppliedForces, DynamicsError, Model};

/// The 3-D workspace: every buffer of Eq. (14) allocated once.
#[derive(Debug, Clone)]
pub(crate) struct SpatialVt {
    kinematics: KinematicState,
    accelerations: Vec<BodyAcceleration>,
    applied: AppliedForces,
    /// `T`, Cartesian rows × degrees of freedom.
    transform: DMatrix<f64>,
    /// `M T`.
    mass_transform: DMatrix<f64>,
    /// `Ṫ q̇`, then `f − M Ṫ q̇`.
    cartesian: DVector<f64>,
    /// `f`.
    forces: Vec<f64>,
    /// `Tᵀ M T`, factored in place.
    pub(crate) mass_matrix: DMatrix<f64>,
    solver: SpdSolver,
    /// The right-hand side, then `q̈`.
    pub(crate) rhs: DVector<f64>,
    /// Each body's inertia tensor about its mass centre in global components.
    inertia: Vec<Matrix3<f64>>,
}

/// Planar models take the planar engine ([`crate::planar`]).
const LAYOUT: CartesianLayout = CartesianLayout::Spatial;

impl SpatialVt {
    pub(crate) fn new(model: &Model) -> Self {
        let tree = model.tree();
        let (rows, n) = (tree.cartesian_len(LAYOUT), tree.nv());
        Self {
            kinematics: tree.new_state(),
            accelerations: vec![BodyAcceleration::zero(); tree.len()],
            applied: model.new_applied_forces(),
            transform: DMatrix::zeros(rows, n),
            mass_transform: DMatrix::zeros(rows, n),
            cartesian: DVector::zeros(rows),
            forces: vec![0.0; rows],
            mass_matrix: DMatrix::zeros(n, n),
            solver: SpdSolver::new(n),
            rhs: DVector::zeros(n),
            inertia: vec![Matrix3::zeros(); tree.len()],
        }
    }

    /// Evaluates the kinematics, forces and both sides of Eq. (14).
    pub(crate) fn assemble(&mut self, model: &Model, q: &[f64], v: &[f64]) {
        let tree = model.tree();
        let layout = LAYOUT;
        let rows = layout.rows_per_body();
        tree.update(&mut self.kinematics, q, v);
        tree.velocity_transform(&self.kinematics, layout, &mut self.transform);
        tree.velocity_product_acceleration(
            &self.kinematics,
            layout,
            &mut self.accelerations,
            self.cartesian.as_mut_slice(),
        );
        let base = tree.basebody();
        model.applied_forces(&self.kinematics, &q[base.nq()..], &v[base.nv()..], &mut self.applied);

        for (i, body) in model.bodies().iter().enumerate() {
            let k = self.kinematics.body(i);
            let inertia = k.rotation * body.inertia * k.rotation.transpose();
            let w = &self.applied.bodies[i];
            // The gyroscopic moment −ω × Iω (zero for planar motion).
            let moment = w.moment - k.angular_velocity.cross(&(inertia * k.angular_velocity));
            layout.write(&w.force, &moment, &mut self.forces[rows * i..rows * (i + 1)]);
            self.inertia[i] = inertia;
        }
        // M T and f − M Ṫ q̇, body by body (M is block diagonal).
        for (i, body) in model.bodies().iter().enumerate() {
            let r0 = rows * i;
            for r in 0..3 {
                for c in 0..self.transform.ncols() {
                    self.mass_transform[(r0 + r, c)] = body.mass * self.transform[(r0 + r, c)];
                }
                self.cartesian[r0 + r] = self.forces[r0 + r] - body.mass * self.cartesian[r0 + r];
            }
            let inertia = self.inertia[i];
            let t_rot = self.transform.fixed_rows::<3>(r0 + 3).into_owned();
            self.mass_transform.fixed_rows_mut::<3>(r0 + 3).copy_from(&(inertia * t_rot));
            let bias = self.cartesian.fixed_rows::<3>(r0 + 3).into_owned();
            let f = nalgebra::Vector3::from_column_slice(&self.forces[r0 + 3..r0 + 6]);
            self.cartesian.fixed_rows_mut::<3>(r0 + 3).copy_from(&(f - inertia * bias));
        }
        self.transform.tr_mul_to(&self.mass_transform, &mut self.mass_matrix);
        self.rhs.gemv_tr(1.0, &self.transform, &self.cartesian, 0.0);
        let nv0 = base.nv();
        for (k, tau) in self.applied.joints.iter().enumerate() {
            self.rhs[nv0 + k] += tau;
        }
    }

    /// Solves `(Tᵀ M T) q̈ = rhs` in place (Cholesky by `vehsim-linalg`).
    pub(crate) fn solve(&mut self) -> Result<(), DynamicsError> {
        self.solver
            .solve_in_place(self.mass_matrix.as_mut_slice(), self.rhs.as_mut_slice())
            .map_err(|_| DynamicsError::Singular { matrix: "generalized mass matrix TᵀMT" })
    }
}
