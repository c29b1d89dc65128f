//! The Python binding of vehsim: the module `vehsim._vehsim` behind the
//! `vehsim` Python package. No logic of its own: models, runs, the paper's
//! comparison and sweeps are the Rust API's ([`vehsim_model`],
//! [`vehsim_driver`], [`vehsim_study`], [`vehsim_sweep`]; never the CLI's
//! facade, so no clap, plotting or progress bars are built into it),
//! here with Python types, numpy arrays and the GIL released while Rust
//! runs. Every error is a `vehsim.VehsimError` carrying vehsim's one-line
//! message.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use toml::Value;
use vehsim_driver::{Method, RunOptions};
use vehsim_model::{EquilibriumOptions, Model};
use vehsim_sweep::{Settings, Sweep, Table, build_model, model_path};

// Named by its full module path, so that pickle (a Dask worker's error on
// its way to the client) finds the class again.
create_exception!(
    vehsim._vehsim,
    VehsimError,
    PyException,
    "A vehsim error: a bad model or sweep file, a run that is refused or fails, output that cannot be written. The message is vehsim's."
);

/// A `VehsimError` with vehsim's message, its control and invisible
/// characters escaped as the CLI prints them.
fn error(e: impl ToString) -> PyErr {
    VehsimError::new_err(vehsim_text::escape(&e.to_string()).into_owned())
}

/// A validated vehicle model, its parameters readable and settable by
/// their path in the model file.
#[pyclass(name = "Model", module = "vehsim._vehsim")]
struct PyModel {
    root: Value,
    dir: PathBuf,
    model: Arc<Model>,
}

impl PyModel {
    fn new(text: &str, dir: PathBuf, name: &str) -> PyResult<Self> {
        let model = Model::from_toml(text, &dir).map_err(|e| error(format!("{name}: {e}")))?;
        let root: Value = toml::from_str(text).map_err(|e| error(format!("{name}: {e}")))?;
        Ok(Self { root, dir, model: Arc::new(model) })
    }

    fn options(&self, dt: Option<f64>, t_end: Option<f64>, force: bool) -> RunOptions {
        let mut options = RunOptions::from_model(&self.model);
        if let Some(dt) = dt {
            options.step = dt;
        }
        if let Some(t_end) = t_end {
            options.end_time = t_end;
        }
        options.force = force;
        options
    }
}

fn method(name: &str) -> PyResult<Method> {
    name.parse().map_err(error)
}

