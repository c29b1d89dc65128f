//! One evaluation of the equations of motion against model size: chains
//! and binary trees of n = 2, 4, ..., 128, 1024 and 10 000 links on a
//! moving basebody (the recursive formula, the Cartesian method, and the
//! velocity transformation, whose `TᵀMT` is dense on a chain: to 128
//! links there), and combs of n = 2 ... 1024 of the paper's suspensions
//! under one chassis (all four methods).
//!
//! `cargo bench --bench scaling`; `cargo run --release --example bench_report`
//! turns the results into the table of `docs/performance.md` (time per
//! evaluation, log-log slopes, where the recursive formula starts to win).

use std::hint::black_box;
use std::sync::Arc;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use vehsim::integrate::OdeSystem;
use vehsim::recursive::Recursive;
use vehsim::velocity_transform::VelocityTransform;
use vehsim_suite::scaling::{Shape, model, state};

/// Link counts of the benchmark.
const SIZES: [usize; 9] = [2, 4, 8, 16, 32, 64, 128, 1024, 10_000];

/// The velocity transformation on a chain is O(n³) (its `TᵀMT` is dense:
/// every joint is an ancestor of the next): measured to this size.
const DENSE_CHAIN: usize = 128;

/// Twenty samples in two seconds after one of warm-up: the sizes to
/// 10 000 in minutes.
fn short(group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    group.sample_size(20);
    group.warm_up_time(std::time::Duration::from_secs(1));
    group.measurement_time(std::time::Duration::from_secs(2));
}

/// The Cartesian method at the state `x = (q, q̇)` of the tree's
/// coordinates, with its own state `(Q, Q̇)` built from it.
fn cartesian(m: &Arc<vehsim::model::Model>, x: &[f64]) -> (vehsim::cartesian::Cartesian, Vec<f64>) {
    let options = vehsim::cartesian::CartesianOptions::default();
    let mut cartesian = vehsim::cartesian::Cartesian::new(Arc::clone(m), options).unwrap();
    let mut xc = vec![0.0; cartesian.dimension()];
    let (q, v) = x.split_at(m.dof());
    vehsim::model::Formulation::initial_state(&mut cartesian, q, v, &mut xc).unwrap();
    (cartesian, xc)
}

fn evaluate<F: OdeSystem>(f: &mut F, x: &[f64], dx: &mut [f64])
where
    F::Error: std::fmt::Debug,
{
    f.derivative(0.0, black_box(x), dx).expect("evaluation");
    black_box(&dx);
}

fn scaling(c: &mut Criterion) {
    for shape in [Shape::Chain, Shape::Tree] {
        let mut group = c.benchmark_group(format!("scaling_{}", shape.name()));
        short(&mut group);
        for n in SIZES {
            let m = Arc::new(model(shape, n));
            let x = state(&m);
            let mut dx = vec![0.0; x.len()];
            let mut rec = Recursive::new(Arc::clone(&m));
            group.bench_with_input(BenchmarkId::new("recursive", n), &n, |b, _| {
                b.iter(|| evaluate(&mut rec, &x, &mut dx))
            });
            let (mut cartesian, xc) = cartesian(&m, &x);
            let mut dxc = vec![0.0; xc.len()];
            group.bench_with_input(BenchmarkId::new("cartesian", n), &n, |b, _| {
                b.iter(|| evaluate(&mut cartesian, &xc, &mut dxc))
            });
            if shape == Shape::Tree || n <= DENSE_CHAIN {
                let mut vt = VelocityTransform::new(Arc::clone(&m));
                group.bench_with_input(BenchmarkId::new("velocity-transform", n), &n, |b, _| {
                    b.iter(|| evaluate(&mut vt, &x, &mut dx))
                });
            }
        }
        group.finish();
    }
}

/// Suspensions under one chassis in the many-axle benchmark (a chassis of
/// 10 000 axles, 14 km long, has a beam's moment of inertia beyond the
/// model's range: 1.2e14 kg m²).
const AXLES: [usize; 7] = [2, 4, 8, 16, 32, 64, 1024];

/// All four methods on vehicles with n of the paper's suspensions.
fn scaling_axles(c: &mut Criterion) {
    let mut group = c.benchmark_group("scaling_axles");
    short(&mut group);
    for n in AXLES {
        let m = Arc::new(vehsim::multi_axle_vehicle(n));
        let x = state(&m);
        let mut dx = vec![0.0; x.len()];
        let (mut cartesian, xc) = cartesian(&m, &x);
        let mut dxc = vec![0.0; xc.len()];
        group.bench_with_input(BenchmarkId::new("cartesian", n), &n, |b, _| {
            b.iter(|| evaluate(&mut cartesian, &xc, &mut dxc))
        });
        let mut vt = VelocityTransform::new(Arc::clone(&m));
        group.bench_with_input(BenchmarkId::new("velocity-transform", n), &n, |b, _| {
            b.iter(|| evaluate(&mut vt, &x, &mut dx))
        });
        let mut se = vehsim::superelement::Superelement::new(Arc::clone(&m)).unwrap();
        group.bench_with_input(BenchmarkId::new("superelement", n), &n, |b, _| {
            b.iter(|| evaluate(&mut se, &x, &mut dx))
        });
        let mut rec = Recursive::new(Arc::clone(&m));
        group.bench_with_input(BenchmarkId::new("recursive", n), &n, |b, _| {
            b.iter(|| evaluate(&mut rec, &x, &mut dx))
        });
    }
    group.finish();
}

criterion_group!(benches, scaling, scaling_axles);
criterion_main!(benches);
