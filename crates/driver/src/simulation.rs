//! The simulation driver: initial state, time stepping, recording.

use std::sync::Arc;
use std::time::{Duration, Instant};

use vehsim_cartesian::{CartesianOptions, KktSolver, Stabilization};
use vehsim_integrate::{IntegratorKind, OdeSystem, Rk4};
use vehsim_model::{
    AppliedForces, Coordinates, DynamicsError, Equilibrium, EquilibriumError, EquilibriumOptions,
    Formulation, MAX_STEPS, Model, Space,
};
use vehsim_velocity_transform::Solver as VtSolver;

use crate::{Build, BuildJob, Method, Unsupported, with_builder};

/// How a formulation solves its linear systems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Solver {
    /// The best way the formulation's structure allows (the default): the
    /// Cartesian method's block LDLᵀ over the tree of bodies and joints, the
    /// velocity transformation's path-pattern `TᵀMT` and branch-sparse LᵀDL.
    #[default]
    Structured,
    /// The paper's way: one dense factorization (the Cartesian method's
    /// whole augmented matrix by LU, the velocity transformation's dense
    /// `T`, `TᵀMT` and Cholesky).
    Dense,
}

/// Settings that only some formulations read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormulationOptions {
    /// Dense or structure-exploiting linear solves.
    pub solver: Solver,
    /// The Cartesian method's constraint stabilization.
    pub stabilization: Stabilization,
    /// The Cartesian run stops when `|Φ|` (m, rad) or `|Φ_Q Q̇|` (m/s,
    /// rad/s) exceeds this; 0 never stops it.
    pub constraint_tolerance: f64,
}

impl FormulationOptions {
    /// The default [`constraint_tolerance`](Self::constraint_tolerance):
    /// both stabilizations keep the paper run below 1e-9, and even an
    /// unstabilized run drifts only to about 1e-9 over its 4 s, so a
    /// micrometre means the integration has gone wrong.
    pub const CONSTRAINT_TOLERANCE: f64 = 1e-6;
}

impl Default for FormulationOptions {
    fn default() -> Self {
        Self {
            solver: Solver::default(),
            stabilization: Stabilization::default(),
            constraint_tolerance: Self::CONSTRAINT_TOLERANCE,
        }
    }
}

/// The physical range a run's state must stay in: beyond it the run has
/// diverged (a step too large for the model, a force law that feeds energy
/// in) and is stopped before its numbers overflow to NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicalRange {
    /// Largest `|q|`, m or rad.
    pub position: f64,
    /// Largest `|q̇|`, m/s or rad/s.
    pub velocity: f64,
    /// Largest `|q̈|`, m/s² or rad/s².
    pub acceleration: f64,
}

impl Default for PhysicalRange {
    /// 1000 km, 1 km/s and 10⁵ g: orders of magnitude beyond any road
    /// vehicle, so a run that reaches them is diverging, not driving.
    fn default() -> Self {
        Self { position: 1e6, velocity: 1e3, acceleration: 1e6 }
    }
}

impl PhysicalRange {
    /// The default range with the model's own bounds on rates and
    /// accelerations where its file sets them.
    pub fn of(model: &Model) -> Self {
        let d = Self::default();
        let r = model.run();
        Self {
            velocity: r.max_rate.unwrap_or(d.velocity),
            acceleration: r.max_acceleration.unwrap_or(d.acceleration),
            ..d
        }
    }
}

/// How to run: the step, the duration and the integrator (by default the
/// model's run settings), and the formulation's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Fixed time step, s.
    pub step: f64,
    /// Duration, s.
    pub end_time: f64,
    /// The integrator.
    pub integrator: IntegratorKind,
    /// The formulation's settings.
    pub formulation: FormulationOptions,
    /// Run even when the step is beyond the integrator's stability limit
    /// for the model's fastest mode ([`Model::step_limit`]), which is
    /// otherwise refused before the run starts.
    pub force: bool,
    /// Where the run is stopped as diverged.
    pub range: PhysicalRange,
}

impl RunOptions {
    /// The model's own run settings.
    pub fn from_model(model: &Model) -> Self {
        let r = model.run();
        Self {
            step: r.step,
            end_time: r.end_time,
            integrator: r.integrator,
            formulation: FormulationOptions::default(),
            force: false,
            range: PhysicalRange::of(model),
        }
    }

