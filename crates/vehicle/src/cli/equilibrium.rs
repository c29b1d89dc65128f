//! `vehsim equilibrium`: the static equilibrium a run starts from.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use serde::Serialize;
use vehsim_model::{EquilibriumOptions, Space};

use super::CliError;
use crate::model_or_default;

#[derive(Debug, Args)]
pub(super) struct EquilibriumArgs {
    /// The model file (default: the embedded paper vehicle).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Report<'a> {
    model: &'a str,
    coordinates: Vec<(&'a str, f64)>,
    /// A spatial chassis' roll, pitch and yaw.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    attitude: Vec<(&'a str, f64)>,
    generalized_forces: Vec<(&'a str, f64)>,
    /// The coordinates solved for and the generalized force left on each
    /// (with loops, on the constraint manifold).
    unknowns: Vec<(&'a str, f64)>,
    residual: f64,
    iterations: usize,
    tire_forces: Vec<(&'a str, f64)>,
}

pub(super) fn run(args: EquilibriumArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let model = model_or_default(args.model.as_deref())?;
    let eq = model
        .static_equilibrium(model.run().start_x, &EquilibriumOptions::default())
        .map_err(|e| crate::Error::Simulation(e.into()))?;
    let names = model.coordinates();
    let tires: Vec<&str> = model.tires().iter().map(|t| t.name.as_str()).collect();
    // The position columns (a spatial chassis' roll, pitch and yaw among them).
    let columns = model.names().position_columns();
    let mut values = vec![0.0; columns.len()];
    model.names().write_positions(&eq.q, &mut values);
    let attitude: Vec<(&str, f64)> = match model.space() {
        Space::Planar => Vec::new(),
        Space::Spatial => {
            columns[7..10].iter().map(String::as_str).zip(values[7..10].to_vec()).collect()
        }
    };
    if args.json {
        let report = Report {
            model: model.name(),
            coordinates: names.iter().map(String::as_str).zip(eq.q.iter().copied()).collect(),
            attitude: attitude.clone(),
            generalized_forces: model
                .dof_names()
                .iter()
                .map(String::as_str)
                .zip(eq.forces.iter().copied())
                .collect(),
            unknowns: eq.unknowns.iter().map(|(n, f)| (n.as_str(), *f)).collect(),
            residual: eq.residual,
            iterations: eq.iterations,
            tire_forces: tires.iter().copied().zip(eq.tire_forces.iter().copied()).collect(),
        };
        // Objects keyed by name, in the model's order.
        let mut value = serde_json::to_value(&report).map_err(std::io::Error::other)?;
        for key in ["coordinates", "attitude", "generalized_forces", "unknowns", "tire_forces"] {
            if value.get(key).is_none() {
                continue;
            }
            let pairs: Vec<(String, serde_json::Value)> =
                serde_json::from_value(value[key].take()).map_err(std::io::Error::other)?;
            value[key] = serde_json::Value::Object(pairs.into_iter().collect());
        }
        writeln!(out, "{value}")?;
        return Ok(());
    }
    let closure = model.loops().closure();
    let held = if closure.held_rows() > 0 {
        "with its basebody fixed to the ground".to_owned()
    } else {
        format!("at x_B = {}", eq.q[0])
    };
    writeln!(
        out,
        "static equilibrium of {} {held} ({} Newton iterations, largest generalized force {:.2e})",
        vehsim_topology::escape(model.name()),
        eq.iterations,
        eq.residual
    )?;
    if !closure.cuts().is_empty() {
        // The tree's generalized forces carry the loops' reactions: the
        // equations are those on the independent coordinates.
        let width = columns.iter().map(String::len).max().unwrap_or(0);
        for (name, q) in columns.iter().zip(&values) {
            writeln!(out, "  {name:<width$} = {q}")?;
        }
        let width = eq.unknowns.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
        writeln!(
            out,
            "  generalized forces on the constraint manifold (independent coordinates):"
        )?;
        for (name, f) in &eq.unknowns {
            writeln!(out, "    Q({name}){:pad$} = {f:.2e}", "", pad = width - name.len())?;
        }
    } else {
        match model.space() {
            Space::Planar => {
                let width = names.iter().map(String::len).max().unwrap_or(0);
                for (name, (q, f)) in names.iter().zip(eq.q.iter().zip(&eq.forces)) {
                    writeln!(out, "  {name:<width$} = {q:<22}  (Q = {f:.2e})")?;
                }
            }
            Space::Spatial => {
                let width = columns.iter().map(String::len).max().unwrap_or(0);
                for (name, q) in columns.iter().zip(&values) {
                    writeln!(out, "  {name:<width$} = {q}")?;
                }
                let width = model.dof_names().iter().map(String::len).max().unwrap_or(0);
                writeln!(out, "  generalized forces left:")?;
                for (name, f) in model.dof_names().iter().zip(&eq.forces) {
                    writeln!(out, "    Q({name}){:pad$} = {f:.2e}", "", pad = width - name.len())?;
                }
            }
        }
    }
    for (name, f) in tires.iter().zip(&eq.tire_forces) {
        writeln!(out, "  tire {name}: {f:.3} N")?;
    }
    Ok(())
}
