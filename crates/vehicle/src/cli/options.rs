//! Command-line options shared by the commands that run formulations.

use clap::{Args, ValueEnum};

use super::CliError;
use vehsim_cartesian::Stabilization;

use crate::{FormulationOptions, Method, RunOptions, SimulationError, Solver};

/// The formulations, as the command line names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(super) enum MethodArg {
    /// Cartesian coordinates with Lagrange multipliers (Eq. 2), stabilized.
    Cartesian,
    /// Velocity transformation, (TᵀMT) q̈ = Tᵀ(f − M Ṫ q̇) (Eq. 14).
    VelocityTransform,
    /// Closed-form suspension superelements (struts, trailing arms).
    Superelement,
    /// The recursive formula: O(n) basebody and trees (section 3).
    Recursive,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::Cartesian => Method::Cartesian,
            MethodArg::VelocityTransform => Method::VelocityTransform,
            MethodArg::Superelement => Method::Superelement,
            MethodArg::Recursive => Method::Recursive,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(super) enum SolverArg {
    /// Exploit each formulation's structure (tree-sparse Eq. 2, ...).
    Sparse,
    /// One dense factorization, as in the paper.
    Dense,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(super) enum StabilizationArg {
    /// Project positions and velocities onto the constraints after each step.
    Projection,
    /// Baumgarte's stabilized acceleration constraint (the paper's choice).
    Baumgarte,
}

/// How the formulations solve and stabilize.
#[derive(Debug, Args)]
pub(super) struct FormulationArgs {
    /// Linear solves: exploit the structure, or the paper's dense factorization.
    #[arg(long, value_enum, default_value = "sparse")]
    solver: SolverArg,
    /// Constraint stabilization of the Cartesian method.
    #[arg(long, value_enum, default_value = "projection")]
    stabilization: StabilizationArg,
    /// Baumgarte's α, 1/s (with --stabilization baumgarte; default 10).
    #[arg(long, value_name = "1/S", allow_negative_numbers = true)]
    baumgarte_alpha: Option<f64>,
    /// Baumgarte's β, 1/s (with --stabilization baumgarte; default 10).
    #[arg(long, value_name = "1/S", allow_negative_numbers = true)]
    baumgarte_beta: Option<f64>,
    /// Stop a Cartesian run whose constraint violation |Φ| or |Φ_Q Q̇|
    /// exceeds this (m, rad, m/s, rad/s); 0 never stops it.
    #[arg(long, value_name = "TOL", allow_negative_numbers = true, default_value_t = FormulationOptions::CONSTRAINT_TOLERANCE)]
    constraint_tolerance: f64,
}

/// The run's step and duration, overriding the model's.
#[derive(Debug, Args)]
pub(super) struct RunArgs {
    /// Time step, s (default: the model's).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    dt: Option<f64>,
    /// End time, s (default: the model's).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    t_end: Option<f64>,
    /// Run even with a step beyond the integrator's stability limit for
    /// the model's fastest mode (refused otherwise).
    #[arg(long)]
    force: bool,
}

impl RunArgs {
    /// The model's run settings with these flags and the formulation's
    /// applied, checked against the model: flags that contradict each other
    /// or make the run unusable are usage errors, a step beyond the
    /// stability limit a failure that points at `--force`.
    pub(super) fn options(
        &self,
        model: &vehsim_model::Model,
        formulation: &FormulationArgs,
    ) -> Result<RunOptions, CliError> {
        let mut options = RunOptions::from_model(model);
        options.formulation = formulation.options().map_err(CliError::Usage)?;
        for (flag, value) in [("--dt", self.dt), ("--t-end", self.t_end)] {
            if let Some(v) = value
                && !(v > 0.0 && v.is_finite())
            {
                return Err(CliError::Usage(format!(
                    "{flag} must be a positive finite number of seconds, got {v}"
                )));
            }
        }
        options.step = self.dt.unwrap_or(options.step);
        options.end_time = self.t_end.unwrap_or(options.end_time);
        options.force = self.force;
        match options.check(model) {
            Ok(()) => Ok(options),
            // The model's own settings were checked when it was read.
            Err(SimulationError::Settings(message)) => Err(CliError::Usage(message)),
            Err(e @ SimulationError::StepTooLarge { .. }) => {
                Err(CliError::Failure(format!("{e}, or pass --force to run anyway")))
            }
            Err(e) => Err(crate::Error::from(e).into()),
        }
    }
}

impl FormulationArgs {
    /// The options, or a usage error for flags that contradict each other.
    pub(super) fn options(&self) -> Result<FormulationOptions, String> {
        let solver = match self.solver {
            SolverArg::Sparse => Solver::Structured,
            SolverArg::Dense => Solver::Dense,
        };
        let stabilization = match self.stabilization {
            StabilizationArg::Projection => {
                if self.baumgarte_alpha.is_some() || self.baumgarte_beta.is_some() {
                    return Err(
                        "--baumgarte-alpha and --baumgarte-beta need --stabilization baumgarte"
                            .into(),
                    );
                }
                Stabilization::PROJECTION
            }
            StabilizationArg::Baumgarte => {
                let Stabilization::Baumgarte { alpha, beta } = Stabilization::BAUMGARTE else {
                    unreachable!("BAUMGARTE is Baumgarte")
                };
                let alpha = self.baumgarte_alpha.unwrap_or(alpha);
                let beta = self.baumgarte_beta.unwrap_or(beta);
                for (name, v) in [("--baumgarte-alpha", alpha), ("--baumgarte-beta", beta)] {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(format!("{name} must be a finite number >= 0, got {v}"));
                    }
                }
                Stabilization::Baumgarte { alpha, beta }
            }
        };
        let constraint_tolerance = self.constraint_tolerance;
        if !(constraint_tolerance.is_finite() && constraint_tolerance >= 0.0) {
            return Err(format!(
                "--constraint-tolerance must be a finite number >= 0, got {constraint_tolerance}"
            ));
        }
        Ok(FormulationOptions { solver, stabilization, constraint_tolerance })
    }
}