    /// Checks the settings against `model` before a run: a positive finite
    /// step no longer than the run, at most [`MAX_STEPS`] steps, and unless
    /// [`force`](Self::force)d, a step within the integrator's stability
    /// limit for the model's fastest mode.
    ///
    /// # Errors
    /// [`SimulationError::Settings`] or [`SimulationError::StepTooLarge`].
    pub fn check(&self, model: &Model) -> Result<(), SimulationError> {
        let settings = |message: String| Err(SimulationError::Settings(message));
        if !(self.step > 0.0 && self.step.is_finite()) {
            return settings(format!(
                "the step must be a positive finite number of seconds, got {}",
                self.step
            ));
        }
        if !(self.end_time > 0.0 && self.end_time.is_finite()) {
            return settings(format!(
                "the end time must be a positive finite number of seconds, got {}",
                self.end_time
            ));
        }
        if self.step > self.end_time {
            return settings(format!(
                "the step ({} s) is longer than the run ({} s)",
                self.step, self.end_time
            ));
        }
        if self.steps() > MAX_STEPS {
            return settings(format!(
                "{} steps of {} s over {} s is more than the {MAX_STEPS} a run may take",
                step_count(self.end_time / self.step),
                seconds(self.step),
                seconds(self.end_time)
            ));
        }
        if !self.force
            && let Some(limit) = model.step_limit(self.integrator)
            && self.step > limit.step
        {
            return Err(SimulationError::StepTooLarge {
                step: self.step,
                limit: limit.step,
                integrator: self.integrator.name(),
                body: limit.mode.body,
            });
        }
        Ok(())
    }

    /// The Cartesian formulation's options.
    pub fn cartesian(&self) -> CartesianOptions {
        CartesianOptions {
            stabilization: self.formulation.stabilization,
            solver: match self.formulation.solver {
                Solver::Structured => KktSolver::Tree,
                Solver::Dense => KktSolver::Dense,
            },
            violation_limit: self.formulation.constraint_tolerance,
        }
    }

    /// The velocity transformation's solver for these options.
    pub fn velocity_transform_solver(&self) -> VtSolver {
        match self.formulation.solver {
            Solver::Structured => VtSolver::Structured,
            Solver::Dense => VtSolver::Dense,
        }
    }

    /// The number of steps, `round(end_time / step)`.
    pub fn steps(&self) -> usize {
        (self.end_time / self.step).round() as usize
    }

    /// The rows a run writes: one per step and the last state's.
    pub fn rows(&self) -> usize {
        self.steps().saturating_add(1)
    }
}

/// Why a simulation stopped without a result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// No initial state: the static equilibrium was not found.
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    /// A mechanism its constraints lock: nothing moves.
    #[error(
        "the model is locked by its constraints: rank {rank} of its constraint rows fixes all \
         {tree} tree velocities (0 degrees of freedom), so there is no motion to run"
    )]
    Locked {
        /// The tree's velocities.
        tree: usize,
        /// The constraint Jacobian's rank at the initial state.
        rank: usize,
    },
    /// The equations of motion could not be evaluated at some time.
    #[error("{method} stopped at t = {} s: {source}", instant(.time))]
    Dynamics {
        /// The method.
        method: &'static str,
        /// When.
        time: f64,
        /// Why.
        source: DynamicsError,
    },
    /// The run settings are unusable.
    #[error("{0}")]
    Settings(String),
    /// The formulation cannot be built for the model (the superelement
    /// catalogue does not cover it, the model is not planar, ...).
    #[error("{method} cannot run this model: {reason}")]
    Unsupported {
        /// The method.
        method: &'static str,
        /// Why.
        reason: String,
    },
    /// The fixed step is beyond the integrator's stability limit for the
    /// model's fastest mode: the run would blow up, so it is not started.
    #[error(
        "the step {step} s is beyond {integrator}'s stability limit {} s for the model's \
         fastest mode (the joint of body '{body}'); use a step below it",
        three_digits(*.limit)
    )]
    StepTooLarge {
        /// The step asked for, s.
        step: f64,
        /// The largest stable step, s.
        limit: f64,
        /// The integrator.
        integrator: &'static str,
        /// The body whose joint mode sets the limit.
        body: String,
    },
    /// Where the rows went failed (a file that could not be written).
    #[error("{0}")]
    Sink(String),
    /// The state left the physical range (or went non-finite): the run
    /// diverged and was stopped.
    #[error(
        "{method} diverged at t = {} s: {column} = {value:.3e} is beyond ±{bound:.0e}; {}",
        instant(.time),
        divergence_cause(.time)
    )]
    Diverged {
        /// The method.
        method: &'static str,
        /// The time of the first state out of range.
        time: f64,
        /// The output column that left it (e.g. `y_B_dot`).
        column: String,
        /// Its value.
        value: f64,
        /// The bound it crossed.
        bound: f64,
    },
}

