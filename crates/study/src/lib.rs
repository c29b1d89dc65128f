//! The paper's study: every method on one model, timed and checked
//! against the recursive formula, beside the paper's Table 1 (`vehsim
//! compare`, and `Model.compare` in Python: both sit on this crate and
//! only print what it computes).
//!
//! ```
//! use std::sync::Arc;
//! use vehsim_driver::RunOptions;
//!
//! let model = Arc::new(vehsim_models::paper_vehicle());
//! let mut options = RunOptions::from_model(&model);
//! options.end_time = 0.2;
//! let study = vehsim_study::compare(&model, &options, 1, |_, _, _| {}).unwrap();
//! assert!(study.check().is_ok(), "the four methods agree");
//! assert_eq!(study.runs.len(), 4);
//! assert!(vehsim_study::compare(&model, &options, 0, |_, _, _| {}).is_err());
//! ```

use std::sync::Arc;
use std::time::{Duration, Instant};

use vehsim_cartesian::Stabilization;
use vehsim_model::{Model, Space};

use vehsim_driver::{Method, RunOptions, SimulationError, Trajectory, simulate};

/// The paper's Table 1: simulation time of its 4 s run, seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperTime {
    /// IBM PC/AT with an 80287 coprocessor.
    pub pc_at: f64,
    /// CDC Cyber 180/830.
    pub cyber: f64,
}

/// The paper's time for `method` (Table 1).
pub fn paper_time(method: Method) -> PaperTime {
    match method {
        Method::Cartesian => PaperTime { pc_at: 1944.90, cyber: 563.662 },
        Method::VelocityTransform => PaperTime { pc_at: 1171.89, cyber: 335.241 },
        Method::Superelement => PaperTime { pc_at: 593.79, cyber: 145.036 },
        Method::Recursive => PaperTime { pc_at: 163.12, cyber: 28.658 },
    }
}

/// What a comparison compares: the chassis of a vehicle (planar or
/// spatial), or every tree coordinate of a mechanism with loops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compared {
    /// The chassis' vertical position, velocity and acceleration.
    Planar,
    /// The chassis' height, roll and pitch.
    Spatial,
    /// Every joint coordinate, its rate and its acceleration (a model with
    /// closed loops or a fixed basebody), and a moving basebody's too.
    Mechanism,
}

impl Compared {
    /// What the study compares of `model`.
    pub fn of(model: &Model) -> Self {
        match (model.loops().is_empty(), model.space()) {
            (false, _) => Self::Mechanism,
            (true, Space::Planar) => Self::Planar,
            (true, Space::Spatial) => Self::Spatial,
        }
    }
}

/// The largest deviations from the recursive formula allowed over a
/// run in the columns [`Deviation`] checks: round-off for the exact
/// rewrites, the constraint tolerance for the Cartesian method (the
/// formulation issues' 1e-8 m with projection and 1e-6 m with
/// Baumgarte). Planar: `y_B` (m), and ten and a thousand times that for
/// `y_B_dot` (m/s) and `y_B_ddot` (m/s²); spatial: `z_B` (m), roll and
/// pitch (rad); a mechanism: each of `q`, `q̇`, `q̈` relative to the
/// reference run's largest magnitude of it (at least 1).
pub fn tolerance(
    method: Method,
    stabilization: Stabilization,
    compared: Compared,
    reference: &Trajectory,
    model: &Model,
) -> Deviation {
    let y = match (method, stabilization) {
        (Method::Cartesian, Stabilization::Projection { .. }) => 1e-8,
        (Method::Cartesian, Stabilization::Baumgarte { .. }) => 1e-6,
        // With loops the superelement method integrates its independent
        // coordinates alone, a different discretization from the projected
        // tree's (on Andrews' mechanism the recursive formula ends 1.1e-9
        // rad from the published reference, this one 1.7e-9 rad, the two
        // 6.3e-10 rad apart).
        (Method::Superelement, _) if compared == Compared::Mechanism => 1e-8,
        _ => 1e-9,
    };
    let values = match compared {
        Compared::Planar => [y, 10.0 * y, 1e3 * y],
        Compared::Spatial => [y, y, y],
        Compared::Mechanism => {
            let [q, v, a] = joint_columns(model);
            let scale = |names: &[String]| {
                names
                    .iter()
                    .filter_map(|n| reference.column(n))
                    .flat_map(|c| c.into_iter().map(f64::abs))
                    .fold(1.0, f64::max)
            };
            [y * scale(&q), y * scale(&v), y * scale(&a)]
        }
    };
    Deviation { compared, values }
}

