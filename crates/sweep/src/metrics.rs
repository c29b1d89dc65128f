//! One case's metrics, taken row by row as the run goes (no row kept): the
//! sweep's statistics of chosen columns, the first tire lift-off, the
//! largest constraint violation of a Cartesian run, and the ride metrics.

use vehsim_analysis::ride::{Axis, RideOptions};
use vehsim_analysis::{Ride, RowForces};
use vehsim_driver::{RowSink, SimulationError};
use vehsim_model::{AppliedForces, Model, Space};

use crate::spec::{Metric, Stat};

/// The name of the first tire lift-off's column: the time at which a tire
/// first carries no load (empty when none does).
pub const LIFT_OFF: &str = "lift_off.t";

/// The name of the largest constraint violation's column (Cartesian rows;
/// empty for the other methods, which have no constraints to violate).
pub const CONSTRAINT_VIOLATION: &str = "constraint_violation.max";

/// The metric columns of a sweep's table and where each comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    names: Vec<String>,
    metrics: Vec<Metric>,
    ride: bool,
}

impl Layout {
    pub(crate) fn new(model: &Model, metrics: &[Metric], ride: bool) -> Self {
        let mut names: Vec<String> = metrics.iter().map(Metric::name).collect();
        names.push(LIFT_OFF.to_owned());
        names.push(CONSTRAINT_VIOLATION.to_owned());
        if ride {
            for axis in Axis::of(model.space()) {
                names.push(format!("ride.{}.a_w", axis.name()));
                names.push(format!("ride.{}.vdv", axis.name()));
            }
            if model.space() == Space::Spatial {
                names.push("ride.total".to_owned());
            }
            for tire in model.tires() {
                names.push(format!("ride.{}.dlc", tire.name));
                names.push(format!("ride.{}.lift_off_fraction", tire.name));
            }
            // The joint variables follow the basebody's coordinates.
            for joint in &model.coordinates()[model.tree().basebody().nq()..] {
                names.push(format!("ride.{joint}.travel_rms"));
            }
        }
        Self { names, metrics: metrics.to_vec(), ride }
    }

    /// The metric columns' names, in the table's order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The statistics of the runs' columns, in the table's order.
    pub fn metrics(&self) -> &[Metric] {
        &self.metrics
    }

    /// Whether the ride metrics are taken.
    pub fn ride(&self) -> bool {
        self.ride
    }
}

/// Running statistics of one column.
#[derive(Debug, Clone, Copy)]
struct Running {
    column: usize,
    max: f64,
    min: f64,
    max_abs: f64,
    squares: f64,
    t_max: f64,
}

impl Running {
    fn new(column: usize) -> Self {
        Self {
            column,
            max: f64::NEG_INFINITY,
            min: f64::INFINITY,
            max_abs: 0.0,
            squares: 0.0,
            t_max: f64::NAN,
        }
    }

    fn push(&mut self, t: f64, x: f64) {
        if x > self.max {
            self.max = x;
            self.t_max = t;
        }
        self.min = self.min.min(x);
        self.max_abs = self.max_abs.max(x.abs());
        self.squares += x * x;
    }

    fn value(&self, stat: Stat, rows: usize) -> f64 {
        match stat {
            Stat::Max => self.max,
            Stat::Min => self.min,
            Stat::MaxAbs => self.max_abs,
            Stat::Rms => (self.squares / rows as f64).sqrt(),
            Stat::TMax => self.t_max,
        }
    }
}

/// The sink of one case's run.
pub(crate) struct CaseSink<'a> {
    model: &'a Model,
    layout: &'a Layout,
    /// One per distinct column of the metrics, and for each metric the
    /// index of its column's statistics.
    running: Vec<Running>,
    of_metric: Vec<usize>,
    rows: usize,
    forces: Option<RowForces<'a>>,
    lift_off: f64,
    violation: Option<(usize, f64)>,
    ride: Option<Ride<'a>>,
}

