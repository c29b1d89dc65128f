//! The state `[q, q̇]` shared by the relative-coordinate formulations
//! (velocity transformation, recursive formula, superelement): the default
//! state methods of [`Formulation`], and the pieces of
//! their `OdeSystem` implementations that are the same for all of them.

use crate::{DynamicsError, Formulation, Model};

/// The state length: positions then velocities (`nq + nv`).
pub fn dimension(model: &Model) -> usize {
    model.nq() + model.dof()
}

/// `(q, q̇)` of a state.
pub fn split<'a>(model: &Model, state: &'a [f64]) -> (&'a [f64], &'a [f64]) {
    state.split_at(model.nq())
}

/// The state derivative `[q̇, q̈]` of a relative-coordinate formulation:
/// `forward_dynamics(formulation, q, q̇, q̈)` writes the accelerations, then
/// [`complete_derivative`] checks them and writes `q̇` in front. The
/// `OdeSystem::derivative` of the velocity transformation and the
/// superelement (the recursive formula checks its accelerations in its
/// outward pass, through [`finite`], and writes `q̇` itself).
///
/// # Errors
/// Those of `forward_dynamics`, and [`DynamicsError::NonFinite`] as
/// [`complete_derivative`].
#[inline]
pub fn derivative<F: Formulation>(
    formulation: &mut F,
    state: &[f64],
    rate: &mut [f64],
    forward_dynamics: impl FnOnce(&mut F, &[f64], &[f64], &mut [f64]) -> Result<(), DynamicsError>,
) -> Result<(), DynamicsError> {
    let nq = formulation.model().nq();
    let (q, v) = state.split_at(nq);
    forward_dynamics(formulation, q, v, &mut rate[nq..])?;
    complete_derivative(formulation.model(), state, rate)
}

/// Completes a state derivative whose accelerations (`rate[nq..]`) the
/// formulation has written: checks them and writes `q̇(q, v)` in front.
///
/// # Errors
/// [`DynamicsError::NonFinite`] when an acceleration is NaN or infinite.
#[inline]
pub fn complete_derivative(
    model: &Model,
    state: &[f64],
    rate: &mut [f64],
) -> Result<(), DynamicsError> {
    let nq = model.nq();
    let (q, v) = state.split_at(nq);
    let (dq, dv) = rate.split_at_mut(nq);
    // `a * 0` is 0 for a finite `a` and NaN otherwise: one branch for all.
    finite(dv.iter().fold(0.0, |probe, a| probe + a * 0.0))?;
    model.tree().configuration_rate(q, v, dq);
    Ok(())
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

/// The end-of-step projection of the state `[q, q̇]`: a spatial basebody's
/// Euler parameters divided by their norm (`shared/spec/full-vehicle.md`:
/// after each full step, not at the stages); nothing for a planar one.
#[inline]
pub fn normalize(model: &Model, state: &mut [f64]) {
    model.tree().basebody().normalize(&mut state[..model.nq()]);
}

/// The state of positions `q` and velocities `v`.
pub fn initial_state(model: &Model, q: &[f64], v: &[f64], state: &mut [f64]) {
    let (sq, sv) = state.split_at_mut(model.nq());
    sq.copy_from_slice(q);
    sv.copy_from_slice(v);
}

/// Positions and velocities out of a state.
pub fn generalized(model: &Model, state: &[f64], q: &mut [f64], v: &mut [f64]) {
    let (sq, sv) = split(model, state);
    q.copy_from_slice(sq);
    v.copy_from_slice(sv);
}

/// Accelerations out of a state derivative.
pub fn generalized_acceleration(model: &Model, rate: &[f64], a: &mut [f64]) {
    a.copy_from_slice(&rate[model.nq()..]);
}
