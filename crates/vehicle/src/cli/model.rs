//! `vehsim model default` and `vehsim model check FILE`.

use std::io::Write;
use std::path::Path;

use vehsim_model::Model;

use super::CliError;
use crate::{load_model, paper_vehicle};

/// Prints the default model's description as TOML (it parses back to the
/// same model).
pub(super) fn print_default(out: &mut dyn Write) -> Result<(), CliError> {
    let model = paper_vehicle();
    let description = model.description().expect("the paper vehicle is read from its TOML");
    let text = description
        .to_toml()
        .map_err(|e| CliError::Output(std::io::Error::other(e.to_string())))?;
    out.write_all(text.as_bytes())?;
    Ok(())
}

/// Validates a model file and prints its one-line summary, and with
/// `path_matrix` the path matrix π below it.
pub(super) fn check(file: &Path, path_matrix: bool, out: &mut dyn Write) -> Result<(), CliError> {
    let model = load_model(file)?;
    writeln!(out, "{}", summary(&model))?;
    write_unphysical_inertias(&model, out)?;
    if !model.loops().is_empty() {
        write_loops(&model, out)?;
    }
    if path_matrix {
        write_path_matrix(&model, out)?;
    }
    Ok(())
}

/// `NAME: B bodies, J joints, N degrees of freedom (q...)` (the massless
/// links of joints of several coordinates counted, and said; `N tree
/// coordinates` for a model with loops); where the positions outnumber the
/// velocities (a spatial basebody's Euler parameters), `N degrees of
/// freedom, M coordinates (q...)`.
pub(crate) fn summary(model: &Model) -> String {
    let n = model.bodies().len();
    // With loops the tree's coordinates are not all free: the degrees of
    // freedom follow on the mobility line.
    let what = match (model.loops().is_empty(), model.nq() == model.dof()) {
        (true, _) => "degrees of freedom",
        (false, true) => "tree coordinates",
        (false, false) => "tree velocities",
    };
    let positions = if model.nq() == model.dof() {
        String::new()
    } else {
        format!(", {} coordinates", model.nq())
    };
    // A joint of several coordinates is a chain through massless links.
    let links = model.bodies().iter().filter(|b| b.mass == 0.0).count();
    let links = match links {
        0 => String::new(),
        1 => " (one a massless link of a joint of several coordinates)".to_owned(),
        k => format!(" ({k} of them massless links of joints of several coordinates)"),
    };
    format!(
        "{}: {n} bodies{links}, {} joints, {} {what}{positions} ({})",
        vehsim_topology::escape(model.name()),
        n - 1,
        model.dof(),
        model.coordinates().join(", "),
    )
}

/// A note per body whose inertia tensor breaks the triangle inequality
/// (accepted: the equations need only a positive definite tensor).
fn write_unphysical_inertias(model: &Model, out: &mut dyn Write) -> std::io::Result<()> {
    for body in model.bodies().iter().filter(|b| b.breaks_triangle_inequality()) {
        // Four significant figures are enough to see the breach.
        let rounded = |x: f64| vehsim_text::number(format!("{x:.3e}").parse().unwrap_or(x));
        let [a, b, c] = body.principal_moments();
        writeln!(
            out,
            "note: body '{}' has principal moments {}, {}, {} kg m^2: the largest exceeds the \
             sum of the other two, which no mass distribution gives (accepted as given)",
            vehsim_topology::escape(&body.name),
            rounded(a),
            rounded(b),
            rounded(c),
        )?;
    }
    Ok(())
}

/// The loops of a model: its cut constraints and what they leave mobile
/// at the initial state (the reference configuration when the file gives
/// none), `tree coordinates − rank(Φ_q)`, with any redundant rows named.
fn write_loops(model: &Model, out: &mut dyn Write) -> std::io::Result<()> {
    let loops = model.loops();
    let closure = loops.closure();
    let q = match loops.initial() {
        Some(initial) => initial.q.clone(),
        None => {
            let mut q = model.tree().basebody().origin_coordinates().to_vec();
            q.resize(model.nq(), 0.0);
            q
        }
    };
    let mobility = model.mobility(&q);
    let topology = model.topology();
    let cuts: Vec<String> = closure
        .cuts()
        .iter()
        .zip(loops.cut_names())
        .map(|(cut, name)| {
            let body = |b: Option<usize>| b.map_or("ground", |i| topology.body_name(i));
            format!("{} ({}-{})", vehsim_topology::escape(name), body(cut.a.body), body(cut.b.body))
        })
        .collect();
    let held = if closure.held_rows() > 0 { ", the basebody fixed to the ground" } else { "" };
    writeln!(
        out,
        "loops: {} cut constraint{}{held}{}{}",
        cuts.len(),
        if cuts.len() == 1 { "" } else { "s" },
        if cuts.is_empty() { "" } else { ": " },
        cuts.join(", ")
    )?;
    writeln!(
        out,
        "mobility at the {}: {} tree {} - rank {} of {} constraint rows = {} degree{} of freedom",
        if loops.initial().is_some() { "initial state" } else { "reference configuration" },
        mobility.tree,
        if model.nq() == model.dof() { "coordinates" } else { "velocities" },
        mobility.rank,
        closure.rows(),
        mobility.dof,
        if mobility.dof == 1 { "" } else { "s" }
    )?;
    if !mobility.redundant.is_empty() {
        writeln!(out, "redundant rows: {}", mobility.redundant.join(", "))?;
    }
    Ok(())
}

/// The path matrix π (Eq. 8) with its bodies named, one row per line:
/// `π[i][j] = 1` when body `j` is on the path from the basebody to body
/// `i`. Written row by row: a 20 000-body model's matrix is 800 MB of
/// text, never held at once.
fn write_path_matrix(model: &Model, out: &mut dyn Write) -> std::io::Result<()> {
    let topology = model.topology();
    let n = topology.len();
    let names: Vec<String> =
        (0..n).map(|i| vehsim_topology::escape(topology.body_name(i)).into_owned()).collect();
    writeln!(out, "path matrix (Eq. 8), rows and columns in body order: {}", names.join(", "))?;
    // π row by row from the parents, without the n × n matrix.
    let mut row = vec![b'0'; 2 * n];
    for i in 0..n {
        row.iter_mut().step_by(2).for_each(|c| *c = b'0');
        row.iter_mut().skip(1).step_by(2).for_each(|c| *c = b' ');
        let mut j = Some(i);
        while let Some(k) = j {
            row[2 * k] = b'1';
            j = topology.parent(k);
        }
        row[2 * n - 1] = b'\n';
        out.write_all(&row)?;
    }
    Ok(())
}