/// A recorded run: one row per step, `t = 0` included.
///
/// Columns ([`vehsim_model::Coordinates`]): `t`, each generalized coordinate
/// by name (a spatial chassis' roll, pitch and yaw after its Euler
/// parameters), each velocity (`NAME_dot`, a spatial chassis' `wx_B` ...),
/// each acceleration (`NAME_ddot`, `wx_B_dot` ..., at that row's state),
/// then the method's diagnostics (e.g. constraint violations).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The method that produced it.
    pub method: &'static str,
    /// The model's name.
    pub model: String,
    /// The generalized coordinates' names (one per position).
    pub coordinates: Vec<String>,
    /// Extra columns after the contract columns.
    pub diagnostics: Vec<String>,
    /// Every column's name, `t` first.
    columns: Vec<String>,
    /// The number of position and velocity columns.
    blocks: (usize, usize),
    /// The equilibrium the run started from.
    pub equilibrium: Equilibrium,
    /// Evaluations of the equations of motion.
    pub evaluations: usize,
    /// Wall time of the run (initial state and time stepping), no I/O.
    pub wall_time: Duration,
    width: usize,
    data: Vec<f64>,
}

impl Trajectory {
    /// The column names, in order.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The number of rows.
    pub fn len(&self) -> usize {
        self.data.len() / self.width
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The largest value of each diagnostic column over the run, by name.
    pub fn diagnostic_maxima(&self) -> Vec<(&str, f64)> {
        let first = 1 + self.blocks.0 + 2 * self.blocks.1;
        self.diagnostics
            .iter()
            .enumerate()
            .map(|(k, name)| {
                (name.as_str(), self.rows().map(|r| r[first + k].abs()).fold(0.0, f64::max))
            })
            .collect()
    }

    /// Row `k`: the values of every column.
    pub fn row(&self, k: usize) -> &[f64] {
        &self.data[k * self.width..(k + 1) * self.width]
    }

    /// Every row, in order.
    pub fn rows(&self) -> impl Iterator<Item = &[f64]> {
        self.data.chunks_exact(self.width)
    }

    /// The index of the column called `name`.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns().iter().position(|c| c == name)
    }

    /// The values of the column called `name`.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.column_index(name)?;
        Some(self.rows().map(|r| r[k]).collect())
    }
}

/// Work done with one formulation, whichever it is: [`with_method`] builds
/// the formulation and hands it over, monomorphized for each (no dynamic
/// dispatch per evaluation).
pub trait Job {
    /// What the work gives.
    type Output;
    /// Does the work with `formulation`.
    ///
    /// # Errors
    /// The work's.
    fn run<F: Formulation>(self, formulation: F) -> Result<Self::Output, SimulationError>;
}

/// `method`'s formulation of `model` (the Cartesian and velocity
/// transformation ones with `options`' solver and stabilization), handed
/// to `job`.
///
/// # Errors
/// [`SimulationError::Unsupported`] when the method cannot take the model
/// (the superelement catalogue), and the job's.
pub fn with_method<J: Job>(
    model: &Arc<Model>,
    method: Method,
    options: &RunOptions,
    job: J,
) -> Result<J::Output, SimulationError> {
    /// Builds the formulation of `model` and runs the job with it.
    struct Built<'a, J> {
        model: &'a Arc<Model>,
        job: J,
    }
    impl<J: Job> BuildJob for Built<'_, J> {
        type Output = Result<J::Output, SimulationError>;
        fn run<B: Build>(self, build: B) -> Self::Output {
            self.job.run(build.build(Arc::clone(self.model))?)
        }
    }
    with_builder(method, options, Built { model, job })
}

/// Simulates `model` with `method`: the model's run from its static
/// equilibrium at `start_x` with every body moving forward at `speed`.
///
/// # Errors
/// When the equilibrium is not found or the run stops (see [`SimulationError`]).
pub fn simulate(
    model: &Arc<Model>,
    method: Method,
    options: &RunOptions,
) -> Result<Trajectory, SimulationError> {
    struct Record<'a>(&'a RunOptions);
    impl Job for Record<'_> {
        type Output = Trajectory;
        fn run<F: Formulation>(self, mut f: F) -> Result<Trajectory, SimulationError> {
            run(&mut f, self.0)
        }
    }
    with_method(model, method, options, Record(options))
}

