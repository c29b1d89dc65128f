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

mod engine;
mod planar;
mod root_block;
mod spatial;

use std::sync::Arc;

use nalgebra::DMatrix;
use vehsim_integrate::SecondOrder;
use vehsim_kinematics::planar::PlanarTree;
use vehsim_model::{
    AppliedForces, DynamicsError, Formulation, LoopDynamics, Model, Stabilization, relative,
};

use crate::planar::PlanarAlgebra;
use crate::spatial::SpatialAlgebra;

/// How Eq. (14) is assembled and solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Solver {
    /// Exploit the structure: only the non-zero blocks of `T` (the path
    /// matrix π's pattern, Eq. 8) are formed, `Tᵀ M T` is accumulated body
    /// by body (each body's rigid inertia about the basebody's origin into
    /// the basebody's dense block), and the tree-sparse result is factored
    /// by `Lᵀ D L` without fill (Featherstone 2005) down to the basebody's
    /// block, then one Cholesky of it.
    #[default]
    Structured,
    /// The paper's way: the dense `T`, the products `Tᵀ M T` and
    /// `Tᵀ (f − M Ṫ q̇)`, one dense Cholesky.
    Dense,
}

/// The velocity transformation formulation of a [`Model`], with its
/// workspace: every buffer of Eq. (14) allocated once.
///
/// Planar models run on the planar kinematics, other models (3-D joint
/// axes, a spatial basebody) on the 3-D form in the basebody's axes; both
/// with the [`Solver`] chosen.
#[derive(Debug, Clone)]
pub struct VelocityTransform {
    model: Arc<Model>,
    engine: Engine,
    /// The cut constraints' multipliers and projection, for a model with
    /// loops.
    loops: Option<Box<LoopDynamics>>,
}

/// The one engine ([`engine::Engine`]), monomorphized for each algebra.
#[derive(Debug, Clone)]
enum Engine {
    Planar(Box<engine::Engine<PlanarAlgebra, 3, 3>>),
    Spatial(Box<engine::Engine<SpatialAlgebra, 6, 6>>),
}

impl VelocityTransform {
    /// The formulation of `model` with the structure-exploiting solver.
    pub fn new(model: impl Into<Arc<Model>>) -> Self {
        Self::with_solver(model, Solver::Structured)
    }

    /// The same with the loops' drift controlled by `stabilization`
    /// (projection after each step by default; a model without loops has
    /// none to control).
    pub fn with_stabilization(mut self, stabilization: Stabilization) -> Self {
        if let Some(loops) = self.loops.as_deref_mut() {
            loops.set_stabilization(stabilization);
        }
        self
    }

    /// The formulation of `model` with `solver`.
    pub fn with_solver(model: impl Into<Arc<Model>>, solver: Solver) -> Self {
        let model = model.into();
        let engine = match PlanarTree::new(model.tree()) {
            Some(tree) => {
                let algebra = PlanarAlgebra::new(&model, tree);
                Engine::Planar(Box::new(engine::Engine::new(&model, algebra, solver)))
            }
            None => {
                let algebra = SpatialAlgebra::new(&model);
                Engine::Spatial(Box::new(engine::Engine::new(&model, algebra, solver)))
            }
        };
        let loops = (!model.loops().is_empty()).then(|| Box::new(LoopDynamics::new(&model)));
        Self { model, engine, loops }
    }

    /// The generalized mass matrix `Tᵀ M T` at positions `q` (for tests and
    /// for comparison with the other formulations).
    pub fn mass_matrix(&mut self, q: &[f64]) -> DMatrix<f64> {
        match &mut self.engine {
            Engine::Planar(e) => e.mass_matrix(&self.model, q),
            Engine::Spatial(e) => e.mass_matrix(&self.model, q),
        }
    }

    /// Forward dynamics: the generalized accelerations at `(q, q̇)` under the
    /// model's applied forces, by Eq. (14), written into `qdd`. With loops,
    /// Eq. (14) with the cut constraints' multipliers: `Tᵀ M T q̈ + Φ_qᵀ λ =
    /// Tᵀ (f − M Ṫ q̇) + τ` and `Φ_q q̈ = −Φ̇_q q̇`, by the Schur complement
    /// over the one factored `Tᵀ M T` ([`LoopDynamics`]).
    ///
    /// # Errors
    /// When `Tᵀ M T` is singular.
    pub fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let model = &self.model;
        match &mut self.engine {
            Engine::Planar(e) => e.forward_dynamics(model, q, v, qdd)?,
            Engine::Spatial(e) => e.forward_dynamics(model, q, v, qdd)?,
        }
        if self.loops.is_some() {
            self.close_loops(q, v, qdd)?;
        }
        Ok(())
    }

    /// The tree's accelerations corrected by the cut constraints'
    /// multipliers; out of line, so that a tree's evaluation does not
    /// carry it.
    #[inline(never)]
    fn close_loops(&mut self, q: &[f64], v: &[f64], qdd: &mut [f64]) -> Result<(), DynamicsError> {
        let model = &self.model;
        let Some(loops) = &mut self.loops else { return Ok(()) };
        match &mut self.engine {
            Engine::Planar(e) => loops.constrain(model, q, v, qdd, |x| e.solve_factored(model, x)),
            Engine::Spatial(e) => loops.constrain(model, q, v, qdd, |x| e.solve_factored(model, x)),
        }
    }
}

impl SecondOrder for VelocityTransform {
    type Error = DynamicsError;
    type Configuration = Model;

    fn configuration(&self) -> &Model {
        &self.model
    }

    #[inline]
    fn acceleration(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        a: &mut [f64],
    ) -> Result<(), DynamicsError> {
        match &mut self.engine {
            Engine::Planar(e) => e.applied.time = t,
            Engine::Spatial(e) => e.applied.time = t,
        }
        self.forward_dynamics(q, v, a)?;
        relative::finite_accelerations(a)
    }

    /// The Euler parameters normalized and, with loops, the state projected
    /// onto `Φ = 0`, `Φ_q q̇ = 0`.
    fn end_step(&mut self, q: &mut [f64], v: &mut [f64]) -> Result<(), DynamicsError> {
        let model = &self.model;
        let loops = self.loops.as_deref_mut();
        // `Tᵀ M T` as the step's last evaluation factored it.
        match &mut self.engine {
            Engine::Planar(e) => {
                relative::end_step(model, loops, q, v, |x| e.solve_factored(model, x))
            }
            Engine::Spatial(e) => {
                relative::end_step(model, loops, q, v, |x| e.solve_factored(model, x))
            }
        }
    }
}

impl Formulation for VelocityTransform {
    fn name(&self) -> &'static str {
        "velocity-transform"
    }

    fn model(&self) -> &Model {
        &self.model
    }

    fn forces(&self) -> &AppliedForces {
        match &self.engine {
            Engine::Planar(e) => &e.applied,
            Engine::Spatial(e) => &e.applied,
        }
    }

    fn diagnostic_names(&self) -> &[&'static str] {
        relative::loop_diagnostic_names(self.loops.as_deref())
    }

    fn diagnostics(&mut self, state: &[f64], out: &mut [f64]) {
        relative::loop_diagnostics(&self.model, self.loops.as_deref_mut(), state, out);
    }
}