impl<'a> CaseSink<'a> {
    /// The sink for `model` run with `step` to `end_time`.
    pub(crate) fn new(
        model: &'a Model,
        layout: &'a Layout,
        step: f64,
        end_time: f64,
    ) -> Result<Self, vehsim_analysis::AnalysisError> {
        let ride = if layout.ride {
            Some(Ride::new(model, step, end_time, RideOptions::default())?)
        } else {
            None
        };
        Ok(Self {
            model,
            layout,
            running: Vec::new(),
            of_metric: Vec::new(),
            rows: 0,
            forces: (!model.tires().is_empty()).then(|| RowForces::new(model)),
            lift_off: f64::NAN,
            violation: None,
            ride,
        })
    }

    /// The metric values, in the layout's order.
    pub(crate) fn finish(self) -> Result<Vec<f64>, vehsim_analysis::AnalysisError> {
        let mut values: Vec<f64> = self
            .layout
            .metrics
            .iter()
            .zip(&self.of_metric)
            .map(|(m, &k)| self.running[k].value(m.stat, self.rows))
            .collect();
        values.push(self.lift_off);
        values.push(self.violation.map_or(f64::NAN, |(_, v)| v));
        if let Some(ride) = self.ride {
            let r = ride.finish()?;
            for axis in &r.axes {
                values.push(axis.metrics.a_w);
                values.push(axis.metrics.vdv);
            }
            if self.model.space() == Space::Spatial {
                values.push(r.total.unwrap_or(f64::NAN));
            }
            for tire in &r.tires {
                values.push(tire.dynamic_load_coefficient);
                values.push(tire.lift_off_fraction);
            }
            for joint in &r.joints {
                values.push(joint.travel_rms);
            }
        }
        assert_eq!(values.len(), self.layout.names.len(), "a value per metric column");
        Ok(values)
    }

    /// One row, with the forces at its state when the driver gives them
    /// (else the tire loads are computed from the row).
    fn take(&mut self, row: &[f64], forces: Option<&AppliedForces>) {
        let t = row[0];
        for r in &mut self.running {
            r.push(t, row[r.column]);
        }
        self.rows += 1;
        if let Some((c, v)) = &mut self.violation {
            *v = v.max(row[*c].abs());
        }
        if self.lift_off.is_nan()
            && let Some(own) = &mut self.forces
        {
            let tires = match forces {
                Some(f) => &f.tires,
                None => &own.at(row).tires,
            };
            if tires.iter().any(|f| *f <= 0.0) {
                self.lift_off = t;
            }
        }
        if let Some(ride) = &mut self.ride {
            match forces {
                Some(f) => ride.push_with_forces(row, f),
                None => ride.push(row),
            }
        }
    }
}

impl RowSink for CaseSink<'_> {
    fn begin(&mut self, columns: &[String]) -> Result<(), SimulationError> {
        let index = |name: &str| columns.iter().position(|c| c == name);
        for m in &self.layout.metrics {
            let column = index(&m.column).expect("metric columns are checked against the model");
            let k = match self.running.iter().position(|r| r.column == column) {
                Some(k) => k,
                None => {
                    self.running.push(Running::new(column));
                    self.running.len() - 1
                }
            };
            self.of_metric.push(k);
        }
        self.violation = index("constraint_violation").map(|c| (c, 0.0));
        Ok(())
    }

    fn row(&mut self, row: &[f64]) -> Result<(), SimulationError> {
        self.take(row, None);
        Ok(())
    }

    /// Lift-off and the ride read the forces the formulation computed at
    /// the row's state.
    fn wants_forces(&self) -> bool {
        self.forces.is_some() || self.ride.is_some()
    }

    fn row_with_forces(
        &mut self,
        row: &[f64],
        forces: &AppliedForces,
    ) -> Result<(), SimulationError> {
        self.take(row, Some(forces));
        Ok(())
    }
}
