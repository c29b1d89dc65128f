//! Linear analysis of a vehicle model through any formulation of its
//! equations of motion (the `Formulation` seam): nothing here knows which
//! formulation it is given, so the four can be compared.
//!
//! - [`linearize`]: `ẋ = A x` about a state, by central differences of the
//!   formulation's own accelerations in tangent coordinates (a spatial
//!   basebody's rotation perturbed by small rotations in its own axes); a
//!   Cartesian formulation is evaluated at the consistent states of the
//!   perturbed generalized coordinates, so its linearization is on its
//!   constraint manifold, in the independent coordinates;
//! - [`modes`]: the eigenvalues of `A` as natural frequency, damping ratio
//!   and mode shape, each mode named by its dominant coordinates (kinetic
//!   energy weights), the cyclic coordinates reported as rigid-body modes;
//! - [`frequency_response`]: the transmissibility from the road under each
//!   track (every wheel delayed by its distance at the speed) to the
//!   chassis' vertical, pitch and roll accelerations;
//! - [`Ride`]: a run's ISO 2631-1 comfort (through `vehsim-signal`), the
//!   tires' dynamic load and lift-off and the suspension travel, row by
//!   row from whatever makes the rows.
//!
//! The asymmetric damper has no slope at zero rate: the linear model takes
//! dampers of one coefficient ([`Damping`], default the mean of rebound and
//! compression).

mod linear;
mod methods;
mod modes;
mod response;
pub mod ride;
mod ride_run;

pub use linear::{
    AnalysisError, Damping, Linearization, STEP, accelerations, linear_model, linearize,
};
pub use methods::{ModeSets, log_frequencies, modes_by, modes_by_methods, response_by};
pub use modes::{Mode, ModeDifference, mode_difference, modes};
pub use response::{Response, frequency_response};
pub use ride::{Ride, RideMetrics, RideOptions, RowForces, check_road};
pub use ride_run::{RideReport, ride};
