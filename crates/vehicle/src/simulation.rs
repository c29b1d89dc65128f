//! The simulation driver: initial state, time stepping, recording.

use std::sync::Arc;
use std::time::{Duration, Instant};

use vehsim_cartesian::{Cartesian, CartesianOptions, KktSolver, Stabilization};
use vehsim_integrate::{IntegratorKind, Rk4};
use vehsim_model::{
    DynamicsError, Equilibrium, EquilibriumError, EquilibriumOptions, Formulation, Model,
};
use vehsim_recursive::Recursive;
use vehsim_superelement::Superelement;
use vehsim_velocity_transform::{Solver as VtSolver, VelocityTransform};

use crate::Method;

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
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FormulationOptions {
    /// Dense or structure-exploiting linear solves.
    pub solver: Solver,
    /// The Cartesian method's constraint stabilization.
    pub stabilization: Stabilization,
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
        }
    }

    /// The Cartesian formulation's options.
    pub fn cartesian(&self) -> CartesianOptions {
        CartesianOptions {
            stabilization: self.formulation.stabilization,
            solver: match self.formulation.solver {
                Solver::Structured => KktSolver::Tree,
                Solver::Dense => KktSolver::Dense,
            },
            violation_limit: 0.0,
        }
    }

    /// The number of steps, `round(end_time / step)`.
    pub fn steps(&self) -> usize {
        (self.end_time / self.step).round() as usize
    }
}

/// Why a simulation stopped without a result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// No initial state: the static equilibrium was not found.
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    /// The equations of motion could not be evaluated at some time.
    #[error("{method} stopped at t = {time} s: {source}")]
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
}

/// A recorded run: one row per step, `t = 0` included.
///
/// Columns: `t`, each generalized coordinate by name, each `NAME_dot`, each
/// `NAME_ddot` (the accelerations at that row's state), then the method's
/// diagnostics (e.g. constraint violations).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The method that produced it.
    pub method: &'static str,
    /// The model's name.
    pub model: String,
    /// The generalized coordinates' names.
    pub coordinates: Vec<String>,
    /// Extra columns after the contract columns.
    pub diagnostics: Vec<String>,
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
    pub fn columns(&self) -> Vec<String> {
        let mut c = Vec::with_capacity(self.width);
        c.push("t".to_owned());
        c.extend(self.coordinates.iter().cloned());
        c.extend(self.coordinates.iter().map(|n| format!("{n}_dot")));
        c.extend(self.coordinates.iter().map(|n| format!("{n}_ddot")));
        c.extend(self.diagnostics.iter().cloned());
        c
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
        let first = 1 + 3 * self.coordinates.len();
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
    match method {
        Method::Cartesian => {
            let mut f = Cartesian::new(Arc::clone(model), options.cartesian())
                .map_err(|e| SimulationError::Settings(e.to_string()))?;
            run(&mut f, options)
        }
        Method::VelocityTransform => {
            let solver = match options.formulation.solver {
                Solver::Structured => VtSolver::Structured,
                Solver::Dense => VtSolver::Dense,
            };
            run(&mut VelocityTransform::with_solver(Arc::clone(model), solver), options)
        }
        Method::Superelement => {
            let mut f = Superelement::new(Arc::clone(model))
                .map_err(|e| SimulationError::Settings(e.to_string()))?;
            run(&mut f, options)
        }
        Method::Recursive => run(&mut Recursive::new(Arc::clone(model)), options),
    }
}

/// The initial generalized state of a model's run: the static equilibrium
/// at `start_x`, then `ẋ_B = speed` and every other rate zero.
///
/// # Errors
/// When the equilibrium is not found.
pub fn initial_state(model: &Model) -> Result<(Equilibrium, Vec<f64>), EquilibriumError> {
    let eq = model.static_equilibrium(model.run().start_x, &EquilibriumOptions::default())?;
    let mut v = vec![0.0; model.dof()];
    v[0] = model.run().speed;
    Ok((eq, v))
}

/// Runs any formulation (monomorphized: no dynamic dispatch per evaluation).
///
/// # Errors
/// As [`simulate`].
pub fn run<F: Formulation>(
    formulation: &mut F,
    options: &RunOptions,
) -> Result<Trajectory, SimulationError> {
    if !(options.step > 0.0 && options.step.is_finite() && options.end_time.is_finite()) {
        return Err(SimulationError::Settings(format!(
            "the step ({} s) must be positive and the end time ({} s) finite",
            options.step, options.end_time
        )));
    }
    if formulation.model().nq() != formulation.model().dof() {
        return Err(SimulationError::Settings(
            "the driver simulates planar-basebody models; a spatial basebody (quaternion coordinates) is not supported yet"
                .into(),
        ));
    }
    let (equilibrium, v0) = initial_state(formulation.model())?;
    let steps = options.steps();
    let n = formulation.model().dof();
    let method = formulation.name();
    let diagnostics: Vec<String> =
        formulation.diagnostic_names().iter().map(|s| (*s).to_owned()).collect();
    let width = 1 + 3 * n + diagnostics.len();
    let mut data = Vec::with_capacity((steps + 1) * width);
    let fail = |time: f64| move |source| SimulationError::Dynamics { method, time, source };

    let started = Instant::now();
    let dim = formulation.dimension();
    let mut x = vec![0.0; dim];
    formulation.initial_state(&equilibrium.q, &v0, &mut x).map_err(fail(0.0))?;
    let mut rk4 = match options.integrator {
        IntegratorKind::Rk4 => Rk4::new(dim),
    };
    let mut row = vec![0.0; width];
    let mut start = vec![0.0; dim];
    let h = options.step;
    for k in 0..steps {
        let t = k as f64 * h;
        start.copy_from_slice(&x);
        rk4.step(formulation, t, &mut x, h).map_err(fail(t))?;
        // k1 of the step is the derivative at the row's state.
        write_row(formulation, t, &start, rk4.start_derivative(), &mut row);
        data.extend_from_slice(&row);
    }
    // The last row's accelerations need one more evaluation.
    let t_end = steps as f64 * h;
    let mut dx = vec![0.0; dim];
    formulation.derivative(t_end, &x, &mut dx).map_err(fail(t_end))?;
    write_row(formulation, t_end, &x, &dx, &mut row);
    data.extend_from_slice(&row);
    let wall_time = started.elapsed();

    Ok(Trajectory {
        method,
        model: formulation.model().name().to_owned(),
        coordinates: formulation.model().coordinates().to_vec(),
        diagnostics,
        equilibrium,
        evaluations: 4 * steps + 1,
        wall_time,
        width,
        data,
    })
}

/// Writes one output row: `t`, then `q, q̇, q̈` read out of the state `x`
/// and its derivative `dx`, then the diagnostics of `x`.
fn write_row<F: Formulation>(f: &mut F, t: f64, x: &[f64], dx: &[f64], row: &mut [f64]) {
    let n = f.model().dof();
    row[0] = t;
    let (q, rest) = row[1..].split_at_mut(n);
    let (v, rest) = rest.split_at_mut(n);
    let (a, diagnostics) = rest.split_at_mut(n);
    f.generalized(x, q, v);
    f.generalized_acceleration(x, dx, a);
    f.diagnostics(x, diagnostics);
}
