//! Force laws of vehicle models (the paper's section 4): the
//! [`BilinearSpring`] and [`AsymmetricDamper`] of the suspension, the
//! [`PointFollowerTire`], [`Gravity`], [`Road`] profiles ([`FlatRoad`],
//! the [`HaversineBump`] of Fig. 9, measured [`RoadTable`]s) and the
//! [`Ground`] of a vehicle (a profile per [`Track`], along a heading).
//!
//! Each law is a small `Copy` type with serde parameters (rejecting unknown
//! fields) and a pure, allocation-free force function; `validate` checks the
//! parameters once, when a model is built.
//!
//! ```
//! use vehsim_forces::{AsymmetricDamper, BilinearSpring, HaversineBump, PointFollowerTire};
//!
//! // The paper's suspension and tire, over the bump of the reference spec.
//! let spring = BilinearSpring { stiffness: 2.764e5, free_length: 0.5, knee: Some(0.15), stiffness_ratio: 3.0 };
//! let damper = AsymmetricDamper { rebound: 1549.8, compression: 4971.0 };
//! let tire = PointFollowerTire { radius: 0.6, stiffness: 2.82e5, damping: 925.0 };
//! let bump = HaversineBump { height: 0.1, length: 1.2, start: 3.2 };
//!
//! // Generalized force on a strut compressed 3 cm and closing at 0.1 m/s:
//! let d = 0.47;
//! let q = -spring.force_at(d) - damper.force(-0.1);
//! assert!((q - (0.03 * 2.764e5 + 497.1)).abs() < 1e-9);
//!
//! // The tire on top of the bump, 4 cm into it.
//! let f = tire.vertical_force(&bump, [3.8, 0.66], [4.0, 0.0]);
//! assert!((f - 0.04 * 2.82e5).abs() < 1e-6);
//! ```

mod damper;
mod gravity;
mod ground;
mod iso8608;
mod parameter;
mod road;
mod sample;
mod spring;
mod table;
mod tire;

pub use damper::AsymmetricDamper;
pub use gravity::Gravity;
pub use ground::{Ground, Track};
pub use iso8608::{Iso8608, N0, RoadClass, SPACING, SplitMix64, fit_gd_n0};
pub use parameter::ParameterError;
pub use road::{FlatRoad, HaversineBump, Interpolation, Road, RoadError, RoadProfile, RoadTable};
pub use sample::RoadSample;
pub use spring::BilinearSpring;
pub use table::{DamperLaw, ForceTable, SpringLaw};
pub use tire::PointFollowerTire;

#[cfg(test)]
mod tests;
