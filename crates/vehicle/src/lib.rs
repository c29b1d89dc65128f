//! vehsim: multibody vehicle dynamics with the four formulations of
//! "Comparative study of dynamic analysis techniques in vehicle simulation".
//!
//! This crate is the facade: it loads users' model files ([`load_model`];
//! the paper's vehicle, [`paper_vehicle`], is the default) and holds the
//! `vehsim` command-line tool, its plots and output writers. The work is done in the layers
//! below, which can be used on their own:
//!
//! | crate | job |
//! |---|---|
//! | [`vehsim_topology`] | bodies and joints as a rooted tree, the path matrix π (Eq. 8) |
//! | [`vehsim_kinematics`] | DH frames, outward recursions, `T` and `Ṫ q̇` (Eqs. 10-13, 28-30) |
//! | [`vehsim_forces`] | spring, damper, tire, gravity, roads |
//! | [`vehsim_integrate`] | the `OdeSystem` seam and RK4 |
//! | [`vehsim_model`] | the validated model, applied forces, equilibrium, the `Formulation` trait |
//! | [`vehsim_signal`] | ISO 2631-1 weightings, comfort metrics, spectra (no mechanics) |
//! | [`vehsim_analysis`] | linearization at equilibrium, modes, frequency response |
//! | [`vehsim_driver`] | a model run by any formulation, its rows recorded or streamed |
//! | [`vehsim_sweep`] | grids and Monte Carlo draws over a model's parameters, on every core, as tables |
//! | [`vehsim_study`] | the paper's comparison of the four methods (`vehsim compare`) |
//! | [`vehsim_models`] | the shipped models, embedded |
//! | [`vehsim_text`] | names and numbers in messages |
//!
//! ```
//! let model = vehsim::paper_vehicle();
//! assert_eq!(model.coordinates(), ["x_B", "y_B", "theta_B", "d_2", "d_3"]);
//! assert_eq!(model.topology().path_matrix().to_string(), "[[1,0,0],[1,1,0],[1,0,1]]");
//! ```

pub mod cli;
mod error;
mod files;
pub mod linear;
pub mod output;
#[cfg(feature = "plot")]
pub mod plot;
pub mod ride;
pub mod sweep;

pub use error::Error;
pub use files::{load_model, model_or_default};
pub use sweep::{load_sweep, load_sweep_with_progress, resolve_sweep, sweep_from_toml};
pub use vehsim_analysis as analysis;
pub use vehsim_cartesian as cartesian;
pub use vehsim_driver as driver;
pub use vehsim_driver::{
    FormulationOptions, Job, Method, PhysicalRange, Recorder, RowSink, RunInfo, RunOptions,
    SimulationError, Solver, Trajectory, initial_state, run, run_streaming, simulate,
    simulate_streaming, with_method,
};
pub use vehsim_forces as forces;
pub use vehsim_integrate as integrate;
pub use vehsim_kinematics as kinematics;
pub use vehsim_model as model;
pub use vehsim_models as models;
pub use vehsim_models::{
    PAPER_VEHICLE_TOML, TRAILING_ARM_TOML, multi_axle_vehicle, paper_vehicle, trailing_arm_vehicle,
};
pub use vehsim_recursive as recursive;
pub use vehsim_signal as signal;
pub use vehsim_study as compare;
pub use vehsim_superelement as superelement;
pub use vehsim_suspension as suspension;
pub use vehsim_text as text;
pub use vehsim_topology as topology;
pub use vehsim_velocity_transform as velocity_transform;
