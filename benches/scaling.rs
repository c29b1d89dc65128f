//! One evaluation of the equations of motion against model size: chains
//! and binary trees of n = 2, 4, ..., 128 links on a moving basebody, the
//! recursive formula against the velocity transformation.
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
const SIZES: [usize; 7] = [2, 4, 8, 16, 32, 64, 128];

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
        for n in SIZES {
            let m = Arc::new(model(shape, n));
            let x = state(&m);
            let mut dx = vec![0.0; x.len()];
            let mut rec = Recursive::new(Arc::clone(&m));
            group.bench_with_input(BenchmarkId::new("recursive", n), &n, |b, _| {
                b.iter(|| evaluate(&mut rec, &x, &mut dx))
            });
            let mut vt = VelocityTransform::new(Arc::clone(&m));
            group.bench_with_input(BenchmarkId::new("velocity-transform", n), &n, |b, _| {
                b.iter(|| evaluate(&mut vt, &x, &mut dx))
            });
        }
        group.finish();
    }
}

/// Suspensions under one chassis in the many-axle benchmark.
const AXLES: [usize; 6] = [2, 4, 8, 16, 32, 64];

/// All four methods on vehicles with n of the paper's suspensions.
fn scaling_axles(c: &mut Criterion) {
    let mut group = c.benchmark_group("scaling_axles");
    for n in AXLES {
        let m = Arc::new(vehsim::multi_axle_vehicle(n));
        let x = state(&m);
        let mut dx = vec![0.0; x.len()];
        let options = vehsim::cartesian::CartesianOptions::default();
        let mut cartesian = vehsim::cartesian::Cartesian::new(Arc::clone(&m), options).unwrap();
        // The Cartesian state is (Q, Q̇): build it from the same q, q̇.
        let mut xc = vec![0.0; cartesian.dimension()];
        vehsim::model::Formulation::initial_state(
            &mut cartesian,
            &x[..m.dof()],
            &x[m.dof()..],
            &mut xc,
        )
        .unwrap();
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
