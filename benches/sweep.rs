//! The throughput of a metrics-only sweep (`docs/sweeps.md`), measured in
//! one run:
//!
//! - `sweep/case`: one case of the throughput sweep (the paper vehicle
//!   over its bump, 4 s, RK4 h = 0.001, the recursive formula): its model
//!   built from the edited file, its equilibrium, the run reduced to its
//!   metrics as it goes;
//! - `sweep/run`: the same as one run with no sweep around it (recording
//!   every row), the reference for what the sweep adds;
//! - `sweep/cases_on_1` and `sweep/cases_on_2`: 64 cases through
//!   [`Sweep::run`](vehsim::sweep::Sweep::run) on one and two threads (the
//!   scaling).
//!
//! `cargo bench --bench sweep`.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use vehsim::sweep::Settings;
use vehsim::{Method, RunOptions, simulate};

const SWEEP: &str = r#"
name = "bench"
chunk = 16
[[parameter]]
path = "springs.front_spring.stiffness"
from = 2.0e5
to = 3.5e5
count = 64
"#;

fn sweep(c: &mut Criterion) {
    let sweep = vehsim::sweep_from_toml(SWEEP, std::path::Path::new(".")).expect("the bench sweep");
    let mut group = c.benchmark_group("sweep");
    group.sample_size(20);
    let mut case = 0;
    group.bench_function("case", |b| {
        b.iter(|| {
            case = (case + 1) % 64;
            black_box(sweep.run_case(case))
        })
    });
    let model = Arc::new(vehsim::paper_vehicle());
    let options = RunOptions::from_model(&model);
    group.bench_function("run", |b| {
        b.iter(|| black_box(simulate(&model, Method::Recursive, &options).unwrap()))
    });
    group.sample_size(10);
    for jobs in [1, 2] {
        let settings = Settings { jobs: Some(jobs), ..Settings::default() };
        group.bench_function(format!("cases_on_{jobs}"), |b| {
            b.iter(|| black_box(sweep.run(&settings).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, sweep);
criterion_main!(benches);
