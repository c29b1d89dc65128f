//! Evaluations of one formulation's equations of motion on the paper
//! vehicle, for profilers: `cargo build --release --example profile_eval`,
//! then `valgrind --tool=callgrind target/release/examples/profile_eval recursive`.
//! `hand-coded` runs the hand-specialized reference (`vehsim_suite::hand_coded`)
//! at the same state, for the instruction count one core needs.
//!
//! `profile_eval run METHOD COUNT` makes `COUNT` whole runs of the spec
//! instead (`vehsim::simulate`: equilibrium, 4000 RK4 steps, recording), for
//! what a run spends outside the evaluations; `run hand-coded` the
//! full-run benchmark's loop of the hand-coded equations.

use std::sync::Arc;

use vehsim::model::Formulation;
use vehsim::{Method, RunOptions, simulate};

fn evaluate<F: Formulation>(mut f: F, count: usize) -> f64 {
    let model = vehsim::paper_vehicle();
    let (eq, v) = vehsim::initial_state(&model).expect("equilibrium");
    let mut x = vec![0.0; f.dimension()];
    f.initial_state(&eq.q, &v, &mut x).expect("initial state");
    x[1] += 0.01; // away from equilibrium
    let mut dx = vec![0.0; x.len()];
    let mut sum = 0.0;
    for _ in 0..count {
        f.derivative(0.0, std::hint::black_box(&x), &mut dx).expect("evaluation");
        sum += dx[dx.len() - 1];
    }
    sum
}

/// The hand-coded reference at the state [`evaluate`] uses.
fn evaluate_hand_coded(count: usize) -> f64 {
    let model = vehsim::paper_vehicle();
    let (eq, v) = vehsim::initial_state(&model).expect("equilibrium");
    let mut x = vehsim_suite::hand_coded::state(&eq.q, &v);
    x[1] += 0.01;
    let mut dx = [0.0; 10];
    let mut sum = 0.0;
    for _ in 0..count {
        vehsim_suite::hand_coded::derivative(std::hint::black_box(&x), &mut dx);
        sum += dx[9];
    }
    sum
}

/// `count` evaluations of `method`'s equations of motion.
fn evaluate_method(method: Method, count: usize) -> f64 {
    let model = Arc::new(vehsim::paper_vehicle());
    let options = RunOptions::from_model(&model);
    match method {
        Method::Recursive => evaluate(vehsim::recursive::Recursive::new(model), count),
        Method::VelocityTransform => {
            evaluate(vehsim::velocity_transform::VelocityTransform::new(model), count)
        }
        Method::Superelement => {
            evaluate(vehsim::superelement::Superelement::new(model).unwrap(), count)
        }
        Method::Cartesian => {
            evaluate(vehsim::cartesian::Cartesian::new(model, options.cartesian()).unwrap(), count)
        }
    }
}

/// `count` whole runs of the spec with `method`.
fn run_method(method: Method, count: usize) -> f64 {
    let model = Arc::new(vehsim::paper_vehicle());
    let options = RunOptions::from_model(&model);
    let mut sum = 0.0;
    for _ in 0..count {
        let run = simulate(&model, method, &options).expect("run");
        sum += run.row(run.len() - 1)[1];
    }
    sum
}

/// `count` runs of the hand-coded equations in the full-run benchmark's
/// RK4 loop (no equilibrium, no recording).
fn run_hand_coded(count: usize) -> f64 {
    let model = vehsim::paper_vehicle();
    let options = RunOptions::from_model(&model);
    let (eq, v) = vehsim::initial_state(&model).expect("equilibrium");
    let mut sum = 0.0;
    for _ in 0..count {
        let x = vehsim_suite::hand_coded::run(&eq.q, &v, options.steps(), options.step);
        sum += std::hint::black_box(x)[1];
    }
    sum
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let runs = args.first().is_some_and(|a| a == "run");
    if runs {
        args.remove(0);
    }
    let name = args.first().cloned().unwrap_or_else(|| "recursive".into());
    let count: usize =
        args.get(1).map_or(if runs { 10 } else { 16_000 }, |s| s.parse().expect("count"));
    let started = std::time::Instant::now();
    let sum = if runs && name == "hand-coded" {
        run_hand_coded(count)
    } else if runs {
        run_method(name.parse().expect("method"), count)
    } else if name == "hand-coded" {
        evaluate_hand_coded(count)
    } else {
        evaluate_method(name.parse().expect("method"), count)
    };
    let elapsed = started.elapsed();
    let what = if runs { "runs" } else { "evaluations" };
    println!(
        "{name}: {count} {what} in {:.2} ms ({:.0} ns each), checksum {sum:e}",
        elapsed.as_secs_f64() * 1e3,
        elapsed.as_secs_f64() * 1e9 / count as f64
    );
}
