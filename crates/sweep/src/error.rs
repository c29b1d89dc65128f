//! What a sweep can fail with before or around its runs. A case whose run
//! fails is no error of the sweep: its row records the message.

use std::path::PathBuf;

/// Why a sweep could not be set up, run or written. Each prints as one
/// line naming what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file is not TOML of the expected shape.
    #[error("sweep file: {0}")]
    Syntax(String),
    /// A field of the sweep file is wrong (a path, a range, a metric ...).
    #[error("sweep file: {0}")]
    Spec(String),
    /// The settings of a run are not usable (no threads, a resume with no
    /// output folder).
    #[error("{0}")]
    Settings(String),
    /// A file the sweep names (its base model) cannot be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The base model file the sweep names is not a valid model (named by
    /// its own file).
    #[error("{}: {source}", path.display())]
    ModelFile {
        /// The model file.
        path: PathBuf,
        /// Its first mistake.
        source: vehsim_model::ModelError,
    },
    /// The base model is not a valid model.
    #[error("base model: {0}")]
    Model(#[source] vehsim_model::ModelError),
    /// One case's model is not valid (checked before anything runs).
    #[error("case {case} ({values}): {source}")]
    Case {
        /// The case's number.
        case: u64,
        /// Its parameters, `path = value, ...`.
        values: String,
        /// The model's first mistake.
        source: Box<vehsim_model::ModelError>,
    },
    /// `--resume` in a folder that does not hold this sweep's unfinished run.
    #[error("{}: {reason}", dir.display())]
    Resume {
        /// The output folder.
        dir: PathBuf,
        /// What is there instead.
        reason: String,
    },
    /// Another process is running a sweep in the output folder.
    #[error(
        "{}: is in use by another sweep{holder}: wait for it to finish, or choose another output folder",
        dir.display()
    )]
    InUse {
        /// The output folder.
        dir: PathBuf,
        /// ` (process N)` when the lock file says which.
        holder: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

impl SweepError {
    pub(crate) fn spec(message: impl Into<String>) -> Self {
        // The message quotes the sweep file (paths, columns, names): its
        // control and invisible characters escaped, as a model's are.
        Self::Spec(vehsim_text::escape(&message.into()).into_owned())
    }

    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| Self::Io { path, source }
    }
}
