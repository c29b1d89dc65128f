//! `vehsim sweep`: many runs of a model over a grid or Monte Carlo draws of
//! its parameters, on every core, written as one table.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use super::CliError;
use crate::load_sweep_with_progress;
use crate::sweep::{Settings, check_jobs};

/// `vehsim sweep`'s arguments.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The sweep file (TOML): the base model, the methods, the parameters
    /// and the metrics (see docs/sweeps.md).
    spec: PathBuf,
    /// The output folder: results.csv and results.parquet (default: the
    /// sweep file's name with '-results', in the current folder).
    #[arg(long, short, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Threads (default: one per core).
    #[arg(long, short, value_name = "N")]
    jobs: Option<usize>,
    /// Finish the unfinished sweep in the output folder (after a crash or
    /// a kill): the cases already written are kept, the others run.
    #[arg(long)]
    resume: bool,
}

pub(super) fn run(args: SweepArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if let Some(jobs) = args.jobs {
        check_jobs(jobs).map_err(|e| CliError::Usage(format!("--{e}")))?;
    }
    let checking =
        super::progress_bar(0, "{spinner} checking [{bar:30}] {pos}/{len} cases, {eta} left");
    let checked = |done: usize, total: usize| {
        checking.set_length(total as u64);
        checking.set_position(done as u64);
    };
    let sweep = load_sweep_with_progress(&args.spec, Some(&checked))?;
    checking.finish_and_clear();
    let dir = args.out.unwrap_or_else(|| {
        let stem = args.spec.file_stem().unwrap_or_default().to_string_lossy();
        PathBuf::from(format!("{stem}-results"))
    });
    let runs = sweep.cases() * sweep.methods().len();
    let bar = super::progress_bar(
        sweep.cases() as u64,
        "{spinner} sweep [{bar:30}] {pos}/{len} cases, {rate}, {eta} left",
    );
    let progress = |done: usize, _total: usize| bar.set_position(done as u64);
    let started = Instant::now();
    let settings = Settings {
        jobs: args.jobs,
        out: Some(&dir),
        resume: args.resume,
        progress: Some(&progress),
    };
    let outcome = sweep.run(&settings).map_err(|source| crate::Error::Sweep {
        path: args.spec.clone(),
        source: Box::new(source),
    })?;
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();
    let threads = args.jobs.unwrap_or_else(rayon::current_num_threads).min(sweep.cases().max(1));
    let failed: Vec<_> = outcome.table.rows.iter().filter(|r| r.error.is_some()).collect();
    let ran = outcome.ran * sweep.methods().len();
    writeln!(
        out,
        "sweep '{}': {} cases x {} method{} = {runs} runs; ran {ran} in {seconds:.2} s \
         ({:.0} runs/s on {threads} thread{}){}",
        sweep.name(),
        sweep.cases(),
        sweep.methods().len(),
        if sweep.methods().len() == 1 { "" } else { "s" },
        ran as f64 / seconds.max(1e-9),
        if threads == 1 { "" } else { "s" },
        if outcome.resumed > 0 {
            format!(", {} cases resumed from an earlier run", outcome.resumed)
        } else {
            String::new()
        },
    )?;
    match failed.first() {
        None => writeln!(out, "all runs ok")?,
        Some(first) => writeln!(
            out,
            "{} run{} failed (recorded in the table), the first: case {} {}: {}",
            failed.len(),
            if failed.len() == 1 { "" } else { "s" },
            first.case,
            first.method,
            first.error.as_deref().unwrap_or_default(),
        )?,
    }
    let parquet = if cfg!(feature = "parquet") { " and results.parquet" } else { "" };
    writeln!(out, "wrote {}/results.csv{parquet}", dir.display())?;
    Ok(())
}
