//! Closed loops (`shared/spec/closed-loops.md`): the model files' loop
//! vocabulary, the assembly, the mobility, and the methods on the
//! benchmarks.

use std::path::Path;
use std::sync::Arc;

use vehsim::model::Model;
use vehsim::{Method, RunOptions, SimulationError, simulate};

fn shipped(name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name);
    vehsim::load_model(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn andrews_mechanism_closes_at_its_initial_state_with_one_degree_of_freedom() {
    let model = shipped("andrews.toml");
    let initial = model.loops().initial().expect("the file gives the initial state");
    assert_eq!(initial.iterations, 0, "the file's coordinates close the loops as given");
    assert!(initial.residual < 1e-14, "residual {:e} m", initial.residual);
    let mobility = model.mobility(&initial.q);
    assert_eq!((mobility.tree, mobility.rank, mobility.dof), (10, 9, 1));
    assert!(mobility.redundant.is_empty(), "{:?}", mobility.redundant);
}

/// The test set's reference at t = 0.03 s (`shared/spec/closed-loops.md`).
const ANDREWS_AT_0_03: [(&str, f64); 7] = [
    ("beta", 15.81077119629904),
    ("theta", -15.75637105984298),
    ("gamma", 0.04082224013073101),
    ("phi", -0.5347301163226948),
    ("delta", 0.5244099658805304),
    ("omega", 0.5347301163226948),
    ("epsilon", 1.048080741042263),
];

/// The methods that run closed loops so far.
const LOOP_METHODS: [Method; 2] = [Method::VelocityTransform, Method::Recursive];

#[test]
fn andrews_mechanism_matches_the_test_set_at_0_03_s() {
    let model = Arc::new(shipped("andrews.toml"));
    for method in LOOP_METHODS {
        let run = simulate(&model, method, &RunOptions::from_model(&model))
            .unwrap_or_else(|e| panic!("{}: {e}", method.name()));
        let last = |name: &str| *run.column(name).unwrap().last().unwrap();
        assert!((last("t") - 0.03).abs() < 1e-12);
        for (name, reference) in ANDREWS_AT_0_03 {
            let error = (last(name) - reference).abs();
            assert!(
                error < 1e-6,
                "{} {name}: {} against {reference} ({error:e})",
                method.name(),
                last(name)
            );
        }
        // The initial accelerations: beta and theta, the others zero.
        let first = |name: &str| run.column(name).unwrap()[0];
        for (name, reference) in
            [("beta_ddot", 14222.4439199541), ("theta_ddot", -10666.8329399656)]
        {
            let error = (first(name) - reference).abs() / reference.abs();
            assert!(error < 1e-6, "{} {name}: {} against {reference}", method.name(), first(name));
        }
        for name in ["gamma_ddot", "phi_ddot", "delta_ddot", "omega_ddot", "epsilon_ddot"] {
            assert!(first(name).abs() < 1e-6, "{} {name}: {}", method.name(), first(name));
        }
        // The projection holds the loops closed through the run.
        let violation = run.column("constraint_violation").unwrap();
        assert!(
            violation.iter().all(|v| *v < 1e-12),
            "{} max |Φ| {:e}",
            method.name(),
            violation.iter().fold(0.0f64, |m, v| m.max(*v))
        );
    }
}

#[test]
fn methods_without_loops_refuse_a_loop_model_by_name() {
    let model = Arc::new(shipped("andrews.toml"));
    for method in Method::ALL.into_iter().filter(|m| !LOOP_METHODS.contains(m)) {
        match simulate(&model, method, &RunOptions::from_model(&model)) {
            Err(SimulationError::Unsupported { reason, .. }) => {
                assert!(reason.contains("closed loops"), "{}: {reason}", method.name())
            }
            other => panic!("{}: {:?}", method.name(), other.map(|_| ())),
        }
    }
}
