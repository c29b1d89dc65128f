//! The paper's study: every method on one model, timed and checked
//! against the recursive formula (`vehsim compare`).

use std::sync::Arc;
use std::time::{Duration, Instant};

use vehsim_cartesian::Stabilization;
use vehsim_model::Model;

use crate::{Method, RunOptions, SimulationError, Trajectory, simulate};

/// The paper's Table 1: simulation time of its 4 s run, seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperTime {
    /// IBM PC/AT with an 80287 coprocessor.
    pub pc_at: f64,
    /// CDC Cyber 180/830.
    pub cyber: f64,
}

impl Method {
    /// The paper's time for this method (Table 1).
    pub fn paper_time(self) -> PaperTime {
        match self {
            Method::Cartesian => PaperTime { pc_at: 1944.90, cyber: 563.662 },
            Method::VelocityTransform => PaperTime { pc_at: 1171.89, cyber: 335.241 },
            Method::Superelement => PaperTime { pc_at: 593.79, cyber: 145.036 },
            Method::Recursive => PaperTime { pc_at: 163.12, cyber: 28.658 },
        }
    }

    /// The largest deviations from the recursive formula allowed for
    /// `y_B` (m), `y_B_dot` (m/s), `y_B_ddot` (m/s²) over a run: round-off
    /// for the exact rewrites, the constraint tolerance for the Cartesian
    /// method (the formulation issues' 1e-8 m with projection and 1e-6 m
    /// with Baumgarte; ten and a thousand times that for the rate and the
    /// acceleration).
    pub fn tolerance(self, stabilization: Stabilization) -> Deviation {
        let y = match (self, stabilization) {
            (Method::Cartesian, Stabilization::Projection { .. }) => 1e-8,
            (Method::Cartesian, Stabilization::Baumgarte { .. }) => 1e-6,
            _ => 1e-9,
        };
        Deviation { y, y_dot: 10.0 * y, y_ddot: 1e3 * y }
    }
}

/// Largest absolute differences of the chassis' vertical motion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Deviation {
    /// `y_B`, m.
    pub y: f64,
    /// `y_B_dot`, m/s.
    pub y_dot: f64,
    /// `y_B_ddot`, m/s².
    pub y_ddot: f64,
}

impl Deviation {
    /// The largest differences between two runs over every row.
    pub fn between(a: &Trajectory, b: &Trajectory) -> Deviation {
        let largest = |name: &str| match (a.column(name), b.column(name)) {
            (Some(x), Some(y)) => x.iter().zip(&y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max),
            _ => f64::INFINITY,
        };
        Deviation { y: largest("y_B"), y_dot: largest("y_B_dot"), y_ddot: largest("y_B_ddot") }
    }

    /// Whether every component is within `tolerance`.
    pub fn within(&self, tolerance: &Deviation) -> bool {
        self.y <= tolerance.y && self.y_dot <= tolerance.y_dot && self.y_ddot <= tolerance.y_ddot
    }
}

/// One method's timed runs.
#[derive(Debug, Clone)]
pub struct MethodRun {
    /// The method.
    pub method: Method,
    /// Wall time of each timed run (after a warm-up): the whole
    /// `simulate` call, equilibrium included, no file I/O.
    pub times: Vec<Duration>,
    /// The run.
    pub trajectory: Trajectory,
    /// Its largest deviation from the recursive formula.
    pub deviation: Deviation,
    /// What is allowed.
    pub tolerance: Deviation,
}

impl MethodRun {
    fn sorted_ms(&self) -> Vec<f64> {
        let mut t: Vec<f64> = self.times.iter().map(|d| d.as_secs_f64() * 1e3).collect();
        t.sort_by(f64::total_cmp);
        t
    }

    /// Median wall time, ms.
    pub fn median_ms(&self) -> f64 {
        let t = self.sorted_ms();
        let n = t.len();
        if n % 2 == 1 { t[n / 2] } else { 0.5 * (t[n / 2 - 1] + t[n / 2]) }
    }

