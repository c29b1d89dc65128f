//! Running a sweep: cases on every core, chunks written as they finish,
//! a killed sweep resumed.
//!
//! With an output folder `DIR`, each chunk of cases is written, as soon as
//! its cases are done, to `DIR/unfinished/chunk-NNNNNN.csv` (atomically:
//! a chunk file is complete or absent). When every chunk is there, the
//! table is written to `DIR/results.csv` and `DIR/results.parquet` (again
//! atomically) and `DIR/unfinished` is removed. After a crash or `kill -9`,
//! a resumed sweep reads the chunks there and runs only the others: no case
//! is lost or run twice, and the table is the one an uninterrupted sweep
//! writes.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use vehsim_analysis::ride::check_road;
use vehsim_driver::{Method, RunOptions, initial_state, simulate_streaming};
use vehsim_model::Model;

use crate::checksum;
use crate::metrics::CaseSink;
use crate::table::{Row, Table, write_atomically, write_header, write_rows};
use crate::{Sweep, SweepError};

/// The folder of an unfinished sweep's chunks, inside its output folder.
pub const UNFINISHED: &str = "unfinished";

/// How to run a sweep.
#[derive(Clone, Copy, Default)]
pub struct Settings<'a> {
    /// Threads (`None`: one per core).
    pub jobs: Option<usize>,
    /// Where to write the table (`None`: only return it).
    pub out: Option<&'a Path>,
    /// Finish the unfinished sweep in `out`.
    pub resume: bool,
    /// Called as cases finish with `(cases done, cases in all)`, from any
    /// thread.
    pub progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
}

/// Threads per core a sweep may be asked for: more only start threads that
/// wait (a run is pure computation), and thousands of them stall the
/// machine.
pub const JOBS_PER_CORE: usize = 8;

/// The most threads a sweep runs on: [`JOBS_PER_CORE`] per core of this
/// machine.
pub fn max_jobs() -> usize {
    JOBS_PER_CORE * std::thread::available_parallelism().map_or(1, usize::from)
}

/// Whether a sweep can run on `jobs` threads: at least one, at most
/// [`max_jobs`].
///
/// # Errors
/// A one-line message naming the limit (`jobs must be at most 16 ...`).
pub fn check_jobs(jobs: usize) -> Result<(), String> {
    let max = max_jobs();
    let cores = max / JOBS_PER_CORE;
    if jobs == 0 {
        Err("jobs must be at least 1".to_owned())
    } else if jobs > max {
        Err(format!(
            "jobs must be at most {max} ({JOBS_PER_CORE} threads per core on this machine's \
             {cores} core{}), got {jobs}",
            if cores == 1 { "" } else { "s" }
        ))
    } else {
        Ok(())
    }
}

/// What a finished sweep gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The table.
    pub table: Table,
    /// Cases read back from the chunks of an earlier, interrupted run.
    pub resumed: usize,
    /// Cases run now.
    pub ran: usize,
}

impl Sweep {
    /// The table's column names between `case, method` and `status, error`.
    pub fn names(&self) -> Vec<String> {
        self.parameters
            .iter()
            .map(|p| p.name.clone())
            .chain(self.layout.names().iter().cloned())
            .collect()
    }

    /// An empty table with this sweep's columns.
    pub fn table(&self, rows: Vec<Row>) -> Table {
        Table { names: self.names(), parameters: self.parameters.len(), rows }
    }

    /// Runs one case with every method: one row per method, a failed run's
    /// error in its row.
    pub fn run_case(&self, case: u64) -> Vec<Row> {
        let values = self.values(case);
        let model = self.model(&values).map(Arc::new);
        let width = self.layout.names().len();
        self.methods
            .iter()
            .map(|&method| {
                let result = match &model {
                    Ok(model) => self.run_method(model, method),
                    Err(e) => Err(e.to_string()),
                };
                let (metrics, error) = match result {
                    Ok(metrics) => (metrics, None),
                    Err(e) => (vec![f64::NAN; width], Some(e)),
                };
                let mut row = values.clone();
                row.extend(metrics);
                Row { case, method, values: row, error }
            })
            .collect()
    }

