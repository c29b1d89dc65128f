//! The simulation driver of vehsim: any of the paper's four formulations
//! of a [`Model`](vehsim_model::Model), stepped by RK4 from the static
//! equilibrium, each row checked against its physical range and either
//! recorded ([`simulate`], a [`Trajectory`]) or handed to a [`RowSink`] as
//! it is made ([`simulate_streaming`]: a ride or a sweep keeps only its
//! metrics).
//!
//! The formulation is chosen by [`Method`] and handed to a [`Job`]
//! monomorphized for it, so nothing is dispatched dynamically per
//! evaluation of the equations of motion.

mod build;
mod method;
mod simulation;

pub use build::{
    Build, BuildCartesian, BuildJob, BuildRecursive, BuildSuperelement, BuildVelocityTransform,
    Unsupported, with_builder,
};
pub use method::Method;
pub use simulation::{
    FormulationOptions, Job, PhysicalRange, Recorder, RowSink, RunInfo, RunOptions,
    SimulationError, Solver, Trajectory, file_order, initial_state, run, run_streaming, simulate,
    simulate_streaming, with_method,
};