/// As [`simulate`], each row handed to `sink` instead of kept.
///
/// # Errors
/// As [`simulate`], and the sink's.
pub fn simulate_streaming(
    model: &Arc<Model>,
    method: Method,
    options: &RunOptions,
    sink: &mut dyn RowSink,
) -> Result<RunInfo, SimulationError> {
    struct Stream<'a, 'b>(&'a RunOptions, &'b mut dyn RowSink);
    impl Job for Stream<'_, '_> {
        type Output = RunInfo;
        fn run<F: Formulation>(self, mut f: F) -> Result<RunInfo, SimulationError> {
            run_streaming(&mut f, self.0, self.1)
        }
    }
    with_method(model, method, options, Stream(options, sink))
}

/// A time `k h` as a message shows it: rounded to the nanosecond, so
/// `0.7`, not `0.7000000000000001`.
fn instant(time: &f64) -> f64 {
    (time * 1e9).round() / 1e9
}

/// What a divergence at `time` points to: at the start, the initial state
/// itself (the model's speed, or forces far out of balance); later, the
/// step or a force element.
fn divergence_cause(time: &f64) -> &'static str {
    if *time == 0.0 {
        "the run starts out of range: check the model's initial speed and its forces"
    } else {
        "the step is too large for the model or a force feeds energy in"
    }
}

/// A step count as a whole number up to 10^15, beyond in exponent notation
/// (a `usize` would saturate).
fn step_count(n: f64) -> String {
    if n < 1e15 { format!("{}", n.round()) } else { format!("{n:.2e}") }
}

/// A time as given, in plain notation from 1e-4 s to 1e7 s (`0.001`, not
/// `1e-3`) and in exponent notation beyond (`1e-9`, not `0.000000001`).
fn seconds(x: f64) -> String {
    if x == 0.0 || (1e-4..1e7).contains(&x.abs()) { format!("{x}") } else { format!("{x:e}") }
}

/// `x` to three significant digits, in plain notation from 1e-4 to 1e6.
fn three_digits(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || !(1e-4..1e6).contains(&x.abs()) {
        return format!("{x:.2e}");
    }
    let decimals = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

impl From<Unsupported> for SimulationError {
    fn from(e: Unsupported) -> Self {
        Self::Unsupported { method: e.method, reason: e.reason }
    }
}

/// The initial generalized state of a model's run: the model file's
/// `[initial]` state when it gives one (assembled on its loops), else the
/// static equilibrium at `start_x`, then every body moving forward at
/// `speed` (`ẋ_B = speed`; along the heading in a spatial model) and every
/// other rate zero.
///
/// # Errors
/// When the equilibrium is not found.
pub fn initial_state(model: &Model) -> Result<(Equilibrium, Vec<f64>), EquilibriumError> {
    if let Some(initial) = model.loops().initial() {
        // The model file's own initial state, assembled on its loops.
        let start = Equilibrium {
            q: initial.q.clone(),
            forces: Vec::new(),
            residual: initial.residual,
            unknowns: Vec::new(),
            iterations: initial.iterations,
            tire_forces: Vec::new(),
        };
        return Ok((start, initial.v.clone()));
    }
    let run = model.run();
    let eq = model.static_equilibrium(run.start_x, &EquilibriumOptions::default())?;
    let mut v = vec![0.0; model.dof()];
    // A held basebody stays put: a rig's road moves under it instead
    // (`Model::belt_speed`).
    if model.loops().closure().held_rows() > 0 {
        return Ok((eq, v));
    }
    match model.space() {
        Space::Planar => v[0] = run.speed,
        Space::Spatial => {
            let (sin, cos) = run.heading.sin_cos();
            v[0] = run.speed * cos;
            v[1] = run.speed * sin;
        }
    }
    Ok((eq, v))
}

/// Where a run's rows go as they are made: [`run`] records them all in a
/// [`Trajectory`]; a ride or a sweep keeps only what its metrics need.
pub trait RowSink {
    /// Called once, before the first row, with every column's name.
    ///
    /// # Errors
    /// When the sink cannot take this run (stops it before any step).
    fn begin(&mut self, columns: &[String]) -> Result<(), SimulationError> {
        let _ = columns;
        Ok(())
    }

    /// Takes one row (`t`, positions, velocities, accelerations,
    /// diagnostics), already checked against the physical range.
    ///
    /// # Errors
    /// When the sink fails (stops the run).
    fn row(&mut self, row: &[f64]) -> Result<(), SimulationError>;

    /// Whether the sink reads the forces of each row's state
    /// ([`row_with_forces`](Self::row_with_forces)); the driver then keeps
    /// a copy of what the formulation computed at each step's start. No
    /// by default.
    fn wants_forces(&self) -> bool {
        false
    }

    /// Takes one row with the applied forces the formulation computed at
    /// its state (`Formulation::forces` of the evaluation whose
    /// accelerations the row holds), when [`wants_forces`](Self::wants_forces)
    /// says so. By default the row alone, to [`row`](Self::row).
    ///
    /// # Errors
    /// When the sink fails (stops the run).
    fn row_with_forces(
        &mut self,
        row: &[f64],
        forces: &AppliedForces,
    ) -> Result<(), SimulationError> {
        let _ = forces;
        self.row(row)
    }
}

/// A formulation as the integrator sees it, keeping a copy of the forces
/// of a step's first evaluation when armed: for RK4 (and any explicit
/// Runge-Kutta method) that is the step's starting state, the row's,
/// while the formulation's own [`forces`](Formulation::forces) are the
/// last stage's by the time the step ends.
struct StartForces<'a, F> {
    formulation: &'a mut F,
    forces: AppliedForces,
    armed: bool,
}