    /// Runs `cases` on the current rayon pool, rows in case order.
    pub fn run_cases(&self, cases: &[u64]) -> Vec<Row> {
        self.run_counted(cases, &|| {})
    }

    fn run_counted(&self, cases: &[u64], done: &(dyn Fn() + Sync)) -> Vec<Row> {
        let rows: Vec<Vec<Row>> = cases
            .par_iter()
            .map(|&case| {
                let rows = self.run_case(case);
                done();
                rows
            })
            .collect();
        rows.into_iter().flatten().collect()
    }

    fn run_method(&self, model: &Arc<Model>, method: Method) -> Result<Vec<f64>, String> {
        let run = || -> Result<Vec<f64>, String> {
            let options = RunOptions::from_model(model);
            if self.ride() {
                let (eq, _) = initial_state(model).map_err(|e| e.to_string())?;
                check_road(model, &eq.q, options.end_time).map_err(|e| e.to_string())?;
            }
            let mut sink = CaseSink::new(model, &self.layout, options.step, options.end_time)
                .map_err(|e| e.to_string())?;
            simulate_streaming(model, method, &options, &mut sink).map_err(|e| e.to_string())?;
            sink.finish().map_err(|e| e.to_string())
        };
        catch_unwind(AssertUnwindSafe(run)).unwrap_or_else(|panic| {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Err(format!("internal error (a bug in vehsim, please report it): {what}"))
        })
    }

    /// The cases of chunk `k`.
    fn chunk_cases(&self, k: usize) -> Vec<u64> {
        let start = k * self.chunk;
        (start as u64..(start + self.chunk).min(self.cases) as u64).collect()
    }

    /// Runs the sweep as `settings` say.
    ///
    /// # Errors
    /// When `jobs` is zero, the output folder cannot be written, or a
    /// resume finds no unfinished sweep of this sweep file there. Failed
    /// runs are no error: their rows say why.
    pub fn run(&self, settings: &Settings) -> Result<Outcome, SweepError> {
        if let Some(jobs) = settings.jobs {
            check_jobs(jobs).map_err(SweepError::Settings)?;
        }
        let pool = rayon::ThreadPoolBuilder::new()
            // No more threads than cases: they would only be started.
            .num_threads(settings.jobs.map_or(0, |jobs| jobs.min(self.cases.max(1))))
            .build()
            .map_err(|e| SweepError::Io {
                path: PathBuf::from("."),
                source: std::io::Error::other(e),
            })?;
        let chunks = self.cases.div_ceil(self.chunk);
        let header_owned = self.table(Vec::new());
        let header = header_owned.header();
        let mut finished: Vec<Option<Vec<Row>>> = vec![None; chunks];
        let unfinished = settings.out.map(|dir| dir.join(UNFINISHED));
        // Held until the sweep returns: one process per output folder.
        let _lock = settings.out.map(|dir| lock(dir, !settings.resume)).transpose()?;
        if let (Some(dir), Some(unfinished)) = (settings.out, &unfinished) {
            remove_stale(dir)?;
            if settings.resume {
                self.read_chunks(dir, unfinished, &header, &mut finished)?;
            } else {
                self.begin(dir, unfinished)?;
            }
        } else if settings.resume {
            return Err(SweepError::Settings("resume needs an output folder".to_owned()));
        }
        let resumed: usize =
            finished.iter().flatten().map(|rows| rows.len() / self.methods.len()).sum();
        let done = AtomicUsize::new(resumed);
        let tick = || {
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(progress) = settings.progress {
                progress(n, self.cases);
            }
        };
        if let Some(progress) = settings.progress {
            progress(resumed, self.cases);
        }
        let todo: Vec<usize> = (0..chunks).filter(|k| finished[*k].is_none()).collect();
        let ran: Vec<(usize, Vec<Row>)> = pool.install(|| {
            todo.par_iter()
                .map(|&k| {
                    let rows = self.run_counted(&self.chunk_cases(k), &tick);
                    if let Some(unfinished) = &unfinished {
                        let path = unfinished.join(chunk_name(k));
                        let mut chunk = Vec::new();
                        write_header(&header, &mut chunk).map_err(SweepError::io(&path))?;
                        write_rows(&rows, &mut chunk).map_err(SweepError::io(&path))?;
                        let trailer = self.chunk_trailer(&chunk);
                        write_atomically(&path, |w| {
                            std::io::Write::write_all(w, &chunk)?;
                            std::io::Write::write_all(w, trailer.as_bytes())
                        })
                        .map_err(SweepError::io(path))?;
                    }
                    Ok((k, rows))
                })
                .collect::<Result<_, SweepError>>()
        })?;
        let ran_cases = ran.iter().map(|(_, rows)| rows.len() / self.methods.len()).sum();
        for (k, rows) in ran {
            finished[k] = Some(rows);
        }
        let table = self.table(finished.into_iter().flatten().flatten().collect());
        if let (Some(dir), Some(unfinished)) = (settings.out, &unfinished) {
            let csv = dir.join("results.csv");
            write_atomically(&csv, |w| table.write_csv(w)).map_err(SweepError::io(&csv))?;
            #[cfg(feature = "parquet")]
            {
                let parquet = dir.join("results.parquet");
                write_atomically(&parquet, |w| table.write_parquet(w))
                    .map_err(SweepError::io(&parquet))?;
            }
            // Out of the way in one step, then removed: a kill during the
            // removal leaves a folder no run mistakes for an unfinished sweep.
            let done = dir.join(DONE);
            std::fs::rename(unfinished, &done).map_err(SweepError::io(unfinished))?;
            std::fs::remove_dir_all(&done).map_err(SweepError::io(&done))?;
        }
        Ok(Outcome { table, resumed, ran: ran_cases })
    }

