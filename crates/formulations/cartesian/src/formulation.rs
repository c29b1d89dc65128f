//! The Cartesian formulation: state, equations of motion, stabilization.

use std::sync::Arc;

use nalgebra::Vector3;
use vehsim_integrate::OdeSystem;
use vehsim_kinematics::Basebody;
pub use vehsim_model::Stabilization;
use vehsim_model::{AppliedForces, DynamicsError, Formulation, Model};

use crate::engine;
use crate::kkt::KktSolver;
use crate::planar::PlanarAlgebra;
use crate::spatial::SpatialAlgebra;

/// Settings of the Cartesian formulation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CartesianOptions {
    /// Constraint stabilization.
    pub stabilization: Stabilization,
    /// How Eq. (2) is solved (the tree factorization pivots a massless
    /// body, a link of a joint of several coordinates, with its joint).
    pub solver: KktSolver,
    /// A step fails when `|Φ|` or `|Φ_Q Q̇|` at the state it reaches (after
    /// the projection, if any) exceeds this (0: never). The stages inside
    /// a step are not checked: they leave the constraints by `O(h²)` by
    /// design, and only the step's end is stabilized.
    pub violation_limit: f64,
}

/// The reaction a joint exerts on its child body: the constraint force
/// `Φ_Qᵀ λ` on the child's coordinates, at its mass centre, global
/// components (a planar model's force has no Z component and its moment
/// only one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointReaction {
    /// Force on the child, N.
    pub force: Vector3<f64>,
    /// Moment on the child about its mass centre, N·m.
    pub moment: Vector3<f64>,
}

/// Why a model cannot be put in Cartesian form.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Unsupported {
    /// A planar basebody carrying joints that leave the plane (only
    /// [`Model::from_tree`] builds such models), whose chassis coordinates
    /// `(x, y, θ)` have no Cartesian counterpart here.
    PlanarBasebody,
}

impl std::fmt::Display for Unsupported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::PlanarBasebody => {
                "the Cartesian formulation needs a planar model or a spatial basebody \
                 (a planar basebody carrying 3-D joints is not covered)"
            }
        })
    }
}

impl std::error::Error for Unsupported {}

/// The Cartesian formulation of a [`Model`] (the paper's section 2.1):
/// every body has its own absolute coordinates, every joint contributes its
/// constraints, and the mixed system of Eq. (2) gives the accelerations and
/// the Lagrange multipliers at each evaluation.
///
/// - Planar models: `Q_i = (x_i, y_i, θ_i)`, two constraints per joint,
///   the state `[Q, Q̇]`.
/// - Spatial models: each body's mass centre and the Euler parameters of
///   its principal axes, velocities `(ṙ_i, ω'_i)` (`ω'` in those axes),
///   five constraints per joint; the state is the 7 positions then the 6
///   velocities of every body, and each step ends with every body's Euler
///   parameters normalized (`docs/spatial.md`).
#[derive(Debug, Clone)]
pub struct Cartesian {
    options: CartesianOptions,
    engine: Engine,
}

/// The one engine ([`engine::Engine`]), monomorphized for each algebra.
#[derive(Debug, Clone)]
enum Engine {
    Planar(Box<engine::Engine<PlanarAlgebra, 3, 2>>),
    Spatial(Box<engine::Engine<SpatialAlgebra, 6, 5>>),
}

impl Cartesian {
    /// The formulation of a planar model or of one on a spatial basebody.
    ///
    /// # Errors
    /// [`Unsupported`] for a planar basebody carrying joints that leave the
    /// X-Y plane.
    pub fn new(
        model: impl Into<Arc<Model>>,
        options: CartesianOptions,
    ) -> Result<Self, Unsupported> {
        let model = model.into();
        let tree = model.tree();
        let engine = match tree.basebody() {
            Basebody::Planar if tree.is_planar() => {
                Engine::Planar(Box::new(engine::Engine::new(model, options)))
            }
            Basebody::Planar => return Err(Unsupported::PlanarBasebody),
            Basebody::Spatial => Engine::Spatial(Box::new(engine::Engine::new(model, options))),
        };
        Ok(Self { options, engine })
    }

    /// The options.
    pub fn options(&self) -> &CartesianOptions {
        &self.options
    }

    /// The accelerations `Q̈` at `(Q, Q̇)`, written into `qdd` (3 per body,
    /// planar; `r̈_i, ω̇'_i`, 6 per body, spatial); the multipliers stay in
    /// the workspace for [`reactions`](Self::reactions).
    ///
    /// # Errors
    /// A singular system.
    pub fn accelerations(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        match &mut self.engine {
            Engine::Planar(e) => e.accelerations(q, qd, qdd),
            Engine::Spatial(e) => e.accelerations(q, qd, qdd),
        }
    }

