//! The sweep file (TOML) and the checked sweep it describes.
//!
//! ```toml
//! model = "../models/paper-vehicle.toml"   # relative to this file; default: the paper vehicle
//! methods = ["recursive"]                  # or "all"
//! set = { "run.end_time" = 4.0 }           # fixed values, every case
//!
//! [[parameter]]                            # a grid axis: a list ...
//! path = "springs.front_spring.stiffness"
//! values = [2.0e5, 2.764e5, 3.5e5]
//!
//! [[parameter]]                            # ... or a range
//! path = "run.speed"
//! from = 2.0
//! to = 20.0
//! count = 10
//! scale = "log"                            # or "linear" (the default)
//!
//! [[parameter]]                            # a Monte Carlo draw
//! path = "bodies.chassis.mass"
//! distribution = "normal"                  # uniform (low, high), normal (mean, std),
//! mean = 1427.25                           # log-normal (median, sigma of ln x)
//! std = 50.0
//!
//! [monte_carlo]
//! draws = 100
//! seed = 7
//!
//! [[metric]]
//! column = "y_B"
//! stats = ["max", "min", "max_abs", "rms", "t_max"]
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Value;
use vehsim_driver::Method;
use vehsim_model::{Model, ModelDescription, ModelError, Space};

use vehsim_text::number;

use crate::SweepError;
use crate::path::ParameterPath;

/// A sweep file as written, before it is checked against its model.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The sweep's name (in messages and outputs).
    pub name: Option<String>,
    /// The base model file, relative to the sweep file (`None`: the caller's
    /// default, the paper vehicle in the `vehsim` CLI).
    pub model: Option<PathBuf>,
    /// The formulations each case runs with: names, or `["all"]`.
    #[serde(default = "recursive_only")]
    pub methods: Vec<String>,
    /// Values set in every case, by path.
    #[serde(default)]
    pub set: BTreeMap<String, f64>,
    /// The parameters varied.
    #[serde(default, rename = "parameter")]
    pub parameters: Vec<ParameterFile>,
    /// The draws of the parameters with a distribution.
    pub monte_carlo: Option<MonteCarloFile>,
    /// The metrics over columns (default: the chassis' height and vertical
    /// acceleration, every statistic).
    #[serde(default, rename = "metric")]
    pub metrics: Vec<MetricFile>,
    /// The ride metrics (ISO 2631-1, tire loads, travel) in every row
    /// (default: when the base model's road is an ISO 8608 road).
    pub ride: Option<bool>,
    /// Cases per chunk of the table written to disk (default 64).
    pub chunk: Option<usize>,
}

fn recursive_only() -> Vec<String> {
    vec![Method::Recursive.name().to_owned()]
}

/// One `[[parameter]]`: `values`, or `from`/`to`/`count`(/`scale`), or a
/// `distribution` with its numbers.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterFile {
    /// The parameter's path in the model file.
    pub path: String,
    /// The column's name in the table (default: the path).
    pub name: Option<String>,
    /// A list of values.
    pub values: Option<Vec<f64>>,
    /// A range's first value.
    pub from: Option<f64>,
    /// A range's last value.
    pub to: Option<f64>,
    /// A range's number of values.
    pub count: Option<usize>,
    /// A range's spacing (default linear).
    pub scale: Option<Scale>,
    /// A Monte Carlo draw's distribution.
    pub distribution: Option<DistributionKind>,
    /// Uniform: the lower bound.
    pub low: Option<f64>,
    /// Uniform: the upper bound.
    pub high: Option<f64>,
    /// Normal: the mean.
    pub mean: Option<f64>,
    /// Normal: the standard deviation.
    pub std: Option<f64>,
    /// Log-normal: the median.
    pub median: Option<f64>,
    /// Log-normal: the standard deviation of the value's logarithm.
    pub sigma: Option<f64>,
}

/// A range's spacing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scale {
    /// Evenly spaced values.
    Linear,
    /// Evenly spaced logarithms (a geometric series).
    Log,
}

/// A Monte Carlo parameter's distribution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DistributionKind {
    /// Uniform on `[low, high)`.
    Uniform,
    /// Normal with `mean` and `std`.
    Normal,
    /// `median · exp(sigma · z)` with `z` standard normal.
    LogNormal,
}

