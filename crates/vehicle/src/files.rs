//! Loading a user's model file.

use std::path::Path;

use vehsim_model::Model;

use crate::{Error, paper_vehicle};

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
