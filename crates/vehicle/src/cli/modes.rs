//! `vehsim modes`: the modes at the static equilibrium by one formulation,
//! or by all four side by side.

use std::io::Write;
use std::path::PathBuf;

use clap::{Args, ValueEnum};
use serde::Serialize;
use vehsim_analysis::Mode;

use super::CliError;
use super::options::{DampingArg, FormulationArgs, MethodArg};
use crate::linear::{ModeDifference, ModeSets, modes_by_methods};
use crate::{Method, RunOptions, model_or_default};

/// `--method`: one formulation or all four.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(super) enum MethodsArg {
    /// Every formulation, side by side, with their largest difference.
    All,
    /// Cartesian coordinates with Lagrange multipliers, on the constraint
    /// manifold.
    Cartesian,
    /// Velocity transformation.
    VelocityTransform,
    /// Suspension superelements.
    Superelement,
    /// The recursive formula.
    Recursive,
}

impl MethodsArg {
    fn methods(self) -> Vec<Method> {
        let one = |m: MethodArg| vec![Method::from(m)];
        match self {
            Self::All => Method::ALL.to_vec(),
            Self::Cartesian => one(MethodArg::Cartesian),
            Self::VelocityTransform => one(MethodArg::VelocityTransform),
            Self::Superelement => one(MethodArg::Superelement),
            Self::Recursive => one(MethodArg::Recursive),
        }
    }
}

#[derive(Debug, Args)]
pub(super) struct ModesArgs {
    /// The model file (default: the embedded paper vehicle).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// The formulation whose equations are linearized, or all four.
    #[arg(long, value_enum, default_value = "recursive")]
    method: MethodsArg,
    /// The coefficient that stands for each asymmetric damper (it has no
    /// slope at zero rate).
    #[arg(long, value_enum, default_value = "mean")]
    damping: DampingArg,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    formulation: FormulationArgs,
}

#[derive(Serialize)]
struct JsonMode<'a> {
    name: &'a str,
    frequency_hz: f64,
    damping_ratio: f64,
    rigid: bool,
    shape: serde_json::Map<String, serde_json::Value>,
}

#[derive(Serialize)]
struct JsonMethod<'a> {
    name: &'static str,
    modes: Vec<JsonMode<'a>>,
}

#[derive(Serialize)]
struct JsonSkipped {
    name: &'static str,
    reason: String,
}

#[derive(Serialize)]
struct JsonReport<'a> {
    model: &'a str,
    damping: &'static str,
    methods: Vec<JsonMethod<'a>>,
    skipped: Vec<JsonSkipped>,
    #[serde(skip_serializing_if = "Option::is_none")]
    largest_difference: Option<JsonDifference>,
}

#[derive(Serialize)]
struct JsonDifference {
    frequency_relative: f64,
    damping_ratio: f64,
    shape: f64,
    tolerance: f64,
    agree: bool,
}

pub(super) fn run(args: ModesArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let model = model_or_default(args.model.as_deref())?;
    let mut options = RunOptions::from_model(&model);
    options.formulation = args.formulation.options().map_err(CliError::Usage)?;
    let damping = args.damping.into();
    let requested = args.method.methods();
    let ModeSets { sets, skipped, reference, difference } =
        modes_by_methods(&model, &requested, &options, damping).map_err(crate::Error::from)?;

    if args.json {
        let report = JsonReport {
            model: model.name(),
            damping: match args.damping {
                DampingArg::Mean => "mean",
                DampingArg::Rebound => "rebound",
                DampingArg::Compression => "compression",
                DampingArg::None => "none",
            },
            methods: sets
                .iter()
                .map(|(method, modes)| JsonMethod {
                    name: method.name(),
                    modes: modes
                        .iter()
                        .map(|m| JsonMode {
                            name: &m.name,
                            frequency_hz: m.frequency_hz,
                            damping_ratio: m.damping_ratio,
                            rigid: m.rigid,
                            shape: m
                                .shape
                                .iter()
                                .map(|(c, v)| (c.clone(), serde_json::Value::from(*v)))
                                .collect(),
                        })
                        .collect(),
                })
                .collect(),
            skipped: skipped
                .iter()
                .map(|(m, reason)| JsonSkipped { name: m.name(), reason: reason.clone() })
                .collect(),
            largest_difference: difference.map(|d| JsonDifference {
                frequency_relative: d.frequency,
                damping_ratio: d.damping_ratio,
                shape: d.shape,
                tolerance: ModeDifference::TOLERANCE,
                agree: d.within_tolerance(),
            }),
        };
        writeln!(out, "{}", serde_json::to_string_pretty(&report).map_err(std::io::Error::other)?)?;
    } else {
        write_table(&model, args.damping, &sets, &skipped, reference, difference, out)?;
    }
    match difference {
        Some(d) if !d.within_tolerance() => Err(CliError::Failure(format!(
            "the formulations' modes differ by more than {:.0e}: frequency {:.1e} (relative), damping ratio {:.1e}, shape {:.1e}",
            ModeDifference::TOLERANCE,
            d.frequency,
            d.damping_ratio,
            d.shape
        ))),
        _ => Ok(()),
    }
}

