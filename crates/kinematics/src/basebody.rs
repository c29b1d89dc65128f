//! The moving basebody: how its generalized coordinates give its pose and motion.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use crate::joint::rot_z;

/// How the basebody moves, and how its part of the generalized coordinates
/// reads.
///
/// The basebody's frame has its origin at the basebody's mass centre (the
/// Cartesian convention the paper keeps for the basebody, section 3.1).
/// Its generalized velocities are *global* components of the velocity of that
/// origin and of the angular velocity, so the basebody's block of the velocity
/// transformation matrix `T` is constant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Basebody {
    /// Motion in the global X-Y plane: `q = [x, y, θ]`, `q̇ = [ẋ, ẏ, θ̇]`,
    /// θ about +Z. The paper's vehicle (Eq. 3).
    Planar,
    /// Free motion in space: `q = [x, y, z, q_w, q_x, q_y, q_z]` (position and
    /// a unit quaternion), velocities `[v_x, v_y, v_z, ω_x, ω_y, ω_z]` in
    /// global components. Seven positions, six velocities.
    Spatial,
}

impl Basebody {
    /// Number of position coordinates.
    pub const fn nq(self) -> usize {
        match self {
            Self::Planar => 3,
            Self::Spatial => 7,
        }
    }

    /// Number of velocity coordinates (degrees of freedom).
    pub const fn nv(self) -> usize {
        match self {
            Self::Planar => 3,
            Self::Spatial => 6,
        }
    }

    /// Orientation `W_B` and origin `r_B` from the basebody's coordinates.
    pub fn pose(self, q: &[f64]) -> (Matrix3<f64>, Vector3<f64>) {
        match self {
            Self::Planar => (rot_z(q[2]), Vector3::new(q[0], q[1], 0.0)),
            Self::Spatial => {
                let quat = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[4], q[5], q[6]));
                (quat.to_rotation_matrix().into_inner(), Vector3::new(q[0], q[1], q[2]))
            }
        }
    }

    /// Linear velocity `V_B` of the origin and angular velocity `ω_B` from the
    /// basebody's velocities (also maps accelerations, the map being constant).
    pub fn motion(self, v: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Self::Planar => (Vector3::new(v[0], v[1], 0.0), Vector3::new(0.0, 0.0, v[2])),
            Self::Spatial => (Vector3::new(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5])),
        }
    }

    /// Column `k` of the basebody's motion map: the (linear, angular) motion
    /// of its origin per unit of velocity coordinate `k`.
    pub fn motion_column(self, k: usize) -> (Vector3<f64>, Vector3<f64>) {
        let mut v = [0.0; 6];
        v[k] = 1.0;
        self.motion(&v)
    }

    /// Advances the basebody's coordinates `q` by the velocities `v` held
    /// constant for `dt` (exactly: the orientation turns about the fixed
    /// global axis `ω dt`).
    pub fn integrate(self, q: &[f64], v: &[f64], dt: f64, out: &mut [f64]) {
        match self {
            Self::Planar => {
                for k in 0..3 {
                    out[k] = q[k] + v[k] * dt;
                }
            }
            Self::Spatial => {
                for k in 0..3 {
                    out[k] = q[k] + v[k] * dt;
                }
                let quat = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[4], q[5], q[6]));
                let turned =
                    UnitQuaternion::from_scaled_axis(Vector3::new(v[3], v[4], v[5]) * dt) * quat;
                out[3] = turned.w;
                out[4] = turned.i;
                out[5] = turned.j;
                out[6] = turned.k;
            }
        }
    }

    /// The rate of the basebody's coordinates for its velocities `v`:
    /// `ẋ = v` for a planar basebody; position rate `v` and quaternion rate
    /// `½ (0, ω) ⊗ q` (global `ω`) for a spatial one.
    pub fn coordinate_rate(self, q: &[f64], v: &[f64], out: &mut [f64]) {
        match self {
            Self::Planar => out[..3].copy_from_slice(&v[..3]),
            Self::Spatial => {
                out[..3].copy_from_slice(&v[..3]);
                let rate = Quaternion::new(0.0, v[3], v[4], v[5])
                    * Quaternion::new(q[3], q[4], q[5], q[6])
                    * 0.5;
                out[3..7].copy_from_slice(&[rate.w, rate.i, rate.j, rate.k]);
            }
        }
    }

    /// The coordinates of the basebody at rest at the origin, unrotated.
    pub fn origin_coordinates(self) -> &'static [f64] {
        match self {
            Self::Planar => &[0.0, 0.0, 0.0],
            Self::Spatial => &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        }
    }
}