#[pymethods]
impl PyModel {
    /// The model in a model file (road tables relative to its folder).
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| error(format!("cannot read {}: {e}", path.display())))?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::new(&text, dir, &path.display().to_string())
    }

    /// The model in a model file's text (road tables relative to `dir`).
    #[staticmethod]
    #[pyo3(signature = (text, dir = None))]
    fn from_toml(text: &str, dir: Option<PathBuf>) -> PyResult<Self> {
        Self::new(text, dir.unwrap_or_else(|| PathBuf::from(".")), "<model>")
    }

    /// The paper's vehicle, the default model.
    #[staticmethod]
    fn paper_vehicle() -> PyResult<Self> {
        Self::new(vehsim_models::PAPER_VEHICLE_TOML, PathBuf::from("."), "paper-vehicle")
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    /// The generalized coordinates' names.
    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.model.coordinates().to_vec()
    }

    /// The number of degrees of freedom.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// The number at `path` in the model file (`springs.front_spring.stiffness`).
    fn get(&self, path: &str) -> PyResult<f64> {
        let p = model_path(path, &self.root).map_err(error)?;
        p.get(&self.root).map_err(error)
    }

    /// Sets the number at `path`; the model is checked again, and left as
    /// it was when the new value is not valid.
    fn set(&mut self, path: &str, value: f64) -> PyResult<()> {
        let p = model_path(path, &self.root).map_err(error)?;
        let mut root = self.root.clone();
        p.set(&mut root, value).map_err(error)?;
        let model = build_model(root.clone(), &self.dir)
            .map_err(|e| error(format!("{path} = {value}: {e}")))?;
        self.root = root;
        self.model = Arc::new(model);
        Ok(())
    }

    /// The model file's text, with any values set.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.root).map_err(error)
    }

    /// The static equilibrium (the runs of a model without an `[initial]`
    /// state start from it): `coordinates`, `q`, `tire_forces`, `residual`,
    /// `iterations` and `unknowns` (each coordinate solved for and the
    /// generalized force left on it; with loops the independent ones).
    fn equilibrium<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let model = Arc::clone(&self.model);
        let eq = py
            .detach(|| {
                model.static_equilibrium(model.run().start_x, &EquilibriumOptions::default())
            })
            .map_err(error)?;
        let d = PyDict::new(py);
        d.set_item("coordinates", self.model.coordinates().to_vec())?;
        d.set_item("q", eq.q.into_pyarray(py))?;
        d.set_item("tire_forces", eq.tire_forces.into_pyarray(py))?;
        d.set_item("residual", eq.residual)?;
        d.set_item("iterations", eq.iterations)?;
        // The coordinates solved for and the force left on each (with
        // loops, the independent ones, on the constraint manifold).
        let unknowns = PyDict::new(py);
        for (name, force) in &eq.unknowns {
            unknowns.set_item(name, *force)?;
        }
        d.set_item("unknowns", unknowns)?;
        Ok(d)
    }

    /// The corners of the model (`fl` for a tire `tire_fl`): what
    /// [`kinematics`](Self::kinematics) takes.
    #[getter]
    fn corners(&self) -> PyResult<Vec<String>> {
        let kc = vehsim_suspension::Kinematics::new(&self.model).map_err(error)?;
        Ok(kc.corners().iter().map(|c| c.name().to_owned()).collect())
    }

    /// Kinematics and compliance: `corner` driven through the wheel
    /// travels `travel` (m, + in bump) with the chassis held. A dict of
    /// arrays, one entry per travel (angles in rad, lengths in m; NaN where
    /// a corner without arms has no kingpin or roll centre): `travel`,
    /// `camber`, `toe`, `caster`, `kingpin_inclination`, `track_change`,
    /// `wheelbase_change`, `roll_centre_height`, `motion_ratios` (travels ×
    /// `elements`), and `corner`, `side`, `elements`.
    fn kinematics<'py>(
        &self,
        py: Python<'py>,
        corner: &str,
        travel: Vec<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        if let Some(bad) = travel.iter().find(|t| !t.is_finite() || t.abs() > 10.0) {
            return Err(error(format!(
                "travel {bad} m is not a wheel travel (finite, within 10 m)"
            )));
        }
        let model = Arc::clone(&self.model);
        let name = corner.to_owned();
        let curve = py
            .detach(move || -> Result<vehsim_suspension::TravelCurve, String> {
                let kc = vehsim_suspension::Kinematics::new(&model).map_err(|e| e.to_string())?;
                let c = kc.corner(&name).map_err(|e| e.to_string())?;
                kc.travel(c, &travel).map_err(|e| e.to_string())
            })
            .map_err(error)?;
        let d = PyDict::new(py);
        let column = |f: &dyn Fn(&vehsim_suspension::TravelPoint) -> f64| -> Vec<f64> {
            curve.points.iter().map(f).collect()
        };
        let nan = f64::NAN;
        d.set_item("corner", &curve.corner)?;
        d.set_item("side", curve.side.name())?;
        d.set_item("elements", curve.elements.clone())?;
        d.set_item("travel", column(&|p| p.travel).into_pyarray(py))?;
        d.set_item("camber", column(&|p| p.camber).into_pyarray(py))?;
        d.set_item("toe", column(&|p| p.toe).into_pyarray(py))?;
        d.set_item("caster", column(&|p| p.caster.unwrap_or(nan)).into_pyarray(py))?;
        d.set_item(
            "kingpin_inclination",
            column(&|p| p.kingpin_inclination.unwrap_or(nan)).into_pyarray(py),
        )?;
        d.set_item("track_change", column(&|p| p.track_change).into_pyarray(py))?;
        d.set_item("wheelbase_change", column(&|p| p.wheelbase_change).into_pyarray(py))?;
        d.set_item(
            "roll_centre_height",
            column(&|p| p.roll_centre_height.unwrap_or(nan)).into_pyarray(py),
        )?;
        let width = curve.elements.len();
        let ratios: Vec<f64> =
            curve.points.iter().flat_map(|p| p.motion_ratios.iter().copied()).collect();
        let ratios = Array2::from_shape_vec((curve.points.len(), width), ratios).map_err(error)?;
        d.set_item("motion_ratios", ratios.into_pyarray(py))?;
        Ok(d)
    }

    /// A run by `method`: the column names and the rows as a 2-D array.
    #[pyo3(signature = (method = "recursive", dt = None, t_end = None, force = false))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        method: &str,
        dt: Option<f64>,
        t_end: Option<f64>,
        force: bool,
    ) -> PyResult<(Vec<String>, Bound<'py, numpy::PyArray2<f64>>)> {
        let method = self::method(method)?;
        let options = self.options(dt, t_end, force);
        let model = Arc::clone(&self.model);
        let run = py.detach(|| vehsim_driver::simulate(&model, method, &options)).map_err(error)?;
        let (rows, width) = (run.len(), run.columns().len());
        let data: Vec<f64> = run.rows().flatten().copied().collect();
        let array = Array2::from_shape_vec((rows, width), data).map_err(error)?;
        Ok((run.columns().to_vec(), array.into_pyarray(py)))
    }

    /// The paper's comparison on this model: every method timed (median of
    /// `repeat` runs) and checked against the recursive formula.
    #[pyo3(signature = (repeat = 3, dt = None, t_end = None))]
    fn compare<'py>(
        &self,
        py: Python<'py>,
        repeat: usize,
        dt: Option<f64>,
        t_end: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let options = self.options(dt, t_end, false);
        let model = Arc::clone(&self.model);
        let c = py
            .detach(|| vehsim_study::compare(&model, &options, repeat, |_, _, _| {}))
            .map_err(error)?;
        let columns = vehsim_study::Deviation::columns(vehsim_study::Compared::of(&self.model));
        let runs = PyList::empty(py);
        for r in &c.runs {
            let d = PyDict::new(py);
            d.set_item("method", r.method.name())?;
            d.set_item("median_ms", r.median_ms())?;
            d.set_item("min_ms", r.min_ms())?;
            d.set_item("max_ms", r.max_ms())?;
            let deviation = PyDict::new(py);
            let tolerance = PyDict::new(py);
            for (k, column) in columns.iter().enumerate() {
                deviation.set_item(*column, r.deviation.values[k])?;
                tolerance.set_item(*column, r.tolerance.values[k])?;
            }
            d.set_item("deviation", deviation)?;
            d.set_item("tolerance", tolerance)?;
            d.set_item("ratio", r.median_ms() / c.reference().median_ms())?;
            // Against the model file's published reference, when it gives one.
            if let Some(miss) = &r.reference {
                d.set_item("reference_deviation", miss.deviation)?;
            }
            runs.append(d)?;
        }
        let out = PyDict::new(py);
        out.set_item("model", &c.model)?;
        out.set_item("runs", runs)?;
        let skipped: Vec<(String, String)> =
            c.skipped.iter().map(|(m, why)| (m.name().to_owned(), why.clone())).collect();
        out.set_item("skipped", skipped)?;
        out.set_item("agree", c.check().is_ok())?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!("Model('{}', {} dof)", self.model.name(), self.model.dof())
    }
}

