//! The state `[q, q̇]` shared by the relative-coordinate formulations
//! (velocity transformation, recursive formula, superelement): the default
//! state methods of [`Formulation`](crate::Formulation), and the model as
//! the configuration of their [`SecondOrder`](vehsim_integrate::SecondOrder)
//! systems, so that their `OdeSystem` wiring is written once.

use vehsim_integrate::Configuration;

use crate::{DynamicsError, LoopDynamics, Model};

/// The relative coordinates as a second-order system's configuration:
/// `nq` positions and `nv` velocities, `q̇` by
/// [`KinematicTree::configuration_rate`](vehsim_kinematics::KinematicTree::configuration_rate)
/// (the one place that knows a spatial basebody's Euler-parameter rate),
/// and each step ending with those Euler parameters divided by their norm
/// (`shared/spec/full-vehicle.md`: after each full step, not at the
/// stages; nothing for a planar basebody). A relative-coordinate
/// formulation implements [`SecondOrder`](vehsim_integrate::SecondOrder)
/// with the model as its configuration, and is an `OdeSystem` on
/// `[q, q̇]` by that trait's blanket implementation.
impl Configuration for Model {
    #[inline]
    fn positions(&self) -> usize {
        self.nq()
    }

    #[inline]
    fn velocities(&self) -> usize {
        self.dof()
    }

    #[inline]
    fn position_rate(&self, q: &[f64], v: &[f64], dq: &mut [f64]) {
        self.tree().configuration_rate(q, v, dq);
    }

    #[inline]
    fn normalize(&self, q: &mut [f64]) {
        self.tree().basebody().normalize(q);
    }
}

/// Checks generalized accelerations: every one finite.
///
/// # Errors
/// [`DynamicsError::NonFinite`] when one is NaN or infinite.
#[inline]
pub fn finite_accelerations(a: &[f64]) -> Result<(), DynamicsError> {
    // `a * 0` is 0 for a finite `a` and NaN otherwise: one branch for all.
    finite(a.iter().fold(0.0, |probe, a| probe + a * 0.0))
}

/// The finiteness check of generalized accelerations from `probe`, the sum
/// of each acceleration times zero (zero when all are finite, NaN
/// otherwise), for a formulation that forms the sum in a loop of its own.
///
/// # Errors
/// [`DynamicsError::NonFinite`] when `probe` is not zero.
#[inline]
pub fn finite(probe: f64) -> Result<(), DynamicsError> {
    if probe != 0.0 {
        std::hint::cold_path();
        return Err(DynamicsError::NonFinite { what: "generalized acceleration" });
    }
    Ok(())
}

/// The state of positions `q` and velocities `v`.
pub fn initial_state(model: &Model, q: &[f64], v: &[f64], state: &mut [f64]) {
    let (sq, sv) = state.split_at_mut(model.nq());
    sq.copy_from_slice(q);
    sv.copy_from_slice(v);
}

/// Positions and velocities out of a state.
pub fn generalized(model: &Model, state: &[f64], q: &mut [f64], v: &mut [f64]) {
    let (sq, sv) = state.split_at(model.nq());
    q.copy_from_slice(sq);
    v.copy_from_slice(sv);
}

/// Accelerations out of a state derivative.
pub fn generalized_acceleration(model: &Model, rate: &[f64], a: &mut [f64]) {
    a.copy_from_slice(&rate[model.nq()..]);
}

/// The end of a relative-coordinate method's step: the Euler parameters
/// normalized, and with loops the state projected onto `Φ = 0`,
/// `Φ_q q̇ = 0` in the kinetic-energy metric ([`LoopDynamics::project`],
/// `solve` applying the method's `M⁻¹`).
///
/// # Errors
/// When the projection does not converge.
#[inline]
pub fn end_step(
    model: &Model,
    loops: Option<&mut LoopDynamics>,
    q: &mut [f64],
    v: &mut [f64],
    solve: impl FnMut(&mut [f64]) -> Result<(), DynamicsError>,
) -> Result<(), DynamicsError> {
    model.tree().basebody().normalize(q);
    match loops {
        Some(loops) => loops.project(model, q, v, solve),
        None => Ok(()),
    }
}

/// The constraint diagnostics' names of a relative-coordinate method: the
/// position and velocity violations with loops, none without.
pub fn loop_diagnostic_names(loops: Option<&LoopDynamics>) -> &'static [&'static str] {
    match loops {
        Some(_) => &["constraint_violation", "constraint_velocity_violation"],
        None => &[],
    }
}

/// The constraint diagnostics of a state `[q, q̇]`: `max |Φ|`, `max |Φ_q q̇|`.
pub fn loop_diagnostics(
    model: &Model,
    loops: Option<&mut LoopDynamics>,
    state: &[f64],
    out: &mut [f64],
) {
    if let Some(loops) = loops {
        let (q, v) = state.split_at(model.nq());
        out.copy_from_slice(&loops.violation(model, q, v));
    }
}