/// `[monte_carlo]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloFile {
    /// Draws per grid point.
    pub draws: usize,
    /// The generator's seed.
    pub seed: u64,
}

/// One `[[metric]]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricFile {
    /// A column of the run (`y_B`, `d_2_dot`, `y_B_ddot` ...).
    pub column: String,
    /// The statistics (default: all of them).
    #[serde(default = "every_stat")]
    pub stats: Vec<Stat>,
}

fn every_stat() -> Vec<Stat> {
    Stat::ALL.to_vec()
}

/// A statistic of one column over the whole run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stat {
    /// The largest value.
    Max,
    /// The smallest value.
    Min,
    /// The largest absolute value.
    MaxAbs,
    /// The root mean square over every row.
    Rms,
    /// The time of the largest value (the first, if it repeats).
    TMax,
}

impl Stat {
    /// Every statistic, in the table's order.
    pub const ALL: [Stat; 5] = [Stat::Max, Stat::Min, Stat::MaxAbs, Stat::Rms, Stat::TMax];

    /// Its name in the table: `column.name`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Max => "max",
            Self::Min => "min",
            Self::MaxAbs => "max_abs",
            Self::Rms => "rms",
            Self::TMax => "t_max",
        }
    }
}

impl SweepFile {
    /// Parses a sweep file's text (its shape only; [`Sweep::new`] checks
    /// it against the model).
    ///
    /// # Errors
    /// [`SweepError::Syntax`] with the line of the mistake.
    pub fn from_toml(text: &str) -> Result<Self, SweepError> {
        toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
                .map_or(String::new(), |l| format!("line {l}: "));
            let message = vehsim_text::escape(e.message().trim_end()).into_owned();
            SweepError::Syntax(format!("{line}{message}"))
        })
    }
}

/// A varied parameter, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Its column's name.
    pub name: String,
    /// Where it goes in the model file.
    pub path: ParameterPath,
    /// How its values are chosen.
    pub values: Values,
}

/// How a parameter's values are chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// A grid axis: these values, in order.
    Grid(Vec<f64>),
    /// A grid axis: a range's values, each computed when a case needs it
    /// (a range of the largest allowed count holds no list).
    Range(Range),
    /// A Monte Carlo draw.
    Draw(Distribution),
}

impl Values {
    /// The number of values of a grid axis (`None` for a draw).
    pub fn grid_len(&self) -> Option<usize> {
        match self {
            Self::Grid(v) => Some(v.len()),
            Self::Range(r) => Some(r.count),
            Self::Draw(_) => None,
        }
    }

    /// Value `k` of a grid axis.
    ///
    /// # Panics
    /// For a draw, or `k` beyond [`grid_len`](Self::grid_len).
    pub fn at(&self, k: usize) -> f64 {
        match self {
            Self::Grid(v) => v[k],
            Self::Range(r) => r.value(k),
            Self::Draw(_) => panic!("a draw has no grid values"),
        }
    }
}

/// `count` values from `from` to `to`, both included, evenly spaced or
/// evenly spaced in their logarithms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// The first value.
    pub from: f64,
    /// The last value.
    pub to: f64,
    /// How many values (one only when `from == to`).
    pub count: usize,
    /// Their spacing.
    pub scale: Scale,
}

impl Range {
    /// Value `k`: the ends exactly, the others by their spacing.
    ///
    /// # Panics
    /// If `k` is not below `count`.
    pub fn value(&self, k: usize) -> f64 {
        assert!(k < self.count, "value {k} of a range of {}", self.count);
        let Self { from, to, count, scale } = *self;
        if k == 0 {
            return from;
        }
        if k == count - 1 {
            return to;
        }
        let s = k as f64 / (count - 1) as f64;
        match scale {
            Scale::Linear => from + (to - from) * s,
            Scale::Log => (from.ln() + (to.ln() - from.ln()) * s).exp(),
        }
    }
}

/// A distribution to draw from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// Uniform on `[low, high)`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Normal.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        std: f64,
    },
    /// Log-normal: `median · exp(sigma · z)`.
    LogNormal {
        /// Median.
        median: f64,
        /// Standard deviation of the logarithm.
        sigma: f64,
    },
}

