//! `vehsim ride`: a run on the model's road, weighed by ISO 2631-1, with
//! the tires' dynamic loads and the suspension travel.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use serde::Serialize;
use vehsim_signal::{Comfort, Metrics};

use super::CliError;
use super::options::{FormulationArgs, MethodArg, RunArgs, duration, point};
use crate::model_or_default;
use crate::ride::{RideOptions, RideReport, SETTLE, ride};

#[derive(Debug, Args)]
pub(super) struct RideArgs {
    /// The model file (default: the embedded paper vehicle); its road is
    /// the ride's (an `iso8608` road for a random one).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// The formulation of the equations of motion.
    #[arg(long, value_enum, default_value = "recursive")]
    method: MethodArg,
    /// Forward speed, m/s (default: the model's run speed).
    #[arg(long, value_name = "M/S", allow_negative_numbers = true)]
    speed: Option<f64>,
    #[command(flatten)]
    run: RunArgs,
    /// The chassis point whose acceleration is weighed, m from its mass
    /// centre in the chassis frame: X,Y (planar: forward, up) or X,Y,Z
    /// (spatial: forward, left, up). Default: the mass centre.
    #[arg(long, value_name = "X,Y[,Z]", allow_hyphen_values = true)]
    point: Option<String>,
    /// The evaluation window's start, s: the filters and the vehicle
    /// settle before it.
    #[arg(long, value_name = "S", default_value_t = SETTLE, allow_negative_numbers = true)]
    settle: f64,
    /// Print JSON instead of tables.
    #[arg(long)]
    json: bool,
    /// Write the acceleration spectra and the time history (PNG and SVG)
    /// into this folder.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    formulation: FormulationArgs,
}

pub(super) fn run(
    args: RideArgs,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), CliError> {
    let mut model = model_or_default(args.model.as_deref())?;
    #[cfg(not(feature = "plot"))]
    if args.plot.is_some() {
        return Err(CliError::Usage(
            "this vehsim was built without the 'plot' feature: --plot is not available".into(),
        ));
    }
    if let Some(speed) = args.speed {
        if !(speed > 0.0 && speed.is_finite()) {
            return Err(CliError::Usage(format!(
                "--speed must be a positive finite number of m/s, got {speed}"
            )));
        }
        model = model.with_speed(speed).map_err(|e| CliError::Usage(e.to_string()))?;
    }
    let model = Arc::new(model);
    let options = args.run.options(&model, &args.formulation)?;
    let ride_options = RideOptions {
        point: point(args.point.as_deref(), model.space())?,
        settle: duration("--settle", args.settle)?,
        spectra: args.plot.is_some(),
    };
    let bar = super::progress_bar(
        options.steps() as u64 + 1,
        "{spinner} ride [{bar:30}] {percent:>3}% of {len} steps, {eta} left",
    );
    let progress = |done: usize, _total: usize| bar.set_position(done as u64);
    let report = ride(&model, args.method.into(), &options, ride_options, &progress);
    bar.finish_and_clear();
    let report = report.map_err(crate::Error::from)?;
    #[cfg(feature = "plot")]
    let figures = match &args.plot {
        Some(dir) => crate::plot::write_ride_figures(dir, &report)?,
        None => Vec::new(),
    };
    #[cfg(not(feature = "plot"))]
    let figures: Vec<PathBuf> = Vec::new();
    if args.json {
        writeln!(out, "{}", json(&report, model.run().speed, &figures)?)?;
    } else {
        write_report(&report, model.run().speed, out)?;
        for f in &figures {
            writeln!(out, "wrote {}", f.display())?;
        }
    }
    writeln!(
        err,
        "{}: {} steps of {} s ({} evaluations) in {:.1} ms",
        report.run.method,
        options.steps(),
        options.step,
        report.run.evaluations,
        report.run.wall_time.as_secs_f64() * 1e3
    )?;
    Ok(())
}

#[derive(Serialize)]
struct JsonRide<'a> {
    model: &'a str,
    method: &'static str,
    speed: f64,
    step: f64,
    t_end: f64,
    settle: f64,
    point: [f64; 3],
    axes: serde_json::Map<String, serde_json::Value>,
    #[serde(skip_serializing_if = "Option::is_none")]
    total: Option<f64>,
    tires: serde_json::Map<String, serde_json::Value>,
    joints: serde_json::Map<String, serde_json::Value>,
    figures: Vec<String>,
}

/// An object keyed by name, in order.
fn keyed<T: Serialize>(
    items: impl Iterator<Item = (String, T)>,
) -> Result<serde_json::Map<String, serde_json::Value>, std::io::Error> {
    items.map(|(k, v)| Ok((k, serde_json::to_value(v).map_err(std::io::Error::other)?))).collect()
}

