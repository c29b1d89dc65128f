//! The recursive formula against the velocity transformation on random
//! trees (branching, depth, both joint kinds, random geometry; planar models
//! with every force element, and spatial trees on planar or spatial
//! basebodies): forward dynamics agree, inverse dynamics inverts forward
//! dynamics, and the mass matrix implied by the recursive passes is `TᵀMT`.

use proptest::prelude::*;
use vehsim_model::Model;
use vehsim_model::strategies::{close, model_and_state, spatial_model_and_state};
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
}
