//! The seam between the simulation driver and the four formulations.

use vehsim_integrate::OdeSystem;

use crate::{AppliedForces, Model};

/// Why an evaluation of the equations of motion, or a step, failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// A matrix that must be invertible is not (a mass matrix, the
    /// constraint Jacobian's Schur complement...).
    #[error("the {matrix} is singular")]
    Singular {
        /// Which matrix.
        matrix: &'static str,
    },
    /// A number of the state or its derivative is NaN or infinite.
    #[error("the {what} is not finite")]
    NonFinite {
        /// What went non-finite.
        what: &'static str,
    },
    /// The kinematic constraints are violated beyond the tolerance.
    #[error("constraint violation {violation:.3e} exceeds the tolerance {tolerance:.1e}")]
    ConstraintViolation {
        /// The largest `|Φ|` or `|Φ_Q Q̇|`.
        violation: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// A Newton projection onto the constraints did not converge.
    #[error("the projection onto the constraints did not converge (residual {residual:.3e})")]
    Projection {
        /// The residual when it stopped.
        residual: f64,
    },
}

/// A formulation of the equations of motion of a [`Model`]: what the driver
/// integrates.
///
/// The formulation chooses its own state (the relative-coordinate methods
/// use `[q, q̇]`, the Cartesian method `[Q, Q̇]`); through this trait the
/// driver reads the generalized coordinates `q, q̇, q̈` back out of it, in the
/// order of [`Model::coordinates`]. The state methods default to the
/// relative-coordinate state `[q, q̇]` ([`crate::relative`]); a formulation
/// with a state of its own overrides all three. Evaluating [`OdeSystem::derivative`]
/// allocates nothing: every buffer lives in the formulation, sized once
/// from the model.
pub trait Formulation: OdeSystem<Error = DynamicsError> {
    /// The method's name, as the CLI spells it (`recursive`, ...).
    fn name(&self) -> &'static str;

    /// The model the formulation was built from.
    fn model(&self) -> &Model;

    /// What the last evaluation of the equations of motion computed of the
    /// applied forces (every body's external wrench at its mass centre,
    /// the springs' and dampers' force on every joint variable, every
    /// tire's vertical load), as Pinocchio's `Data` or MuJoCo's `mjData`
    /// keep theirs: valid after [`OdeSystem::derivative`], at the state it
    /// was given (zero before the first).
    fn forces(&self) -> &AppliedForces;

    /// Writes the state for generalized positions `q` and velocities `v`
    /// (consistent with the constraints, for the Cartesian method).
    ///
    /// # Errors
    /// When no consistent state exists (never for `[q, q̇]`).
    fn initial_state(
        &mut self,
        q: &[f64],
        v: &[f64],
        state: &mut [f64],
    ) -> Result<(), DynamicsError> {
        crate::relative::initial_state(self.model(), q, v, state);
        Ok(())
    }

    /// Reads the generalized positions and velocities out of a state.
    fn generalized(&mut self, state: &[f64], q: &mut [f64], v: &mut [f64]) {
        crate::relative::generalized(self.model(), state, q, v);
    }

    /// Reads the generalized accelerations out of a state and its derivative.
    fn generalized_acceleration(&mut self, _state: &[f64], derivative: &[f64], a: &mut [f64]) {
        crate::relative::generalized_acceleration(self.model(), derivative, a);
    }

    /// Names of extra per-row diagnostics (e.g. constraint violations).
    fn diagnostic_names(&self) -> &[&'static str] {
        &[]
    }

    /// Writes the diagnostics of a state, one per [`diagnostic_names`](Self::diagnostic_names).
    fn diagnostics(&mut self, _state: &[f64], _out: &mut [f64]) {}
}