impl Distribution {
    /// The value for two uniform numbers `u1` in `(0, 1]` and `u2` in
    /// `[0, 1)` (Box-Muller for the normal ones).
    pub fn sample(self, u1: f64, u2: f64) -> f64 {
        let z = || (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        match self {
            Self::Uniform { low, high } => low + (high - low) * u2,
            Self::Normal { mean, std } => mean + std * z(),
            Self::LogNormal { median, sigma } => median * (sigma * z()).exp(),
        }
    }
}

/// A metric column of the table: a statistic of a run's column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Metric {
    /// The run's column.
    pub column: String,
    /// The statistic.
    pub stat: Stat,
}

impl Metric {
    /// Its name in the table.
    pub fn name(&self) -> String {
        format!("{}.{}", self.column, self.stat.name())
    }
}

/// Where a sweep's base model comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseModel {
    /// The model file's text.
    pub text: String,
    /// The folder its road tables are read from.
    pub dir: PathBuf,
}

/// A sweep file's text parsed, and its base model read and checked: the
/// file it names relative to `dir`, or the paper's vehicle when it names
/// none. What [`Sweep::new`] and [`Sweep::trusted`] take.
///
/// # Errors
/// [`SweepError::Syntax`] for the sweep file, [`SweepError::Read`] when
/// the model file cannot be read, [`SweepError::ModelFile`] naming the
/// model file and its first mistake.
pub fn resolve(text: &str, dir: &Path) -> Result<(SweepFile, BaseModel), SweepError> {
    let file = SweepFile::from_toml(text)?;
    let base = match &file.model {
        None => BaseModel { text: vehsim_models::PAPER_VEHICLE_TOML.to_owned(), dir: ".".into() },
        Some(model) => {
            let path = dir.join(model);
            let text = std::fs::read_to_string(&path)
                .map_err(|source| SweepError::Read { path: path.clone(), source })?;
            let model_dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
            // The model's own mistakes are named by its file.
            Model::from_toml(&text, &model_dir)
                .map_err(|source| SweepError::ModelFile { path: path.clone(), source })?;
            BaseModel { text, dir: model_dir }
        }
    };
    Ok((file, base))
}

/// The most cases a sweep may have.
pub const MAX_CASES: usize = 100_000_000;

/// A checked sweep: the base model, the methods, the parameters, the
/// metrics. Every case's model has been built once and found valid.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub(crate) name: String,
    pub(crate) base: Value,
    pub(crate) dir: PathBuf,
    pub(crate) methods: Vec<Method>,
    pub(crate) parameters: Vec<Parameter>,
    pub(crate) draws: usize,
    pub(crate) seed: u64,
    pub(crate) chunk: usize,
    pub(crate) grid: Vec<usize>,
    pub(crate) cases: usize,
    pub(crate) fingerprint: String,
    pub(crate) layout: crate::metrics::Layout,
}

impl Sweep {
    /// Checks `file` against `base`: the methods, each path and its
    /// values, the metrics' columns, and then every case's model.
    ///
    /// # Errors
    /// The first mistake, as one line: [`SweepError::Spec`] for the file,
    /// [`SweepError::Model`] for the base model, [`SweepError::Case`] for
    /// a case whose model is not valid.
    pub fn new(file: SweepFile, base: BaseModel) -> Result<Self, SweepError> {
        let sweep = Self::trusted(file, base)?;
        sweep.check(None)?;
        Ok(sweep)
    }

