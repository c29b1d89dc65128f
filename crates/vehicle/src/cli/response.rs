//! `vehsim response`: the transmissibility from the road under each track
//! to the chassis' accelerations, from the linear model.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;

use super::CliError;
use super::options::{DampingArg, FormulationArgs, MethodArg, point};
use crate::linear::{log_frequencies, response};
use crate::{RunOptions, model_or_default};

/// The band of the response, Hz.
const BAND: (f64, f64) = (0.1, 30.0);

#[derive(Debug, Args)]
pub(super) struct ResponseArgs {
    /// The model file (default: the embedded paper vehicle).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// The formulation whose equations are linearized.
    #[arg(long, value_enum, default_value = "recursive")]
    method: MethodArg,
    /// The chassis point whose acceleration is the output, m from its mass
    /// centre in the chassis frame: X,Y (planar: forward, up) or X,Y,Z
    /// (spatial: forward, left, up). Default: the mass centre.
    #[arg(long, value_name = "X,Y[,Z]", allow_hyphen_values = true)]
    point: Option<String>,
    /// Forward speed, m/s, for the delay between the axles (default: the
    /// model's run speed).
    #[arg(long, value_name = "M/S", allow_negative_numbers = true)]
    speed: Option<f64>,
    /// The coefficient that stands for each asymmetric damper.
    #[arg(long, value_enum, default_value = "mean")]
    damping: DampingArg,
    /// Frequencies per decade in the table (the plots have 100).
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=1000))]
    per_decade: u64,
    /// Write the log-log plots (PNG and SVG) into this folder.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    formulation: FormulationArgs,
}

/// `per_decade` log-spaced frequencies over [`BAND`], both ends included.
fn band(per_decade: u64) -> Vec<f64> {
    let decades = (BAND.1 / BAND.0).log10();
    let n = (decades * per_decade as f64).ceil() as usize + 1;
    log_frequencies(BAND.0, BAND.1, n)
}

pub(super) fn run(args: ResponseArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let model = model_or_default(args.model.as_deref())?;
    #[cfg(not(feature = "plot"))]
    if args.plot.is_some() {
        return Err(CliError::Usage(
            "this vehsim was built without the 'plot' feature: --plot is not available".into(),
        ));
    }
    let at = point(args.point.as_deref(), model.space())?;
    let speed = args.speed.unwrap_or(model.run().speed);
    if !(speed > 0.0 && speed.is_finite()) {
        return Err(CliError::Usage(format!(
            "--speed must be a positive finite number of m/s (the delay between the axles), got {speed}{}",
            if args.speed.is_none() { " from the model's run" } else { "" }
        )));
    }
    let mut options = RunOptions::from_model(&model);
    options.formulation = args.formulation.options().map_err(CliError::Usage)?;
    let method = args.method.into();
    let damping = args.damping.into();
    let table = response(&model, method, &options, damping, at, speed, &band(args.per_decade))
        .map_err(crate::Error::from)?;
    #[cfg(feature = "plot")]
    let figures = match &args.plot {
        Some(dir) => {
            let dense = response(&model, method, &options, damping, at, speed, &band(100))
                .map_err(crate::Error::from)?;
            crate::plot::write_response_figures(dir, model.name(), speed, &dense)?
        }
        None => Vec::new(),
    };
    #[cfg(not(feature = "plot"))]
    let figures: Vec<PathBuf> = Vec::new();

    writeln!(
        out,
        "transmissibility of {} from the road height to the chassis point ({}, {}, {}) m at {speed} m/s \
         ({} formulation, {})",
        vehsim_topology::escape(model.name()),
        at.x,
        at.y,
        at.z,
        method,
        args.damping.describe()
    )?;
    writeln!(out, "vertical in m/s² per m of road, pitch and roll in rad/s² per m")?;
    writeln!(out)?;
    write!(out, "{:>9}", "f (Hz)")?;
    for (name, _) in &table.outputs {
        write!(out, " {:>15}", name)?;
    }
    writeln!(out)?;
    for (k, f) in table.frequency.iter().enumerate() {
        write!(out, "{f:>9.4}")?;
        for (_, magnitudes) in &table.outputs {
            write!(out, " {:>15.6e}", magnitudes[k])?;
        }
        writeln!(out)?;
    }
    for f in &figures {
        writeln!(out, "wrote {}", f.display())?;
    }
    Ok(())
}