/// A checked sweep (its file's text and the folder its paths are relative
/// to).
#[pyclass(name = "Sweep", module = "vehsim._vehsim", frozen)]
struct PySweep {
    sweep: Sweep,
}

/// A table as a dict of columns: `case` (int64), `method`, the parameters
/// and metrics (float64, NaN where empty), `status`, `error` (None where
/// the run did not fail).
fn columns<'py>(py: Python<'py>, table: &Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let case: Vec<i64> = table.rows.iter().map(|r| r.case as i64).collect();
    d.set_item("case", case.into_pyarray(py))?;
    let method: Vec<&str> = table.rows.iter().map(|r| r.method.name()).collect();
    d.set_item("method", method)?;
    for (k, name) in table.names.iter().enumerate() {
        let column: Vec<f64> = table.rows.iter().map(|r| r.values[k]).collect();
        d.set_item(name, PyArray1::from_vec(py, column))?;
    }
    let status: Vec<&str> = table.rows.iter().map(|r| r.status()).collect();
    d.set_item("status", status)?;
    let errors: Vec<Option<&str>> = table.rows.iter().map(|r| r.error.as_deref()).collect();
    d.set_item("error", errors)?;
    Ok(d)
}

#[pymethods]
impl PySweep {
    /// The sweep in a sweep file's `text`, its model path relative to
    /// `dir`. With `check`, every case's model is built first (a bad value
    /// is an error here); without, a bad case becomes a failed row (for
    /// workers running parts of a sweep checked elsewhere).
    #[new]
    #[pyo3(signature = (text, dir = None, check = true))]
    fn new(py: Python<'_>, text: &str, dir: Option<PathBuf>, check: bool) -> PyResult<Self> {
        let dir = dir.unwrap_or_else(|| PathBuf::from("."));
        let sweep = py.detach(|| {
            let (file, base) = vehsim_sweep::resolve(text, &dir).map_err(error)?;
            if check { Sweep::new(file, base) } else { Sweep::trusted(file, base) }.map_err(error)
        })?;
        Ok(Self { sweep })
    }

