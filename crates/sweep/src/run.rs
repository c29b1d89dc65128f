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
        if settings.jobs == Some(0) {
            return Err(SweepError::Settings("jobs must be at least 1".to_owned()));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(settings.jobs.unwrap_or(0))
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
        if let (Some(dir), Some(unfinished)) = (settings.out, &unfinished) {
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
                        write_atomically(&path, |w| {
                            write_header(&header, w)?;
                            write_rows(&rows, w)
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
            std::fs::remove_dir_all(unfinished).map_err(SweepError::io(unfinished))?;
        }
        Ok(Outcome { table, resumed, ran: ran_cases })
    }

    /// Starts a sweep in `dir`: refuses a folder with an unfinished sweep,
    /// records this sweep's fingerprint.
    fn begin(&self, dir: &Path, unfinished: &Path) -> Result<(), SweepError> {
        if unfinished.exists() {
            return Err(SweepError::Resume {
                dir: dir.to_owned(),
                reason: format!(
                    "holds an unfinished sweep: finish it with --resume, or remove {} to start over",
                    unfinished.display()
                ),
            });
        }
        std::fs::create_dir_all(unfinished).map_err(SweepError::io(unfinished))?;
        let path = unfinished.join("sweep.txt");
        write_atomically(&path, |w| std::io::Write::write_all(w, self.fingerprint.as_bytes()))
            .map_err(SweepError::io(path))
    }

    /// Reads the chunks an interrupted run of this sweep left in `dir`.
    fn read_chunks(
        &self,
        dir: &Path,
        unfinished: &Path,
        header: &[&str],
        finished: &mut [Option<Vec<Row>>],
    ) -> Result<(), SweepError> {
        let refuse = |reason: String| SweepError::Resume { dir: dir.to_owned(), reason };
        let fingerprint = match std::fs::read_to_string(unfinished.join("sweep.txt")) {
            Ok(text) => text,
            Err(_) if dir.join("results.csv").exists() && !unfinished.exists() => {
                return Err(refuse(
                    "the sweep there is complete (results.csv): nothing to resume; run without --resume to run it again".to_owned(),
                ));
            }
            Err(_) => return Err(refuse("holds no unfinished sweep to resume".to_owned())),
        };
        if fingerprint != self.fingerprint {
            return Err(refuse(
                "its unfinished sweep was begun from another sweep file or model: resume with that one, or choose another --out".to_owned(),
            ));
        }
        for (k, slot) in finished.iter_mut().enumerate() {
            let path = unfinished.join(chunk_name(k));
            let Ok(text) = std::fs::read_to_string(&path) else { continue };
            let rows = Table::read_rows(&text, header)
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

fn chunk_name(k: usize) -> String {
    format!("chunk-{k:06}.csv")
}
