//! The velocity transformation formulation (the paper's section 2.3).
//!
//! The Cartesian velocities of the bodies are `Q̇ = T(q) q̇` (Eq. 10), so
//! `Q̈ = T q̈ + Ṫ q̇` (Eq. 11), and the Cartesian equations of motion
//! `M Q̈ = f` premultiplied by `Tᵀ` become, in the relative coordinates `q`,
//!
//! ```text
//! (Tᵀ M T) q̈ = Tᵀ (f − M Ṫ q̇) + τ            (Eq. 14)
//! ```
//!
//! with `M = diag(M_i)`, `M_i = diag(m_i, m_i, J_i)` for a planar model,
//! `f` the applied forces at the mass centres (weight, tires; the
//! gyroscopic moment `−ω × Iω` in 3-D) and `τ` the spring and damper forces
//! on the joint variables. `T` and `Ṫ q̇` come from the kinematics layer for
//! any tree the model describes; the state is `[q, q̇]`.
//!
//! ```
//! use vehsim_integrate::OdeSystem;
//! use vehsim_model::Formulation;
//! use vehsim_velocity_transform::VelocityTransform;
//! # let model = vehsim_model::Model::from_toml(r#"
//! #   name = "quarter-car"
//! #   [[bodies]]
//! #   name = "body"
//! #   basebody = true
//! #   mass = 300.0
//! #   inertia = 100.0
//! #   [[bodies]]
//! #   name = "wheel"
//! #   mass = 40.0
//! #   inertia = 1.0
//! #   [[joints]]
//! #   name = "strut"
//! #   kind = "translational"
//! #   parent = "body"
//! #   child = "wheel"
//! #   point = [0.0, 0.0]
//! #   axis = [0.0, -1.0]
//! #   [run]
//! #   speed = 0.0
//! #   step = 0.001
//! #   end_time = 1.0
//! # "#, std::path::Path::new("."))?;
//!
//! // A body and a wheel on a strut, no spring, no tire: both fall freely.
//! let mut vt = VelocityTransform::new(model);
//! let mut state = vec![0.0; vt.dimension()];
//! vt.initial_state(&[0.0, 1.0, 0.0, 0.4], &[0.0; 4], &mut state)?;
//! let mut rate = vec![0.0; vt.dimension()];
//! vt.derivative(0.0, &state, &mut rate)?;
//! let mut qdd = [0.0; 4];
//! vt.generalized_acceleration(&state, &rate, &mut qdd);
//! assert!((qdd[1] + 9.81).abs() < 1e-12); // ÿ_B = -g
//! assert!(qdd[3].abs() < 1e-12);          // the strut does not move
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Matrix3};
use vehsim_integrate::OdeSystem;
use vehsim_kinematics::{BodyAcceleration, CartesianLayout, KinematicState};
use vehsim_linalg::SpdSolver;
use vehsim_model::{AppliedForces, DynamicsError, Formulation, Model, relative};

/// The velocity transformation formulation of a [`Model`], with its
/// workspace: every buffer of Eq. (14) allocated once.
#[derive(Debug, Clone)]
pub struct VelocityTransform {
    model: Arc<Model>,
    layout: CartesianLayout,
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
    mass_matrix: DMatrix<f64>,
    solver: SpdSolver,
    /// The right-hand side, then `q̈`.
    rhs: DVector<f64>,
    /// Each body's inertia tensor about its mass centre in global components.
    inertia: Vec<Matrix3<f64>>,
}

impl VelocityTransform {
    /// The formulation of `model`, its buffers sized once.
    pub fn new(model: impl Into<Arc<Model>>) -> Self {
        let model = model.into();
        let tree = model.tree();
        let layout = tree.cartesian_layout();
        let (rows, n) = (tree.cartesian_len(layout), tree.nv());
        Self {
            layout,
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
            model,
        }
    }

    /// The generalized mass matrix `Tᵀ M T` at positions `q` (for tests and
    /// for comparison with the other formulations).
    pub fn mass_matrix(&mut self, q: &[f64]) -> DMatrix<f64> {
        let zero = vec![0.0; self.model.dof()];
        self.assemble(q, &zero);
        self.mass_matrix.clone()
    }

