//! The reference run of `shared/spec/paper-vehicle.md`, checked hard:
//! equilibrium, the response's onset, conservation of the mass centre's
//! forward speed, energy conservation with damping off, and the shape of the
//! response against the spec's reference figure.

use std::sync::Arc;

use vehsim::integrate::{OdeSystem, Rk4};
use vehsim::model::{EquilibriumOptions, Formulation, Model, RoadDescription};
use vehsim::{Method, RunOptions, Trajectory, simulate};

fn paper_run(method: Method) -> Trajectory {
    let model = Arc::new(vehsim::paper_vehicle());
    simulate(&model, method, &RunOptions::from_model(&model)).unwrap()
}

#[test]
fn equilibrium_of_the_paper_vehicle() {
    let model = vehsim::paper_vehicle();
    let eq = model.static_equilibrium(0.0, &EquilibriumOptions::default()).unwrap();
    assert!(eq.residual <= 1e-10, "residual {:e}", eq.residual);
    // Springs compressed, tires carrying the whole weight, nose slightly down.
    let weight = model.total_mass() * 9.81;
    assert!((eq.tire_forces.iter().sum::<f64>() - weight).abs() < 1e-8);
    assert!(eq.q[2] < 0.0 && eq.q[2] > -0.01, "theta_B = {}", eq.q[2]);
    assert!(eq.q[3] < 0.5 && eq.q[4] < 0.5);
    // The spec's reference figure: y_B about 1.245 m, tire forces 9.2 and 7.1 kN.
    assert!((eq.q[1] - 1.245).abs() < 1e-3, "y_B = {}", eq.q[1]);
    assert!((eq.tire_forces[0] - 9.2e3).abs() < 0.1e3 && (eq.tire_forces[1] - 7.1e3).abs() < 0.1e3);
}

#[test]
fn the_run_has_the_header_contract_and_4001_rows() {
    let run = paper_run(Method::VelocityTransform);
    assert_eq!(run.len(), 4001);
    assert_eq!(run.evaluations, 16001);
    let header = run.columns().join(",");
    assert!(header.starts_with(
        "t,x_B,y_B,theta_B,d_2,d_3,x_B_dot,y_B_dot,theta_B_dot,d_2_dot,d_3_dot,\
         x_B_ddot,y_B_ddot,theta_B_ddot,d_2_ddot,d_3_ddot"
    ));
    assert_eq!(run.row(0)[0], 0.0);
    assert!((run.row(4000)[0] - 4.0).abs() < 1e-12);
}

/// Nothing happens until the front tire reaches the bump at
/// `x = 3.2 m`, i.e. `t = (3.2 - 1.2) / 4 = 0.5 s`.
#[test]
fn the_response_starts_when_the_front_tire_reaches_the_bump() {
    let run = paper_run(Method::VelocityTransform);
    let (t, y) = (run.column("t").unwrap(), run.column("y_B").unwrap());
    let before = t
        .iter()
        .zip(&y)
        .filter(|(t, _)| **t <= 0.5)
        .map(|(_, yk)| (yk - y[0]).abs())
        .fold(0.0, f64::max);
    assert!(before < 1e-9, "y_B moved by {before:e} before t = 0.5 s");
    let onset = (0..y.len()).find(|&k| (y[k] - y[0]).abs() > 1e-6).unwrap();
    assert!(t[onset] > 0.5 && t[onset] < 0.55, "y_B starts moving at t = {}", t[onset]);
}

/// No horizontal force acts, so the system's mass centre keeps 4 m/s
/// (while `x_B_dot` itself varies as the chassis pitches).
#[test]
fn the_mass_centre_keeps_its_forward_speed() {
    let model = vehsim::paper_vehicle();
    let run = paper_run(Method::VelocityTransform);
    let tree = model.tree();
    let mut state = tree.new_state();
    let (mut worst, mut xb_dot_range) = (0.0f64, (f64::INFINITY, f64::NEG_INFINITY));
    for row in run.rows() {
        let (q, v) = (&row[1..6], &row[6..11]);
        tree.update(&mut state, q, v);
        let momentum: f64 = model
            .bodies()
            .iter()
            .enumerate()
            .map(|(i, b)| b.mass * state.body(i).mass_centre_velocity().x)
            .sum();
        worst = worst.max((momentum / model.total_mass() - 4.0).abs());
        xb_dot_range = (xb_dot_range.0.min(v[0]), xb_dot_range.1.max(v[0]));
    }
    assert!(worst < 1e-10, "mass-centre speed off by {worst:e}");
    let spread = xb_dot_range.1 - xb_dot_range.0;
    assert!(spread > 1e-3 && spread < 0.2, "x_B_dot varies by {spread} m/s");
}

