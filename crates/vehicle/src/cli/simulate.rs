//! `vehsim simulate`: one run, written as CSV or JSON.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use clap::{Args, ValueEnum};

use super::CliError;
use super::options::{FormulationArgs, MethodArg, RunArgs};
use crate::output::{
    Format, RowWriter, Written, unwritten, write_file_streaming, write_trajectory,
};
use crate::{Method, Recorder, SimulationError, model_or_default, simulate_streaming};
use vehsim_driver::RowSink;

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
    // the run's length) into a file named only when complete; for standard
    // output they are kept and written once the run is done (a failed run
    // writes nothing), through the same writer. A terminal shows the
    // progress.
    let rows = options.rows() as u64;
    let bar =
        super::progress_bar(rows, "{spinner} simulating [{bar:30}] {pos}/{len} rows, {eta} left");
    let outcome = match &args.out {
        Some(path) => {
            let run = |w: &mut dyn Write| -> Result<(Cost, Written), crate::Error> {
                let mut writer = RowWriter::new(&model, method.name(), format, w);
                let info =
                    simulate_streaming(&model, method, &options, &mut Shown(&mut writer, &bar))?;
                let written = writer.finish().map_err(unwritten)?;
                Ok(((info.evaluations, info.wall_time), written))
            };
            into_file(path, run)
        }
        None => {
            let mut recorder = Recorder::new(&options);
            simulate_streaming(&model, method, &options, &mut Shown(&mut recorder, &bar))
                .map_err(|e| CliError::from(crate::Error::from(e)))
                .and_then(|info| {
                    let run = recorder.into_trajectory(info);
                    let written = write_trajectory(&model, &run, format, out)?;
                    Ok((((run.evaluations, run.wall_time), written), String::new()))
                })
        }
    };
    // The bar cleared before any message, a failure's too.
    bar.finish_and_clear();
    let (((evaluations, wall_time), written), destination) = outcome?;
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

/// A run's evaluations and wall time.
type Cost = (usize, std::time::Duration);

/// `run` writing into the file `path`, which is named only once complete;
/// with the summary's destination.
fn into_file(
    path: &Path,
    run: impl FnOnce(&mut dyn Write) -> Result<(Cost, Written), crate::Error>,
) -> Result<((Cost, Written), String), CliError> {
    let mut outcome = None;
    let result = write_file_streaming(path, |w| {
        let ran = run(w);
        let io = ran.as_ref().err().map(|e| std::io::Error::other(e.to_string()));
        outcome = Some(ran);
        io.map_or(Ok(()), Err)
    });
    match (outcome, result) {
        (Some(Err(e)), _) => Err(e.into()),
        (_, Err(e)) => Err(e.into()),
        (Some(Ok(done)), Ok(())) => Ok((done, format!("; wrote {}", path.display()))),
        (None, Ok(())) => {
            Err(std::io::Error::other(format!("nothing was written to {}", path.display())).into())
        }
    }
}

/// A run's rows to `.0`, each one a row more on the progress bar `.1`.
struct Shown<'a, S: RowSink>(&'a mut S, &'a indicatif::ProgressBar);

impl<S: RowSink> RowSink for Shown<'_, S> {
    fn begin(&mut self, columns: &[String]) -> Result<(), SimulationError> {
        self.0.begin(columns)
    }

    fn row(&mut self, row: &[f64]) -> Result<(), SimulationError> {
        self.0.row(row)?;
        self.1.inc(1);
        Ok(())
    }

    fn wants_forces(&self) -> bool {
        self.0.wants_forces()
    }

    fn row_with_forces(
        &mut self,
        row: &[f64],
        forces: &vehsim_model::AppliedForces,
    ) -> Result<(), SimulationError> {
        self.0.row_with_forces(row, forces)?;
        self.1.inc(1);
        Ok(())
    }
}
