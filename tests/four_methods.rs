//! All four formulations on the shipped models, against the recursive
//! formula, over the whole run: the superelement to 1e-9 m in y_B, the
//! Cartesian method to 1e-8 m with projection (constraint violation below
//! 1e-8) and to 1e-6 m with Baumgarte stabilization; the velocity
//! transformation to 1e-9 m; dense and structured solvers alike.

use std::sync::Arc;

use vehsim::cartesian::Stabilization;
use vehsim::model::Model;
use vehsim::{FormulationOptions, Method, RunOptions, Solver, Trajectory, simulate};

fn run(
    model: &Arc<Model>,
    method: Method,
    solver: Solver,
    stabilization: Stabilization,
) -> Trajectory {
    let mut options = RunOptions::from_model(model);
    options.formulation = FormulationOptions { solver, stabilization, ..options.formulation };
    simulate(model, method, &options).unwrap_or_else(|e| panic!("{method}: {e}"))
}

fn largest_difference(a: &Trajectory, b: &Trajectory, column: &str) -> f64 {
    let (x, y) = (a.column(column).unwrap(), b.column(column).unwrap());
    x.iter().zip(&y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max)
}

fn check_model(model: Model) {
    let model = Arc::new(model);
    let reference = run(&model, Method::Recursive, Solver::Structured, Stabilization::PROJECTION);
    let cases = [
        (Method::Superelement, Solver::Structured, Stabilization::PROJECTION, 1e-9),
        (Method::VelocityTransform, Solver::Structured, Stabilization::PROJECTION, 1e-9),
        (Method::VelocityTransform, Solver::Dense, Stabilization::PROJECTION, 1e-9),
        (Method::Cartesian, Solver::Structured, Stabilization::PROJECTION, 1e-8),
        (Method::Cartesian, Solver::Dense, Stabilization::PROJECTION, 1e-8),
        (Method::Cartesian, Solver::Structured, Stabilization::BAUMGARTE, 1e-6),
    ];
    for (method, solver, stabilization, tolerance) in cases {
        let t = run(&model, method, solver, stabilization);
        let dev = largest_difference(&t, &reference, "y_B");
        assert!(
            dev <= tolerance,
            "{} {method} {solver:?} {stabilization:?}: y_B off by {dev:e} m",
            model.name()
        );
        for name in reference.coordinates.iter() {
            let dev = largest_difference(&t, &reference, name);
            assert!(dev <= 10.0 * tolerance, "{method}: {name} off by {dev:e}");
        }
        if method == Method::Cartesian {
            let maxima = t.diagnostic_maxima();
            assert_eq!(maxima.len(), 2);
            if matches!(stabilization, Stabilization::Projection { .. }) {
                assert!(maxima.iter().all(|(_, m)| *m < 1e-8), "violations {maxima:?}");
            }
        }
    }
}

#[test]
fn four_methods_agree_on_the_paper_vehicle() {
    check_model(vehsim::paper_vehicle());
}

#[test]
fn four_methods_agree_on_the_trailing_arm_vehicle() {
    check_model(vehsim::trailing_arm_vehicle());
}

/// The model file of the `own_vehicle` example, read as a user's file.
#[test]
fn four_methods_agree_on_the_three_axle_truck() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/three-axle-truck.toml");
    check_model(vehsim::load_model(&path).unwrap_or_else(|e| panic!("{e}")));
}

/// The superelement method refuses what its catalogue does not cover,
/// naming the body.
#[test]
fn superelement_refuses_a_chain_by_name() {
    let text = vehsim::TRAILING_ARM_TOML.replacen(
        "[[joints]]\nname = \"rear_pivot\"\nkind = \"revolute\"\nparent = \"chassis\"",
        "[[joints]]\nname = \"rear_pivot\"\nkind = \"revolute\"\nparent = \"front_arm\"",
        1,
    );
    assert_ne!(text, vehsim::TRAILING_ARM_TOML);
    let model = Arc::new(Model::from_toml(&text, std::path::Path::new(".")).unwrap());
    let e = simulate(&model, Method::Superelement, &RunOptions::from_model(&model)).unwrap_err();
    assert!(
        e.to_string().contains("does not cover body 'front_arm': it carries body 'rear_arm'"),
        "{e}"
    );
}

/// The many-axle vehicles of the scaling benchmark run with every method,
/// and the methods agree.
#[test]
fn four_methods_agree_on_a_four_axle_vehicle() {
    let model = vehsim::multi_axle_vehicle(4);
    assert_eq!(model.dof(), 7);
    let mut d = model.description().unwrap().clone();
    d.run.end_time = 1.5;
    check_model(Model::new(d, std::path::Path::new(".")).unwrap());
}