/// The response's shape against the spec's reference figure
/// (`shared/spec/figures/paper-bump-response.png`).
#[test]
fn the_response_matches_the_reference_figure() {
    let run = paper_run(Method::VelocityTransform);
    let (t, y, theta) =
        (run.column("t").unwrap(), run.column("y_B").unwrap(), run.column("theta_B").unwrap());
    let argmax = |v: &[f64]| (0..v.len()).max_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap();
    let argmin = |v: &[f64]| (0..v.len()).min_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap();
    let (k, j) = (argmax(&y), argmin(&y));
    assert!(
        (y[k] - 1.327).abs() < 0.003 && (t[k] - 0.77).abs() < 0.03,
        "peak {} at {}",
        y[k],
        t[k]
    );
    assert!(
        (y[j] - 1.202).abs() < 0.003 && (t[j] - 2.12).abs() < 0.03,
        "trough {} at {}",
        y[j],
        t[j]
    );
    let (k, j) = (argmax(&theta), argmin(&theta));
    assert!((theta[k] - 0.046).abs() < 0.002 && (t[k] - 0.89).abs() < 0.03);
    assert!((theta[j] + 0.059).abs() < 0.002 && (t[j] - 1.29).abs() < 0.03);
}

/// The paper vehicle with its dampers and tire damping removed, on a flat
/// road.
fn undamped_paper_vehicle() -> Model {
    let mut d = vehsim::paper_vehicle().description().unwrap().clone();
    d.dampers.clear();
    for t in &mut d.tires {
        t.damping = 0.0;
    }
    d.road = RoadDescription::Flat {};
    Model::new(d, std::path::Path::new(".")).unwrap()
}

/// With damping off and a flat road the motion conserves energy: RK4 at
/// 1 ms keeps it to 1e-7 relative over 2 s of bouncing and pitching (tires
/// stay on the road and springs inside the knee, so the motion is smooth).
#[test]
fn energy_is_conserved_without_damping() {
    let model = undamped_paper_vehicle();
    let eq = model.static_equilibrium(0.0, &EquilibriumOptions::default()).unwrap();
    let mut q = eq.q.clone();
    q[1] += 0.01; // lift the chassis 1 cm and tilt it: it bounces and pitches
    q[2] += 0.005;
    let v = vec![4.0, 0.0, 0.0, 0.0, 0.0];
    let mut f = vehsim::velocity_transform::VelocityTransform::new(model.clone());
    let mut x = vec![0.0; f.dimension()];
    f.initial_state(&q, &v, &mut x).unwrap();
    let tree = model.tree();
    let mut state = tree.new_state();
    let energy = |x: &[f64], state: &mut vehsim::kinematics::KinematicState| {
        tree.update(state, &x[..5], &x[5..]);
        model.energy(&*state, &x[3..5]).total()
    };
    let e0 = energy(&x, &mut state);
    let mut rk4 = Rk4::new(x.len());
    let mut worst = 0.0f64;
    for k in 0..2000 {
        rk4.step(&mut f, k as f64 * 1e-3, &mut x, 1e-3).unwrap();
        worst = worst.max((energy(&x, &mut state) - e0).abs() / e0.abs());
    }
    assert!(worst < 1e-7, "energy drift {worst:e}");
    // It really moved: the chassis is away from equilibrium and moving.
    assert!(x[5..].iter().skip(1).any(|v| v.abs() > 1e-3), "rates {:?}", &x[5..]);
}

/// The recursive formula and the velocity transformation are exact
/// rewrites of the same equations: their runs agree to round-off.
#[test]
fn recursive_and_velocity_transform_agree_over_the_whole_run() {
    let rec = paper_run(Method::Recursive);
    let vt = paper_run(Method::VelocityTransform);
    assert_eq!(rec.columns(), vt.columns());
    let largest = |name: &str| {
        let (a, b) = (rec.column(name).unwrap(), vt.column(name).unwrap());
        a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
    };
    assert!(largest("y_B") < 1e-9, "y_B differs by {:e} m", largest("y_B"));
    assert!(largest("y_B_dot") < 1e-8, "y_B_dot differs by {:e}", largest("y_B_dot"));
    assert!(largest("y_B_ddot") < 1e-6, "y_B_ddot differs by {:e}", largest("y_B_ddot"));
    for name in ["theta_B", "d_2", "d_3"] {
        assert!(largest(name) < 1e-9, "{name} differs by {:e}", largest(name));
    }
}

/// The CSV round-trips exactly: every number parses back to the same f64.
#[test]
fn csv_numbers_round_trip_exactly() {
    let run = paper_run(Method::VelocityTransform);
    let mut text = Vec::new();
    let model = vehsim::paper_vehicle();
    vehsim::output::write_trajectory(&model, &run, vehsim::output::Format::Csv, &mut text).unwrap();
    let text = String::from_utf8(text).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), run.columns().join(","));
    for (line, row) in lines.zip(run.rows()) {
        let parsed: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        assert_eq!(parsed.as_slice(), row);
    }
}
