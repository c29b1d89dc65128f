//! `vehsim simulate`: one run, written as CSV or JSON.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;

use clap::{Args, ValueEnum};

use super::CliError;
use super::options::{FormulationArgs, MethodArg, RunArgs};
use crate::output::{Format, RowWriter, write_file_atomically, write_trajectory};
use crate::{Method, RunInfo, SimulationError, model_or_default, simulate, simulate_streaming};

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
    let method: Method = args.method.into();
    let format = match args.format {
        FormatArg::Csv => Format::Csv,
        FormatArg::Json => Format::Json,
    };
    // To a file, the rows are streamed into it as the run makes them (the
    // memory does not grow with the run); to standard output the run is
    // kept and written whole, so a run that fails prints nothing.
    let summary = match &args.out {
        Some(path) => {
            let mut stopped: Option<SimulationError> = None;
            let mut done: Option<(RunInfo, usize, Vec<f64>)> = None;
            let written = write_file_atomically(path, |w| {
                let mut writer = RowWriter::new(format, model.name(), method.name(), w);
                match simulate_streaming(&model, method, &options, &mut writer) {
                    Ok(run) => {
                        let (rows, largest) = (writer.rows(), writer.largest().to_vec());
                        writer.finish()?;
                        done = Some((run, rows, largest));
                        Ok(())
                    }
                    Err(e) => {
                        // A write that failed is the file's error; a run
                        // that stopped leaves no file and is its own.
                        writer.finish()?;
                        stopped = Some(e);
                        Err(std::io::Error::other("the run stopped"))
                    }
                }
            });
            if let Some(e) = stopped {
                return Err(crate::Error::from(e).into());
            }
            written?;
            let (run, rows, largest) = done.expect("a run that did not stop is written");
            let first = 1 + run.blocks.0 + 2 * run.blocks.1;
            let maxima: Vec<(&str, f64)> = run
                .diagnostics
                .iter()
                .enumerate()
                .map(|(k, name)| (name.as_str(), largest[first + k]))
                .collect();
            Summary {
                method: run.method,
                model: run.model.clone(),
                rows,
                columns: run.columns.len(),
                evaluations: run.evaluations,
                wall_time: run.wall_time,
                maxima: format_maxima(&maxima),
                destination: format!("; wrote {}", path.display()),
            }
        }
        None => {
            let trajectory = simulate(&model, method, &options).map_err(crate::Error::from)?;
            write_trajectory(&trajectory, format, out)?;
            Summary {
                method: trajectory.method,
                model: trajectory.model.clone(),
                rows: trajectory.len(),
                columns: trajectory.columns().len(),
                evaluations: trajectory.evaluations,
                wall_time: trajectory.wall_time,
                maxima: format_maxima(&trajectory.diagnostic_maxima()),
                destination: String::new(),
            }
        }
    };
    writeln!(
        err,
        "{}: {}, {} steps of {} s ({} evaluations) in {:.1} ms{}{} ({} rows x {} columns)",
        summary.method,
        vehsim_topology::escape(&summary.model),
        summary.rows - 1,
        options.step,
        summary.evaluations,
        summary.wall_time.as_secs_f64() * 1e3,
        summary.maxima,
        summary.destination,
        summary.rows,
        summary.columns,
    )?;
    Ok(())
}

/// The one-line summary of a run on standard error.
struct Summary {
    method: &'static str,
    model: String,
    rows: usize,
    columns: usize,
    evaluations: usize,
    wall_time: std::time::Duration,
    maxima: String,
    destination: String,
}

/// `, max NAME 1.23e-12` for each diagnostic column.
fn format_maxima(maxima: &[(&str, f64)]) -> String {
    maxima.iter().map(|(name, max)| format!(", max {name} {max:.2e}")).collect()
}