    /// The last line of a chunk file: the checksum of the sweep's
    /// fingerprint and the chunk's text before it, so a chunk edited, cut
    /// short or copied from another sweep is not taken for this one's.
    fn chunk_trailer(&self, chunk: &[u8]) -> String {
        let state = checksum::fnv1a(checksum::START, self.fingerprint.as_bytes());
        format!("{CHECKSUM}{:016x}\n", checksum::fnv1a(state, chunk))
    }

    /// Starts a sweep in `dir`: refuses a folder with an unfinished sweep,
    /// records this sweep's fingerprint. The folder of chunks appears in
    /// one step with its `sweep.txt` in it (made beside it, then renamed),
    /// so a kill never leaves one without.
    fn begin(&self, dir: &Path, unfinished: &Path) -> Result<(), SweepError> {
        if unfinished.exists() {
            let reason = if unfinished.join(SWEEP_TXT).exists() {
                format!(
                    "holds an unfinished sweep: finish it with --resume, or remove {} to start over",
                    unfinished.display()
                )
            } else {
                not_a_sweep(unfinished)
            };
            return Err(SweepError::Resume { dir: dir.to_owned(), reason });
        }
        let fresh = dir.join(FRESH);
        std::fs::create_dir_all(&fresh).map_err(SweepError::io(&fresh))?;
        let path = fresh.join(SWEEP_TXT);
        write_atomically(&path, |w| std::io::Write::write_all(w, self.fingerprint.as_bytes()))
            .map_err(SweepError::io(path))?;
        std::fs::rename(&fresh, unfinished).map_err(SweepError::io(unfinished))
    }