    /// As [`new`](Self::new) without building every case's model first:
    /// for a sweep already checked elsewhere (the client of a Dask
    /// cluster, whose workers each run a part). A case whose model is not
    /// valid becomes a failed row.
    ///
    /// # Errors
    /// As [`new`](Self::new), except [`SweepError::Case`].
    pub fn trusted(file: SweepFile, base: BaseModel) -> Result<Self, SweepError> {
        // The base model: its own checks first, so its mistakes are named
        // as its own.
        let described = ModelDescription::from_toml(&base.text).map_err(SweepError::Model)?;
        let fingerprint = fingerprint(&file, &base, &described);
        let model = Model::new(described, &base.dir).map_err(SweepError::Model)?;
        let mut root: Value = toml::from_str(&base.text)
            .map_err(|e| SweepError::Syntax(format!("base model: {}", e.message())))?;

        let methods = methods(&file.methods)?;
        for (path, value) in &file.set {
            let p = model_path(path, &root).map_err(|e| SweepError::spec(format!("set: {e}")))?;
            if !value.is_finite() {
                return Err(SweepError::spec(format!(
                    "set: '{path}' must be a finite number, got {}",
                    number(*value)
                )));
            }
            p.set(&mut root, *value).map_err(|e| SweepError::spec(format!("set: {e}")))?;
        }
        let mut parameters = Vec::with_capacity(file.parameters.len());
        for (k, p) in file.parameters.iter().enumerate() {
            let parameter = parameter(p, &root)
                .map_err(|e| SweepError::spec(format!("parameter {} ({}): {e}", k + 1, p.path)))?;
            if file.set.contains_key(&p.path) {
                return Err(SweepError::spec(format!(
                    "parameter {} ({}): the path is also in `set`",
                    k + 1,
                    p.path
                )));
            }
            if let Some(other) = parameters
                .iter()
                .find(|q: &&Parameter| q.path == parameter.path || q.name == parameter.name)
            {
                return Err(SweepError::spec(format!(
                    "parameter {} ({}): '{}' is given twice",
                    k + 1,
                    p.path,
                    other.name
                )));
            }
            parameters.push(parameter);
        }
        let random = parameters.iter().filter(|p| matches!(p.values, Values::Draw(_))).count();
        let (draws, seed) = match (file.monte_carlo, random) {
            (Some(mc), r) if r > 0 => {
                if mc.draws == 0 {
                    return Err(SweepError::spec("monte_carlo: draws must be at least 1"));
                }
                (mc.draws, mc.seed)
            }
            (Some(_), _) => {
                return Err(SweepError::spec(
                    "monte_carlo is given but no parameter has a distribution",
                ));
            }
            (None, 0) => (1, 0),
            (None, _) => {
                return Err(SweepError::spec(
                    "a parameter has a distribution: give [monte_carlo] with draws and seed",
                ));
            }
        };
        let grid: Vec<usize> = parameters.iter().filter_map(|p| p.values.grid_len()).collect();
        let cases = grid
            .iter()
            .try_fold(draws, |n, &k| n.checked_mul(k))
            .filter(|&n| n <= MAX_CASES)
            .ok_or_else(|| {
                let counts: Vec<String> = grid.iter().map(usize::to_string).collect();
                let draws = if draws > 1 { format!(" x {draws} draws") } else { String::new() };
                SweepError::spec(format!(
                    "the sweep has more than {MAX_CASES} cases, the most it may have ({}{draws})",
                    counts.join(" x ")
                ))
            })?;

        let metrics = metrics(&file.metrics, &model)?;
        let ride = file.ride.unwrap_or_else(|| is_random_road(&root));
        let chunk = file.chunk.unwrap_or(64);
        if chunk == 0 {
            return Err(SweepError::spec("chunk must be at least 1 case"));
        }
        let layout = crate::metrics::Layout::new(&model, &metrics, ride);
        let name = file.name.clone().unwrap_or_else(|| model.name().to_owned());
        Ok(Self {
            name,
            base: root,
            dir: base.dir,
            methods,
            parameters,
            draws,
            seed,
            chunk,
            grid,
            cases,
            fingerprint,
            layout,
        })
    }

    /// Builds every case's model once (on every core), the first invalid
    /// one an error: what [`new`](Self::new) does after
    /// [`trusted`](Self::trusted). `progress(cases checked, cases in all)`
    /// is called as the cases are checked, from any thread (a sweep of
    /// the largest size takes minutes here).
    ///
    /// # Errors
    /// [`SweepError::Case`] for the first case found invalid.
    pub fn check(
        &self,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> Result<(), SweepError> {
        use rayon::prelude::*;
        use std::sync::atomic::{AtomicUsize, Ordering};
        let checked = AtomicUsize::new(0);
        (0..self.cases as u64).into_par_iter().try_for_each(|case| {
            let values = self.values(case);
            self.model(&values).map_err(|source| SweepError::Case {
                case,
                values: self.describe(&values),
                source: Box::new(source),
            })?;
            if let Some(progress) = progress {
                progress(checked.fetch_add(1, Ordering::Relaxed) + 1, self.cases);
            }
            Ok(())
        })
    }

    /// The sweep's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The number of cases.
    pub fn cases(&self) -> usize {
        self.cases
    }

    /// The methods each case runs with.
    pub fn methods(&self) -> &[Method] {
        &self.methods
    }

    /// The varied parameters, in the file's order.
    pub fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }

