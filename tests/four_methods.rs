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

/// The forces an evaluation computed, read from the formulation after
/// `derivative` at a state (`Formulation::forces`).
fn forces_at<F: vehsim::model::Formulation>(
    mut f: F,
    q: &[f64],
    v: &[f64],
) -> vehsim::model::AppliedForces {
    let mut x = vec![0.0; f.dimension()];
    f.initial_state(q, v, &mut x).unwrap();
    let mut dx = vec![0.0; f.dimension()];
    f.derivative(0.0, &x, &mut dx).unwrap();
    f.forces().clone()
}

/// Every method exposes the same forces after an evaluation (tire loads,
/// joint forces, body wrenches), and they are those of the state it was
/// given, not of an earlier one: at two states of the paper vehicle and of
/// the full car, against the recursive formula's and against
/// `Model::applied_forces` evaluated on the state's own kinematics.
#[test]
fn every_method_exposes_the_forces_of_its_last_evaluation() {
    let full_car =
        Model::from_toml(vehsim::models::FULL_CAR_TOML, std::path::Path::new("models")).unwrap();
    for model in [vehsim::paper_vehicle(), full_car] {
        let model = Arc::new(model);
        let (eq, v0) = vehsim::initial_state(&model).unwrap();
        let height = match model.space() {
            vehsim::model::Space::Planar => 1,
            vehsim::model::Space::Spatial => 2,
        };
        let mut previous: Option<Vec<f64>> = None;
        for raised in [0.0, 0.02] {
            let mut q = eq.q.clone();
            q[height] += raised;
            let mut v = v0.clone();
            v[height] = 0.3;
            let reference = forces_at(vehsim::recursive::Recursive::new(model.clone()), &q, &v);
            // The state's own forces: the generalized-force evaluation the
            // equilibrium uses, on the tree's kinematics.
            let mut generalized = vehsim::model::GeneralizedForces::new(&model);
            let mut out = vec![0.0; model.dof()];
            generalized.evaluate(&model, &q, &v, &mut out);
            let tires = reference.tires.clone();
            assert!(tires.iter().any(|&t| t > 100.0), "{}: tires {tires:?}", model.name());
            assert_eq!(generalized.applied().tires.len(), tires.len());
            for (a, b) in generalized.applied().tires.iter().zip(&tires) {
                assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{}: {a} vs {b}", model.name());
            }
            if let Some(p) = &previous {
                assert_ne!(p, &tires, "{}: forces of an earlier state", model.name());
            }
            previous = Some(tires.clone());
            let others = [
                (
                    "superelement",
                    forces_at(
                        vehsim::superelement::Superelement::new(model.clone()).unwrap(),
                        &q,
                        &v,
                    ),
                ),
                (
                    "velocity-transform",
                    forces_at(
                        vehsim::velocity_transform::VelocityTransform::new(model.clone()),
                        &q,
                        &v,
                    ),
                ),
                (
                    "cartesian",
                    forces_at(
                        vehsim::cartesian::Cartesian::new(model.clone(), Default::default())
                            .unwrap(),
                        &q,
                        &v,
                    ),
                ),
            ];
            for (name, f) in others {
                let close = |a: &[f64], b: &[f64]| {
                    a.len() == b.len()
                        && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-8 * y.abs().max(1.0))
                };
                assert!(
                    close(&f.tires, &reference.tires),
                    "{name}: tires {:?} vs {:?}",
                    f.tires,
                    reference.tires
                );
                assert!(
                    close(&f.joints, &reference.joints),
                    "{name}: joints {:?} vs {:?}",
                    f.joints,
                    reference.joints
                );
                for (a, b) in f.bodies.iter().zip(&reference.bodies) {
                    assert!(
                        (a.force - b.force).norm() <= 1e-8 * b.force.norm().max(1.0),
                        "{name}: {a:?} vs {b:?}"
                    );
                    assert!(
                        (a.moment - b.moment).norm() <= 1e-8 * b.moment.norm().max(1.0),
                        "{name}: {a:?} vs {b:?}"
                    );
                }
            }
        }
    }
}

/// A sink that checks each row's forces, handed over by the driver from
/// the formulation's evaluation at the row's state, against the forces
/// recomputed from the row (`RowForces`).
struct CheckForces<'a> {
    own: vehsim::analysis::RowForces<'a>,
    rows: usize,
    worst: f64,
}

impl vehsim::driver::RowSink for CheckForces<'_> {
    fn row(&mut self, _row: &[f64]) -> Result<(), vehsim::driver::SimulationError> {
        panic!("the driver gave a row without its forces to a sink that wants them");
    }

    fn wants_forces(&self) -> bool {
        true
    }

    fn row_with_forces(
        &mut self,
        row: &[f64],
        forces: &vehsim::model::AppliedForces,
    ) -> Result<(), vehsim::driver::SimulationError> {
        let own = self.own.at(row);
        for (a, b) in
            forces.tires.iter().chain(&forces.joints).zip(own.tires.iter().chain(&own.joints))
        {
            // Relative to a kilonewton at least: a tire near lift-off
            // carries next to nothing.
            self.worst = self.worst.max((a - b).abs() / b.abs().max(1e3));
        }
        self.rows += 1;
        Ok(())
    }
}

/// Every row a sink that wants forces gets comes with the forces of its
/// own state (not of the step's last stage): against the forces
/// recomputed from the row, every method, the paper vehicle and the full
/// car, relative to the force or a kilonewton: 1e-12 for the
/// relative-coordinate methods, 1e-8 for the Cartesian one (its state,
/// and so its wheel centres, is consistent with the row's coordinates to
/// its constraint tolerance: on the bump its tire loads differ from the
/// recomputed ones by about 2e-6 N).
#[test]
fn each_row_comes_with_the_forces_of_its_state() {
    let full_car =
        Model::from_toml(vehsim::models::FULL_CAR_TOML, std::path::Path::new("models")).unwrap();
    for model in [vehsim::paper_vehicle(), full_car] {
        let model = Arc::new(model);
        let mut options = RunOptions::from_model(&model);
        options.end_time = options.end_time.min(1.5);
        for method in Method::ALL {
            let mut sink =
                CheckForces { own: vehsim::analysis::RowForces::new(&model), rows: 0, worst: 0.0 };
            vehsim::driver::simulate_streaming(&model, method, &options, &mut sink).unwrap();
            assert_eq!(sink.rows, options.steps() + 1, "{method}");
            // The Cartesian method to its agreement tolerance in this file.
            let tolerance = if method == Method::Cartesian { 1e-8 } else { 1e-12 };
            assert!(
                sink.worst <= tolerance,
                "{} {method}: forces off by {:e}",
                model.name(),
                sink.worst
            );
        }
    }
}
