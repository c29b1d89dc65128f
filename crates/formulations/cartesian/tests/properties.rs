//! The Cartesian formulation on random planar trees (branching, depth
//! above one, both joint kinds, every force element) and on random spatial
//! vehicles (at least four links deep, 3-D axes, inertia tensors, tires on
//! two tracks): at consistent states its `Q̈`, read back as `q̈`, equals
//! the recursive formula's; the tree solver equals the dense LU of Eq. (2);
//! the projection restores the constraints; the joint variables read back
//! from `Q` are the generalized coordinates.

use proptest::prelude::*;
use vehsim_cartesian::{Cartesian, CartesianOptions, KktSolver, Stabilization};
use vehsim_integrate::OdeSystem;
use vehsim_model::strategies::{close, model_and_state, spatial_vehicle, with_state};
use vehsim_model::{Formulation, Model};
use vehsim_recursive::Recursive;

const MAX_BODIES: usize = 12;

fn options(solver: KktSolver) -> CartesianOptions {
    CartesianOptions { solver, stabilization: Stabilization::PROJECTION, violation_limit: 0.0 }
}

/// `Q̈` of Eq. (2), mapped to `q̈`, is the recursive formula's `q̈`, with
/// either solver.
fn accelerations_are_the_recursive_ones(
    model: &Model,
    q: &[f64],
    v: &[f64],
) -> Result<(), TestCaseError> {
    let n = model.dof();
    let mut expected = vec![0.0; n];
    Recursive::new(model.clone()).forward_dynamics(q, v, &mut expected).unwrap();
    for solver in [KktSolver::Tree, KktSolver::Dense] {
        let mut c = Cartesian::new(model.clone(), options(solver)).unwrap();
        let mut x = vec![0.0; c.dimension()];
        c.initial_state(q, v, &mut x).unwrap();
        let mut dx = vec![0.0; c.dimension()];
        c.derivative(0.0, &x, &mut dx).unwrap();
        let mut qdd = vec![0.0; n];
        c.generalized_acceleration(&x, &dx, &mut qdd);
        close(&qdd, &expected, 1e-9)?;
    }
    Ok(())
}

