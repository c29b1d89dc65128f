//! The linear analyses behind `vehsim modes` and `vehsim response`, by
//! method: [`vehsim_analysis`]'s (each method linearizes its own equations
//! of motion, built by the driver's factory), under the names the CLI and
//! earlier users know.

pub use vehsim_analysis::{
    ModeDifference, ModeSets, log_frequencies, mode_difference, modes_by as modes,
    modes_by_methods, response_by as response,
};
