//! `vehsim ride`'s run and metrics: [`vehsim_analysis`]'s, under the
//! names the CLI and earlier users know.

pub use vehsim_analysis::ride::{
    Axis, AxisReport, HISTORY, JointReport, RideMetrics, RideOptions, SETTLE, TireReport,
    check_road,
};
pub use vehsim_analysis::{RideReport, ride};