/// The names of a mechanism's joint coordinates, rates and accelerations,
/// and, when its basebody moves (a vehicle on closed-loop suspensions),
/// the basebody's position, angles, velocities and accelerations before
/// them (a spatial chassis' roll, pitch and yaw rather than its Euler
/// parameters, whose sign is a convention).
fn joint_columns(model: &Model) -> [Vec<String>; 3] {
    let names = model.names();
    let (nq0, nv0) = (model.tree().basebody().nq(), model.tree().basebody().nv());
    if model.loops().closure().held_rows() == 0 {
        let euler: &[&str] = match model.space() {
            Space::Spatial => &vehsim_model::SPATIAL_BASEBODY_COORDINATES[3..],
            Space::Planar => &[],
        };
        let positions = names
            .position_columns()
            .iter()
            .filter(|c| !euler.contains(&c.as_str()))
            .cloned()
            .collect();
        return [positions, names.velocities().to_vec(), names.accelerations().to_vec()];
    }
    [
        names.positions()[nq0..].to_vec(),
        names.velocities()[nv0..].to_vec(),
        names.accelerations()[nv0..].to_vec(),
    ]
}

/// Largest absolute differences of the chassis' motion, or of a
/// mechanism's joints, in the columns [`Deviation::columns`] names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Deviation {
    /// Which columns.
    pub compared: Compared,
    /// One per column.
    pub values: [f64; 3],
}

impl Deviation {
    /// The columns compared: the chassis' vertical position, velocity and
    /// acceleration `y_B`, `y_B_dot`, `y_B_ddot` of a planar model (the
    /// paper's Figs. 10-12); the height, roll and pitch `z_B`, `roll_B`,
    /// `pitch_B` of a spatial one; the largest over every joint coordinate,
    /// rate and acceleration of a mechanism.
    pub const fn columns(compared: Compared) -> [&'static str; 3] {
        match compared {
            Compared::Planar => ["y_B", "y_B_dot", "y_B_ddot"],
            Compared::Spatial => ["z_B", "roll_B", "pitch_B"],
            Compared::Mechanism => ["q", "q_dot", "q_ddot"],
        }
    }

    /// The units of [`columns`](Self::columns).
    pub const fn units(compared: Compared) -> [&'static str; 3] {
        match compared {
            Compared::Planar => ["m", "m/s", "m/s²"],
            Compared::Spatial => ["m", "rad", "rad"],
            Compared::Mechanism => ["m|rad", "/s", "/s²"],
        }
    }

    /// No deviation.
    pub fn zero(compared: Compared) -> Self {
        Self { compared, values: [0.0; 3] }
    }

    /// The largest differences between two runs of `model` over every row.
    pub fn between(model: &Model, a: &Trajectory, b: &Trajectory) -> Deviation {
        Self::between_rows(model, a, b, 1)
    }

    /// The largest differences between row `k` of `a` and row `k stride`
    /// of `b` (a run at `1 / stride` of `a`'s step), over `a`'s rows.
    pub fn between_rows(model: &Model, a: &Trajectory, b: &Trajectory, stride: usize) -> Deviation {
        let largest = |name: &str| match (a.column(name), b.column(name)) {
            (Some(x), Some(y)) => x
                .iter()
                .zip(y.iter().step_by(stride))
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max),
            _ => f64::INFINITY,
        };
        let compared = Compared::of(model);
        let values = match compared {
            Compared::Mechanism => joint_columns(model)
                .map(|names| names.iter().map(|n| largest(n)).fold(0.0, f64::max)),
            _ => Self::columns(compared).map(largest),
        };
        Deviation { compared, values }
    }

    /// Whether every component is within `tolerance`.
    pub fn within(&self, tolerance: &Deviation) -> bool {
        self.values.iter().zip(&tolerance.values).all(|(v, t)| v <= t)
    }

    /// The larger of `self` and `other`, component by component.
    pub fn max(&self, other: &Deviation) -> Deviation {
        self.combine(other, f64::max)
    }

    /// `self + other`, component by component.
    pub fn plus(&self, other: &Deviation) -> Deviation {
        self.combine(other, |a, b| a + b)
    }

    fn combine(&self, other: &Deviation, f: impl Fn(f64, f64) -> f64) -> Deviation {
        let mut values = self.values;
        for (v, o) in values.iter_mut().zip(other.values) {
            *v = f(*v, o);
        }
        Deviation { compared: self.compared, values }
    }

    /// Each component times `factor`.
    pub fn scaled(&self, factor: f64) -> Deviation {
        Deviation { compared: self.compared, values: self.values.map(|v| v * factor) }
    }
}

