//! The `vehsim` command line: argument parsing and the commands.
//!
//! [`run`] is the whole program behind `main`, writing to the streams it is
//! given so tests can drive it. Usage errors exit with 2, failures with 1,
//! each as one line on the error stream; nothing panics on bad input.

mod comfort;
mod compare;
mod equilibrium;
mod kinematics;
mod model;
mod modes;
mod options;
mod response;
mod ride;
mod road;
mod simulate;
mod sweep;

use std::ffi::OsString;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::Error;

/// Multibody vehicle dynamics: the four formulations of "Comparative study
/// of dynamic analysis techniques in vehicle simulation", on the paper's
/// vehicle or your own.
#[derive(Debug, Parser)]
#[command(name = "vehsim", version, propagate_version = true, after_help = AFTER_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Reproduce the paper: every method on one model, timed beside Table 1,
    /// checked against the recursive formula, optionally with Figs. 9-12.
    Compare(compare::CompareArgs),
    /// Simulate a model with one formulation and write the run (CSV or JSON).
    Simulate(simulate::SimulateArgs),
    /// Print the static equilibrium a run starts from.
    Equilibrium(equilibrium::EquilibriumArgs),
    /// The modes at the static equilibrium (frequency, damping ratio,
    /// shape) by one formulation, or by all four side by side.
    Modes(modes::ModesArgs),
    /// The transmissibility from the road under each track to the
    /// chassis' vertical, pitch (and roll) accelerations, 0.1-30 Hz.
    Response(response::ResponseArgs),
    /// Write the road under each track (CSV), fit its ISO 8608 class and
    /// plot its spectrum against the class limits.
    Road(road::RoadArgs),
    /// A run on the model's road weighed by ISO 2631-1 (a_w, MTVV, VDV,
    /// crest factor, comfort), with the tires' dynamic load and lift-off
    /// and the suspension travel.
    Ride(ride::RideArgs),
    /// Many runs: a grid or Monte Carlo draws over a model's parameters,
    /// on every core, as one table (results.csv, results.parquet).
    Sweep(sweep::SweepArgs),
    /// Kinematics and compliance: each corner through wheel travel with the
    /// chassis held (camber, toe, caster, kingpin inclination, track,
    /// motion ratios, roll centre), and with --roll, roll camber and steer.
    Kinematics(kinematics::KinematicsArgs),
    /// The ISO 2631-1 metrics of a recorded signal: a CSV with a `t`
    /// column and the acceleration.
    Comfort(comfort::ComfortArgs),
    /// Print or check model files.
    Model {
        #[command(subcommand)]
        action: ModelAction,
    },
}

#[derive(Debug, Subcommand)]
enum ModelAction {
    /// Print the embedded default model (the paper's vehicle) as TOML.
    Default,
    /// Validate a model file ('-' reads standard input) and print a one-line summary.
    Check {
        /// The model file.
        file: PathBuf,
        /// Also print the path matrix π of the paper's Eq. (8), one row
        /// per line (n × n: large for a model of thousands of bodies).
        #[arg(long)]
        path_matrix: bool,
    },
}

/// The end of `vehsim --help`: the methods and what the exit codes mean.
const AFTER_HELP: &str = "\
Methods (--method of simulate; compare runs them all):
  cartesian, velocity-transform, superelement, recursive

Exit status: 0 on success, 1 when a command fails (a bad model file, a run
that is refused or diverges, output that cannot be written), 2 for a usage
error. Errors are one line on standard error.

'vehsim COMMAND --help' lists each command's options.";

/// Runs `vehsim` with the process's arguments and streams.
pub fn main() -> ExitCode {
    let stdout = std::io::stdout();
    // Standard error stays unlocked between writes: progress bars drawn
    // from worker threads (`vehsim sweep`) write to it too, and a lock
    // held here for the whole run would block them forever.
    ExitCode::from(run(std::env::args_os(), &mut stdout.lock(), &mut std::io::stderr()))
}

/// Runs `vehsim` with `args` (the program name first), writing results to
/// `out` and messages to `err`; returns the exit code (0 success, 1
/// failure, 2 usage error).
pub fn run<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = write!(out, "{}", e.render());
            return 0;
        }
        Err(e) => {
            let _ = writeln!(err, "vehsim: {}", one_line_usage_error(&e.render().to_string()));
            return 2;
        }
    };
    let result = match cli.command {
        Command::Compare(args) => compare::run(args, out, err),
        Command::Simulate(args) => simulate::run(args, out, err),
        Command::Equilibrium(args) => equilibrium::run(args, out),
        Command::Modes(args) => modes::run(args, out),
        Command::Response(args) => response::run(args, out),
        Command::Road(args) => road::run(args, out),
        Command::Ride(args) => ride::run(args, out, err),
        Command::Comfort(args) => comfort::run(args, out),
        Command::Kinematics(args) => kinematics::run(args, out),
        Command::Sweep(args) => sweep::run(args, out),
        Command::Model { action: ModelAction::Default } => model::print_default(out),
        Command::Model { action: ModelAction::Check { file, path_matrix } } => {
            model::check(&file, path_matrix, out)
        }
    };
    match result {
        Ok(()) => 0,
        Err(CliError::Usage(message)) => {
            let _ = writeln!(err, "vehsim: error: {message}; see 'vehsim --help'");
            2
        }
        // A closed pipe (`vehsim ... | head`) is not a failure.
        Err(CliError::Output(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => 0,
        Err(e) => {
            // Names in messages are escaped where they are echoed; this
            // keeps any other control character off the one line too.
            let _ = writeln!(err, "vehsim: error: {}", vehsim_topology::escape(&e.to_string()));
            1
        }
    }
}

/// Clap's multi-line usage error as one line: the message, any tip, and
/// where to look for help.
fn one_line_usage_error(text: &str) -> String {
    let mut message = String::new();
    let mut tips = String::new();
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if line.starts_with("Usage:") || line.starts_with("For more information") {
            break;
        }
        if let Some(tip) = line.strip_prefix("tip:") {
            tips.push_str(&format!(" ({})", tip.trim()));
        } else {
            if !message.is_empty() {
                message.push(' ');
            }
            message.push_str(line);
        }
    }
    if message.is_empty() {
        message.push_str("error: invalid arguments");
    }
    format!("{message}{tips}; see 'vehsim --help'")
}

/// A progress bar of `len` steps drawn with `template` on standard error
/// when it is a terminal; hidden otherwise (piped, in CI).
fn progress_bar(len: u64, template: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    let style = indicatif::ProgressStyle::with_template(template)
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        // `{rate}`: steps per second as a whole number.
        .with_key("rate", |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
            let _ = write!(w, "{:.0}/s", state.per_sec());
        });
    bar.set_style(style);
    bar
}

/// A command's failure.
#[derive(Debug, thiserror::Error)]
enum CliError {
    #[error(transparent)]
    Vehsim(#[from] Error),
    #[error("cannot write output: {0}")]
    Output(#[from] std::io::Error),
    #[error("{0}")]
    Usage(String),
    #[error("{0}")]
    Failure(String),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Method;

    #[test]
    fn the_top_level_help_names_every_method() {
        for method in Method::ALL {
            assert!(AFTER_HELP.contains(method.name()), "{} missing", method.name());
        }
    }
}
