//! Writing results: CSV and JSON, to files that appear only when complete.

use std::io::Write;
use std::path::Path;

use vehsim_model::Model;

use crate::{Error, SimulationError, Trajectory};

/// The output formats of `vehsim simulate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Format {
    /// Comma-separated values with a header row.
    #[default]
    Csv,
    /// A JSON object with the columns and the rows.
    Json,
}

/// Writes a file that `write` fills as it goes (a run streamed row by
/// row), so that it appears only once complete and no partial or temporary
/// file is left if the process dies: on Linux the data goes into an
/// anonymous file in the target's folder (`O_TMPFILE`), given a name only
/// when `write` has succeeded and the data is on disk (linked beside the
/// target, renamed over it); elsewhere, or where the file system has no
/// anonymous files, through a named temporary file as
/// [`write_file_atomically`] (which a killed process leaves behind).
///
/// # Errors
/// [`Error::Write`] naming `path`.
pub fn write_file_streaming(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), Error> {
    let fail = |source| Error::Write { path: path.to_owned(), source };
    #[cfg(target_os = "linux")]
    {
        if let Some(file) = anonymous::create(path).map_err(fail)? {
            return anonymous::fill(file, path, write).map_err(fail);
        }
    }
    write_file_atomically(path, write)
}

#[cfg(target_os = "linux")]
mod anonymous {
    use std::fs::File;
    use std::io::{BufWriter, Write};
    use std::os::fd::AsRawFd;
    use std::path::{Path, PathBuf};

    use rustix::fs::{AtFlags, CWD, Mode, OFlags};

    fn folder(path: &Path) -> PathBuf {
        match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        }
    }

    /// An anonymous file in `path`'s folder; `None` where the file system
    /// has none (the caller then writes a named temporary file).
    pub(super) fn create(path: &Path) -> std::io::Result<Option<File>> {
        let flags = OFlags::WRONLY | OFlags::TMPFILE | OFlags::CLOEXEC;
        match rustix::fs::open(folder(path), flags, Mode::from_raw_mode(0o644)) {
            Ok(fd) => Ok(Some(File::from(fd))),
            Err(e)
                if e == rustix::io::Errno::OPNOTSUPP
                    || e == rustix::io::Errno::ISDIR
                    || e == rustix::io::Errno::INVAL =>
            {
                Ok(None)
            }
            Err(e) => Err(e.into()),
        }
    }

    /// Fills `file` by `write`, syncs it, and names it `path`.
    pub(super) fn fill(
        file: File,
        path: &Path,
        write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        let mut out = BufWriter::new(file);
        write(&mut out)?;
        let file = out.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        // Linked under a name of its own (a link cannot replace a file),
        // then renamed over the target: a microsecond's window.
        let temp = folder(path).join(format!(".{name}.{}.tmp", std::process::id()));
        let proc = format!("/proc/self/fd/{}", file.as_raw_fd());
        rustix::fs::linkat(CWD, proc.as_str(), CWD, &temp, AtFlags::SYMLINK_FOLLOW)?;
        std::fs::rename(&temp, path).inspect_err(|_| {
            let _ = std::fs::remove_file(&temp);
        })
    }
}

/// A run's rows written as they are made, in `format`, the columns in the
/// run's file order ([`vehsim_driver::file_order`], found from the first
/// row's positions): what `vehsim simulate --out` streams, so that its
/// memory does not grow with the run, and what [`write_trajectory`]
/// writes a recorded run through.
pub struct RowWriter<'w> {
    model: &'w Model,
    method: &'static str,
    format: Format,
    out: &'w mut dyn Write,
    columns: Vec<String>,
    order: Vec<usize>,
    /// The diagnostic columns (after the accelerations) and their largest
    /// magnitudes so far.
    diagnostics: usize,
    maxima: Vec<f64>,
    rows: usize,
}

/// What a [`RowWriter`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    /// Rows written.
    pub rows: usize,
    /// Columns per row.
    pub columns: usize,
    /// Each diagnostic column's largest magnitude over the run.
    pub maxima: Vec<(String, f64)>,
}

impl<'w> RowWriter<'w> {
    /// A writer of `method`'s run of `model` into `out`.
    pub fn new(
        model: &'w Model,
        method: &'static str,
        format: Format,
        out: &'w mut dyn Write,
    ) -> Self {
        Self {
            model,
            method,
            format,
            out,
            columns: Vec::new(),
            order: Vec::new(),
            diagnostics: 0,
            maxima: Vec::new(),
            rows: 0,
        }
    }

