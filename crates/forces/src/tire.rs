//! The point-follower tire of the paper's section 4.

use serde::{Deserialize, Serialize};

use crate::Road;
use crate::parameter::{ParameterError, non_negative, positive};

/// A tire as a radial spring and damper that follows the road directly under
/// the wheel centre.
///
/// With the wheel centre at distance `x` along the road and height `y`
/// above it (the global X and Y of a planar model; the distance along the
/// road's heading and Z of a spatial one), road height `h(x)`, the
/// penetration is `pen = R - (y - h(x))` and its rate `pen' = h'(x) ẋ - ẏ`.
/// While `pen > 0` the road pushes the wheel centre up with
/// `F = max(0, k pen + c pen')`; otherwise the force is zero. The tire never
/// pulls the wheel down and carries no horizontal force.
///
/// ```
/// use vehsim_forces::{FlatRoad, PointFollowerTire};
/// let tire = PointFollowerTire { radius: 0.6, stiffness: 2.82e5, damping: 925.0 };
/// // 1 cm into a flat road, at rest: 2820 N.
/// assert!((tire.vertical_force(&FlatRoad, [0.0, 0.59], [4.0, 0.0]) - 2820.0).abs() < 1e-9);
/// // Above the road: no force.
/// assert_eq!(tire.vertical_force(&FlatRoad, [0.0, 0.61], [4.0, 0.0]), 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointFollowerTire {
    /// Radius `R`, m.
    pub radius: f64,
    /// Radial stiffness `k_t`, N/m.
    pub stiffness: f64,
    /// Radial damping `c_t`, N·s/m.
    pub damping: f64,
}

impl PointFollowerTire {
    /// The vertical force from penetration `pen` and its rate `pen'`.
    #[inline]
    pub fn force(&self, penetration: f64, penetration_rate: f64) -> f64 {
        if penetration > 0.0 {
            (self.stiffness * penetration + self.damping * penetration_rate).max(0.0)
        } else {
            0.0
        }
    }

    /// Penetration and its rate for a wheel centre at `centre` moving at
    /// `velocity` over `road` (components along the road and up).
    #[inline]
    pub fn penetration<R: Road + ?Sized>(
        &self,
        road: &R,
        centre: [f64; 2],
        velocity: [f64; 2],
    ) -> (f64, f64) {
        let (h, slope) = road.profile(centre[0]);
        (self.radius - (centre[1] - h), slope * velocity[0] - velocity[1])
    }

    /// The vertical (upward) force on a wheel centre at `centre` moving at
    /// `velocity` (components along the road and up).
    #[inline]
    pub fn vertical_force<R: Road + ?Sized>(
        &self,
        road: &R,
        centre: [f64; 2],
        velocity: [f64; 2],
    ) -> f64 {
        let (pen, rate) = self.penetration(road, centre, velocity);
        self.force(pen, rate)
    }

    /// Energy stored in the tire's spring at penetration `pen`, J.
    pub fn potential_energy(&self, penetration: f64) -> f64 {
        if penetration > 0.0 { 0.5 * self.stiffness * penetration * penetration } else { 0.0 }
    }

    /// Checks that every parameter is in range.
    ///
    /// # Errors
    /// The first parameter out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        positive("radius", self.radius)?;
        positive("stiffness", self.stiffness)?;
        non_negative("damping", self.damping)
    }
}
