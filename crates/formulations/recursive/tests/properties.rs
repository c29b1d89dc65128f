//! The recursive formula against the velocity transformation on random
//! trees (branching, depth, both joint kinds, random geometry; planar models
//! with every force element, spatial trees on planar or spatial
//! basebodies, and spatial vehicles from model descriptions: inertia
//! tensors, tires on two tracks): forward dynamics agree, inverse dynamics
//! inverts forward dynamics, and the mass matrix implied by the recursive
//! passes is `TᵀMT`.

use proptest::prelude::*;
use vehsim_integrate::Rk4;
use vehsim_model::strategies::{
    close, model_and_state, spatial_model_and_state, spatial_vehicle, with_state,
};
use vehsim_model::{Formulation, Model};
use vehsim_recursive::Recursive;
use vehsim_velocity_transform::VelocityTransform;

/// Bodies of the random trees (depth reaches 6 and more).
const MAX_BODIES: usize = 12;

fn forward_both(model: &Model, q: &[f64], v: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = model.dof();
    let (mut rec, mut vt) = (vec![0.0; n], vec![0.0; n]);
    Recursive::new(model.clone()).forward_dynamics(q, v, &mut rec).unwrap();
    VelocityTransform::new(model.clone()).forward_dynamics(q, v, &mut vt).unwrap();
    (rec, vt)
}

fn inverse_gives_back_the_joint_forces(
    model: &Model,
    q: &[f64],
    v: &[f64],
) -> Result<(), TestCaseError> {
    let n = model.dof();
    let mut rec = Recursive::new(model.clone());
    let mut qdd = vec![0.0; n];
    rec.forward_dynamics(q, v, &mut qdd).unwrap();
    let mut tau = vec![0.0; n];
    rec.inverse_dynamics(q, v, &qdd, &mut tau);
    // The applied joint forces at this state; zero on the basebody.
    let tree = model.tree();
    let mut state = tree.new_state();
    tree.update(&mut state, q, v);
    let mut applied = model.new_applied_forces();
    let base = tree.basebody();
    model.applied_forces(&state, &q[base.nq()..], &v[base.nv()..], &mut applied);
    let mut expected = vec![0.0; base.nv()];
    expected.extend_from_slice(&applied.joints);
    // Scale by the forces in play: weights, springs.
    let scale =
        1.0 + model.total_mass() * 9.81 + expected.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let err = tau.iter().zip(&expected).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    prop_assert!(err <= 1e-9 * scale, "inverse dynamics off by {err:e}: {tau:?} vs {expected:?}");
    Ok(())
}

fn mass_matrices_agree(model: &Model, q: &[f64]) -> Result<(), TestCaseError> {
    let from_passes = Recursive::new(model.clone()).mass_matrix(q);
    let t_m_t = VelocityTransform::new(model.clone()).mass_matrix(q);
    close(from_passes.as_slice(), t_m_t.as_slice(), 1e-10)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn forward_dynamics_agree_on_planar_models((model, q, v) in model_and_state(MAX_BODIES)) {
        let (rec, vt) = forward_both(&model, &q, &v);
        close(&rec, &vt, 1e-9)?;
    }

    #[test]
    fn forward_dynamics_agree_on_spatial_trees((model, q, v) in spatial_model_and_state(MAX_BODIES)) {
        let (rec, vt) = forward_both(&model, &q, &v);
        close(&rec, &vt, 1e-9)?;
    }

    #[test]
    fn inverse_dynamics_inverts_forward_dynamics_planar((model, q, v) in model_and_state(MAX_BODIES)) {
        inverse_gives_back_the_joint_forces(&model, &q, &v)?;
    }

    #[test]
    fn inverse_dynamics_inverts_forward_dynamics_spatial((model, q, v) in spatial_model_and_state(MAX_BODIES)) {
        inverse_gives_back_the_joint_forces(&model, &q, &v)?;
    }

    #[test]
    fn mass_matrix_of_the_passes_is_t_m_t_planar((model, q, _v) in model_and_state(MAX_BODIES)) {
        mass_matrices_agree(&model, &q)?;
    }

    #[test]
    fn mass_matrix_of_the_passes_is_t_m_t_spatial((model, q, _v) in spatial_model_and_state(MAX_BODIES)) {
        mass_matrices_agree(&model, &q)?;
    }

    #[test]
    fn forward_dynamics_agree_on_spatial_vehicles((model, q, v) in with_state(spatial_vehicle(MAX_BODIES, true))) {
        let (rec, vt) = forward_both(&model, &q, &v);
        close(&rec, &vt, 1e-9)?;
    }

    #[test]
    fn inverse_dynamics_inverts_forward_dynamics_spatial_vehicles((model, q, v) in with_state(spatial_vehicle(MAX_BODIES, true))) {
        inverse_gives_back_the_joint_forces(&model, &q, &v)?;
    }

    #[test]
    fn mass_matrix_of_the_passes_is_t_m_t_spatial_vehicles((model, q, _v) in with_state(spatial_vehicle(MAX_BODIES, true))) {
        mass_matrices_agree(&model, &q)?;
    }
}

/// The largest drift of the energy over `steps` RK4 steps of `h` from
/// `(q, v)`, with the recursive formula (and the driver's normalization of
/// the Euler parameters after each step), and the initial energy.
fn energy_drift(model: &Model, q: &[f64], v: &[f64], h: f64, steps: usize) -> (f64, f64) {
    let (nq, n, b) = (model.nq(), model.dof(), model.tree().basebody().nq());
    let tree = model.tree();
    let mut state = tree.new_state();
    let mut energy = |x: &[f64]| {
        tree.update(&mut state, &x[..nq], &x[nq..]);
        model.energy(&state, &x[b..nq]).total()
    };
    let mut rec = Recursive::new(model.clone());
    let mut x = vec![0.0; nq + n];
    rec.initial_state(q, v, &mut x).unwrap();
    let e0 = energy(&x);
    let mut rk4 = Rk4::new(nq + n);
    let mut drift = 0.0f64;
    for k in 0..steps {
        rk4.step(&mut rec, k as f64 * h, &mut x, h).unwrap();
        drift = drift.max((energy(&x) - e0).abs());
    }
    (drift, e0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// A conservative spatial vehicle (gravity, springs, undamped tires on
    /// two flat tracks, no dampers) keeps its energy over a run to RK4's
    /// accuracy: the largest drift over 30 ms shrinks at least by half when
    /// the step is four times finer, unless it is at round-off already. The
    /// drift of smooth motion shrinks 256-fold; a tire touching or leaving
    /// the road is a kink in the force, which RK4 crosses at some phase of
    /// a step, and those crossings shrink it some 5 to 20-fold on random
    /// vehicles. A force that does work (a sign error, a missing term)
    /// leaves a drift that does not shrink.
    #[test]
    fn energy_is_conserved_by_a_conservative_spatial_vehicle(
        (model, q, v) in with_state(spatial_vehicle(8, false)),
    ) {
        let (coarse, e0) = energy_drift(&model, &q, &v, 2e-4, 150);
        let (fine, _) = energy_drift(&model, &q, &v, 5e-5, 600);
        let scale = e0.abs() + model.total_mass() * 9.81;
        prop_assert!(
            coarse <= 1e-10 * scale || fine <= coarse / 2.0,
            "E0 = {e0}: drift {coarse:e} at 0.2 ms, {fine:e} at 0.05 ms"
        );
    }
}
