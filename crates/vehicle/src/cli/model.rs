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

/// Validates a model file and prints its one-line summary.
pub(super) fn check(file: &Path, out: &mut dyn Write) -> Result<(), CliError> {
    let model = load_model(file)?;
    writeln!(out, "{}", summary(&model))?;
    Ok(())
}

/// `NAME: B bodies, J joints, N degrees of freedom (q...), path matrix π`.
pub(crate) fn summary(model: &Model) -> String {
    let n = model.bodies().len();
    format!(
        "{}: {n} bodies, {} joints, {} degrees of freedom ({}), path matrix {}",
        vehsim_topology::escape(model.name()),
        n - 1,
        model.dof(),
        model.coordinates().join(", "),
        model.topology().path_matrix(),
    )
}
