//! The paper vehicle, measured in one run:
//!
//! - `evaluation`: one evaluation of the equations of motion (state
//!   derivative) for each method and solver, beside two references: the
//!   vehicle's equations hand-specialized (`vehsim_suite::hand_coded`, the
//!   physical limit of one core) and a peer library, `phyz-rigid`'s ABA on
//!   the same tree given the same generalized forces (forces precomputed,
//!   so it does less than the vehsim methods);
//! - `full_run`: the whole 4 s run of the spec (equilibrium, 4000 RK4 steps,
//!   recording) for each method, and the hand-coded equations in the same
//!   RK4 loop.
//!
//! `cargo bench --bench paper`; results in `docs/performance.md`.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use vehsim::cartesian::{Cartesian, CartesianOptions, KktSolver};
use vehsim::model::{Formulation, GeneralizedForces};
use vehsim::recursive::Recursive;
use vehsim::superelement::Superelement;
use vehsim::velocity_transform::{Solver, VelocityTransform};
use vehsim::{FormulationOptions, Method, RunOptions, simulate};

#[path = "support/peers.rs"]
mod peers;

/// A state on the bump, away from equilibrium.
fn state<F: Formulation>(f: &mut F) -> Vec<f64> {
    let model = vehsim::paper_vehicle();
    let (eq, mut v) = vehsim::initial_state(&model).unwrap();
    let mut q = eq.q.clone();
    q[0] = 2.6; // front tire on the bump
    q[1] += 0.01;
    v[1] = 0.2;
    let mut x = vec![0.0; f.dimension()];
    f.initial_state(&q, &v, &mut x).unwrap();
    x
}

fn evaluate<F: Formulation>(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    mut f: F,
) {
    let x = state(&mut f);
    let mut dx = vec![0.0; x.len()];
    group.bench_function(name, |b| b.iter(|| f.derivative(0.0, black_box(&x), &mut dx).unwrap()));
}

fn evaluation(c: &mut Criterion) {
    let model = Arc::new(vehsim::paper_vehicle());
    let mut group = c.benchmark_group("evaluation");
    let cartesian = |solver| CartesianOptions { solver, ..CartesianOptions::default() };
    evaluate(
        &mut group,
        "cartesian",
        Cartesian::new(Arc::clone(&model), cartesian(KktSolver::Tree)).unwrap(),
    );
    evaluate(
        &mut group,
        "cartesian-dense",
        Cartesian::new(Arc::clone(&model), cartesian(KktSolver::Dense)).unwrap(),
    );
    evaluate(&mut group, "velocity-transform", VelocityTransform::new(Arc::clone(&model)));
    evaluate(
        &mut group,
        "velocity-transform-dense",
        VelocityTransform::with_solver(Arc::clone(&model), Solver::Dense),
    );
    evaluate(&mut group, "superelement", Superelement::new(Arc::clone(&model)).unwrap());
    evaluate(&mut group, "recursive", Recursive::new(Arc::clone(&model)));

    // The hand-coded equations at the same state.
    let mut rec = Recursive::new(Arc::clone(&model));
    let x = state(&mut rec);
    let xa: [f64; 10] = x.clone().try_into().unwrap();
    let mut dxa = [0.0; 10];
    group.bench_function("hand-coded", |b| {
        b.iter(|| vehsim_suite::hand_coded::derivative(black_box(&xa), &mut dxa))
    });

    // phyz-rigid's ABA, given vehsim's generalized forces at that state.
    let peer = peers::paper_vehicle();
    let mut forces = vec![0.0; 5];
    GeneralizedForces::new(&model).evaluate(&model, &x[..5], &x[5..], &mut forces);
    let peer_state = peers::state(&peer, &x[..5], &x[5..], &forces);
    let mut qdd = [0.0; 5];
    group.bench_function("phyz-rigid-aba", |b| {
        b.iter(|| peers::forward_dynamics(&peer, black_box(&peer_state), &mut qdd))
    });
    group.finish();
}

fn full_run(c: &mut Criterion) {
    let model = Arc::new(vehsim::paper_vehicle());
    let mut group = c.benchmark_group("full_run");
    group.sample_size(30);
    for method in Method::ALL {
        let options = RunOptions::from_model(&model);
        group.bench_with_input(BenchmarkId::new(method.name(), "sparse"), &method, |b, &m| {
            b.iter(|| black_box(simulate(&model, m, &options).unwrap()))
        });
    }
    for method in [Method::Cartesian, Method::VelocityTransform] {
        let mut options = RunOptions::from_model(&model);
        options.formulation =
            FormulationOptions { solver: vehsim::Solver::Dense, ..options.formulation };
        group.bench_with_input(BenchmarkId::new(method.name(), "dense"), &method, |b, &m| {
            b.iter(|| black_box(simulate(&model, m, &options).unwrap()))
        });
    }
    // The hand-coded equations in the same RK4 loop, from the same state.
    let (eq, v) = vehsim::initial_state(&model).unwrap();
    let options = RunOptions::from_model(&model);
    group.bench_function(BenchmarkId::new("hand-coded", "rk4"), |b| {
        b.iter(|| {
            black_box(vehsim_suite::hand_coded::run(&eq.q, &v, options.steps(), options.step))
        })
    });
    group.finish();
}

criterion_group!(benches, evaluation, full_run);
criterion_main!(benches);
