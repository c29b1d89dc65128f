//! A ride run: the model on its road by one formulation, each row streamed
//! into the ride's metrics ([`Ride`]), nothing of the trajectory kept
//! (`vehsim ride`).

use std::sync::Arc;

use vehsim_driver::{Method, RowSink, RunInfo, RunOptions, SimulationError};
use vehsim_model::{AppliedForces, Model};

use crate::ride::{RideMetrics, RideOptions};
use crate::{AnalysisError, Ride, check_road};

/// A ride: the run and its metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct RideReport {
    /// The run.
    pub run: RunInfo,
    /// The comfort and vehicle metrics.
    pub metrics: RideMetrics,
}

/// The driver's rows into a [`Ride`], reporting progress every thousand.
struct Sink<'a> {
    ride: Ride<'a>,
    rows: usize,
    progress: &'a dyn Fn(usize, usize),
}

impl Sink<'_> {
    fn progress(&self) {
        let done = self.ride.rows();
        if done.is_multiple_of(1000) {
            (self.progress)(done, self.rows);
        }
    }
}

/// The rows with the forces their formulation computed (the tire loads
/// not recomputed), or without when a driver gives none.
impl RowSink for Sink<'_> {
    fn row(&mut self, row: &[f64]) -> Result<(), SimulationError> {
        self.ride.push(row);
        self.progress();
        Ok(())
    }

    fn wants_forces(&self) -> bool {
        true
    }

    fn row_with_forces(
        &mut self,
        row: &[f64],
        forces: &AppliedForces,
    ) -> Result<(), SimulationError> {
        self.ride.push_with_forces(row, forces);
        self.progress();
        Ok(())
    }
}

/// Runs `model` with `method` and `options` and reports the ride:
/// `progress(done, total)` every thousand rows.
///
/// # Errors
/// When the run stops, the tires would leave a tabulated road, or the
/// evaluation window holds less than one full second.
pub fn ride(
    model: &Arc<Model>,
    method: Method,
    options: &RunOptions,
    ride: RideOptions,
    progress: &dyn Fn(usize, usize),
) -> Result<RideReport, AnalysisError> {
    let (eq, _) = vehsim_driver::initial_state(model)?;
    check_road(model, &eq.q, options.end_time)?;
    let mut sink = Sink {
        ride: Ride::new(model, options.step, options.end_time, ride)?,
        rows: options.rows(),
        progress,
    };
    let run = vehsim_driver::simulate_streaming(model, method, options, &mut sink)?;
    Ok(RideReport { run, metrics: sink.ride.finish()? })
}
