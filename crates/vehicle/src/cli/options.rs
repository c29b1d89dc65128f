//! Command-line options shared by the commands that run formulations.

use clap::{Args, ValueEnum};
use vehsim_cartesian::Stabilization;

use crate::{FormulationOptions, Method, Solver};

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
    #[arg(long, value_name = "1/S")]
    baumgarte_alpha: Option<f64>,
    /// Baumgarte's β, 1/s (with --stabilization baumgarte; default 10).
    #[arg(long, value_name = "1/S")]
    baumgarte_beta: Option<f64>,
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
        Ok(FormulationOptions { solver, stabilization })
    }
}