    /// Forward dynamics: the generalized accelerations at `(q, q̇)` under the
    /// model's applied forces, by Eq. (14), written into `qdd`.
    ///
    /// # Errors
    /// When `Tᵀ M T` is singular.
    pub fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        self.assemble(q, v);
        self.solve()?;
        qdd.copy_from_slice(self.rhs.as_slice());
        Ok(())
    }

    /// Evaluates the kinematics, forces and both sides of Eq. (14).
    fn assemble(&mut self, q: &[f64], v: &[f64]) {
        let model = &*self.model;
        let tree = model.tree();
        let layout = self.layout;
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
            // Gyroscopic moment, zero for planar motion.
            let moment = w.moment - k.angular_velocity.cross(&(inertia * k.angular_velocity));
            layout.write(&w.force, &moment, &mut self.forces[rows * i..rows * (i + 1)]);
            self.inertia[i] = inertia;
        }
        // M T and f − M Ṫ q̇, body by body (M is block diagonal).
        for (i, body) in model.bodies().iter().enumerate() {
            let r0 = rows * i;
            match layout {
                CartesianLayout::Planar => {
                    let diag = [body.mass, body.mass, self.inertia[i][(2, 2)]];
                    for (r, m) in diag.iter().enumerate() {
                        let row = r0 + r;
                        for c in 0..self.transform.ncols() {
                            self.mass_transform[(row, c)] = m * self.transform[(row, c)];
                        }
                        self.cartesian[row] = self.forces[row] - m * self.cartesian[row];
                    }
                }
                CartesianLayout::Spatial => {
                    for r in 0..3 {
                        for c in 0..self.transform.ncols() {
                            self.mass_transform[(r0 + r, c)] =
                                body.mass * self.transform[(r0 + r, c)];
                        }
                        self.cartesian[r0 + r] =
                            self.forces[r0 + r] - body.mass * self.cartesian[r0 + r];
                    }
                    let inertia = self.inertia[i];
                    let t_rot = self.transform.fixed_rows::<3>(r0 + 3).into_owned();
                    self.mass_transform.fixed_rows_mut::<3>(r0 + 3).copy_from(&(inertia * t_rot));
                    let bias = self.cartesian.fixed_rows::<3>(r0 + 3).into_owned();
                    let f = nalgebra::Vector3::from_column_slice(&self.forces[r0 + 3..r0 + 6]);
                    self.cartesian.fixed_rows_mut::<3>(r0 + 3).copy_from(&(f - inertia * bias));
                }
            }
        }
        self.transform.tr_mul_to(&self.mass_transform, &mut self.mass_matrix);
        self.rhs.gemv_tr(1.0, &self.transform, &self.cartesian, 0.0);
        let nv0 = base.nv();
        for (k, tau) in self.applied.joints.iter().enumerate() {
            self.rhs[nv0 + k] += tau;
        }
    }

    /// Solves `(Tᵀ M T) q̈ = rhs` in place by Cholesky (the matrix is
    /// symmetric positive definite); `vehsim-linalg` picks its own loops or
    /// faer by size (the loops at the paper vehicle's 5 unknowns: 0.2 µs,
    /// the same as nalgebra's `DMatrix` Cholesky and half faer's).
    fn solve(&mut self) -> Result<(), DynamicsError> {
        self.solver
            .solve_in_place(self.mass_matrix.as_mut_slice(), self.rhs.as_mut_slice())
            .map_err(|_| DynamicsError::Singular { matrix: "generalized mass matrix TᵀMT" })
    }
}

impl OdeSystem for VelocityTransform {
    type Error = DynamicsError;

    fn dimension(&self) -> usize {
        relative::dimension(&self.model)
    }

    fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
        let nq = self.model.nq();
        let (q, v) = x.split_at(nq);
        self.forward_dynamics(q, v, &mut dx[nq..])?;
        relative::complete_derivative(&self.model, x, dx)
    }
}

impl Formulation for VelocityTransform {
    fn name(&self) -> &'static str {
        "velocity-transform"
    }

    fn model(&self) -> &Model {
        &self.model
    }

    fn initial_state(
        &mut self,
        q: &[f64],
        v: &[f64],
        state: &mut [f64],
    ) -> Result<(), DynamicsError> {
        relative::initial_state(&self.model, q, v, state);
        Ok(())
    }

    fn generalized(&mut self, state: &[f64], q: &mut [f64], v: &mut [f64]) {
        relative::generalized(&self.model, state, q, v);
    }

    fn generalized_acceleration(&mut self, _state: &[f64], derivative: &[f64], a: &mut [f64]) {
        relative::generalized_acceleration(&self.model, derivative, a);
    }
}
