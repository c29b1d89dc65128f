//! The moving basebody: how its generalized coordinates give its pose and motion.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use crate::euler;
use crate::joint::rot_z;

/// How the basebody moves, and how its part of the generalized coordinates
/// reads.
///
/// The basebody's frame has its origin at the basebody's mass centre (the
/// Cartesian convention the paper keeps for the basebody, section 3.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Basebody {
    /// Motion in the global X-Y plane: `q = [x, y, θ]`, `q̇ = [ẋ, ẏ, θ̇]`,
    /// θ about +Z. The paper's vehicle (Eq. 3).
    Planar,
    /// Free motion in space (`shared/spec/full-vehicle.md`): positions
    /// `q = [x, y, z, e0, e1, e2, e3]` (the origin, and the Euler parameters
    /// `e` of the body frame, scalar first), velocities
    /// `[ẋ, ẏ, ż, ω_x, ω_y, ω_z]`: the origin's velocity in *global*
    /// components and the angular velocity `ω` in *body* axes, with
    /// `ė = ½ e ⊗ (0, ω)`. Seven positions, six velocities.
    ///
    /// The rotation is that of the unit quaternion `e / |e|`, so a state
    /// whose `e` has drifted from unit length between renormalizations
    /// still has an orthonormal frame.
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
            Self::Spatial => (euler::rotation(&q[3..7]), Vector3::new(q[0], q[1], q[2])),
        }
    }

    /// Linear velocity `V_B` of the origin and angular velocity `ω_B`, both
    /// in global components, from the basebody's velocities `v`, with `W_B`
    /// the basebody's orientation (a spatial basebody's `ω` is in its own
    /// axes: `ω_B = W_B ω`).
    ///
    /// The same map takes the rates `v̇` to the accelerations `V̇_B`, `ω̇_B`:
    /// `d(W_B ω)/dt = W_B (ω × ω) + W_B ω̇ = W_B ω̇`.
    #[inline]
    pub fn motion(self, rotation: &Matrix3<f64>, v: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Self::Planar => (Vector3::new(v[0], v[1], 0.0), Vector3::new(0.0, 0.0, v[2])),
            Self::Spatial => {
                (Vector3::new(v[0], v[1], v[2]), rotation * Vector3::new(v[3], v[4], v[5]))
            }
        }
    }

    /// Column `k` of the basebody's motion map at orientation `rotation`:
    /// the (linear, angular) motion of its origin, global components, per
    /// unit of velocity coordinate `k`.
    pub fn motion_column(self, rotation: &Matrix3<f64>, k: usize) -> (Vector3<f64>, Vector3<f64>) {
        let mut v = [0.0; 6];
        v[k] = 1.0;
        self.motion(rotation, &v)
    }

    /// Advances the basebody's coordinates `q` by the velocities `v` held
    /// constant for `dt`, exactly: the origin moves by `v dt` and the frame
    /// turns about its own axis `ω dt`, `e ← e ⊗ exp(½ (0, ω dt))`.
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
                let e = Quaternion::new(q[3], q[4], q[5], q[6]);
                let turn = UnitQuaternion::from_scaled_axis(Vector3::new(v[3], v[4], v[5]) * dt);
                let turned = e * turn.into_inner();
                out[3..7].copy_from_slice(&[turned.w, turned.i, turned.j, turned.k]);
            }
        }
    }

    /// The rate of the basebody's coordinates for its velocities `v`:
    /// `ẋ = v` for a planar basebody; position rate `v` and
    /// `ė = ½ e ⊗ (0, ω)` (body-axes `ω`) for a spatial one.
    #[inline]
    pub fn coordinate_rate(self, q: &[f64], v: &[f64], out: &mut [f64]) {
        match self {
            Self::Planar => out[..3].copy_from_slice(&v[..3]),
            Self::Spatial => {
                out[..3].copy_from_slice(&v[..3]);
                let rate = euler::rate(&[q[3], q[4], q[5], q[6]], &[v[3], v[4], v[5]]);
                out[3..7].copy_from_slice(&rate);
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

    /// Divides a spatial basebody's Euler parameters (`q[3..7]`) by their
    /// norm, as the run does after each step (nothing for a planar one).
    #[inline]
    pub fn normalize(self, q: &mut [f64]) {
        if self == Self::Spatial {
            let e = &mut q[3..7];
            let norm = e.iter().map(|x| x * x).sum::<f64>().sqrt();
            e.iter_mut().for_each(|x| *x /= norm);
        }
    }
}
