//! The models that ship with vehsim, and loading a user's model file.

use std::path::Path;

use vehsim_model::Model;

use crate::Error;

/// The paper's vehicle, exactly as `shared/spec/paper-vehicle.md` fixes it:
/// the text of `models/paper-vehicle.toml`, embedded in the binary.
pub const PAPER_VEHICLE_TOML: &str = include_str!("../models/paper-vehicle.toml");

/// The paper's chassis on two trailing-arm suspensions: the text of
/// `models/trailing-arm.toml`.
pub const TRAILING_ARM_TOML: &str = include_str!("../models/trailing-arm.toml");

/// The paper's vehicle: the default model of every command.
pub fn paper_vehicle() -> Model {
    Model::from_toml(PAPER_VEHICLE_TOML, Path::new("."))
        .expect("the embedded paper vehicle is a valid model (checked by the test suite)")
}

/// The paper's chassis on two trailing arms (`models/trailing-arm.toml`).
pub fn trailing_arm_vehicle() -> Model {
    Model::from_toml(TRAILING_ARM_TOML, Path::new("."))
        .expect("the embedded trailing-arm vehicle is a valid model (checked by the test suite)")
}

/// Reads and validates a model file (`-` reads standard input). Road
/// tables named in it are read relative to the file's folder.
///
/// # Errors
/// [`Error::Read`] when the file cannot be read, [`Error::Model`] naming
/// the file and the first mistake in it.
pub fn load_model(path: &Path) -> Result<Model, Error> {
    let (text, dir) = if path == Path::new("-") {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut text)
            .map_err(|source| Error::Read { path: path.to_owned(), source })?;
        (text, std::env::current_dir().unwrap_or_default())
    } else {
        let text = std::fs::read_to_string(path)
            .map_err(|source| Error::Read { path: path.to_owned(), source })?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        (text, dir)
    };
    Model::from_toml(&text, &dir).map_err(|source| Error::Model { path: path.to_owned(), source })
}

/// The model at `path`, or the paper's vehicle when there is none.
///
/// # Errors
/// As [`load_model`].
pub fn model_or_default(path: Option<&Path>) -> Result<Model, Error> {
    path.map_or_else(|| Ok(paper_vehicle()), load_model)
}