    /// The metrics over columns.
    pub fn metrics(&self) -> &[Metric] {
        self.layout.metrics()
    }

    /// Whether each row has the ride metrics.
    pub fn ride(&self) -> bool {
        self.layout.ride()
    }

    /// Cases per chunk written to disk.
    pub fn chunk(&self) -> usize {
        self.chunk
    }

    /// Case `case`'s parameter values, in the parameters' order. The grid
    /// is walked with the first parameter slowest; a grid point's draws
    /// are consecutive cases, and draw `k` takes the same random numbers
    /// at every grid point (common random numbers: designs compared on the
    /// same tolerances).
    ///
    /// # Panics
    /// If `case` is not below [`cases`](Self::cases).
    pub fn values(&self, case: u64) -> Vec<f64> {
        assert!((case as usize) < self.cases, "case {case} of {}", self.cases);
        let draw = case % self.draws as u64;
        let mut point = case / self.draws as u64;
        let mut rng = vehsim_forces::SplitMix64::new(
            vehsim_forces::SplitMix64::new(self.seed).next_u64() ^ draw,
        );
        // Grid coordinates, last axis fastest.
        let mut index = vec![0usize; self.grid.len()];
        for (i, n) in index.iter_mut().zip(&self.grid).rev() {
            *i = (point % *n as u64) as usize;
            point /= *n as u64;
        }
        let mut axis = 0;
        self.parameters
            .iter()
            .map(|p| match &p.values {
                Values::Draw(d) => {
                    let u1 = 1.0 - rng.uniform();
                    let u2 = rng.uniform();
                    d.sample(u1, u2)
                }
                grid => {
                    axis += 1;
                    grid.at(index[axis - 1])
                }
            })
            .collect()
    }

    /// `path = value, ...` for messages.
    pub fn describe(&self, values: &[f64]) -> String {
        let parts: Vec<String> = self
            .parameters
            .iter()
            .zip(values)
            .map(|(p, v)| format!("{} = {}", p.path, number(*v)))
            .collect();
        if parts.is_empty() { "the base model".to_owned() } else { parts.join(", ") }
    }

    /// The model of a case with these parameter values.
    ///
    /// # Errors
    /// The model's first mistake.
    pub fn model(&self, values: &[f64]) -> Result<Model, ModelError> {
        let mut root = self.base.clone();
        for (p, v) in self.parameters.iter().zip(values) {
            p.path.set(&mut root, *v).map_err(|_| ModelError::Field {
                location: format!("parameter '{}'", p.path),
                field: "its value".to_owned(),
                expected: "a whole number".to_owned(),
                value: number(*v),
            })?;
        }
        build_model(root, &self.dir)
    }

    /// A text that changes whenever the sweep, its model or a file the
    /// model reads does (a resumed sweep must be the one begun; a worker
    /// of a cluster must run the sweep its client checked).
    pub fn fingerprint(&self) -> &str {
        &self.fingerprint
    }

