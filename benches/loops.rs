//! The four methods on the closed-loop benchmarks
//! (`shared/spec/closed-loops.md`), measured in one run:
//!
//! - `loop_evaluation`: one evaluation of the equations of motion of each
//!   method at the run's initial state (the model file's, or the static
//!   equilibrium), on Andrews' mechanism, the four-bar chain of 40,
//!   Bricard's mechanism, the HMMWV on its double wishbones
//!   (`shared/spec/hmmwv.md`), the MacPherson rig
//!   (`shared/spec/macpherson.md`) and, beside them, the full car on its
//!   translational struts (no loops);
//! - `loop_run`: whole runs (initial state, RK4, projections, recording):
//!   Andrews' 0.03 s (3000 steps), Bricard's 10 s (10 000 steps), the
//!   four-bar chain of 40 over its first 2 s (400 of its 4000 steps: the
//!   20 s run takes 2.3 to 4.8 s a method), the HMMWV's, the MacPherson
//!   rig's and the full car's 4 s (4000 steps).
//!
//! `cargo bench --bench loops`; results in `docs/performance.md`.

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

const MODELS: [&str; 6] =
    ["andrews", "four-bar-chain", "bricard", "hmmwv", "macpherson-corner", "full-car"];

fn shipped(name: &str) -> Arc<Model> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("models/{name}.toml"));
    Arc::new(vehsim::load_model(&path).expect("a shipped model"))
}

fn evaluate<F: Formulation>(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    model: &Model,
    id: BenchmarkId,
    mut f: F,
) {
    let (start, v) = vehsim::initial_state(model).expect("the run's initial state");
    let mut x = vec![0.0; f.dimension()];
    f.initial_state(&start.q, &v, &mut x).unwrap();
    let mut dx = vec![0.0; x.len()];
    group.bench_function(id, |b| b.iter(|| f.derivative(0.0, black_box(&x), &mut dx).unwrap()));
}

fn evaluation(c: &mut Criterion) {
    let mut group = c.benchmark_group("loop_evaluation");
    for name in MODELS {
        let model = shipped(name);
        let options = RunOptions::from_model(&model);
        let id = |method: &str| BenchmarkId::new(method.to_owned(), name);
        let m = || Arc::clone(&model);
        evaluate(
            &mut group,
            &model,
            id("cartesian"),
            Cartesian::new(m(), options.cartesian()).unwrap(),
        );
        evaluate(&mut group, &model, id("velocity-transform"), VelocityTransform::new(m()));
        evaluate(&mut group, &model, id("superelement"), Superelement::new(m()).unwrap());
        evaluate(&mut group, &model, id("recursive"), Recursive::new(m()));
    }
    group.finish();
}

fn full_run(c: &mut Criterion) {
    let mut group = c.benchmark_group("loop_run");
    group.sample_size(10);
    for name in MODELS {
        let model = shipped(name);
        let mut options = RunOptions::from_model(&model);
        if name == "four-bar-chain" {
            options.end_time = 2.0;
        }
        for method in Method::ALL {
            group.bench_with_input(BenchmarkId::new(method.name(), name), &method, |b, &m| {
                b.iter(|| black_box(simulate(&model, m, &options).unwrap()))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, evaluation, full_run);
criterion_main!(benches);
