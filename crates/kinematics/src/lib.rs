//! Kinematics of a tree of bodies on a moving basebody, in 3-D, with the
//! frame convention of the paper's section 3.1 (modified Denavit-Hartenberg
//! frames, Z along each joint axis, ε = 0 for revolute and 1 for
//! translational joints, Eq. 15).
//!
//! A [`KinematicTree`] holds the [`Topology`](vehsim_topology::Topology), a
//! [`Joint`] per non-basebody body and every body's mass centre. From the
//! generalized positions and velocities it computes, into a pre-sized
//! [`KinematicState`] (no allocation):
//!
//! - every body's pose `W_i, r_i` and joint axis `U_i`
//!   ([`KinematicTree::update_positions`]);
//! - every body's velocity by the outward recursion of Eqs. (28)-(29)
//!   ([`KinematicTree::update_velocities`]);
//! - the velocity transformation matrix `T(q)` of Eqs. (10)-(13)
//!   ([`KinematicTree::velocity_transform`]) and `Ṫ q̇` of Eq. (11)
//!   ([`KinematicTree::velocity_product_acceleration`]);
//! - the outward acceleration recursion of Eq. (30)
//!   ([`KinematicTree::accelerations`]).
//!
//! Planar models are the special case where the basebody is
//! [`Basebody::Planar`], revolute axes are along Z and translational axes lie
//! in the X-Y plane; [`CartesianLayout::Planar`] then gives the paper's three
//! Cartesian coordinates per body.
//!
//! ```
//! use nalgebra::{DMatrix, Vector3};
//! use vehsim_kinematics::{Basebody, CartesianLayout, JointKind, KinematicTree, ReferenceJoint};
//! use vehsim_topology::Topology;
//!
//! // The paper's vehicle: wheels on struts pointing down from the chassis.
//! let topology = Topology::builder()
//!     .basebody("chassis").body("front").body("rear")
//!     .joint("front_strut", "chassis", "front")
//!     .joint("rear_strut", "chassis", "rear")
//!     .build()?;
//! let strut = |x: f64| ReferenceJoint {
//!     kind: JointKind::Translational,
//!     point: Vector3::new(x, -0.2, 0.0),
//!     axis: Vector3::new(0.0, -1.0, 0.0),
//! };
//! let tree = KinematicTree::from_reference_geometry(
//!     topology,
//!     Basebody::Planar,
//!     &[strut(1.2), strut(-1.6)],
//!     &[Vector3::new(1.2, -0.2, 0.0), Vector3::new(-1.6, -0.2, 0.0)],
//! )?;
//! assert!(tree.is_planar());
//!
//! let mut state = tree.new_state();
//! let q = [0.0, 1.2, 0.01, 0.47, 0.48]; // x_B, y_B, theta_B, d_2, d_3
//! let v = [4.0, 0.1, 0.2, -0.3, 0.5];
//! tree.update(&mut state, &q, &v);
//!
//! // Q̇ = T q̇ (Eq. 10) agrees with the outward recursion (Eqs. 28-29).
//! let mut t = DMatrix::zeros(9, 5);
//! tree.velocity_transform(&state, CartesianLayout::Planar, &mut t);
//! let mut recursive = [0.0; 9];
//! tree.cartesian_velocities(&state, CartesianLayout::Planar, &mut recursive);
//! let product = &t * nalgebra::DVector::from_column_slice(&v);
//! for k in 0..9 {
//!     assert!((product[k] - recursive[k]).abs() < 1e-12);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod angle;
mod basebody;
pub mod closure;
mod error;
pub mod euler;
mod frame;
mod joint;
pub mod planar;
mod state;
#[cfg(feature = "proptest")]
pub mod strategies;
mod transform;
mod tree;

pub use basebody::Basebody;
pub use closure::{
    Attachment, Closure, CutConstraint, CutKind, CutRows, MAX_CUT_ROWS, RowDirection, Side,
};
pub use error::KinematicsError;
pub use frame::BasebodyFrame;
pub use joint::{Joint, JointKind, Placement, rot_x, rot_z};
pub use state::{BodyAcceleration, BodyKinematics, KinematicState};
pub use transform::CartesianLayout;
pub use tree::{KinematicTree, ReferenceJoint};

#[cfg(test)]
mod tests;