impl std::fmt::Display for Deviation {
    /// `|Δy_B| 1.234e-12 m, |Δy_B_dot| ... m/s, ...`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let columns = Self::columns(self.compared).into_iter().zip(Self::units(self.compared));
        for (k, ((column, unit), value)) in columns.zip(&self.values).enumerate() {
            let sep = if k == 0 { "" } else { ", " };
            write!(f, "{sep}|Δ{column}| {value:.3e} {unit}")?;
        }
        Ok(())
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
    /// Measured when a mechanism's method differs from the reference
    /// beyond the fixed allowance (and then for the reference too): its
    /// own discretization error at this step, its run's largest
    /// difference from its run at half the step. The methods are other
    /// discretizations of the same motion (singular passages, as the
    /// four-bar chain's, amplify each one's error), so such a method is
    /// held to [`DISCRETIZATION_FACTOR`] times its own error and the
    /// reference's together.
    pub discretization: Option<Deviation>,
    /// Its deviation from the model file's published reference, when the
    /// file gives one.
    pub reference: Option<ReferenceDeviation>,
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

/// How many times the sum of their own discretization errors a
/// mechanism's method and the reference may differ
/// ([`MethodRun::discretization`]). Step halving estimates an error
/// roughly where it does not shrink smoothly: through the four-bar
/// chain's flat positions (bifurcation points, where even the round-off
/// apart of the velocity transformation and the recursive formula grows
/// to 8e-6 rad over 20 s on the chain of 10) a method differs from the
/// recursive formula by up to 3.2 times the two estimates' sum (chains of
/// 1, 5, 10 and 40; 20 s at 5 ms).
pub const DISCRETIZATION_FACTOR: f64 = 4.0;

/// A method that disagrees with the recursive formula, or with the
/// model's published reference, beyond its tolerance.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Disagreement {
    /// With the recursive formula.
    #[error(
        "{method} disagrees with recursive: largest {deviation} (allowed {:.0e}, {:.0e}, {:.0e})",
        tolerance.values[0], tolerance.values[1], tolerance.values[2]
    )]
    Methods {
        /// The method.
        method: Method,
        /// Its deviation.
        deviation: Deviation,
        /// What is allowed.
        tolerance: Deviation,
    },
    /// With the model file's `[reference]`.
    #[error(
        "{method} is {:.3e} from the published reference in {column} at t = {time} s (allowed \
         {tolerance:.0e}; {source})",
        miss.deviation, column = miss.column, time = miss.time, tolerance = miss.tolerance,
        source = miss.source
    )]
    Reference {
        /// The method.
        method: Method,
        /// How far, and where.
        miss: ReferenceDeviation,
    },
}

/// A run's largest deviation from the model's published reference
/// ([`Model::reference`](vehsim_model::Model::reference)).
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceDeviation {
    /// The largest `|run − reference|` over the reference's columns.
    pub deviation: f64,
    /// The column it is in.
    pub column: String,
    /// The reference's time, s.
    pub time: f64,
    /// What is allowed.
    pub tolerance: f64,
    /// Where the reference comes from.
    pub source: String,
}

impl ReferenceDeviation {
    /// `run`'s deviation from `model`'s reference, at the row nearest its
    /// time; `None` without a reference (or a run that ends before it).
    pub fn of(model: &Model, run: &Trajectory) -> Option<Self> {
        let r = model.reference()?;
        let t = run.column("t")?;
        let row = (0..t.len())
            .min_by(|&a, &b| (t[a] - r.time).abs().total_cmp(&(t[b] - r.time).abs()))?;
        let mut worst = (0.0f64, String::new());
        for (column, value) in &r.values {
            let d = (run.column(column)?[row] - value).abs();
            if d >= worst.0 {
                worst = (d, column.clone());
            }
        }
        Some(Self {
            deviation: worst.0,
            column: worst.1,
            time: r.time,
            tolerance: r.tolerance,
            source: r.source.clone(),
        })
    }

    /// Whether it is within its tolerance.
    pub fn within(&self) -> bool {
        self.deviation <= self.tolerance
    }
}

impl Comparison {
    /// The reference run: the recursive formula's, or the first method's
    /// when it refused the model ([`compare`] returns a comparison only
    /// when some method ran).
    pub fn reference(&self) -> &MethodRun {
        self.runs
            .iter()
            .find(|r| r.method == Method::Recursive)
            .or(self.runs.first())
            .expect("a comparison holds at least one run")
    }