    /// Ends the file (JSON's closing brackets) and says what was written.
    ///
    /// # Errors
    /// When the writer fails.
    pub fn finish(mut self) -> std::io::Result<Written> {
        if self.rows == 0 {
            // No row to place the columns by: the run's own order.
            self.order = (0..self.columns.len()).collect();
            self.header()?;
        }
        if self.format == Format::Json {
            self.out.write_all(b"]}\n")?;
        }
        let maxima =
            self.columns[self.diagnostics..].iter().cloned().zip(self.maxima.iter().copied());
        Ok(Written { rows: self.rows, columns: self.columns.len(), maxima: maxima.collect() })
    }

    /// Takes the run's columns (before its first row).
    fn start(&mut self, columns: &[String]) {
        let names = self.model.names();
        self.columns = columns.to_vec();
        self.diagnostics = (1
            + names.position_columns().len()
            + names.velocities().len()
            + names.accelerations().len())
        .min(columns.len());
        self.maxima = vec![0.0; columns.len() - self.diagnostics];
    }

    /// The file order from the first row's positions.
    fn order_by(&mut self, row: &[f64]) {
        let names = self.model.names();
        let positions = names.position_columns().len();
        let mut q = vec![0.0; self.model.nq()];
        names.read_positions(&row[1..1 + positions], &mut q);
        self.order = vehsim_driver::file_order(self.model, &self.columns, &q);
    }

    fn header(&mut self) -> std::io::Result<()> {
        let columns: Vec<&str> = self.order.iter().map(|&k| self.columns[k].as_str()).collect();
        match self.format {
            Format::Csv => writeln!(self.out, "{}", columns.join(",")),
            Format::Json => {
                let text = |s: &str| serde_json::to_string(s).map_err(std::io::Error::other);
                write!(
                    self.out,
                    "{{\"model\":{},\"method\":{},\"columns\":{},\"rows\":[",
                    text(self.model.name())?,
                    text(self.method)?,
                    serde_json::to_string(&columns).map_err(std::io::Error::other)?
                )
            }
        }
    }

    fn write_row(&mut self, row: &[f64]) -> std::io::Result<()> {
        if self.rows == 0 {
            self.order_by(row);
            self.header()?;
        }
        for (m, x) in self.maxima.iter_mut().zip(&row[self.diagnostics..]) {
            *m = m.max(x.abs());
        }
        match self.format {
            Format::Csv => {
                for (i, &k) in self.order.iter().enumerate() {
                    if i > 0 {
                        self.out.write_all(b",")?;
                    }
                    write!(self.out, "{}", row[k])?;
                }
                self.out.write_all(b"\n")?;
            }
            Format::Json => {
                if self.rows > 0 {
                    self.out.write_all(b",")?;
                }
                let values: Vec<f64> = self.order.iter().map(|&k| row[k]).collect();
                serde_json::to_writer(&mut *self.out, &values).map_err(std::io::Error::other)?;
            }
        }
        self.rows += 1;
        Ok(())
    }
}

impl vehsim_driver::RowSink for RowWriter<'_> {
    fn begin(&mut self, columns: &[String]) -> Result<(), SimulationError> {
        self.start(columns);
        Ok(())
    }

    fn row(&mut self, row: &[f64]) -> Result<(), SimulationError> {
        self.write_row(row).map_err(unwritten)
    }
}

/// A writer's failure as the run sees it.
pub(crate) fn unwritten(e: std::io::Error) -> SimulationError {
    SimulationError::Sink(format!("cannot write the run: {e}"))
}

/// Writes a recorded run of `model` in `format`, through a [`RowWriter`]:
/// the same bytes as the run streamed. CSV: the header row, then one row
/// per step; JSON: `{"model", "method", "columns", "rows"}`; the columns
/// in the run's file order (the output contract's first), the numbers in
/// Rust's shortest round-trip form.
///
/// # Errors
/// When the writer fails.
pub fn write_trajectory(
    model: &Model,
    trajectory: &Trajectory,
    format: Format,
    w: &mut dyn Write,
) -> std::io::Result<Written> {
    let mut writer = RowWriter::new(model, trajectory.method, format, w);
    writer.start(trajectory.columns());
    for row in trajectory.rows() {
        writer.write_row(row)?;
    }
    writer.finish()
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