    /// Reads the chunks an interrupted run of this sweep left in `dir`,
    /// each checked against its checksum.
    fn read_chunks(
        &self,
        dir: &Path,
        unfinished: &Path,
        header: &[&str],
        finished: &mut [Option<Vec<Row>>],
    ) -> Result<(), SweepError> {
        let refuse = |reason: String| SweepError::Resume { dir: dir.to_owned(), reason };
        let fingerprint = match std::fs::read(unfinished.join(SWEEP_TXT)) {
            Ok(bytes) => bytes,
            Err(_) if !unfinished.exists() && dir.join("results.csv").exists() => {
                return Err(refuse(
                    "the sweep there is complete (results.csv): nothing to resume; run without --resume to run it again".to_owned(),
                ));
            }
            Err(_) if !unfinished.exists() => {
                return Err(refuse("holds no unfinished sweep to resume".to_owned()));
            }
            Err(_) => return Err(refuse(not_a_sweep(unfinished))),
        };
        if fingerprint != self.fingerprint.as_bytes() {
            return Err(refuse(
                "its unfinished sweep was begun from another sweep file, model or road table: resume with those, or choose another --out".to_owned(),
            ));
        }
        for (k, slot) in finished.iter_mut().enumerate() {
            let path = unfinished.join(chunk_name(k));
            let bytes = match std::fs::read(&path) {
                Ok(bytes) => bytes,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                Err(e) => return Err(SweepError::io(&path)(e)),
            };
            let changed = || {
                refuse(format!(
                    "{} was changed after it was written (its checksum does not match): remove it, and --resume runs its cases again",
                    path.display()
                ))
            };
            let body = bytes
                .strip_suffix(b"\n")
                .and_then(|b| b.iter().rposition(|&c| c == b'\n').map(|at| bytes.split_at(at + 1)))
                .filter(|(chunk, trailer)| *trailer == self.chunk_trailer(chunk).as_bytes())
                .map(|(chunk, _)| chunk)
                .ok_or_else(changed)?;
            let text = std::str::from_utf8(body).map_err(|_| changed())?;
            let rows = Table::read_rows(text, header)
                .map_err(|e| refuse(format!("{}: {e}", path.display())))?;
            let expected: Vec<(u64, Method)> = self
                .chunk_cases(k)
                .into_iter()
                .flat_map(|c| self.methods.iter().map(move |m| (c, *m)))
                .collect();
            let found: Vec<(u64, Method)> = rows.iter().map(|r| (r.case, r.method)).collect();
            if found != expected {
                return Err(refuse(format!("{}: not the cases of chunk {k}", path.display())));
            }
            *slot = Some(rows);
        }
        Ok(())
    }
}

/// The file in `DIR/unfinished` that says which sweep the chunks are of.
const SWEEP_TXT: &str = "sweep.txt";

/// The last line of a chunk file starts so, the checksum follows.
const CHECKSUM: &str = "# checksum ";

/// Where a new `unfinished` folder is made before it is renamed into place.
const FRESH: &str = ".unfinished.new";

/// Where a finished sweep's `unfinished` folder goes to be removed.
const DONE: &str = ".unfinished.done";

/// The lock file of an output folder: held (an OS file lock) by the one
/// process running a sweep there, released when it ends or dies; it holds
/// that process' id.
pub const LOCK: &str = "sweep.lock";

fn not_a_sweep(unfinished: &Path) -> String {
    format!(
        "{} has no {SWEEP_TXT}, so its chunks cannot be told to be this sweep's: remove it to start over",
        unfinished.display()
    )
}

/// Takes the output folder's lock (making the folder with `create`), or
/// says which process holds it.
fn lock(dir: &Path, create: bool) -> Result<std::fs::File, SweepError> {
    use std::io::Write;
    if create {
        std::fs::create_dir_all(dir).map_err(SweepError::io(dir))?;
    } else if !dir.is_dir() {
        return Err(SweepError::Resume {
            dir: dir.to_owned(),
            reason: "holds no unfinished sweep to resume".to_owned(),
        });
    }
    let path = dir.join(LOCK);
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(SweepError::io(&path))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            let holder = std::fs::read_to_string(&path)
                .ok()
                .and_then(|t| t.trim().parse::<u32>().ok())
                .map_or(String::new(), |pid| format!(" (process {pid})"));
            return Err(SweepError::InUse { dir: dir.to_owned(), holder });
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(SweepError::io(&path)(e)),
    }
    file.set_len(0).map_err(SweepError::io(&path))?;
    write!(file, "{}", std::process::id()).map_err(SweepError::io(&path))?;
    Ok(file)
}

/// Removes what a run killed while it made or removed `unfinished` left
/// (the lock is held: no other run is using them).
fn remove_stale(dir: &Path) -> Result<(), SweepError> {
    for name in [FRESH, DONE] {
        let path = dir.join(name);
        if path.exists() {
            std::fs::remove_dir_all(&path).map_err(SweepError::io(&path))?;
        }
    }
    Ok(())
}

fn chunk_name(k: usize) -> String {
    format!("chunk-{k:06}.csv")
}