    /// The first method beyond its tolerance, from the recursive formula
    /// or from the model's published reference, if any.
    pub fn check(&self) -> Result<(), Disagreement> {
        for r in &self.runs {
            if !r.deviation.within(&r.tolerance) {
                return Err(Disagreement::Methods {
                    method: r.method,
                    deviation: r.deviation,
                    tolerance: r.tolerance,
                });
            }
        }
        for r in &self.runs {
            if let Some(miss) = r.reference.as_ref().filter(|m| !m.within()) {
                return Err(Disagreement::Reference { method: r.method, miss: miss.clone() });
            }
        }
        Ok(())
    }
}

/// How many timed runs a comparison makes of each method.
pub const REPEATS: std::ops::RangeInclusive<usize> = 1..=1000;

/// Why a comparison could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    /// A number of timed runs outside [`REPEATS`].
    #[error(
        "repeat must be a whole number of timed runs from {} to {}, got {given}",
        REPEATS.start(),
        REPEATS.end(),
        given = .0
    )]
    Repeats(usize),
    /// A run failed.
    #[error(transparent)]
    Run(#[from] SimulationError),
    /// Every method refused the model.
    #[error("no method runs this model")]
    NoMethod,
}

/// Runs every method on `model`: a warm-up run, then `repeats` timed runs;
/// `progress(method, done, total)` is called before each run.
///
/// # Errors
/// [`CompareError::Repeats`] for a number of runs outside [`REPEATS`],
/// [`CompareError::Run`] when a run fails (a method's refusal of a model
/// it does not cover, the superelement's outside its catalogue or a
/// method without closed loops, is recorded in [`Comparison::skipped`]
/// instead), [`CompareError::NoMethod`] when every method refused it.
pub fn compare(
    model: &Arc<Model>,
    options: &RunOptions,
    repeats: usize,
    mut progress: impl FnMut(Method, usize, usize),
) -> Result<Comparison, CompareError> {
    if !REPEATS.contains(&repeats) {
        return Err(CompareError::Repeats(repeats));
    }
    let total = Method::ALL.len() * (repeats + 1);
    let mut done = 0;
    let mut runs = Vec::new();
    let mut skipped = Vec::new();
    for method in Method::ALL {
        progress(method, done, total);
        let warm_up = match simulate(model, method, options) {
            Ok(t) => t,
            Err(SimulationError::Unsupported { reason, .. }) => {
                skipped.push((method, reason));
                done += repeats + 1;
                continue;
            }
            Err(e) => return Err(e.into()),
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
        let reference = ReferenceDeviation::of(model, &trajectory);
        runs.push(MethodRun {
            method,
            times,
            trajectory,
            deviation: Deviation::zero(Compared::of(model)),
            tolerance: Deviation::zero(Compared::of(model)),
            discretization: None,
            reference,
        });
    }
    // The recursive formula's run is the reference, or the first method's
    // when it refused the model.
    let reference = runs
        .iter()
        .find(|r| r.method == Method::Recursive)
        .or(runs.first())
        .ok_or(CompareError::NoMethod)?
        .trajectory
        .clone();
    let compared = Compared::of(model);
    for r in &mut runs {
        r.deviation = Deviation::between(model, &r.trajectory, &reference);
        r.tolerance =
            tolerance(r.method, options.formulation.stabilization, compared, &reference, model);
    }
    // A mechanism's methods are different discretizations: where one
    // differs beyond the fixed allowance, measure its own error and the
    // reference's (each one's run at half the step) and allow a multiple
    // of their sum.
    if compared == Compared::Mechanism {
        let half = RunOptions { step: options.step / 2.0, ..*options };
        let own_error =
            |trajectory: &Trajectory, method: Method| -> Result<Deviation, CompareError> {
                let fine = simulate(model, method, &half)?;
                Ok(Deviation::between_rows(model, trajectory, &fine, 2))
            };
        let index = runs.iter().position(|r| r.method == Method::Recursive).unwrap_or(0);
        for k in 0..runs.len() {
            if k == index || runs[k].deviation.within(&runs[k].tolerance) {
                continue;
            }
            if runs[index].discretization.is_none() {
                let r = &runs[index];
                runs[index].discretization = Some(own_error(&r.trajectory, r.method)?);
            }
            let reference_error = runs[index].discretization.expect("measured above");
            let error = own_error(&runs[k].trajectory, runs[k].method)?;
            let allowed = error.plus(&reference_error).scaled(DISCRETIZATION_FACTOR);
            runs[k].tolerance = runs[k].tolerance.max(&allowed);
            runs[k].discretization = Some(error);
        }
    }
    Ok(Comparison { model: model.name().to_owned(), runs, skipped, options: *options })
}
