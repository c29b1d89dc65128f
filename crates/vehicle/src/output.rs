//! Writing results: CSV and JSON, to files that appear only when complete.

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::{Error, Trajectory};

/// The output formats of `vehsim simulate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Format {
    /// Comma-separated values with a header row.
    #[default]
    Csv,
    /// A JSON object with the columns and the rows.
    Json,
}

/// Writes a trajectory as CSV: the header row, then one row per step, the
/// columns in the run's file order (`Trajectory::file_order`: the output
/// contract's first).
/// Numbers are written with Rust's shortest round-trip formatting, so
/// reading them back gives the same `f64`s.
///
/// # Errors
/// When the writer fails.
pub fn write_csv(trajectory: &Trajectory, w: &mut dyn Write) -> std::io::Result<()> {
    let order = trajectory.file_order();
    let columns: Vec<&str> = order.iter().map(|&k| trajectory.columns()[k].as_str()).collect();
    writeln!(w, "{}", columns.join(","))?;
    for row in trajectory.rows() {
        let mut first = true;
        for &k in order {
            if !first {
                w.write_all(b",")?;
            }
            first = false;
            write!(w, "{}", row[k])?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

#[derive(Serialize)]
struct JsonTrajectory<'a> {
    model: &'a str,
    method: &'a str,
    columns: Vec<&'a str>,
    rows: Vec<Vec<f64>>,
}

/// Writes a trajectory as JSON: `{"model", "method", "columns", "rows"}`
/// with the same columns and rows as the CSV.
///
/// # Errors
/// When the writer fails.
pub fn write_json(trajectory: &Trajectory, w: &mut dyn Write) -> std::io::Result<()> {
    let order = trajectory.file_order();
    let doc = JsonTrajectory {
        model: &trajectory.model,
        method: trajectory.method,
        columns: order.iter().map(|&k| trajectory.columns()[k].as_str()).collect(),
        rows: trajectory.rows().map(|row| order.iter().map(|&k| row[k]).collect()).collect(),
    };
    serde_json::to_writer(&mut *w, &doc).map_err(std::io::Error::other)?;
    w.write_all(b"\n")
}

/// Writes a trajectory in `format`.
///
/// # Errors
/// When the writer fails.
pub fn write_trajectory(
    trajectory: &Trajectory,
    format: Format,
    w: &mut dyn Write,
) -> std::io::Result<()> {
    match format {
        Format::Csv => write_csv(trajectory, w),
        Format::Json => write_json(trajectory, w),
    }
}

/// Writes a file through a temporary file in the same folder, renamed into
/// place only when `write` has succeeded and the data is on disk: a failed
/// or interrupted write leaves no partial file and never replaces an
/// earlier good one.
///
/// # Errors
/// [`Error::Write`] naming `path`.
pub fn write_file_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), Error> {
    vehsim_sweep::write_atomically(path, |w| write(w))
        .map_err(|source| Error::Write { path: path.to_owned(), source })
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vehsim-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_failed_write_leaves_the_earlier_file_and_no_temporary() {
        let dir = scratch("failed");
        let path = dir.join("run.csv");
        write_file_atomically(&path, |w| w.write_all(b"good\n")).unwrap();
        // Half the data, then a failure: the good file stays as it was.
        let e = write_file_atomically(&path, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("disk on fire"))
        })
        .unwrap_err();
        assert_eq!(e.to_string(), format!("cannot write {}: disk on fire", path.display()));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "good\n");
        let names: Vec<_> =
            std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, ["run.csv"], "no temporary file left behind");
        // A success replaces it whole.
        write_file_atomically(&path, |w| w.write_all(b"better\n")).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "better\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unwritable_destinations_are_errors_naming_the_path() {
        let dir = scratch("unwritable");
        let missing = dir.join("no-such-folder").join("run.csv");
        let e = write_file_atomically(&missing, |w| w.write_all(b"x")).unwrap_err();
        assert!(e.to_string().starts_with(&format!("cannot write {}", missing.display())), "{e}");
        // A folder where the file should go.
        let e = write_file_atomically(&dir, |w| w.write_all(b"x")).unwrap_err();
        assert!(e.to_string().starts_with("cannot write"), "{e}");
        assert!(dir.is_dir());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
