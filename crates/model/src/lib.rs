//! The validated vehicle model of vehsim, and what every formulation shares.
//!
//! - [`ModelDescription`]: the serde mirror of a model file (TOML), with
//!   unknown keys rejected;
//! - [`Model`]: built once from a description and checked, every mistake a
//!   [`ModelError`] that names the body, joint, element or field; immutable
//!   afterwards, so nothing is re-validated in the hot loop;
//! - [`Model::applied_forces`]: gravity, tires, springs and dampers at a
//!   state, for any formulation ([`BodyMotions`]);
//! - [`GeneralizedForces`], [`Model::energy`] and
//!   [`Model::static_equilibrium`] (the reference run's initial state);
//! - [`Formulation`]: the trait the four formulations implement, the seam
//!   between them and the simulation driver.
//!
//! ```
//! use std::path::Path;
//! use vehsim_model::{EquilibriumOptions, Model};
//!
//! // A quarter-car: a body on a spring and damper over one wheel.
//! let model = Model::from_toml(r#"
//!     name = "quarter-car"
//!     [[bodies]]
//!     name = "body"
//!     basebody = true
//!     mass = 300.0
//!     inertia = 100.0
//!     [[bodies]]
//!     name = "wheel"
//!     mass = 40.0
//!     inertia = 1.0
//!     [[joints]]
//!     name = "strut"
//!     kind = "translational"
//!     parent = "body"
//!     child = "wheel"
//!     point = [0.0, 0.0]
//!     axis = [0.0, -1.0]
//!     [[springs]]
//!     joint = "strut"
//!     stiffness = 2.0e4
//!     free_length = 0.4
//!     [[tires]]
//!     body = "wheel"
//!     radius = 0.3
//!     stiffness = 2.0e5
//!     damping = 0.0
//!     [run]
//!     speed = 0.0
//!     step = 0.001
//!     end_time = 1.0
//! "#, Path::new("."))?;
//! assert_eq!(model.coordinates(), ["x_B", "y_B", "theta_B", "d_2"]);
//!
//! // Static equilibrium: the spring carries the body, the tire everything.
//! let eq = model.static_equilibrium(0.0, &EquilibriumOptions::default())?;
//! assert!(eq.residual <= 1e-10);
//! assert!((eq.tire_forces[0] - 340.0 * 9.81).abs() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod applied;
mod chart;
mod constrained;
mod coordinates;
mod description;
mod equilibrium;
mod error;
mod formulation;
mod generalized;
mod joints;
mod loops;
mod model;
pub mod relative;
mod space;
mod stiffness;
#[cfg(feature = "proptest")]
pub mod strategies;

pub use applied::{AppliedForces, BasebodyAxes, BodyMotions, PlanarBodies, Wrench};
pub use chart::{Chart, ColumnPartition, numerical_rank, partition_columns};
pub use constrained::{LoopDynamics, Stabilization};
pub use coordinates::{BASEBODY_COORDINATES, Coordinates, SPATIAL_BASEBODY_COORDINATES};
pub use description::{
    ActuatorDescription, BodyDescription, ConstraintDescription, ConstraintKind, DamperDescription,
    InertiaDescription, InertiaTensor, InitialDescription, JointDescription, JointKindDescription,
    ModelDescription, PointDamperDescription, PointSpringDescription, ReferenceDescription,
    RoadDescription, RunDescription, SpringDescription, TireDescription,
};
pub use equilibrium::{Equilibrium, EquilibriumError, EquilibriumOptions, StiffnessColumns};
pub use error::ModelError;
pub use formulation::{DynamicsError, Formulation};
pub use generalized::{Energy, GeneralizedForces};
pub use loops::{InitialState, Loops, Mobility};
pub use model::{
    Actuator, Body, BodyLoads, BodyPoint, JointDamper, JointSpring, MAX_GRAVITY, MAX_INERTIA,
    MAX_LENGTH, MAX_MASS, MAX_STEPS, Model, PointDamper, PointSpring, Reference, RunSettings, Tire,
};
pub use space::Space;
pub use stiffness::{JointMode, StepLimit};

#[cfg(test)]
mod tests;
