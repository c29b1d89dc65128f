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
    if path_matrix {
        write_path_matrix(&model, out)?;
    }
    Ok(())
}

/// `NAME: B bodies, J joints, N degrees of freedom (q...)`.
pub(crate) fn summary(model: &Model) -> String {
    let n = model.bodies().len();
    format!(
        "{}: {n} bodies, {} joints, {} degrees of freedom ({})",
        vehsim_topology::escape(model.name()),
        n - 1,
        model.dof(),
        model.coordinates().join(", "),
    )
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
