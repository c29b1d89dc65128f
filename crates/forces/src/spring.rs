//! The bilinear suspension spring of the paper's section 4.

use serde::{Deserialize, Serialize};

use crate::parameter::{ParameterError, finite, positive};

/// A spring along a joint whose stiffness changes beyond a knee deformation.
///
/// With deformation `Δl = length - free_length` (negative in compression),
/// the tension-positive force is
///
/// ```text
/// F_s(Δl) = k Δl                                       for |Δl| <= knee
/// F_s(Δl) = sign(Δl) (k knee + r k (|Δl| - knee))      beyond
/// ```
///
/// continuous at the knee, with `r` the stiffness ratio. The paper's spring
/// has `k = 2.764e5 N/m`, stiffness tripling (`r = 3`) past `knee = 0.15 m`.
/// Without a knee the spring is linear.
///
/// ```
/// use vehsim_forces::BilinearSpring;
/// let s = BilinearSpring { stiffness: 2.764e5, free_length: 0.5, knee: Some(0.15), stiffness_ratio: 3.0 };
/// assert_eq!(s.force(-0.1), -2.764e4);
/// assert!((s.force(0.25) - (0.15 * 2.764e5 + 3.0 * 2.764e5 * 0.1)).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BilinearSpring {
    /// Stiffness `k` within the knee, N/m (N·m/rad on a revolute joint).
    pub stiffness: f64,
    /// The joint variable at which the spring carries no force, m (rad).
    pub free_length: f64,
    /// The deformation `|Δl|` beyond which the stiffness changes; `None`
    /// for a linear spring.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub knee: Option<f64>,
    /// Stiffness beyond the knee divided by the stiffness within it.
    #[serde(default = "one")]
    pub stiffness_ratio: f64,
}

fn one() -> f64 {
    1.0
}

impl BilinearSpring {
    /// The tension-positive spring force at deformation `Δl`.
    #[inline]
    pub fn force(&self, deformation: f64) -> f64 {
        let k = self.stiffness;
        match self.knee {
            Some(knee) if deformation.abs() > knee => {
                deformation.signum()
                    * (k * knee + self.stiffness_ratio * k * (deformation.abs() - knee))
            }
            _ => k * deformation,
        }
    }

    /// The force at joint variable `length`: `force(length - free_length)`.
    #[inline]
    pub fn force_at(&self, length: f64) -> f64 {
        self.force(length - self.free_length)
    }

    /// The stored energy `∫₀^Δl F_s`, J.
    pub fn potential_energy(&self, deformation: f64) -> f64 {
        let k = self.stiffness;
        let x = deformation.abs();
        match self.knee {
            Some(knee) if x > knee => {
                let beyond = x - knee;
                0.5 * k * knee * knee
                    + k * knee * beyond
                    + 0.5 * self.stiffness_ratio * k * beyond * beyond
            }
            _ => 0.5 * k * x * x,
        }
    }

    /// Checks that every parameter is in range.
    ///
    /// # Errors
    /// The first parameter out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        positive("stiffness", self.stiffness)?;
        finite("free_length", self.free_length)?;
        if let Some(knee) = self.knee {
            positive("knee", knee)?;
        }
        positive("stiffness_ratio", self.stiffness_ratio)
    }
}