    /// The folder the base model's road tables are read from.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

/// What a sweep is made of, as text: the sweep file as read, the base
/// model's text, and the size and checksum of every file the model reads
/// (its road tables). A resume, or a worker of a cluster, that finds
/// another fingerprint would run another sweep. A file that cannot be read
/// is left out: the model's own check names it.
fn fingerprint(file: &SweepFile, base: &BaseModel, model: &ModelDescription) -> String {
    let mut text = format!("{file:?}\n{}", base.text);
    for name in model.files() {
        if let Ok(bytes) = std::fs::read(base.dir.join(name)) {
            let sum = crate::checksum::checksum(&bytes);
            text.push_str(&format!("\nfile {name:?}: {} bytes, checksum {sum}", bytes.len()));
        }
    }
    text
}

/// The model of a model file's TOML `root` (as edited by parameter paths),
/// road tables read relative to `dir`.
///
/// # Errors
/// The model's first mistake ([`ModelError::Syntax`] without a line when
/// the TOML no longer has the model's shape).
pub fn build_model(root: Value, dir: &Path) -> Result<Model, ModelError> {
    let description: ModelDescription = root.try_into().map_err(|e: toml::de::Error| {
        ModelError::Syntax { line: 0, column: 0, message: e.message().trim_end().to_owned() }
    })?;
    Model::new(description, dir)
}

/// Whether a model file's TOML still has the model's shape.
fn takes_float(root: &Value) -> bool {
    root.clone().try_into::<ModelDescription>().is_ok()
}

/// A parameter path checked against a model file's TOML `root` (see
/// [`ParameterPath`]), integer fields told from float ones by the model's
/// own shape.
///
/// # Errors
/// As [`ParameterPath::parse`].
pub fn model_path(text: &str, root: &Value) -> Result<ParameterPath, String> {
    ParameterPath::parse(text, root, takes_float)
}

fn is_random_road(root: &Value) -> bool {
    root.get("road").and_then(|r| r.get("kind")).and_then(Value::as_str) == Some("iso8608")
}

fn methods(names: &[String]) -> Result<Vec<Method>, SweepError> {
    if names.len() == 1 && names[0] == "all" {
        return Ok(Method::ALL.to_vec());
    }
    if names.is_empty() {
        return Err(SweepError::spec("methods: give at least one method (or \"all\")"));
    }
    let mut methods = Vec::with_capacity(names.len());
    for name in names {
        let m: Method = name.parse().map_err(|e| SweepError::spec(format!("methods: {e}")))?;
        if methods.contains(&m) {
            return Err(SweepError::spec(format!("methods: '{name}' is given twice")));
        }
        methods.push(m);
    }
    Ok(methods)
}

fn finite(what: &str, x: Option<f64>) -> Result<f64, String> {
    match x {
        Some(x) if x.is_finite() => Ok(x),
        Some(x) => Err(format!("{what} must be a finite number, got {}", number(x))),
        None => Err(format!("{what} is missing")),
    }
}

fn parameter(p: &ParameterFile, root: &Value) -> Result<Parameter, String> {
    let path = model_path(&p.path, root)?;
    let range = p.from.is_some() || p.to.is_some() || p.count.is_some() || p.scale.is_some();
    let draw = p.distribution.is_some()
        || [p.low, p.high, p.mean, p.std, p.median, p.sigma].iter().any(Option::is_some);
    let values = match (&p.values, range, draw) {
        (Some(values), false, false) => {
            if values.is_empty() {
                return Err("values is empty".to_owned());
            }
            if let Some(x) = values.iter().find(|x| !x.is_finite()) {
                return Err(format!("values must be finite numbers, got {}", number(*x)));
            }
            Values::Grid(values.clone())
        }
        (None, true, false) => {
            let (from, to) = (finite("from", p.from)?, finite("to", p.to)?);
            let count = p.count.ok_or("count is missing")?;
            if count == 0 || (count == 1 && from != to) {
                return Err(format!(
                    "count must be at least 2 for a range from {} to {}, got {count}",
                    number(from),
                    number(to)
                ));
            }
            if count > MAX_CASES {
                return Err(format!(
                    "count must be at most {MAX_CASES} (the most cases a sweep may have), got {count}"
                ));
            }
            let scale = p.scale.unwrap_or(Scale::Linear);
            if scale == Scale::Log && (from <= 0.0 || to <= 0.0) {
                return Err(format!(
                    "a log range needs positive ends, got {} to {}",
                    number(from),
                    number(to)
                ));
            }
            Values::Range(Range { from, to, count, scale })
        }
        (None, false, true) => {
            if path.integer() {
                return Err(
                    "draws are not whole numbers: give this field values or a range".to_owned()
                );
            }
            let kind =
                p.distribution.ok_or("distribution is missing (uniform, normal or log-normal)")?;
            let unused = |names: &[(&str, Option<f64>)]| {
                names.iter().find(|(_, v)| v.is_some()).map_or(Ok(()), |(n, _)| {
                    Err(format!("{n} is not a parameter of this distribution"))
                })
            };
            Values::Draw(match kind {
                DistributionKind::Uniform => {
                    unused(&[
                        ("mean", p.mean),
                        ("std", p.std),
                        ("median", p.median),
                        ("sigma", p.sigma),
                    ])?;
                    let (low, high) = (finite("low", p.low)?, finite("high", p.high)?);
                    if low >= high {
                        return Err(format!(
                            "low must be below high, got {} and {}",
                            number(low),
                            number(high)
                        ));
                    }
                    Distribution::Uniform { low, high }
                }
                DistributionKind::Normal => {
                    unused(&[
                        ("low", p.low),
                        ("high", p.high),
                        ("median", p.median),
                        ("sigma", p.sigma),
                    ])?;
                    let (mean, std) = (finite("mean", p.mean)?, finite("std", p.std)?);
                    if std <= 0.0 {
                        return Err(format!("std must be positive, got {}", number(std)));
                    }
                    Distribution::Normal { mean, std }
                }
                DistributionKind::LogNormal => {
                    unused(&[("low", p.low), ("high", p.high), ("mean", p.mean), ("std", p.std)])?;
                    let (median, sigma) = (finite("median", p.median)?, finite("sigma", p.sigma)?);
                    if median <= 0.0 || sigma <= 0.0 {
                        return Err(format!(
                            "median and sigma must be positive, got {} and {}",
                            number(median),
                            number(sigma)
                        ));
                    }
                    Distribution::LogNormal { median, sigma }
                }
            })
        }
        (None, false, false) => {
            return Err("give values, a range (from, to, count) or a distribution".to_owned());
        }
        _ => {
            return Err(
                "give only one of values, a range (from, to, count) or a distribution".to_owned()
            );
        }
    };
    if let (true, Some(n)) = (path.integer(), values.grid_len()) {
        // Every value of a whole-number field checked (no list is made);
        // any number fits the others.
        (0..n).try_for_each(|k| path.check(values.at(k)))?;
    }
    let name = p.name.clone().unwrap_or_else(|| p.path.clone());
    if name.is_empty() || reserved(&name) {
        return Err(format!("the column name '{name}' is taken by the table"));
    }
    Ok(Parameter { name, path, values })
}

/// Column names the table uses itself.
fn reserved(name: &str) -> bool {
    matches!(name, "case" | "method" | "status" | "error")
}

fn metrics(files: &[MetricFile], model: &Model) -> Result<Vec<Metric>, SweepError> {
    let names = model.names();
    let columns: Vec<&str> = names
        .position_columns()
        .iter()
        .chain(names.velocities())
        .chain(names.accelerations())
        .map(String::as_str)
        .collect();
    let default;
    let files = if files.is_empty() {
        let height = match model.space() {
            Space::Planar => "y_B",
            Space::Spatial => "z_B",
        };
        default = [height.to_owned(), format!("{height}_ddot")]
            .map(|column| MetricFile { column, stats: every_stat() });
        &default[..]
    } else {
        files
    };
    let mut metrics: Vec<Metric> = Vec::new();
    for f in files {
        if !columns.contains(&f.column.as_str()) {
            return Err(SweepError::spec(format!(
                "metric: the model has no column '{}' (columns: {})",
                f.column,
                columns.join(", ")
            )));
        }
        if f.stats.is_empty() {
            return Err(SweepError::spec(format!("metric '{}': stats is empty", f.column)));
        }
        for stat in &f.stats {
            let m = Metric { column: f.column.clone(), stat: *stat };
            if metrics.contains(&m) {
                return Err(SweepError::spec(format!("metric '{}' is given twice", m.name())));
            }
            metrics.push(m);
        }
    }
    Ok(metrics)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_both_ends() {
        let values = |from, to, count, scale| {
            let r = Range { from, to, count, scale };
            (0..count).map(|k| r.value(k)).collect::<Vec<f64>>()
        };
        assert_eq!(values(1.0, 3.0, 3, Scale::Linear), [1.0, 2.0, 3.0]);
        let log = values(1.0, 100.0, 3, Scale::Log);
        assert_eq!((log[0], log[2]), (1.0, 100.0));
        assert!((log[1] - 10.0).abs() < 1e-12);
        assert_eq!(values(5.0, 5.0, 1, Scale::Linear), [5.0]);
    }

    #[test]
    fn draws_follow_their_distributions() {
        let n = Distribution::Normal { mean: 2.0, std: 0.5 };
        // u1 = e^(-1/2), u2 = 0: z = 1.
        assert!((n.sample((-0.5f64).exp(), 0.0) - 2.5).abs() < 1e-12);
        let u = Distribution::Uniform { low: 1.0, high: 3.0 };
        assert_eq!(u.sample(0.3, 0.25), 1.5);
        let l = Distribution::LogNormal { median: 4.0, sigma: 0.1 };
        assert!((l.sample(1.0, 0.7) - 4.0).abs() < 1e-12);
    }
}
