//! Planar and spatial models: which way is up, and how the basebody moves.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use vehsim_kinematics::Basebody;

/// The space a model moves in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Space {
    /// The X-Y plane, X forward and Y up, gravity along -Y
    /// (`shared/spec/paper-vehicle.md`): a planar basebody `(x, y, θ)`.
    #[default]
    Planar,
    /// Three dimensions in ISO 8855 axes, X forward, Y left and Z up,
    /// gravity along -Z (`shared/spec/full-vehicle.md`): a basebody with
    /// six degrees of freedom and Euler parameters.
    Spatial,
}

impl Space {
    /// The space of a tree on `basebody`.
    pub const fn of(basebody: Basebody) -> Self {
        match basebody {
            Basebody::Planar => Self::Planar,
            Basebody::Spatial => Self::Spatial,
        }
    }

    /// The basebody of a model in this space.
    pub const fn basebody(self) -> Basebody {
        match self {
            Self::Planar => Basebody::Planar,
            Self::Spatial => Basebody::Spatial,
        }
    }

    /// Whether this is [`Space::Planar`] (serde's skip test).
    pub fn is_planar(&self) -> bool {
        *self == Self::Planar
    }

    /// The unit vector up: +Y planar, +Z spatial.
    pub fn up(self) -> Vector3<f64> {
        match self {
            Self::Planar => Vector3::y(),
            Self::Spatial => Vector3::z(),
        }
    }

    /// The height of a point (its component along [`up`](Self::up)).
    #[inline]
    pub fn height(self, v: &Vector3<f64>) -> f64 {
        match self {
            Self::Planar => v.y,
            Self::Spatial => v.z,
        }
    }

    /// A vertical force of `f` (upward positive), global components.
    #[inline]
    pub fn vertical(self, f: f64) -> Vector3<f64> {
        match self {
            Self::Planar => Vector3::new(0.0, f, 0.0),
            Self::Spatial => Vector3::new(0.0, 0.0, f),
        }
    }

    /// The name in model files.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Planar => "planar",
            Self::Spatial => "spatial",
        }
    }
}
