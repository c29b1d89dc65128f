//! Writing results: CSV and JSON, to files that appear only when complete.

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::{Error, RowSink, SimulationError, Trajectory};

/// The output formats of `vehsim simulate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Format {
    /// Comma-separated values with a header row.
    #[default]
    Csv,
    /// A JSON object with the columns and the rows.
    Json,
}

/// Writes a trajectory as CSV: the header row, then one row per step.
/// Numbers are written with Rust's shortest round-trip formatting, so
/// reading them back gives the same `f64`s.
///
/// # Errors
/// When the writer fails.
pub fn write_csv(trajectory: &Trajectory, w: &mut dyn Write) -> std::io::Result<()> {
    writeln!(w, "{}", trajectory.columns().join(","))?;
    trajectory.rows().try_for_each(|row| write_csv_row(row, w))
}

/// One CSV row: the values, shortest round-trip, comma-separated.
fn write_csv_row(row: &[f64], w: &mut dyn Write) -> std::io::Result<()> {
    let mut first = true;
    for value in row {
        if !first {
            w.write_all(b",")?;
        }
        first = false;
        write!(w, "{value}")?;
    }
    w.write_all(b"\n")
}

/// A run's rows written as they come ([`RowSink`]): the bytes
/// [`write_trajectory`] writes of the whole run, without the run held in
/// memory (a file of any length costs the same memory). Keeps each
/// column's largest magnitude for the run's summary.
pub struct RowWriter<'a> {
    format: Format,
    model: &'a str,
    method: &'a str,
    out: &'a mut dyn Write,
    rows: usize,
    largest: Vec<f64>,
    failed: Option<std::io::Error>,
}

impl<'a> RowWriter<'a> {
    /// A writer of `method`'s run of the model called `model` into `out`.
    pub fn new(format: Format, model: &'a str, method: &'a str, out: &'a mut dyn Write) -> Self {
        Self { format, model, method, out, rows: 0, largest: Vec::new(), failed: None }
    }

    fn begin_rows(&mut self, columns: &[String]) -> std::io::Result<()> {
        match self.format {
            Format::Csv => writeln!(self.out, "{}", columns.join(",")),
            Format::Json => {
                // The header as `write_json` writes it: the same bytes.
                let text = |e: serde_json::Error| std::io::Error::other(e);
                write!(
                    self.out,
                    "{{\"model\":{},\"method\":{},\"columns\":{},\"rows\":[",
                    serde_json::to_string(self.model).map_err(text)?,
                    serde_json::to_string(self.method).map_err(text)?,
                    serde_json::to_string(columns).map_err(text)?
                )
            }
        }
    }

    fn write_row(&mut self, row: &[f64]) -> std::io::Result<()> {
        match self.format {
            Format::Csv => write_csv_row(row, self.out),
            Format::Json => {
                if self.rows > 0 {
                    self.out.write_all(b",")?;
                }
                serde_json::to_writer(&mut *self.out, row).map_err(std::io::Error::other)
            }
        }
    }

    /// Ends the document once the run is done.
    ///
    /// # Errors
    /// The writer's, and any a row met (the run stopped there).
    pub fn finish(self) -> std::io::Result<()> {
        if let Some(e) = self.failed {
            return Err(e);
        }
        match self.format {
            Format::Csv => Ok(()),
            Format::Json => self.out.write_all(b"]}\n"),
        }
    }

    /// The rows written.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The largest magnitude of each column over the rows written.
    pub fn largest(&self) -> &[f64] {
        &self.largest
    }
}

impl RowSink for RowWriter<'_> {
    fn begin(&mut self, columns: &[String]) -> Result<(), SimulationError> {
        self.largest = vec![0.0; columns.len()];
        self.begin_rows(columns).map_err(|e| self.stop(e))
    }

    fn row(&mut self, row: &[f64]) -> Result<(), SimulationError> {
        for (m, x) in self.largest.iter_mut().zip(row) {
            *m = m.max(x.abs());
        }
        self.write_row(row).map_err(|e| self.stop(e))?;
        self.rows += 1;
        Ok(())
    }
}

impl RowWriter<'_> {
    /// Keeps a write failure for [`finish`](Self::finish) and stops the run.
    fn stop(&mut self, e: std::io::Error) -> SimulationError {
        let message = format!("the output could not be written: {e}");
        self.failed = Some(e);
        SimulationError::Settings(message)
    }
}

#[derive(Serialize)]
struct JsonTrajectory<'a> {
    model: &'a str,
    method: &'a str,
    columns: &'a [String],
    rows: Vec<&'a [f64]>,
}

/// Writes a trajectory as JSON: `{"model", "method", "columns", "rows"}`
/// with the same columns and rows as the CSV.
///
/// # Errors
/// When the writer fails.
pub fn write_json(trajectory: &Trajectory, w: &mut dyn Write) -> std::io::Result<()> {
    let doc = JsonTrajectory {
        model: &trajectory.model,
        method: trajectory.method,
        columns: trajectory.columns(),
        rows: trajectory.rows().collect(),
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
