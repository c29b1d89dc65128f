//! The asymmetric suspension damper of the paper's section 4.

use serde::{Deserialize, Serialize};

use crate::parameter::{ParameterError, non_negative};

/// A viscous damper along a joint with different coefficients in rebound
/// (extension, rate `> 0`) and compression (rate `< 0`):
/// `F_d = c(ḋ) ḋ`, tension-positive.
///
/// The paper's damper: 1549.8 N·s/m in rebound, 4971.0 N·s/m in compression.
///
/// ```
/// use vehsim_forces::AsymmetricDamper;
/// let d = AsymmetricDamper { rebound: 1549.8, compression: 4971.0 };
/// assert_eq!(d.force(0.5), 774.9);
/// assert_eq!(d.force(-0.5), -2485.5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AsymmetricDamper {
    /// Coefficient for extension (`ḋ > 0`), N·s/m (N·m·s/rad on a revolute joint).
    pub rebound: f64,
    /// Coefficient for compression (`ḋ < 0`).
    pub compression: f64,
}

impl AsymmetricDamper {
    /// The tension-positive damper force at joint rate `rate`.
    #[inline]
    pub fn force(&self, rate: f64) -> f64 {
        let c = if rate > 0.0 { self.rebound } else { self.compression };
        c * rate
    }

    /// Checks that both coefficients are finite and non-negative.
    ///
    /// # Errors
    /// The first coefficient out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        non_negative("rebound", self.rebound)?;
        non_negative("compression", self.compression)
    }
}
