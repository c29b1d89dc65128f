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
    /// Constraint stabilization of the methods that carry dependent
    /// coordinates: the Cartesian method, and on a model with loops the
    /// velocity transformation and the recursive formula.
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

/// The coefficient that stands for each asymmetric damper in a linear model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(super) enum DampingArg {
    /// The mean of rebound and compression (the default).
    Mean,
    /// The rebound coefficient.
    Rebound,
    /// The compression coefficient.
    Compression,
    /// No damping at all: the undamped modes.
    None,
}

impl From<DampingArg> for vehsim_analysis::Damping {
    fn from(d: DampingArg) -> Self {
        match d {
            DampingArg::Mean => Self::Mean,
            DampingArg::Rebound => Self::Rebound,
            DampingArg::Compression => Self::Compression,
            DampingArg::None => Self::None,
        }
    }
}

impl DampingArg {
    /// How the choice reads in a report's heading.
    pub(super) fn describe(self) -> &'static str {
        match self {
            Self::Mean => "dampers linear at the mean of rebound and compression",
            Self::Rebound => "dampers linear at their rebound coefficient",
            Self::Compression => "dampers linear at their compression coefficient",
            Self::None => "undamped",
        }
    }
}

/// How far from the chassis' mass centre a point of the chassis may be, m:
/// further is a typing mistake, not a vehicle.
pub(super) const POINT_RANGE: f64 = 20.0;

/// `--point X,Y` (planar: forward, up) or `X,Y,Z` (spatial: forward, left,
/// up), m from the chassis' mass centre in its frame; `None` gives the mass
/// centre.
pub(super) fn point(
    text: Option<&str>,
    space: vehsim_model::Space,
) -> Result<nalgebra::Vector3<f64>, CliError> {
    let Some(text) = text else { return Ok(nalgebra::Vector3::zeros()) };
    let (expected, form) = match space {
        vehsim_model::Space::Planar => (2, "X,Y (forward, up) for a planar model"),
        vehsim_model::Space::Spatial => (3, "X,Y,Z (forward, left, up) for a spatial model"),
    };
    let parts: Result<Vec<f64>, _> = text.split(',').map(|p| p.trim().parse::<f64>()).collect();
    let parts = match parts {
        Ok(p) if p.len() == expected && p.iter().all(|v| v.is_finite()) => p,
        _ => {
            return Err(CliError::Usage(format!(
                "--point must be {form}, finite numbers in metres, got '{}'",
                vehsim_topology::escape(text)
            )));
        }
    };
    let p = nalgebra::Vector3::new(parts[0], parts[1], parts.get(2).copied().unwrap_or(0.0));
    if p.norm() > POINT_RANGE {
        return Err(CliError::Usage(format!(
            "--point {} is {:.1} m from the chassis' mass centre: a point of the chassis is within {POINT_RANGE} m of it",
            vehsim_topology::escape(text),
            p.norm()
        )));
    }
    Ok(p)
}

/// A `--settle` or similar duration: finite and not negative.
pub(super) fn duration(flag: &str, value: f64) -> Result<f64, CliError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(CliError::Usage(format!("{flag} must be a finite number of seconds >= 0, got {value}")))
    }
}
