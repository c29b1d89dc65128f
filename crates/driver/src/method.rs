//! The four formulations, by name.

use std::fmt;
use std::str::FromStr;

/// One of the paper's four formulations of the equations of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Method {
    /// Cartesian coordinates with Lagrange multipliers: the DAE of Eq. (2)
    /// with constraint stabilization (section 2.1).
    Cartesian,
    /// Suspension superelements: closed-form equations of the chassis and a
    /// catalogue of suspension types (section 2.2).
    Superelement,
    /// Velocity transformation, `(TᵀMT) q̈ = Tᵀ(f − MṪq̇)` (section 2.3, Eq. 14).
    VelocityTransform,
    /// The recursive formula: O(n) forward dynamics of the basebody and its
    /// trees (section 3). The default.
    Recursive,
}

impl Method {
    /// Every method, in the order of the paper's Table 1.
    pub const ALL: [Method; 4] =
        [Method::Cartesian, Method::VelocityTransform, Method::Superelement, Method::Recursive];

    /// The method's name on the command line and in outputs.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Cartesian => "cartesian",
            Self::VelocityTransform => "velocity-transform",
            Self::Superelement => "superelement",
            Self::Recursive => "recursive",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL.iter().copied().find(|m| m.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|m| m.name()).collect();
            format!("unknown method '{s}' (expected one of: {})", names.join(", "))
        })
    }
}