/// `v`, or 0 where it would print as a negative zero with `digits`
/// decimals (an undamped mode's round-off).
fn unsigned_zero(v: f64, digits: i32) -> f64 {
    if v.abs() < 0.5 * 10f64.powi(-digits) { 0.0 } else { v }
}

/// A shape's components of at least 0.5 % of the dominant one.
fn shape_text(mode: &Mode) -> String {
    mode.shape
        .iter()
        .filter(|(_, v)| v.abs() >= 5e-3)
        .map(|(c, v)| format!("{c} {v:.3}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn write_table(
    model: &vehsim_model::Model,
    damping: DampingArg,
    sets: &[(Method, Vec<Mode>)],
    skipped: &[(Method, String)],
    reference: usize,
    difference: Option<ModeDifference>,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let name = vehsim_topology::escape(model.name());
    let modes = &sets[reference].1;
    let width = modes.iter().map(|m| m.name.len()).max().unwrap_or(4).max(4);
    if let [(method, modes)] = sets {
        writeln!(
            out,
            "modes of {name} at its static equilibrium by the {method} formulation ({})",
            damping.describe()
        )?;
        writeln!(out)?;
        writeln!(
            out,
            "  {:>2}  {:<width$}  {:>9}  {:>13}  shape",
            "#", "mode", "f (Hz)", "damping ratio"
        )?;
        for (k, m) in modes.iter().enumerate() {
            let (f, z) = if m.rigid {
                ("rigid".to_owned(), String::new())
            } else {
                (
                    format!("{:.4}", m.frequency_hz),
                    format!("{:.4}", unsigned_zero(m.damping_ratio, 4)),
                )
            };
            writeln!(
                out,
                "  {:>2}  {:<width$}  {f:>9}  {z:>13}  {}",
                k + 1,
                m.name,
                shape_text(m)
            )?;
        }
        return Ok(());
    }
    writeln!(
        out,
        "modes of {name} at its static equilibrium by {} formulations ({})",
        sets.len(),
        damping.describe()
    )?;
    writeln!(out)?;
    write!(out, "  {:>2}  {:<width$}", "", "")?;
    for (method, _) in sets {
        write!(out, "  {:^24}", method.name())?;
    }
    writeln!(out)?;
    write!(out, "  {:>2}  {:<width$}", "#", "mode")?;
    for _ in sets {
        write!(out, "  {:>12} {:>11}", "f (Hz)", "ζ")?;
    }
    writeln!(out)?;
    for (k, m) in modes.iter().enumerate() {
        write!(out, "  {:>2}  {:<width$}", k + 1, m.name)?;
        for (_, set) in sets {
            match set.get(k) {
                Some(x) if x.rigid => write!(out, "  {:>12} {:>11}", "rigid", "")?,
                Some(x) => write!(
                    out,
                    "  {:>12.8} {:>11.8}",
                    x.frequency_hz,
                    unsigned_zero(x.damping_ratio, 8)
                )?,
                None => write!(out, "  {:>24}", "-")?,
            }
        }
        writeln!(out)?;
    }
    for (method, reason) in skipped {
        writeln!(out, "  {} not run: {reason}", method.name())?;
    }
    writeln!(out)?;
    writeln!(out, "shapes by the {} formulation:", sets[reference].0)?;
    for (k, m) in modes.iter().enumerate() {
        writeln!(out, "  {:>2}  {:<width$}  {}", k + 1, m.name, shape_text(m))?;
    }
    if let Some(d) = difference {
        writeln!(out)?;
        writeln!(
            out,
            "largest difference from the {} formulation: frequency {:.1e} (relative), damping ratio {:.1e}, shape {:.1e} ({}; tolerance {:.0e})",
            sets[reference].0,
            d.frequency,
            d.damping_ratio,
            d.shape,
            if d.within_tolerance() { "they agree" } else { "EXCEEDED" },
            ModeDifference::TOLERANCE
        )?;
    }
    Ok(())
}
