//! The suspension superelement formulation (the paper's section 2.2): the
//! equations of motion of a chassis carrying suspension subsystems,
//! derived once per suspension type in closed form from the kinetic energy
//! (Eq. 7) by Lagrange's equations, and assembled as many times as the
//! vehicle repeats the type.
//!
//! The catalogue ([`SuperelementKind`]): the paper's translational strut
//! (Eqs. 4-7) and a trailing arm. Each type gives the closed-form path
//! `p(s)` of its body's points in the chassis frame; the derivation
//! (`docs/superelement.md`) turns that into the superelement's terms of the
//! mass matrix (`M_BB`, `M_Bs`, `M_ss`), its velocity products and its
//! generalized forces. Every superelement couples to the chassis only, so
//! its `s̈` is eliminated by a Schur complement onto the chassis' 3 × 3
//! system: O(k) for k suspensions.
//!
//! A subsystem closed by its own loops (a suspension corner, a mechanism
//! on a fixed base) is a kinematic superelement ([`Subsystem`]): one
//! independent coordinate, its dependent ones solved by Newton's method on
//! its closure at every evaluation, its bodies' paths from the outward
//! recursion, and the same elimination (`docs/loops.md`). A model with any
//! other structure is rejected with a [`SuperelementError`] naming the
//! body or the constraint it cannot cover.
//!
//! ```
//! use vehsim_superelement::{Superelement, SuperelementKind};
//! # let model = vehsim_model::Model::from_toml(r#"
//! #   name = "quarter-car"
//! #   [[bodies]]
//! #   name = "body"
//! #   basebody = true
//! #   mass = 300.0
//! #   inertia = 100.0
//! #   [[bodies]]
//! #   name = "wheel"
//! #   mass = 40.0
//! #   inertia = 1.0
//! #   [[joints]]
//! #   name = "strut"
//! #   kind = "translational"
//! #   parent = "body"
//! #   child = "wheel"
//! #   point = [0.5, -0.2]
//! #   axis = [0.0, -1.0]
//! #   [run]
//! #   speed = 0.0
//! #   step = 0.001
//! #   end_time = 1.0
//! # "#, std::path::Path::new("."))?;
//!
//! let mut se = Superelement::new(model)?;
//! assert!(matches!(se.kinds()[0], SuperelementKind::TranslationalStrut { .. }));
//! // At rest, no springs: chassis and wheel fall together.
//! let mut qdd = [0.0; 4];
//! se.forward_dynamics(&[0.0, 1.0, 0.1, 0.4], &[0.0; 4], &mut qdd)?;
//! assert!((qdd[1] + 9.81).abs() < 1e-12 && qdd[3].abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod catalogue;
mod engine;
mod formulation;
mod kinematic;
mod planar;
mod spatial;

pub use catalogue::{PathPoint, SuperelementKind};
pub use formulation::{Superelement, SuperelementError};
pub use kinematic::Subsystem;
