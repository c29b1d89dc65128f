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
//!
//! `profile_eval tree-N COUNT` (or `chain-N`) evaluates the recursive
//! formula on the scaling benchmark's tree (chain) of `N` links
//! (`vehsim_suite::scaling`) at `q = 0`, `q̇ = 0.1`, for the cost of the
//! general passes on a model without struts.
//!
//! `PROFILE_MODEL=models/full-car.toml profile_eval METHOD` (or `run
//! METHOD`) evaluates or runs another model file instead of the paper
//! vehicle (the hand-coded reference is the paper vehicle's only); a model
//! with loops is evaluated at its file's initial state.
//!
//! `profile_eval ratio METHOD ROUNDS COUNT` times `COUNT` runs of `METHOD`
//! and `COUNT` runs of the hand-coded loop in turn, `ROUNDS` times in one
//! process, and prints each round's ratio and their median: the full-run
//! target of issue 6 measured so that a slow phase of the machine lands on
//! both sides of a round.

use std::sync::Arc;

use vehsim::model::{Formulation, Model};
use vehsim::{Method, RunOptions, simulate};

/// The paper vehicle and its run settings, read once, outside any timing.
struct Spec {
    model: Arc<Model>,
    options: RunOptions,
    /// The static equilibrium's positions and the start rates.
    q0: Vec<f64>,
    v0: Vec<f64>,
}

impl Spec {
    fn new() -> Self {
        let model = Arc::new(match std::env::var("PROFILE_MODEL") {
            Ok(path) => vehsim::load_model(std::path::Path::new(&path)).expect("model file"),
            Err(_) => vehsim::paper_vehicle(),
        });
        let options = RunOptions::from_model(&model);
        let (eq, v0) = vehsim::initial_state(&model).expect("equilibrium");
        Self { model, options, q0: eq.q, v0 }
    }

    /// The state the evaluations are timed at: the equilibrium, the chassis
    /// raised by 1 cm (`y_B` planar, `z_B` spatial).
    const RAISED: f64 = 0.01;

    /// The index of the chassis' height in a formulation's state.
    fn height(&self) -> usize {
        match self.model.space() {
            vehsim::model::Space::Planar => 1,
            vehsim::model::Space::Spatial => 2,
        }
    }

    /// `count` evaluations of `f`'s equations of motion.
    fn evaluate<F: Formulation>(&self, mut f: F, count: usize) -> f64 {
        let mut x = vec![0.0; f.dimension()];
        f.initial_state(&self.q0, &self.v0, &mut x).expect("initial state");
        // A mechanism (loops, a held basebody) is evaluated at its own
        // initial state: raising it would leave its constraints.
        if self.model.loops().is_empty() {
            x[self.height()] += Self::RAISED;
        }
        evaluate_at(&mut f, &x, count)
    }

    /// `count` evaluations of `method`'s equations of motion.
    fn evaluate_method(&self, method: Method, count: usize) -> f64 {
        let model = self.model.clone();
        match method {
            Method::Recursive => self.evaluate(vehsim::recursive::Recursive::new(model), count),
            Method::VelocityTransform => {
                self.evaluate(vehsim::velocity_transform::VelocityTransform::new(model), count)
            }
            Method::Superelement => {
                self.evaluate(vehsim::superelement::Superelement::new(model).unwrap(), count)
            }
            Method::Cartesian => self.evaluate(
                vehsim::cartesian::Cartesian::new(model, self.options.cartesian()).unwrap(),
                count,
            ),
        }
    }

    /// The hand-coded reference at the state [`evaluate`](Self::evaluate) uses.
    fn evaluate_hand_coded(&self, count: usize) -> f64 {
        let mut x = vehsim_suite::hand_coded::state(&self.q0, &self.v0);
        x[1] += Self::RAISED;
        let mut dx = [0.0; 10];
        let mut sum = 0.0;
        for _ in 0..count {
            vehsim_suite::hand_coded::derivative(std::hint::black_box(&x), &mut dx);
            sum += dx[9];
        }
        sum
    }

    /// `count` whole runs with `method` (each finds its equilibrium, as
    /// `vehsim::simulate` does).
    fn run_method(&self, method: Method, count: usize) -> f64 {
        let mut sum = 0.0;
        for _ in 0..count {
            let run = simulate(&self.model, method, &self.options).expect("run");
            sum += run.row(run.len() - 1)[1];
        }
        sum
    }