    /// The reaction of every joint on its child body at the last
    /// evaluation (index `i - 1` for body `i`): `Φ_Qᵀ λ` restricted to the
    /// child, with `λ = -μ` of Eq. (2).
    pub fn reactions(&self) -> Vec<JointReaction> {
        match &self.engine {
            Engine::Planar(e) => e.reactions(),
            Engine::Spatial(e) => e.reactions(),
        }
    }

    /// The largest `|Φ|` and `|Φ_Q Q̇|` at the last evaluation.
    pub fn violation(&self) -> (f64, f64) {
        match &self.engine {
            Engine::Planar(e) => e.violation(),
            Engine::Spatial(e) => e.violation(),
        }
    }

    /// Projects positions onto `Φ = 0` and velocities onto `Φ_Q Q̇ = 0`,
    /// mass-weighted, with the same solver as Eq. (2) (in 3-D every body's
    /// Euler parameters are normalized first); returns the largest `|Φ|`
    /// and `|Φ_Q Q̇|` left (the velocities' is 0 once projected: round-off).
    ///
    /// # Errors
    /// When Newton does not reach `tolerance` in 20 iterations.
    pub fn project(&mut self, x: &mut [f64], tolerance: f64) -> Result<(f64, f64), DynamicsError> {
        match &mut self.engine {
            Engine::Planar(e) => e.project(x, tolerance),
            Engine::Spatial(e) => e.project(x, tolerance),
        }
    }
}

impl OdeSystem for Cartesian {
    type Error = DynamicsError;

    fn dimension(&self) -> usize {
        match &self.engine {
            Engine::Planar(e) => e.dimension(),
            Engine::Spatial(e) => e.dimension(),
        }
    }

    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
        match &mut self.engine {
            Engine::Planar(e) => e.derivative(t, x, dx),
            Engine::Spatial(e) => e.derivative(t, x, dx),
        }
    }

    /// Stabilizes the step's state (projection; in 3-D the Euler parameters
    /// normalized), then checks it against the violation limit.
    fn project(&mut self, _t: f64, x: &mut [f64]) -> Result<(), DynamicsError> {
        let limit = self.options.violation_limit;
        let check = limit > 0.0;
        let end = match &mut self.engine {
            Engine::Planar(e) => e.step_end(x, check)?,
            Engine::Spatial(e) => e.step_end(x, check)?,
        };
        let Some((phi, phi_dot)) = end else { return Ok(()) };
        let violation = phi.max(phi_dot);
        if check && (violation.is_nan() || violation > limit) {
            std::hint::cold_path();
            return Err(DynamicsError::ConstraintViolation { violation, tolerance: limit });
        }
        Ok(())
    }
}

impl Formulation for Cartesian {
    fn name(&self) -> &'static str {
        "cartesian"
    }

    fn model(&self) -> &Model {
        match &self.engine {
            Engine::Planar(e) => e.model(),
            Engine::Spatial(e) => e.model(),
        }
    }

    fn forces(&self) -> &AppliedForces {
        match &self.engine {
            Engine::Planar(e) => e.forces(),
            Engine::Spatial(e) => e.forces(),
        }
    }

    /// `Q, Q̇` from the generalized state by the kinematics layer: consistent
    /// with the constraints to round-off.
    fn initial_state(
        &mut self,
        q: &[f64],
        v: &[f64],
        state: &mut [f64],
    ) -> Result<(), DynamicsError> {
        match &mut self.engine {
            Engine::Planar(e) => e.initial_state(q, v, state),
            Engine::Spatial(e) => e.initial_state(q, v, state),
        }
        Ok(())
    }

    fn generalized(&mut self, state: &[f64], q: &mut [f64], v: &mut [f64]) {
        match &mut self.engine {
            Engine::Planar(e) => e.generalized(state, q, v),
            Engine::Spatial(e) => e.generalized(state, q, v),
        }
    }

    fn generalized_acceleration(&mut self, state: &[f64], derivative: &[f64], a: &mut [f64]) {
        match &mut self.engine {
            Engine::Planar(e) => e.generalized_acceleration(state, derivative, a),
            Engine::Spatial(e) => e.generalized_acceleration(state, derivative, a),
        }
    }

    fn diagnostic_names(&self) -> &[&'static str] {
        &["constraint_violation", "constraint_velocity_violation"]
    }

    fn diagnostics(&mut self, state: &[f64], out: &mut [f64]) {
        match &mut self.engine {
            Engine::Planar(e) => e.diagnostics(state, out),
            Engine::Spatial(e) => e.diagnostics(state, out),
        }
    }
}