impl<F: Formulation> OdeSystem for StartForces<'_, F> {
    type Error = DynamicsError;

    fn dimension(&self) -> usize {
        self.formulation.dimension()
    }

    #[inline]
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
        self.formulation.derivative(t, x, dx)?;
        if self.armed {
            self.armed = false;
            self.forces.copy_from(self.formulation.forces());
        }
        Ok(())
    }

    fn project(&mut self, t: f64, x: &mut [f64]) -> Result<(), DynamicsError> {
        self.formulation.project(t, x)
    }
}

/// A run's description without its rows: what [`run_streaming`] returns.
#[derive(Debug, Clone, PartialEq)]
pub struct RunInfo {
    /// The method that produced it.
    pub method: &'static str,
    /// The model's name.
    pub model: String,
    /// The generalized coordinates' names (one per position).
    pub coordinates: Vec<String>,
    /// Extra columns after the contract columns.
    pub diagnostics: Vec<String>,
    /// Every column's name, `t` first.
    pub columns: Vec<String>,
    /// The number of position and velocity columns.
    pub blocks: (usize, usize),
    /// The equilibrium the run started from.
    pub equilibrium: Equilibrium,
    /// Evaluations of the equations of motion.
    pub evaluations: usize,
    /// Wall time of the run (initial state and time stepping).
    pub wall_time: Duration,
}

/// Keeps every row of a run in memory, as [`run`] does: a [`RowSink`]
/// that, with the run's [`RunInfo`], becomes its [`Trajectory`]. For a
/// recorded run that also goes through another sink on the way (a
/// progress bar's, say) by [`run_streaming`].
#[derive(Debug, Clone, Default)]
pub struct Recorder {
    data: Vec<f64>,
    /// The rows the run will make.
    rows: usize,
}

impl Recorder {
    /// A recorder of a run with `options`, room for all its rows made at
    /// the run's start.
    pub fn new(options: &RunOptions) -> Self {
        Self { data: Vec::new(), rows: options.rows() }
    }

    /// The run recorded, described by `info` (what [`run_streaming`]
    /// returned).
    pub fn into_trajectory(self, info: RunInfo) -> Trajectory {
        let width = info.columns.len();
        Trajectory {
            method: info.method,
            model: info.model,
            coordinates: info.coordinates,
            diagnostics: info.diagnostics,
            columns: info.columns,
            blocks: info.blocks,
            equilibrium: info.equilibrium,
            evaluations: info.evaluations,
            wall_time: info.wall_time,
            width,
            data: self.data,
        }
    }
}

impl RowSink for Recorder {
    /// Room for every row at once (no copies as the run grows; a run too
    /// long to hold is left to grow, and to fail, as it goes).
    fn begin(&mut self, columns: &[String]) -> Result<(), SimulationError> {
        if let Some(len) = self.rows.checked_mul(columns.len()) {
            let _ = self.data.try_reserve_exact(len);
        }
        Ok(())
    }

    fn row(&mut self, row: &[f64]) -> Result<(), SimulationError> {
        self.data.extend_from_slice(row);
        Ok(())
    }
}

/// Runs any formulation (monomorphized: no dynamic dispatch per evaluation).
///
/// # Errors
/// As [`simulate`].
pub fn run<F: Formulation>(
    formulation: &mut F,
    options: &RunOptions,
) -> Result<Trajectory, SimulationError> {
    let mut recorder = Recorder::new(options);
    let info = run_streaming(formulation, options, &mut recorder)?;
    Ok(recorder.into_trajectory(info))
}

