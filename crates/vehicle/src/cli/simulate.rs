//! `vehsim simulate`: one run, written as CSV or JSON.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;

use clap::{Args, ValueEnum};

use super::CliError;
use super::options::{FormulationArgs, MethodArg, RunArgs};
use crate::output::{Format, RowWriter, Written, write_file_streaming, write_trajectory};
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
    let format = match args.format {
        FormatArg::Csv => Format::Csv,
        FormatArg::Json => Format::Json,
    };
    let method = Method::from(args.method);
    // Into a file, the rows stream as they are made (memory independent of
    // the run's length) into a file named only when complete; to standard
    // output, only a finished run is written.
    let (evaluations, wall_time, written, destination) = match &args.out {
        Some(path) => {
            let mut outcome: Option<Result<(RunInfo, Written), SimulationError>> = None;
            let result = write_file_streaming(path, |w| {
                let mut writer = RowWriter::new(&model, method.name(), format, w);
                match simulate_streaming(&model, method, &options, &mut writer) {
                    Ok(info) => {
                        let written = writer.finish()?;
                        outcome = Some(Ok((info, written)));
                        Ok(())
                    }
                    Err(e) => {
                        let io = std::io::Error::other(e.to_string());
                        outcome = Some(Err(e));
                        Err(io)
                    }
                }
            });
            match (outcome, result) {
                (Some(Err(e)), _) => return Err(crate::Error::from(e).into()),
                (_, Err(e)) => return Err(e.into()),
                (Some(Ok((info, written))), Ok(())) => (
                    info.evaluations,
                    info.wall_time,
                    written,
                    format!("; wrote {}", path.display()),
                ),
                (None, Ok(())) => unreachable!("the writer ran"),
            }
        }
        None => {
            let trajectory = simulate(&model, method, &options).map_err(crate::Error::from)?;
            write_trajectory(&model, &trajectory, format, out)?;
            let maxima = trajectory
                .diagnostic_maxima()
                .iter()
                .map(|(name, max)| ((*name).to_owned(), *max))
                .collect();
            let written =
                Written { rows: trajectory.len(), columns: trajectory.columns().len(), maxima };
            (trajectory.evaluations, trajectory.wall_time, written, String::new())
        }
    };
    let diagnostics: String =
        written.maxima.iter().map(|(name, max)| format!(", max {name} {max:.2e}")).collect();
    writeln!(
        err,
        "{}: {}, {} steps of {} s ({} evaluations) in {:.1} ms{diagnostics}{destination} ({} rows x {} columns)",
        method.name(),
        vehsim_topology::escape(model.name()),
        written.rows.saturating_sub(1),
        options.step,
        evaluations,
        wall_time.as_secs_f64() * 1e3,
        written.rows,
        written.columns,
    )?;
    Ok(())
}