    /// The sweep's name.
    #[getter]
    fn name(&self) -> &str {
        self.sweep.name()
    }

    /// The number of cases.
    #[getter]
    fn cases(&self) -> usize {
        self.sweep.cases()
    }

    /// The methods each case runs with.
    #[getter]
    fn methods(&self) -> Vec<&'static str> {
        self.sweep.methods().iter().map(|m| m.name()).collect()
    }

    /// What the sweep is made of, as text: the sweep file, the base
    /// model's text, and the checksum of every file the model reads. Two
    /// sweeps with one fingerprint run the same cases to the same rows.
    #[getter]
    fn fingerprint(&self) -> &str {
        self.sweep.fingerprint()
    }

    /// Every column's name, in order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.sweep.table(Vec::new()).header().iter().map(|s| (*s).to_owned()).collect()
    }

    /// Runs every case (on `jobs` threads, every core by default), writing
    /// the table to `out` when given (and finishing an unfinished sweep
    /// there with `resume`); returns the table's columns.
    #[pyo3(signature = (jobs = None, out = None, resume = false))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        jobs: Option<usize>,
        out: Option<PathBuf>,
        resume: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let settings = Settings { jobs, out: out.as_deref(), resume, progress: None };
        let outcome = py.detach(|| self.sweep.run(&settings)).map_err(error)?;
        columns(py, &outcome.table)
    }

    /// Runs the cases numbered `cases` (on every core) and returns their
    /// rows' columns: a part of the sweep, for a worker of a cluster.
    fn run_cases<'py>(&self, py: Python<'py>, cases: Vec<u64>) -> PyResult<Bound<'py, PyDict>> {
        if let Some(bad) = cases.iter().find(|c| **c as usize >= self.sweep.cases()) {
            return Err(error(format!(
                "case {bad} is beyond the sweep's {} cases",
                self.sweep.cases()
            )));
        }
        let rows = py.detach(|| self.sweep.run_cases(&cases));
        columns(py, &self.sweep.table(rows))
    }

    fn __repr__(&self) -> String {
        format!(
            "Sweep('{}', {} cases x {} methods)",
            self.sweep.name(),
            self.sweep.cases(),
            self.sweep.methods().len()
        )
    }
}

/// The module `vehsim._vehsim`.
#[pymodule]
fn _vehsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_class::<PySweep>()?;
    m.add("VehsimError", m.py().get_type::<VehsimError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
