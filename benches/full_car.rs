//! The full car of `shared/spec/full-vehicle.md` (left bump), measured in
//! one run:
//!
//! - `full_car_evaluation`: one evaluation of the equations of motion of
//!   each method at a state on the bump;
//! - `full_car_run`: the whole 4 s run (equilibrium, 4000 RK4 steps,
//!   recording) of each method, and the planar paper vehicle's recursive
//!   run beside it (the spatial-to-planar ratio of issue 17).
//!
//! `cargo bench --bench full_car`; results in `docs/performance.md`.

use std::hint::black_box;
use std::path::Path;
use std::sync::Arc;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use vehsim::cartesian::Cartesian;
use vehsim::model::{Formulation, Model};
use vehsim::recursive::Recursive;
use vehsim::superelement::Superelement;
use vehsim::velocity_transform::VelocityTransform;
use vehsim::{Method, RunOptions, simulate};

fn full_car() -> Arc<Model> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/full-car.toml");
    Arc::new(vehsim::load_model(&path).expect("the shipped full car"))
}

/// A state on the bump, away from equilibrium: the front left wheel at
/// the bump's start, the chassis raised 1 cm and rising.
fn state<F: Formulation>(model: &Model, f: &mut F) -> Vec<f64> {
    let (eq, mut v) = vehsim::initial_state(model).unwrap();
    let mut q = eq.q.clone();
    q[0] = 2.6;
    q[2] += 0.01;
    v[2] = 0.2;
    v[3] = 0.05;
    let mut x = vec![0.0; f.dimension()];
    f.initial_state(&q, &v, &mut x).unwrap();
    x
}

fn evaluate<F: Formulation>(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    model: &Model,
    name: &str,
    mut f: F,
) {
    let x = state(model, &mut f);
    let mut dx = vec![0.0; x.len()];
    group.bench_function(name, |b| b.iter(|| f.derivative(0.0, black_box(&x), &mut dx).unwrap()));
}

fn evaluation(c: &mut Criterion) {
    let model = full_car();
    let options = RunOptions::from_model(&model);
    let mut group = c.benchmark_group("full_car_evaluation");
    let m = Arc::clone(&model);
    evaluate(&mut group, &model, "cartesian", Cartesian::new(m, options.cartesian()).unwrap());
    evaluate(&mut group, &model, "velocity-transform", VelocityTransform::new(Arc::clone(&model)));
    evaluate(&mut group, &model, "superelement", Superelement::new(Arc::clone(&model)).unwrap());
    evaluate(&mut group, &model, "recursive", Recursive::new(Arc::clone(&model)));
    group.finish();
}

fn full_run(c: &mut Criterion) {
    let model = full_car();
    let mut group = c.benchmark_group("full_car_run");
    group.sample_size(20);
    for method in Method::ALL {
        let options = RunOptions::from_model(&model);
        group.bench_with_input(BenchmarkId::new(method.name(), "full-car"), &method, |b, &m| {
            b.iter(|| black_box(simulate(&model, m, &options).unwrap()))
        });
    }
    let planar = Arc::new(vehsim::paper_vehicle());
    let options = RunOptions::from_model(&planar);
    group.bench_function(BenchmarkId::new("recursive", "paper-vehicle"), |b| {
        b.iter(|| black_box(simulate(&planar, Method::Recursive, &options).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, evaluation, full_run);
criterion_main!(benches);