/// The order in which a file of a run of `model` holds its `columns`
/// (the run's, `t` first), the model at positions `q`: the output
/// contracts' (`shared/spec/hmmwv.md`, `shared/spec/macpherson.md`).
/// A tree's file holds them as the run makes them. A model with loops
/// puts first `t`, a moving basebody's position columns and the
/// independent joints' coordinates of the chart at `q` (the HMMWV's lower
/// arms, the rig's `z_s` and `lca`), their rates, their accelerations;
/// then the other columns in the run's order (the dependent joints', a
/// held basebody's, the diagnostics).
pub fn file_order(model: &Model, columns: &[String], q: &[f64]) -> Vec<usize> {
    let identity: Vec<usize> = (0..columns.len()).collect();
    if model.loops().is_empty() {
        return identity;
    }
    let Ok(chart) = model.chart(q) else { return identity };
    let tree = model.tree();
    let (nqb, nvb) = (tree.basebody().nq(), tree.basebody().nv());
    let names = model.names();
    let moving = model.loops().closure().held_rows() == 0;
    let joints: Vec<usize> =
        chart.independent().iter().filter(|&&v| v >= nvb).map(|&v| v - nvb).collect();
    // The basebody's position columns are those before the joints'.
    let basebody_columns = names.position_columns().len() - (model.nq() - nqb);
    let mut first: Vec<&str> = vec!["t"];
    if moving {
        first.extend(names.position_columns()[..basebody_columns].iter().map(String::as_str));
    }
    first.extend(joints.iter().map(|&j| names.positions()[nqb + j].as_str()));
    for block in [names.velocities(), names.accelerations()] {
        if moving {
            first.extend(block[..nvb].iter().map(String::as_str));
        }
        first.extend(joints.iter().map(|&j| block[nvb + j].as_str()));
    }
    let index: std::collections::HashMap<&str, usize> =
        columns.iter().enumerate().map(|(k, c)| (c.as_str(), k)).collect();
    let mut order: Vec<usize> = first.iter().filter_map(|name| index.get(name).copied()).collect();
    let mut taken = vec![false; columns.len()];
    for &k in &order {
        taken[k] = true;
    }
    order.extend((0..columns.len()).filter(|&k| !taken[k]));
    order
}

/// Runs any formulation, handing each row to `sink` as it is made (nothing
/// kept here): the settings checked, the static equilibrium found, RK4
/// stepped, each row range-checked.
///
/// # Errors
/// As [`simulate`], and the sink's.
pub fn run_streaming<F: Formulation, S: RowSink + ?Sized>(
    formulation: &mut F,
    options: &RunOptions,
    sink: &mut S,
) -> Result<RunInfo, SimulationError> {
    options.check(formulation.model())?;
    let (equilibrium, v0) = initial_state(formulation.model())?;
    if !formulation.model().loops().is_empty() {
        let mobility = formulation.model().mobility(&equilibrium.q);
        if mobility.dof == 0 {
            return Err(SimulationError::Locked { tree: mobility.tree, rank: mobility.rank });
        }
    }
    let steps = options.steps();
    let model = formulation.model();
    let names = model.names().clone();
    let (nq, n) = (model.nq(), model.dof());
    let method = formulation.name();
    let diagnostics: Vec<String> =
        formulation.diagnostic_names().iter().map(|s| (*s).to_owned()).collect();
    let columns: Vec<String> = std::iter::once("t")
        .chain(names.position_columns().iter().map(String::as_str))
        .chain(names.velocities().iter().map(String::as_str))
        .chain(names.accelerations().iter().map(String::as_str))
        .chain(diagnostics.iter().map(String::as_str))
        .map(str::to_owned)
        .collect();
    let blocks = (names.position_columns().len(), n);
    sink.begin(&columns)?;
    let fail = |time: f64| move |source| SimulationError::Dynamics { method, time, source };

    let started = Instant::now();
    let dim = formulation.dimension();
    let mut x = vec![0.0; dim];
    formulation.initial_state(&equilibrium.q, &v0, &mut x).map_err(fail(0.0))?;
    let mut rk4 = match options.integrator {
        IntegratorKind::Rk4 => Rk4::new(dim),
    };
    // Each step goes from `x` into `next`, then the two swap: the row of
    // the step's start is written from `x` after the step, with no copy.
    let mut next = vec![0.0; dim];
    let h = options.step;
    let bounds = RowBounds::new(&options.range, blocks);
    let mut q = vec![0.0; nq];
    let mut row = vec![0.0; columns.len()];
    let wants_forces = sink.wants_forces();
    let mut record =
        |f: &mut F, t: f64, x: &[f64], dx: &[f64], forces: &AppliedForces, sink: &mut S| {
            write_row(f, &names, t, x, dx, &mut q, &mut row);
            bounds.check(&row).map_err(|e| e.diverged(method, &columns))?;
            if wants_forces { sink.row_with_forces(&row, forces) } else { sink.row(&row) }
        };
    let forces = formulation.model().new_applied_forces();
    let mut system = StartForces { formulation, forces, armed: false };
    for k in 0..steps {
        let t = k as f64 * h;
        system.armed = wants_forces;
        rk4.step_to(&mut system, t, &x, &mut next, h).map_err(fail(t))?;
        // k1 of the step is the derivative at the row's state, and its
        // forces those the system kept.
        record(system.formulation, t, &x, rk4.start_derivative(), &system.forces, sink)?;
        std::mem::swap(&mut x, &mut next);
    }
    // The last row's accelerations need one more evaluation.
    let t_end = steps as f64 * h;
    let formulation = system.formulation;
    formulation.derivative(t_end, &x, &mut next).map_err(fail(t_end))?;
    system.forces.copy_from(formulation.forces());
    record(formulation, t_end, &x, &next, &system.forces, sink)?;
    let wall_time = started.elapsed();

    Ok(RunInfo {
        method,
        model: formulation.model().name().to_owned(),
        coordinates: formulation.model().coordinates().to_vec(),
        diagnostics,
        columns,
        blocks,
        equilibrium,
        evaluations: 4 * steps + 1,
        wall_time,
    })
}

