//! The velocity transformation matrix `T` and the vector `Ṫ q̇` (the
//! paper's Eqs. 10-13 and 25-27).

use nalgebra::{DMatrix, Vector3};

use crate::{BodyAcceleration, JointKind, KinematicState, KinematicTree};

/// How the Cartesian velocities `Q̇` of the bodies are laid out.
///
/// Each body contributes the velocity of its mass centre and its angular
/// velocity, in global components and in body order (Eq. 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CartesianLayout {
    /// Three rows per body: `ẋ, ẏ, θ̇` (the paper's planar vehicle, Eq. 9).
    /// Only meaningful for a tree whose motion stays in the X-Y plane
    /// ([`KinematicTree::is_planar`]).
    Planar,
    /// Six rows per body: the mass centre's velocity, then the angular velocity.
    Spatial,
}

impl CartesianLayout {
    /// Rows per body.
    pub const fn rows_per_body(self) -> usize {
        match self {
            Self::Planar => 3,
            Self::Spatial => 6,
        }
    }

    /// Writes one body's (linear, angular) vector pair into its rows.
    pub fn write(self, linear: &Vector3<f64>, angular: &Vector3<f64>, out: &mut [f64]) {
        match self {
            Self::Planar => {
                out[0] = linear.x;
                out[1] = linear.y;
                out[2] = angular.z;
            }
            Self::Spatial => {
                out[..3].copy_from_slice(linear.as_slice());
                out[3..6].copy_from_slice(angular.as_slice());
            }
        }
    }
}

impl KinematicTree {
    /// The layout that fits this tree: [`CartesianLayout::Planar`] when its
    /// motion stays in the X-Y plane, [`CartesianLayout::Spatial`] otherwise.
    pub fn cartesian_layout(&self) -> CartesianLayout {
        if self.is_planar() { CartesianLayout::Planar } else { CartesianLayout::Spatial }
    }

    /// The number of Cartesian coordinates in `layout`.
    pub fn cartesian_len(&self, layout: CartesianLayout) -> usize {
        layout.rows_per_body() * self.len()
    }

    /// The velocity transformation matrix `T(q)` of Eq. (10), `Q̇ = T q̇`,
    /// after [`update_positions`](Self::update_positions).
    ///
    /// Row block `i` (body `i`) has non-zero columns only for the basebody and
    /// for the joints on the path to body `i`: the pattern of the path matrix
    /// π (Eq. 8). The column of joint `j` in row block `i` is (Eq. 23)
    ///
    /// ```text
    /// [ (1 - ε_j) U_j × (c_i - r_j) + ε_j U_j ]
    /// [ (1 - ε_j) U_j                         ]
    /// ```
    ///
    /// with `c_i` body `i`'s mass centre; for the paper's vehicle this is the
    /// 9×5 matrix of Eq. (12).
    ///
    /// # Panics
    /// If `t` is not [`cartesian_len`](Self::cartesian_len) × [`nv`](Self::nv).
    pub fn velocity_transform(
        &self,
        state: &KinematicState,
        layout: CartesianLayout,
        t: &mut DMatrix<f64>,
    ) {
        let rows = layout.rows_per_body();
        assert_eq!(t.shape(), (self.cartesian_len(layout), self.nv()), "shape of T");
        t.fill(0.0);
        let base = self.basebody();
        let mut column = [0.0; 6];
        for i in 0..self.len() {
            for k in 0..base.nv() {
                let (lin, ang) = self.basebody_column(state, i, k);
                layout.write(&lin, &ang, &mut column);
                t.view_mut((rows * i, k), (rows, 1)).copy_from_slice(&column[..rows]);
            }
            for j in self.topology().path_to_basebody(i).take_while(|&j| j != 0) {
                let (lin, ang) = self.joint_column(state, i, j);
                layout.write(&lin, &ang, &mut column);
                t.view_mut((rows * i, self.v_index(j)), (rows, 1)).copy_from_slice(&column[..rows]);
            }
        }
    }

    /// The column of `T` (Eq. 10) of the basebody's velocity `k` in row
    /// block `i`: the motion `(V, ω)` of body `i`'s mass centre `c_i` per
    /// unit of it, `(V_k + ω_k × (c_i - r_B), ω_k)`.
    #[inline]
    pub fn basebody_column(
        &self,
        state: &KinematicState,
        i: usize,
        k: usize,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let b0 = state.body(0);
        let (lin, ang) = self.basebody().motion_column(&b0.rotation, k);
        (lin + ang.cross(&(state.body(i).mass_centre() - b0.origin)), ang)
    }

    /// The column of `T` of joint `j` in row block `i` (Eq. 23), body `j`
    /// on the path from body `i` to the basebody:
    /// `((1 - ε) U_j × (c_i - r_j) + ε U_j, (1 - ε) U_j)`.
    #[inline]
    pub fn joint_column(
        &self,
        state: &KinematicState,
        i: usize,
        j: usize,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let bj = state.body(j);
        match self.joint(j).kind {
            JointKind::Revolute => {
                (bj.axis.cross(&(state.body(i).mass_centre() - bj.origin)), bj.axis)
            }
            JointKind::Translational => (bj.axis, Vector3::zeros()),
        }
    }

    /// The vector `Ṫ q̇` of Eq. (11): the Cartesian accelerations when every
    /// generalized acceleration is zero, after [`update`](Self::update).
    /// With it, `Q̈ = T q̈ + Ṫ q̇`.
    ///
    /// `scratch` holds one [`BodyAcceleration`] per body.
    ///
    /// # Panics
    /// If `out` or `scratch` has the wrong length.
    pub fn velocity_product_acceleration(
        &self,
        state: &KinematicState,
        layout: CartesianLayout,
        scratch: &mut [BodyAcceleration],
        out: &mut [f64],
    ) {
        self.outward_accelerations(state, None, scratch);
        self.write_mass_centre_accelerations(state, layout, scratch, out);
    }

    /// The Cartesian velocities `Q̇` of Eq. (9) from the outward recursion,
    /// after [`update`](Self::update): each body's mass-centre velocity and
    /// angular velocity in `layout`.
    ///
    /// # Panics
    /// If `out` has the wrong length.
    pub fn cartesian_velocities(
        &self,
        state: &KinematicState,
        layout: CartesianLayout,
        out: &mut [f64],
    ) {
        let rows = layout.rows_per_body();
        assert_eq!(out.len(), self.cartesian_len(layout), "Cartesian velocities");
        for (b, chunk) in state.bodies().iter().zip(out.chunks_exact_mut(rows)) {
            layout.write(&b.mass_centre_velocity(), &b.angular_velocity, chunk);
        }
    }

    /// The Cartesian accelerations `Q̈` (mass centres, Eq. 31, and angular) of
    /// the body accelerations `acc` from [`accelerations`](Self::accelerations).
    ///
    /// # Panics
    /// If `acc` or `out` has the wrong length.
    pub fn write_mass_centre_accelerations(
        &self,
        state: &KinematicState,
        layout: CartesianLayout,
        acc: &[BodyAcceleration],
        out: &mut [f64],
    ) {
        let rows = layout.rows_per_body();
        assert_eq!(out.len(), self.cartesian_len(layout), "Cartesian accelerations");
        assert_eq!(acc.len(), self.len(), "one acceleration per body");
        for ((b, a), chunk) in state.bodies().iter().zip(acc).zip(out.chunks_exact_mut(rows)) {
            layout.write(&a.of_mass_centre(b), &a.angular, chunk);
        }
    }
}
