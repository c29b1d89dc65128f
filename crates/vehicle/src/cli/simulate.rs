//! `vehsim simulate`: one run, written as CSV or JSON.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;

use clap::{Args, ValueEnum};

use super::CliError;
use super::options::{FormulationArgs, MethodArg, RunArgs};
use crate::output::{Format, write_file_atomically, write_trajectory};
use crate::{model_or_default, simulate};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(super) enum FormatArg {
    /// Comma-separated values with a header row.
    Csv,
    /// A JSON object with the columns and rows.
    Json,
}

#[derive(Debug, Args)]
pub(super) struct SimulateArgs {
    /// The model file (default: the embedded paper vehicle).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// The formulation of the equations of motion.
    #[arg(long, value_enum, default_value = "recursive")]
    method: MethodArg,
    #[command(flatten)]
    run: RunArgs,
    /// Write the run here (default: standard output). The file appears only
    /// once it is complete.
    #[arg(long, short, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value = "csv")]
    format: FormatArg,
    #[command(flatten)]
    formulation: FormulationArgs,
}

pub(super) fn run(
    args: SimulateArgs,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), CliError> {
    let model = Arc::new(model_or_default(args.model.as_deref())?);
    let options = args.run.options(&model, &args.formulation)?;
    let trajectory = simulate(&model, args.method.into(), &options).map_err(crate::Error::from)?;
    let format = match args.format {
        FormatArg::Csv => Format::Csv,
        FormatArg::Json => Format::Json,
    };
    let destination = match &args.out {
        Some(path) => {
            write_file_atomically(path, |w| write_trajectory(&trajectory, format, w))?;
            format!("; wrote {}", path.display())
        }
        None => {
            write_trajectory(&trajectory, format, out)?;
            String::new()
        }
    };
    let diagnostics: String = trajectory
        .diagnostic_maxima()
        .iter()
        .map(|(name, max)| format!(", max {name} {max:.2e}"))
        .collect();
    writeln!(
        err,
        "{}: {}, {} steps of {} s ({} evaluations) in {:.1} ms{diagnostics}{destination} ({} rows x {} columns)",
        trajectory.method,
        vehsim_topology::escape(&trajectory.model),
        trajectory.len() - 1,
        options.step,
        trajectory.evaluations,
        trajectory.wall_time.as_secs_f64() * 1e3,
        trajectory.len(),
        trajectory.columns().len(),
    )?;
    Ok(())
}
