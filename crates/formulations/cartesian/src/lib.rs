//! The Cartesian formulation (the paper's section 2.1): absolute
//! coordinates for every body, the joints as algebraic constraints, and
//! Lagrange multipliers.
//!
//! For a planar model each body has `Q_i = (x_i, y_i, θ_i)` (Eq. 1: nine
//! coordinates for the paper's vehicle), each joint two constraints
//! `Φ(Q) = 0` (a translational joint: no relative rotation and no offset
//! across its axis; a revolute joint: the joint points coincide), and the
//! equations of motion are the mixed system of Eq. (2),
//!
//! ```text
//! [ M    Φ_Qᵀ ] [  Q̈ ]   [ f ]
//! [ Φ_Q  0    ] [ -λ ] = [ γ ],      γ = -(Φ_Q Q̇)_Q Q̇
//! ```
//!
//! (13 × 13 for the paper's vehicle), solved at every evaluation for `Q̈`
//! and `λ`: by a block LDLᵀ over the tree of bodies and joints (O(n), the
//! default) or by a dense LU of the whole matrix (the paper's way).
//! Constraint drift is controlled by [`Stabilization::Baumgarte`] or by
//! [`Stabilization::Projection`] after each step. The joint reactions
//! come from `λ` ([`Cartesian::reactions`]).
//!
//! ```
//! use vehsim_integrate::OdeSystem;
//! use vehsim_model::Formulation;
//! use vehsim_cartesian::{Cartesian, CartesianOptions};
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
//! // A rod hinged to a free body: 6 absolute coordinates, 2 constraints.
//! let mut cart = Cartesian::new(model, CartesianOptions::default())?;
//! assert_eq!(cart.dimension(), 12);
//! let (mut x, mut dx) = (vec![0.0; 12], vec![0.0; 12]);
//!
//! // At rest under gravity alone both bodies fall together: no reaction.
//! cart.initial_state(&[0.0, 0.0, 0.0, 0.3], &[0.0; 4], &mut x)?;
//! cart.derivative(0.0, &x, &mut dx)?;
//! assert!(cart.reactions()[0].force.norm() < 1e-9);
//!
//! // Spinning, the hinge holds the rod in: a centripetal reaction.
//! cart.initial_state(&[0.0, 0.0, 0.0, 0.3], &[0.0, 0.0, 0.0, 2.0], &mut x)?;
//! cart.derivative(0.0, &x, &mut dx)?;
//! assert!(cart.reactions()[0].force.norm() > 1.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod algebra;
mod constraints;
mod cuts;
mod engine;
mod formulation;
mod kkt;
mod planar;
mod spatial;

pub use formulation::{Cartesian, CartesianOptions, JointReaction, Stabilization, Unsupported};
pub use kkt::KktSolver;