/// The first value of a row (`t`, positions, velocities, accelerations,
/// ...) beyond its physical range.
struct OutOfRange {
    time: f64,
    /// Its column (0 is `t`).
    column: usize,
    value: f64,
    bound: f64,
}

impl OutOfRange {
    fn diverged(self, method: &'static str, columns: &[String]) -> SimulationError {
        SimulationError::Diverged {
            method,
            time: self.time,
            column: columns[self.column].clone(),
            value: self.value,
            bound: self.bound,
        }
    }
}

/// The bound of each of a row's position, velocity and acceleration
/// columns, laid out once per run so that the check of a row is one
/// branch-free pass over two slices.
struct RowBounds {
    bounds: Vec<f64>,
}

impl RowBounds {
    /// `range` for `positions` position columns and `velocities` velocity
    /// and acceleration columns each.
    fn new(range: &PhysicalRange, (positions, velocities): (usize, usize)) -> Self {
        let blocks = [
            (range.position, positions),
            (range.velocity, velocities),
            (range.acceleration, velocities),
        ];
        Self { bounds: blocks.iter().flat_map(|&(b, n)| std::iter::repeat_n(b, n)).collect() }
    }

    /// Checks the positions, velocities and accelerations of one row (a NaN
    /// fails too: its comparison is false); the culprit is searched for
    /// only once one is out.
    fn check(&self, row: &[f64]) -> Result<(), OutOfRange> {
        let values = &row[1..1 + self.bounds.len()];
        let within = |(x, bound): (&f64, &f64)| x.abs() <= *bound;
        if values.iter().zip(&self.bounds).fold(true, |ok, pair| ok & within(pair)) {
            return Ok(());
        }
        let k = values.iter().zip(&self.bounds).position(|pair| !within(pair)).unwrap_or(0);
        Err(OutOfRange { time: row[0], column: 1 + k, value: values[k], bound: self.bounds[k] })
    }
}