    /// Fastest run, ms.
    pub fn min_ms(&self) -> f64 {
        self.sorted_ms()[0]
    }

    /// Slowest run, ms.
    pub fn max_ms(&self) -> f64 {
        *self.sorted_ms().last().expect("at least one run")
    }
}

/// Every method on one model.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The model's name.
    pub model: String,
    /// The runs, in the order of the paper's Table 1.
    pub runs: Vec<MethodRun>,
    /// Methods that could not run this model, and why (the superelement
    /// method covers its catalogue only).
    pub skipped: Vec<(Method, String)>,
    /// The settings of the runs.
    pub options: RunOptions,
}

/// A method that disagrees with the recursive formula beyond its tolerance.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{method} disagrees with recursive: largest |Δy_B| {:.3e} m, |Δy_B_dot| {:.3e} m/s, |Δy_B_ddot| {:.3e} m/s² (allowed {:.0e}, {:.0e}, {:.0e})",
    deviation.y, deviation.y_dot, deviation.y_ddot, tolerance.y, tolerance.y_dot, tolerance.y_ddot
)]
pub struct Disagreement {
    /// The method.
    pub method: Method,
    /// Its deviation.
    pub deviation: Deviation,
    /// What is allowed.
    pub tolerance: Deviation,
}

impl Comparison {
    /// The recursive formula's run (the reference).
    pub fn reference(&self) -> &MethodRun {
        self.runs
            .iter()
            .find(|r| r.method == Method::Recursive)
            .expect("the recursive formula always runs")
    }

    /// The first method beyond its tolerance, if any.
    pub fn check(&self) -> Result<(), Disagreement> {
        for r in &self.runs {
            if !r.deviation.within(&r.tolerance) {
                return Err(Disagreement {
                    method: r.method,
                    deviation: r.deviation,
                    tolerance: r.tolerance,
                });
            }
        }
        Ok(())
    }
}

/// Runs every method on `model`: a warm-up run, then `repeats` timed runs;
/// `progress(method, done, total)` is called before each run.
///
/// # Errors
/// When a run fails (the superelement method's refusal of a model outside
/// its catalogue is recorded in [`Comparison::skipped`] instead).
pub fn compare(
    model: &Arc<Model>,
    options: &RunOptions,
    repeats: usize,
    mut progress: impl FnMut(Method, usize, usize),
) -> Result<Comparison, SimulationError> {
    let repeats = repeats.max(1);
    let total = Method::ALL.len() * (repeats + 1);
    let mut done = 0;
    let mut runs = Vec::new();
    let mut skipped = Vec::new();
    for method in Method::ALL {
        progress(method, done, total);
        let warm_up = match simulate(model, method, options) {
            Ok(t) => t,
            Err(SimulationError::Unsupported { reason, .. }) if method == Method::Superelement => {
                skipped.push((method, reason));
                done += repeats + 1;
                continue;
            }
            Err(e) => return Err(e),
        };
        done += 1;
        let mut times = Vec::with_capacity(repeats);
        let mut trajectory = warm_up;
        for _ in 0..repeats {
            progress(method, done, total);
            let started = Instant::now();
            trajectory = simulate(model, method, options)?;
            times.push(started.elapsed());
            done += 1;
        }
        runs.push(MethodRun {
            method,
            times,
            trajectory,
            deviation: Deviation::default(),
            tolerance: method.tolerance(options.formulation.stabilization),
        });
    }
    let reference = runs
        .iter()
        .find(|r| r.method == Method::Recursive)
        .expect("recursive runs")
        .trajectory
        .clone();
    for r in &mut runs {
        r.deviation = Deviation::between(&r.trajectory, &reference);
    }
    Ok(Comparison { model: model.name().to_owned(), runs, skipped, options: *options })
}
