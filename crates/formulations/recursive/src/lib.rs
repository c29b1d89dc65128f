//! The recursive formula (the paper's section 3): O(n) forward dynamics of a
//! moving basebody carrying trees of links on revolute and translational
//! joints, and the inverse dynamics of Eqs. (33)-(35), in the paper's
//! absolute-coordinate notation (every vector in global components, forces
//! about the link origins).
//!
//! The paper writes the inverse dynamics and only sketches the forward solve
//! (steps 5-9 of its tree analysis). [`Recursive`] completes it the way
//! modern O(n) algorithms do: articulated-body inertias are passed inward
//! from the leaves, the basebody is solved with the trees' articulated
//! inertias attached, and the accelerations are recovered outward. The
//! derivation, with the paper's equation numbers, is in `docs/recursive.md`.
//!
//! ```
//! use vehsim_integrate::OdeSystem;
//! use vehsim_model::Formulation;
//! use vehsim_recursive::Recursive;
//! # let model = vehsim_model::Model::from_toml(r#"
//! #   name = "pendulum-cart"
//! #   [[bodies]]
//! #   name = "cart"
//! #   basebody = true
//! #   mass = 10.0
//! #   inertia = 1.0
//! #   [[bodies]]
//! #   name = "rod"
//! #   mass = 2.0
//! #   inertia = 0.5
//! #   mass_centre = [0.5, 0.0]
//! #   [[joints]]
//! #   name = "hinge"
//! #   kind = "revolute"
//! #   parent = "cart"
//! #   child = "rod"
//! #   point = [0.0, 0.0]
//! #   [run]
//! #   speed = 0.0
//! #   step = 0.001
//! #   end_time = 1.0
//! # "#, std::path::Path::new("."))?;
//!
//! // A rod hinged to a free body: forward dynamics, then inverse dynamics
//! // of the result gives back the joint force (zero here) and no basebody force.
//! let mut rec = Recursive::new(model);
//! let (q, v) = ([0.0, 0.0, 0.0, 0.3], [1.0, 0.0, 0.5, -2.0]);
//! let mut qdd = [0.0; 4];
//! rec.forward_dynamics(&q, &v, &mut qdd)?;
//! let mut tau = [0.0; 4];
//! rec.inverse_dynamics(&q, &v, &qdd, &mut tau);
//! assert!(tau.iter().all(|t| t.abs() < 1e-10));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod algebra;
mod forward;
mod inverse;
mod passes;
mod spatial;
mod spatial_engine;
mod strut;

pub use algebra::{Algebra, Planar, PlanarInertia, PlanarMotion, Spatial};
pub use forward::Recursive;
pub use spatial::{Inertia, Pair};