/// Writes one output row: `t`, then the position, velocity and
/// acceleration columns read out of the state `x` and its derivative `dx`
/// (`q` holds the positions on the way, when the position columns are more
/// than the positions), then the diagnostics of `x`.
fn write_row<F: Formulation>(
    f: &mut F,
    names: &Coordinates,
    t: f64,
    x: &[f64],
    dx: &[f64],
    q: &mut [f64],
    row: &mut [f64],
) {
    let (positions, n) = (names.position_columns().len(), names.dofs().len());
    row[0] = t;
    let (p, rest) = row[1..].split_at_mut(positions);
    let (v, rest) = rest.split_at_mut(n);
    let (a, diagnostics) = rest.split_at_mut(n);
    if positions == q.len() {
        f.generalized(x, p, v);
    } else {
        f.generalized(x, q, v);
        names.write_positions(q, p);
    }
    f.generalized_acceleration(x, dx, a);
    f.diagnostics(x, diagnostics);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> Model {
        vehsim_models::paper_vehicle()
    }

    #[test]
    fn numbers_in_messages() {
        assert_eq!(instant(&(7.0 * 0.1)), 0.7);
        assert_eq!(three_digits(0.029_837), "0.0298");
        assert_eq!(three_digits(124.93), "125");
        assert_eq!(three_digits(1.5e-7), "1.50e-7");
        assert_eq!(three_digits(0.0), "0.00e0");
        assert_eq!(seconds(0.001), "0.001");
        assert_eq!(seconds(1e-9), "1e-9");
        assert_eq!(step_count(4000.0), "4000");
        assert_eq!(step_count(1e300), "1.00e300");
        assert!(divergence_cause(&0.0).contains("starts out of range"));
        assert!(divergence_cause(&0.5).contains("step is too large"));
    }

    #[test]
    fn settings_are_checked_before_the_run() {
        let model = paper();
        let base = RunOptions::from_model(&model);
        assert_eq!(base.check(&model), Ok(()));
        let refused = |edit: fn(&mut RunOptions)| {
            let mut o = base;
            edit(&mut o);
            o.check(&model).unwrap_err().to_string()
        };
        assert!(
            refused(|o| o.step = -1e-3).contains("positive finite number of seconds, got -0.001")
        );
        assert!(refused(|o| o.end_time = f64::INFINITY).contains("end time must be"));
        assert!(refused(|o| o.step = 5.0).contains("longer than the run"));
        assert!(refused(|o| o.step = 1e-9).contains("more than the 50000000"));
        let unstable = refused(|o| o.step = 0.05);
        assert!(
            unstable.starts_with("the step 0.05 s is beyond RK4's stability limit 0.0")
                && unstable.contains("'front_wheel'"),
            "{unstable}"
        );
        // The limit quoted is the one the model reports, and forcing lifts it.
        let limit = model.step_limit(IntegratorKind::Rk4).unwrap();
        assert!(unstable.contains(&three_digits(limit.step)));
        let mut forced = base;
        forced.step = 0.05;
        forced.force = true;
        assert_eq!(forced.check(&model), Ok(()));
    }

    #[test]
    fn rows_out_of_range_name_the_column() {
        let bounds = RowBounds::new(&PhysicalRange::default(), (2, 2));
        let row = [0.5, 1.0, 2.0, 0.1, 0.2, 3.0, 4.0];
        assert!(bounds.check(&row).is_ok());
        let mut fast = row;
        fast[4] = -2e3; // the second coordinate's rate
        let e = bounds.check(&fast).unwrap_err();
        assert_eq!((e.column, e.value, e.bound), (4, -2e3, 1e3));
        let mut far = row;
        far[1] = 2e6; // the first coordinate
        let e = bounds.check(&far).unwrap_err();
        assert_eq!((e.column, e.value, e.bound), (1, 2e6, 1e6));
        let mut nan = row;
        nan[6] = f64::NAN;
        let e = bounds.check(&nan).unwrap_err();
        assert_eq!((e.column, e.time), (6, 0.5));
        // More position columns than rates (a spatial chassis' angles).
        let bounds = RowBounds::new(&PhysicalRange::default(), (3, 1));
        let e = bounds.check(&[0.0, 1.0, 2.0, 3.0, 2e3, 0.0]).unwrap_err();
        assert_eq!((e.column, e.bound), (4, 1e3));
    }

    #[test]
    fn a_run_that_diverges_stops_with_the_time_and_the_column() {
        let model = Arc::new(paper());
        let mut options = RunOptions::from_model(&model);
        options.step = 0.1;
        options.force = true;
        for method in Method::ALL {
            let e = simulate(&model, method, &options).unwrap_err();
            match e {
                SimulationError::Diverged { method: name, time, ref column, value, bound } => {
                    assert_eq!(name, method.name());
                    assert!(time > 0.0 && time < 4.0 && value.abs() > bound, "{e}");
                    let named = model.coordinates().iter().any(|c| column.starts_with(c.as_str()));
                    assert!(named, "{e}");
                }
                // The Cartesian run leaves its constraints first: the
                // projection fails before the state is out of range.
                SimulationError::Dynamics {
                    method: "cartesian",
                    time,
                    source: DynamicsError::Projection { .. },
                } if method == Method::Cartesian => assert!(time > 0.0, "{e}"),
                e => panic!("{method:?}: {e}"),
            }
        }
    }
}