/// The generalized coordinates read back from `Q, Q̇` are the ones the
/// state was built from (a spatial chassis' Euler parameters up to sign),
/// and that state satisfies the constraints.
fn generalized_coordinates_round_trip(
    model: &Model,
    q: &[f64],
    v: &[f64],
) -> Result<(), TestCaseError> {
    let n = model.dof();
    let mut c = Cartesian::new(model.clone(), options(KktSolver::Tree)).unwrap();
    let mut x = vec![0.0; c.dimension()];
    c.initial_state(q, v, &mut x).unwrap();
    let (mut q2, mut v2) = (vec![0.0; model.nq()], vec![0.0; n]);
    c.generalized(&x, &mut q2, &mut v2);
    close(&q2, q, 1e-12)?;
    close(&v2, v, 1e-12)?;
    let mut d = [0.0; 2];
    c.diagnostics(&x, &mut d);
    prop_assert!(d[0] < 1e-12 && d[1] < 1e-11, "violations {d:?}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn cartesian_accelerations_are_the_recursive_ones((model, q, v) in model_and_state(MAX_BODIES)) {
        accelerations_are_the_recursive_ones(&model, &q, &v)?;
    }

    #[test]
    fn generalized_coordinates_round_trip_planar((model, q, v) in model_and_state(MAX_BODIES)) {
        generalized_coordinates_round_trip(&model, &q, &v)?;
    }

    /// The tree solver and the dense LU give the same multipliers.
    #[test]
    fn tree_and_dense_solvers_agree((model, q, v) in model_and_state(MAX_BODIES)) {
        let mut reactions = Vec::new();
        for solver in [KktSolver::Tree, KktSolver::Dense] {
            let mut c = Cartesian::new(model.clone(), options(solver)).unwrap();
            let mut x = vec![0.0; c.dimension()];
            c.initial_state(&q, &v, &mut x).unwrap();
            let mut dx = vec![0.0; c.dimension()];
            c.derivative(0.0, &x, &mut dx).unwrap();
            reactions.push(c.reactions().iter().flat_map(|r| [r.force.x, r.force.y, r.moment.z]).collect::<Vec<_>>());
        }
        close(&reactions[0], &reactions[1], 1e-8)?;
    }

    /// A perturbed state is projected back onto `Φ = 0`, `Φ_Q Q̇ = 0`.
    #[test]
    fn projection_restores_the_constraints(
        (model, q, v) in model_and_state(MAX_BODIES),
        noise in prop::collection::vec(-1e-4..1e-4f64, 80),
    ) {
        let mut c = Cartesian::new(model, options(KktSolver::Tree)).unwrap();
        let mut x = vec![0.0; c.dimension()];
        c.initial_state(&q, &v, &mut x).unwrap();
        for (k, xi) in x.iter_mut().enumerate() {
            *xi += noise[k % noise.len()];
        }
        let (phi, phi_dot) = c.project(&mut x, 1e-12).unwrap();
        let mut d = [0.0; 2];
        c.diagnostics(&x, &mut d);
        prop_assert!(d[0] <= 1e-12 && d[1] <= 1e-10, "violations after projection {d:?}");
        prop_assert!(phi <= 1e-12 && phi_dot <= 1e-10 && phi == d[0], "reported {phi:e} {phi_dot:e}");
    }

    /// A step's state beyond the violation limit fails the step (the
    /// driver's `project` hook), whichever the stabilization; within it,
    /// the step stands.
    #[test]
    fn steps_beyond_the_violation_limit_fail(
        (model, q, v) in model_and_state(MAX_BODIES),
        kick in 1e-5..1e-3f64,
        baumgarte in any::<bool>(),
    ) {
        let stabilization =
            if baumgarte { Stabilization::BAUMGARTE } else { Stabilization::PROJECTION };
        let limit = 1e-6;
        let options = CartesianOptions { stabilization, violation_limit: limit, ..options(KktSolver::Tree) };
        let mut c = Cartesian::new(model, options).unwrap();
        let mut x = vec![0.0; c.dimension()];
        c.initial_state(&q, &v, &mut x).unwrap();
        let mut consistent = x.clone();
        OdeSystem::project(&mut c, 0.0, &mut consistent).unwrap();
        // Move every body: most moves leave some joint.
        for (k, xi) in x.iter_mut().enumerate() {
            *xi += kick * (k as f64).sin();
        }
        let mut d = [0.0; 2];
        c.diagnostics(&x, &mut d);
        let violated = d[0].max(d[1]);
        let result = OdeSystem::project(&mut c, 0.0, &mut x);
        if baumgarte && violated > limit {
            prop_assert!(
                matches!(result, Err(vehsim_model::DynamicsError::ConstraintViolation { violation, tolerance })
                    if violation == violated && tolerance == limit),
                "{result:?}"
            );
        } else {
            prop_assert!(result.is_ok(), "within the limit or projected back: {result:?}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn spatial_accelerations_are_the_recursive_ones((model, q, v) in with_state(spatial_vehicle(MAX_BODIES, true))) {
        accelerations_are_the_recursive_ones(&model, &q, &v)?;
    }

    #[test]
    fn generalized_coordinates_round_trip_spatial((model, q, v) in with_state(spatial_vehicle(MAX_BODIES, true))) {
        generalized_coordinates_round_trip(&model, &q, &v)?;
    }

    /// A perturbed spatial state is projected back onto `Φ = 0` (the
    /// normalization constraints included) and `Φ_Q Q̇ = 0`.
    #[test]
    fn spatial_projection_restores_the_constraints(
        (model, q, v) in with_state(spatial_vehicle(MAX_BODIES, true)),
        noise in prop::collection::vec(-1e-4..1e-4f64, 80),
    ) {
        let mut c = Cartesian::new(model, options(KktSolver::Tree)).unwrap();
        let mut x = vec![0.0; c.dimension()];
        c.initial_state(&q, &v, &mut x).unwrap();
        for (k, xi) in x.iter_mut().enumerate() {
            *xi += noise[k % noise.len()];
        }
        c.project(&mut x, 1e-12).unwrap();
        let mut d = [0.0; 2];
        c.diagnostics(&x, &mut d);
        prop_assert!(d[0] <= 1e-12 && d[1] <= 1e-10, "violations after projection {d:?}");
    }

    /// The violation a projection keeps for the diagnostics of the state it
    /// left (a run's row) is the one the constraints give at that state, to
    /// the bit: a consistent state projected again is left as it is, with
    /// its violation known.
    #[test]
    fn the_violation_a_projection_keeps_is_the_states(
        (model, q, v) in with_state(spatial_vehicle(MAX_BODIES, true)),
        noise in prop::collection::vec(-1e-4..1e-4f64, 80),
    ) {
        let mut c = Cartesian::new(model.clone(), options(KktSolver::Tree)).unwrap();
        let mut x = vec![0.0; c.dimension()];
        c.initial_state(&q, &v, &mut x).unwrap();
        for (k, xi) in x.iter_mut().enumerate() {
            *xi += noise[k % noise.len()];
        }
        c.project(&mut x, 1e-12).unwrap();
        c.project(&mut x, 1e-10).unwrap();
        let (mut kept, mut fresh) = ([0.0; 2], [0.0; 2]);
        c.diagnostics(&x, &mut kept);
        Cartesian::new(model, options(KktSolver::Tree)).unwrap().diagnostics(&x, &mut fresh);
        prop_assert_eq!(kept.map(f64::to_bits), fresh.map(f64::to_bits), "{:?} kept, {:?} evaluated", kept, fresh);
    }
}
