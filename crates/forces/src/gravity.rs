//! Uniform gravity, pointing down.

use serde::{Deserialize, Serialize};

use crate::parameter::{ParameterError, non_negative};

/// Uniform gravity of magnitude `acceleration`, pointing down: along -Y in
/// a planar model (Y up), along -Z in a spatial one (ISO 8855, Z up).
///
/// ```
/// use vehsim_forces::Gravity;
/// assert_eq!(Gravity::STANDARD.weight(2.0), 19.62);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Gravity {
    /// `g`, m/s².
    pub acceleration: f64,
}

impl Gravity {
    /// The paper's `g = 9.81 m/s²`.
    pub const STANDARD: Gravity = Gravity { acceleration: 9.81 };

    /// The weight `m g` of a mass `m`, N (it acts down, at the mass centre).
    #[inline]
    pub fn weight(&self, mass: f64) -> f64 {
        mass * self.acceleration
    }

    /// Potential energy of a mass `m` whose mass centre is at height `y`, J.
    pub fn potential_energy(&self, mass: f64, y: f64) -> f64 {
        mass * self.acceleration * y
    }

    /// Checks that `g` is finite and non-negative.
    ///
    /// # Errors
    /// When it is not.
    pub fn validate(&self) -> Result<(), ParameterError> {
        non_negative("gravity", self.acceleration)
    }
}

impl Default for Gravity {
    fn default() -> Self {
        Self::STANDARD
    }
}
