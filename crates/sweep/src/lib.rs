//! Parameter sweeps of vehsim models.
//!
//! A sweep file ([`SweepFile`]) names a base model, the formulations, and
//! the parameters to vary by their path in the model file
//! (`springs.front_spring.stiffness`, `run.speed`, `road.height`): lists
//! and ranges combined as a grid, Monte Carlo draws from a seeded
//! generator. [`Sweep::new`] checks it against the model and builds every
//! case's model once, so a bad path or value is an error before anything
//! runs. [`Sweep::run`] runs the cases on every core, each reduced to its
//! metrics as it goes (no trajectory kept), and writes the table in chunks
//! that a killed sweep resumes from. A failed run is a row with its error,
//! not a failed sweep. The table does not depend on the number of threads.
//!
//! ```
//! use vehsim_sweep::{BaseModel, Settings, Sweep, SweepFile};
//! let model = vehsim_models::PAPER_VEHICLE_TOML;
//! let file = SweepFile::from_toml(r#"
//!     set = { "run.end_time" = 0.5 }
//!     [[parameter]]
//!     path = "run.speed"
//!     values = [2.0, 4.0]
//! "#).unwrap();
//! let sweep = Sweep::new(file, BaseModel { text: model.into(), dir: ".".into() }).unwrap();
//! let table = sweep.run(&Settings::default()).unwrap().table;
//! assert_eq!(table.rows.len(), 2);
//! assert_eq!(table.column("run.speed").unwrap(), [2.0, 4.0]);
//! assert!(table.rows.iter().all(|r| r.error.is_none()));
//! ```

mod checksum;
mod error;
pub mod metrics;
pub mod path;
mod run;
pub mod spec;
mod table;

pub use error::SweepError;
pub use metrics::{CONSTRAINT_VIOLATION, LIFT_OFF, Layout};
pub use path::ParameterPath;
pub use run::{JOBS_PER_CORE, LOCK, Outcome, Settings, UNFINISHED, check_jobs, max_jobs};
pub use spec::{
    BaseModel, Distribution, Metric, Parameter, Range, Stat, Sweep, SweepFile, Values, build_model,
    model_path, resolve,
};
pub use table::{Row, Table, write_atomically};
