//! Kinematics in the basebody's axes: the tree relative to its basebody.
//!
//! The outward recursions are instantaneous, so they hold in any
//! orthonormal basis. In the basebody's own axes the tree is one whose
//! basebody sits at the origin, unrotated, moving at its velocity in those
//! axes; what the world adds is the basebody's pose ([`BasebodyFrame`]),
//! needed only where the world acts (gravity, the road) and to turn the
//! basebody's acceleration back to global components.

use nalgebra::{Matrix3, Vector3};

use crate::{KinematicState, KinematicTree};

/// The basebody's pose in the world and its motion in its own axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasebodyFrame {
    /// `W_B`: the basebody's axes in global components.
    pub rotation: Matrix3<f64>,
    /// `r_B`: its origin.
    pub origin: Vector3<f64>,
    /// `W_Bᵀ V_B`: its origin's velocity in its own axes.
    pub velocity: Vector3<f64>,
    /// `W_Bᵀ ω_B`: its angular velocity in its own axes.
    pub angular_velocity: Vector3<f64>,
}

impl KinematicTree {
    /// The basebody's frame at positions `q`, velocities `v`.
    #[inline]
    pub fn basebody_frame(&self, q: &[f64], v: &[f64]) -> BasebodyFrame {
        let base = self.basebody();
        let (rotation, origin) = base.pose(&q[..base.nq()]);
        let (linear, angular) = base.motion(&rotation, &v[..base.nv()]);
        BasebodyFrame {
            rotation,
            origin,
            velocity: rotation.tr_mul(&linear),
            angular_velocity: rotation.tr_mul(&angular),
        }
    }

    /// Poses and motions of every body relative to the basebody, in its
    /// axes, into `state`, and the basebody's frame: the outward
    /// recursions from the basebody at the origin, unrotated, moving at
    /// its velocity in its own axes. `scratch` holds those positions and
    /// velocities (length [`nq`](Self::nq) + [`nv`](Self::nv); its
    /// basebody positions are set on the first call).
    ///
    /// # Panics
    /// If a slice has the wrong length.
    pub fn update_in_basebody_axes(
        &self,
        state: &mut KinematicState,
        q: &[f64],
        v: &[f64],
        scratch: &mut [f64],
    ) -> BasebodyFrame {
        let frame = self.basebody_frame(q, v);
        let base = self.basebody();
        let (nqb, nvb) = (base.nq(), base.nv());
        let (local_q, local_v) = scratch.split_at_mut(self.nq());
        local_q[..nqb].copy_from_slice(base.origin_coordinates());
        local_q[nqb..].copy_from_slice(&q[nqb..]);
        let (u, w) = (frame.velocity, frame.angular_velocity);
        match base {
            crate::Basebody::Planar => local_v[..3].copy_from_slice(&[u.x, u.y, w.z]),
            crate::Basebody::Spatial => {
                local_v[..3].copy_from_slice(u.as_slice());
                local_v[3..6].copy_from_slice(w.as_slice());
            }
        }
        local_v[nvb..].copy_from_slice(&v[nvb..]);
        self.update(state, local_q, local_v);
        frame
    }
}