fn json(report: &RideReport, speed: f64, figures: &[PathBuf]) -> Result<String, std::io::Error> {
    let p = report.metrics.options.point;
    let doc = JsonRide {
        model: &report.run.model,
        method: report.run.method,
        speed,
        step: report.metrics.step,
        t_end: report.metrics.end,
        settle: report.metrics.options.settle,
        point: [p.x, p.y, p.z],
        axes: keyed(report.metrics.axes.iter().map(|a| (a.axis.name().to_owned(), &a.metrics)))?,
        total: report.metrics.total,
        tires: keyed(report.metrics.tires.iter().map(|t| (t.name.clone(), t)))?,
        joints: keyed(report.metrics.joints.iter().map(|j| (j.name.clone(), j)))?,
        figures: figures.iter().map(|f| f.display().to_string()).collect(),
    };
    serde_json::to_string_pretty(&doc).map_err(std::io::Error::other)
}

/// The comfort reactions as words (translational axes only: the
/// standard's reactions are for m/s²).
pub(super) fn reactions(axis_unit: &str, metrics: &Metrics) -> String {
    if axis_unit != "m/s²" {
        return "-".into();
    }
    metrics.comfort.iter().map(|c: &Comfort| c.name()).collect::<Vec<_>>().join(" / ")
}

/// The metrics table's heading, its first column `width` wide.
pub(super) fn metrics_heading(
    out: &mut dyn Write,
    first: &str,
    width: usize,
) -> std::io::Result<()> {
    writeln!(
        out,
        "  {first:<width$} {:<9} {:>11} {:>11} {:>12} {:>6}   {:<8} comfort (ISO 2631-1)",
        "weighting", "a_w", "MTVV", "VDV", "crest", "unit"
    )
}

/// One row of the metrics table.
pub(super) fn metrics_row(
    out: &mut dyn Write,
    name: &str,
    width: usize,
    weighting: &str,
    unit: &str,
    m: &Metrics,
) -> std::io::Result<()> {
    writeln!(
        out,
        "  {name:<width$} {weighting:<9} {:>11.4e} {:>11.4e} {:>12.4e} {:>6.2}   {unit:<8} {}",
        m.a_w,
        m.mtvv,
        m.vdv,
        m.crest_factor,
        reactions(unit, m)
    )
}

fn write_report(report: &RideReport, speed: f64, out: &mut dyn Write) -> std::io::Result<()> {
    let p = report.metrics.options.point;
    writeln!(
        out,
        "ride of {} by the {} formulation at {speed} m/s: {} s, weighed from {} s at the chassis point ({}, {}, {}) m",
        vehsim_topology::escape(&report.run.model),
        report.run.method,
        report.metrics.end,
        report.metrics.options.settle,
        p.x,
        p.y,
        p.z
    )?;
    writeln!(out)?;
    writeln!(out, "weighted accelerations (VDV in unit·s^0.75)")?;
    metrics_heading(out, "axis", 5)?;
    for a in &report.metrics.axes {
        metrics_row(out, a.axis.name(), 5, a.axis.weighting().name(), a.axis.unit(), &a.metrics)?;
    }
    if let Some(total) = report.metrics.total {
        writeln!(out, "  total of x, y, z: {total:.4e} m/s²")?;
    }
    writeln!(out)?;
    writeln!(out, "tires")?;
    let width = report.metrics.tires.iter().map(|t| t.name.len()).max().unwrap_or(4).max(4);
    writeln!(
        out,
        "  {:<width$} {:>16} {:>26} {:>10}",
        "tire", "static load (N)", "dynamic load coefficient", "lift-off"
    )?;
    for t in &report.metrics.tires {
        writeln!(
            out,
            "  {:<width$} {:>16.1} {:>26.4} {:>9.2}%",
            vehsim_topology::escape(&t.name),
            t.static_load,
            t.dynamic_load_coefficient,
            100.0 * t.lift_off_fraction
        )?;
    }
    writeln!(out)?;
    writeln!(out, "suspension travel about the static value (m; rad on a revolute joint)")?;
    let width = report.metrics.joints.iter().map(|j| j.name.len()).max().unwrap_or(5).max(5);
    writeln!(
        out,
        "  {:<width$} {:>12} {:>12} {:>12} {:>18}",
        "joint", "r.m.s.", "min", "max", "past the knee (s)"
    )?;
    for j in &report.metrics.joints {
        writeln!(
            out,
            "  {:<width$} {:>12.4e} {:>12.4e} {:>12.4e} {:>18.3}",
            vehsim_topology::escape(&j.name),
            j.travel_rms,
            j.travel_min,
            j.travel_max,
            j.time_past_knee
        )?;
    }
    Ok(())
}
