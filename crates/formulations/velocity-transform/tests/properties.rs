//! Property tests of the velocity transformation on random models.
//! (Agreement with the recursive formula is tested where both are in scope,
//! in the recursive crate and the workspace's `tests/`.)

use std::path::Path;

use proptest::prelude::*;
use vehsim_integrate::{OdeSystem, Rk4};
use vehsim_model::strategies::{model_and_state, planar_model, spatial_vehicle, with_state};
use vehsim_model::{Formulation, Model};
use vehsim_velocity_transform::VelocityTransform;

/// The same model with every force element removed: gravity alone.
fn gravity_only(model: &Model) -> Model {
    let mut d = model.description().expect("built from a description").clone();
    d.springs.clear();
    d.dampers.clear();
    d.tires.clear();
    Model::new(d, Path::new(".")).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// `Tᵀ M T` is symmetric and positive definite at any configuration.
    #[test]
    fn generalized_mass_matrix_is_spd((model, q, _v) in model_and_state(10)) {
        let mut vt = VelocityTransform::new(model);
        let m = vt.mass_matrix(&q);
        let n = m.nrows();
        for i in 0..n {
            for j in 0..n {
                prop_assert!((m[(i, j)] - m[(j, i)]).abs() <= 1e-9 * (1.0 + m[(i, j)].abs()));
            }
        }
        prop_assert!(m.clone().cholesky().is_some());
    }

    /// At rest under uniform gravity every body falls at -g and no joint moves.
    #[test]
    fn at_rest_everything_falls_together(model in planar_model(10)) {
        let model = gravity_only(&model);
        let n = model.dof();
        let mut vt = VelocityTransform::new(model);
        let q: Vec<f64> = (0..n).map(|k| 0.3 * (k as f64).sin()).collect();
        let mut x = vec![0.0; 2 * n];
        vt.initial_state(&q, &vec![0.0; n], &mut x).unwrap();
        let mut dx = vec![0.0; 2 * n];
        vt.derivative(0.0, &x, &mut dx).unwrap();
        let mut expected = vec![0.0; n];
        expected[1] = -9.81;
        for (a, e) in dx[n..].iter().zip(&expected) {
            prop_assert!((a - e).abs() < 1e-9, "q̈ = {:?}", &dx[n..]);
        }
    }

    /// With gravity alone, energy is conserved while a random tree tumbles
    /// (RK4, 0.1 ms steps, 20 ms).
    #[test]
    fn energy_is_conserved_under_gravity_alone((model, q, v) in model_and_state(8)) {
        let model = gravity_only(&model);
        let n = model.dof();
        let tree = model.tree();
        let mut state = tree.new_state();
        let mut energy = |x: &[f64]| {
            tree.update(&mut state, &x[..n], &x[n..]);
            model.energy(&state, &x[3..n]).total()
        };
        let mut vt = VelocityTransform::new(model.clone());
        let mut x = vec![0.0; 2 * n];
        vt.initial_state(&q, &v, &mut x).unwrap();
        let e0 = energy(&x);
        let mut rk4 = Rk4::new(2 * n);
        for k in 0..200 {
            rk4.step(&mut vt, k as f64 * 1e-4, &mut x, 1e-4).unwrap();
        }
        let scale = e0.abs() + model.total_mass() * 9.81;
        prop_assert!((energy(&x) - e0).abs() < 1e-8 * scale, "E0 = {e0}, E = {}", energy(&x));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// The structured solve (path-matrix pattern, branch-sparse LᵀDL) and
    /// the paper's dense solve give the same `TᵀMT` and the same `q̈`.
    #[test]
    fn structured_and_dense_solvers_agree((model, q, v) in model_and_state(12)) {
        solvers_agree(&model, &q, &v)?;
    }

    /// In 3-D (the dense root block of the basebody, the joints' tree).
    #[test]
    fn structured_and_dense_solvers_agree_in_3d((model, q, v) in with_state(spatial_vehicle(12, true))) {
        solvers_agree(&model, &q, &v)?;
    }
}

fn solvers_agree(model: &Model, q: &[f64], v: &[f64]) -> Result<(), TestCaseError> {
    use vehsim_velocity_transform::Solver;
    let n = model.dof();
    let mut structured = VelocityTransform::with_solver(model.clone(), Solver::Structured);
    let mut dense = VelocityTransform::with_solver(model.clone(), Solver::Dense);
    let (ms, md) = (structured.mass_matrix(q), dense.mass_matrix(q));
    let scale = 1.0 + md.amax();
    prop_assert!((ms - &md).amax() <= 1e-12 * scale);
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    structured.forward_dynamics(q, v, &mut a).unwrap();
    dense.forward_dynamics(q, v, &mut b).unwrap();
    let scale = 1.0 + b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let err = a.iter().zip(&b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    prop_assert!(err <= 1e-9 * scale, "q̈ differs by {err:e}");
    Ok(())
}
