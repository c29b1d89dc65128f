//! Sweeps (`vehsim sweep`): [`vehsim_sweep`] with the sweep file's base
//! model resolved the way every command resolves a model (a file relative
//! to the sweep file, or the embedded paper vehicle).

use std::path::Path;

pub use vehsim_sweep::{
    BaseModel, CONSTRAINT_VIOLATION, JOBS_PER_CORE, LIFT_OFF, Outcome, Row, Settings, Stat, Sweep,
    SweepError, SweepFile, Table, UNFINISHED, check_jobs, max_jobs, metrics, path, spec,
    write_atomically,
};

use crate::Error;

/// Reads and checks a sweep file: its model, parameters and metrics, and
/// every case's model.
///
/// # Errors
/// [`Error::Read`] when a file cannot be read, [`Error::Model`] naming the
/// base model file, [`Error::Sweep`] naming the sweep file and its first
/// mistake.
pub fn load_sweep(path: &Path) -> Result<Sweep, Error> {
    load_sweep_with_progress(path, None)
}

/// As [`load_sweep`], `progress(cases checked, cases in all)` called as
/// every case's model is checked ([`Sweep::check`]).
///
/// # Errors
/// As [`load_sweep`].
pub fn load_sweep_with_progress(
    path: &Path,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> Result<Sweep, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|source| Error::Read { path: path.to_owned(), source })?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let named = |e: Error| match e {
        Error::Sweep { source, .. } => Error::Sweep { path: path.to_owned(), source },
        e => e,
    };
    let (file, base) = resolve_sweep(&text, dir).map_err(named)?;
    let sweep = Sweep::trusted(file, base).map_err(sweep_error).map_err(named)?;
    sweep.check(progress).map_err(sweep_error).map_err(named)?;
    Ok(sweep)
}

/// A sweep from its file's text, its base model (if named) relative to
/// `dir`.
///
/// # Errors
/// As [`load_sweep`], the sweep file named `<sweep>`.
pub fn sweep_from_toml(text: &str, dir: &Path) -> Result<Sweep, Error> {
    let (file, base) = resolve_sweep(text, dir)?;
    Sweep::new(file, base).map_err(sweep_error)
}

fn sweep_error(source: SweepError) -> Error {
    Error::Sweep { path: "<sweep>".into(), source: Box::new(source) }
}

/// A sweep file's text parsed, and its base model read (a file relative to
/// `dir`, or the paper vehicle) and checked: [`vehsim_sweep::resolve`],
/// its errors as the facade's.
///
/// # Errors
/// As [`load_sweep`].
pub fn resolve_sweep(text: &str, dir: &Path) -> Result<(SweepFile, BaseModel), Error> {
    vehsim_sweep::resolve(text, dir).map_err(|e| match e {
        SweepError::Read { path, source } => Error::Read { path, source },
        SweepError::ModelFile { path, source } => Error::Model { path, source },
        e => sweep_error(e),
    })
}