    /// `count` runs of the hand-coded equations in the full-run benchmark's
    /// RK4 loop (no equilibrium, no recording).
    fn run_hand_coded(&self, count: usize) -> f64 {
        let (steps, h) = (self.options.steps(), self.options.step);
        let mut sum = 0.0;
        for _ in 0..count {
            let x = vehsim_suite::hand_coded::run(&self.q0, &self.v0, steps, h);
            sum += std::hint::black_box(x)[1];
        }
        sum
    }
}

/// Seconds per run of `f`, over `count` runs.
fn per_run(count: usize, f: impl FnOnce(usize) -> f64) -> f64 {
    let started = std::time::Instant::now();
    std::hint::black_box(f(count));
    started.elapsed().as_secs_f64() / count as f64
}

/// `rounds` rounds of `count` runs of `method`, then `count` runs of the
/// hand-coded loop; prints each round and the median ratio.
fn ratio(method: Method, rounds: usize, count: usize) {
    let spec = Spec::new();
    let mut ratios = Vec::with_capacity(rounds);
    for round in 1..=rounds {
        let generic = per_run(count, |n| spec.run_method(method, n));
        let hand = per_run(count, |n| spec.run_hand_coded(n));
        ratios.push(generic / hand);
        println!(
            "round {round}: {method} {:.3} ms, hand-coded {:.3} ms, ratio {:.3}",
            generic * 1e3,
            hand * 1e3,
            generic / hand
        );
    }
    ratios.sort_by(f64::total_cmp);
    let (min, max) = (ratios[0], ratios[rounds - 1]);
    println!(
        "{method} / hand-coded per full run: median {:.3} (min {min:.3}, max {max:.3}, {rounds} rounds of {count} runs)",
        ratios[rounds / 2]
    );
}

/// `count` evaluations of the recursive formula on the scaling model
/// `name` (`tree-N` or `chain-N`), or `None` for another name.
fn evaluate_scaling(name: &str, count: usize) -> Option<f64> {
    use vehsim::integrate::OdeSystem;
    use vehsim_suite::scaling::{Shape, model};
    let (shape, n) = name.split_once('-')?;
    let shape = match shape {
        "tree" => Shape::Tree,
        "chain" => Shape::Chain,
        _ => return None,
    };
    let mut f = vehsim::recursive::Recursive::new(model(shape, n.parse().ok()?));
    let nq = f.dimension() / 2;
    let mut x = vec![0.0; 2 * nq];
    x[nq..].fill(0.1);
    Some(evaluate_at(&mut f, &x, count))
}

/// `count` evaluations of `f`'s state derivative at `x`; the sum of the
/// last component, so that none is optimized away.
fn evaluate_at<F: vehsim::integrate::OdeSystem>(f: &mut F, x: &[f64], count: usize) -> f64
where
    F::Error: std::fmt::Debug,
{
    let mut dx = vec![0.0; x.len()];
    let mut sum = 0.0;
    for _ in 0..count {
        f.derivative(0.0, std::hint::black_box(x), &mut dx).expect("evaluation");
        sum += dx[dx.len() - 1];
    }
    sum
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().is_some_and(|a| a == "ratio") {
        let method = args.get(1).map_or(Method::Recursive, |s| s.parse().expect("method"));
        let number =
            |k: usize, default| args.get(k).map_or(default, |s| s.parse().expect("number"));
        let (rounds, count) = (number(2, 9).max(1), number(3, 20).max(1));
        ratio(method, rounds, count);
        return;
    }
    let runs = args.first().is_some_and(|a| a == "run");
    if runs {
        args.remove(0);
    }
    let name = args.first().cloned().unwrap_or_else(|| "recursive".into());
    let count: usize =
        args.get(1).map_or(if runs { 10 } else { 16_000 }, |s| s.parse().expect("count"));
    let spec = Spec::new();
    let started = std::time::Instant::now();
    let scaling = if runs { None } else { evaluate_scaling(&name, count) };
    let sum = match (runs, name.as_str()) {
        (false, _) if let Some(sum) = scaling => sum,
        (true, "hand-coded") => spec.run_hand_coded(count),
        (true, _) => spec.run_method(name.parse().expect("method"), count),
        (false, "hand-coded") => spec.evaluate_hand_coded(count),
        (false, _) => spec.evaluate_method(name.parse().expect("method"), count),
    };
    let elapsed = started.elapsed();
    let what = if runs { "runs" } else { "evaluations" };
    println!(
        "{name}: {count} {what} in {:.2} ms ({:.0} ns each), checksum {sum:e}",
        elapsed.as_secs_f64() * 1e3,
        elapsed.as_secs_f64() * 1e9 / count as f64
    );
}
