//! The planar special case of the outward recursions, for speed.
//!
//! A planar tree ([`KinematicTree::is_planar`]) moves in the X-Y plane:
//! orientations are angles, positions and velocities 2-vectors, angular
//! velocities scalars. [`PlanarTree`] holds its geometry in the plane and
//! runs Eqs. (28)-(30) with a fraction of the 3-D work (no rotation
//! matrices, one `sin_cos` per revolute joint and one for the basebody).
//! Property tests check it against the 3-D recursions of
//! [`KinematicTree`] on random planar trees.
//!
//! In planar terms, for body `i` on joint `i` from parent `p`:
//!
//! ```text
//! θ_i = θ_p + (1 - ε) σ_i q_i                  (σ_i = ±1: the revolute axis is ±Z)
//! r_i = r_p + A(θ_p) (s_i + ε u_i q_i),   U_i = A(θ_p) u_i
//! ω_i = ω_p + (1 - ε) σ_i q̇_i
//! V_i = V_p + ω_p e_z × r_{p,i} + ε U_i q̇_i
//! c_i = -ω_p² r_{p,i} + 2 ε ω_p e_z × U_i q̇_i   (the origin's velocity-product acceleration)
//! ```

use nalgebra::{DMatrix, Matrix3, Vector2, Vector3};

use crate::{Basebody, CartesianLayout, JointKind, KinematicTree};

/// `e_z × v`.
#[inline]
pub fn perp(v: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

/// The z component of `a × b`.
#[inline]
pub fn cross(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `A(θ) v` with `(cos θ, sin θ)` given.
#[inline]
pub fn rotate(cos: f64, sin: f64, v: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(cos * v.x - sin * v.y, sin * v.x + cos * v.y)
}

/// A vector of a planar body's frame in global components: the frame is
/// the body's reference orientation `W_ref` turned by its planar angle,
/// `A(θ) W_ref` (`cos θ`, `sin θ` given).
#[inline]
pub fn to_global(cos: f64, sin: f64, reference: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    let u = reference * v;
    Vector3::new(cos * u.x - sin * u.y, sin * u.x + cos * u.y, u.z)
}

/// The inverse of [`to_global`]: a global vector in the body's frame.
#[inline]
pub fn to_body(cos: f64, sin: f64, reference: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    let u = Vector3::new(cos * v.x + sin * v.y, -sin * v.x + cos * v.y, v.z);
    reference.tr_mul(&u)
}

/// A planar kinematic tree: each body's joint in the plane, in its
/// parent's reference axes (the model's axes, every body having angle 0 at
/// the reference configuration).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarTree {
    /// Body by body (the basebody first), everything an update reads of it.
    links: Vec<PlanarLink>,
}

/// The geometry of one body of a planar tree and of its joint.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PlanarLink {
    parent: usize,
    kind: JointKind,
    /// +1 or -1: the revolute axis along +Z or -Z.
    sign: f64,
    /// `s_i`: the joint origin from the parent's origin.
    attachment: Vector2<f64>,
    /// `u_i`: the translational axis (unit).
    axis: Vector2<f64>,
    /// `ρ_i`: the mass centre from the body's origin.
    mass_centre: Vector2<f64>,
    /// `ρ_i = 0`: the offset stays zero and is never rotated.
    centred: bool,
}

/// Pose and motion of one body of a planar tree.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanarBody {
    /// `θ_i`, from the body's reference orientation.
    pub angle: f64,
    /// `cos θ_i`.
    pub cos: f64,
    /// `sin θ_i`.
    pub sin: f64,
    /// `r_i`.
    pub origin: Vector2<f64>,
    /// `U_i` (translational joints; zero otherwise).
    pub axis: Vector2<f64>,
    /// `r_{p,i}`.
    pub from_parent: Vector2<f64>,
    /// `A(θ_i) ρ_i`: from the origin to the mass centre.
    pub mass_centre_offset: Vector2<f64>,
    /// `ω_i`.
    pub omega: f64,
    /// `V_i`.
    pub velocity: Vector2<f64>,
    /// The origin's velocity-product acceleration `c_i` (relative to the
    /// parent's motion).
    pub bias: Vector2<f64>,
    /// `q̇_i`.
    pub joint_rate: f64,
}

impl PlanarBody {
    /// The mass centre.
    #[inline]
    pub fn mass_centre(&self) -> Vector2<f64> {
        self.origin + self.mass_centre_offset
    }

    /// The mass centre's velocity.
    #[inline]
    pub fn mass_centre_velocity(&self) -> Vector2<f64> {
        self.velocity + perp(&self.mass_centre_offset) * self.omega
    }
}

impl PlanarTree {
    /// The planar form of `tree`, or `None` when it is not planar.
    pub fn new(tree: &KinematicTree) -> Option<Self> {
        if !tree.is_planar() {
            return None;
        }
        let frames = tree.reference_frames();
        let planar = |v: Vector3<f64>| Vector2::new(v.x, v.y);
        let links = (0..tree.len())
            .map(|i| {
                let f = &frames[i];
                let mass_centre = planar(f.rotation * tree.mass_centre(i));
                let mut link = PlanarLink {
                    parent: 0,
                    kind: JointKind::Revolute,
                    sign: 1.0,
                    attachment: Vector2::zeros(),
                    axis: Vector2::zeros(),
                    mass_centre,
                    centred: mass_centre == Vector2::zeros(),
                };
                if let Some(p) = tree.topology().parent(i) {
                    link.parent = p;
                    link.kind = tree.joint(i).kind;
                    link.attachment = planar(f.origin - frames[p].origin);
                    let z = f.z_axis();
                    match link.kind {
                        JointKind::Revolute => link.sign = z.z.signum(),
                        JointKind::Translational => link.axis = planar(z),
                    }
                }
                link
            })
            .collect();
        Some(Self { links })
    }

    /// The number of bodies.
    pub fn len(&self) -> usize {
        self.links.len()
    }

    /// Always false: a tree has at least its basebody.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The parent of body `i` (`i >= 1`).
    #[inline]
    pub fn parent(&self, i: usize) -> usize {
        self.links[i].parent
    }

    /// The joint kind of body `i` (`i >= 1`).
    #[inline]
    pub fn kind(&self, i: usize) -> JointKind {
        self.links[i].kind
    }

    /// Whether body `i`'s mass centre is its origin (`ρ_i = 0`, so its
    /// [`PlanarBody::mass_centre_offset`] is exactly zero).
    #[inline]
    pub fn is_centred(&self, i: usize) -> bool {
        self.links[i].centred
    }

    /// `σ_i`: +1 when the revolute axis of body `i` is +Z, -1 when it is -Z.
    #[inline]
    pub fn sign(&self, i: usize) -> f64 {
        self.links[i].sign
    }

    /// Poses, velocities and velocity-product accelerations of every body
    /// from `q = [x_B, y_B, θ_B, q_1, ...]` and `q̇` (Eqs. 28-30 in the plane):
    /// [`update_basebody`](Self::update_basebody), then each body from its
    /// parent's motion, outward.
    #[inline]
    pub fn update(&self, state: &mut [PlanarBody], q: &[f64], v: &[f64]) {
        self.update_basebody(&mut state[0], q, v);
        // Body i's joint variable is q[2 + i]: an index loop, which compiles
        // to less bookkeeping than the iterator chain.
        for i in 1..self.links.len().min(state.len()) {
            let (head, tail) = state.split_at_mut(i);
            let link = &self.links[i];
            link.update(&head[link.parent], q[2 + i], v[2 + i], &mut tail[0]);
        }
    }

    /// The basebody's pose and motion from `q`, `q̇` (its three coordinates first).
    #[inline]
    pub fn update_basebody(&self, b: &mut PlanarBody, q: &[f64], v: &[f64]) {
        let (sin, cos) = crate::angle::sin_cos(q[2]);
        *b = PlanarBody {
            angle: q[2],
            cos,
            sin,
            origin: Vector2::new(q[0], q[1]),
            axis: Vector2::zeros(),
            from_parent: Vector2::zeros(),
            mass_centre_offset: self.links[0].mass_centre_offset(cos, sin),
            omega: v[2],
            velocity: Vector2::new(v[0], v[1]),
            bias: Vector2::zeros(),
            joint_rate: 0.0,
        };
    }

    /// The column of `T` for joint `j` in row block `i` (mass centre of
    /// body `i`, `j` on its path): `(U_j, 0)` or `σ_j (e_z × (c_i - r_j), 1)`.
    #[inline]
    pub fn joint_column(&self, state: &[PlanarBody], i: usize, j: usize) -> Vector3<f64> {
        let link = &self.links[j];
        match link.kind {
            JointKind::Translational => Vector3::new(state[j].axis.x, state[j].axis.y, 0.0),
            JointKind::Revolute => {
                let arm = perp(&(state[i].mass_centre() - state[j].origin)) * link.sign;
                Vector3::new(arm.x, arm.y, link.sign)
            }
        }
    }

    /// The column of `T` for basebody coordinate `k` (x, y, θ) in row block `i`.
    #[inline]
    pub fn base_column(&self, state: &[PlanarBody], i: usize, k: usize) -> Vector3<f64> {
        match k {
            0 => Vector3::new(1.0, 0.0, 0.0),
            1 => Vector3::new(0.0, 1.0, 0.0),
            _ => {
                let arm = perp(&(state[i].mass_centre() - state[0].origin));
                Vector3::new(arm.x, arm.y, 1.0)
            }
        }
    }

    /// The dense `T` (3 rows per body), as [`KinematicTree::velocity_transform`]
    /// with [`CartesianLayout::Planar`].
    pub fn velocity_transform(&self, state: &[PlanarBody], t: &mut DMatrix<f64>) {
        t.fill(0.0);
        for i in 0..self.len() {
            for k in 0..3 {
                t.fixed_view_mut::<3, 1>(3 * i, k).copy_from(&self.base_column(state, i, k));
            }
            let mut j = i;
            while j != 0 {
                t.fixed_view_mut::<3, 1>(3 * i, 2 + j).copy_from(&self.joint_column(state, i, j));
                j = self.links[j].parent;
            }
        }
    }

    /// Each body's Cartesian acceleration at zero generalized acceleration:
    /// `Ṫ q̇` of Eq. (11) per body, `(ẍ_c, ÿ_c, θ̈)` of its mass centre.
    pub fn velocity_product_accelerations(&self, state: &[PlanarBody], out: &mut [Vector3<f64>]) {
        // Origins first (linear part; angular accelerations stay zero in the plane).
        out[0] = Vector3::zeros();
        for i in 1..self.len() {
            let p = out[self.links[i].parent];
            let b = &state[i];
            out[i] = Vector3::new(p.x + b.bias.x, p.y + b.bias.y, 0.0);
        }
        for (a, b) in out.iter_mut().zip(state) {
            let centripetal = -b.mass_centre_offset * (b.omega * b.omega);
            a.x += centripetal.x;
            a.y += centripetal.y;
        }
    }

    /// The layout these quantities are in.
    pub fn layout(&self) -> CartesianLayout {
        CartesianLayout::Planar
    }

    /// The basebody kind (always planar).
    pub fn basebody(&self) -> Basebody {
        Basebody::Planar
    }
}

impl PlanarLink {
    /// `A(θ) ρ`: no rotation of a zero offset.
    #[inline]
    fn mass_centre_offset(&self, cos: f64, sin: f64) -> Vector2<f64> {
        if self.centred { Vector2::zeros() } else { rotate(cos, sin, &self.mass_centre) }
    }

    /// The body's pose, motion and velocity-product acceleration from its
    /// parent's `p` and its joint variable `q` and rate `qd`.
    #[inline]
    fn update(&self, p: &PlanarBody, q: f64, qd: f64, b: &mut PlanarBody) {
        b.joint_rate = qd;
        match self.kind {
            JointKind::Revolute => {
                b.axis = Vector2::zeros();
                b.from_parent = rotate(p.cos, p.sin, &self.attachment);
                b.angle = p.angle + self.sign * q;
                (b.sin, b.cos) = crate::angle::sin_cos(b.angle);
                b.omega = p.omega + self.sign * qd;
                b.velocity = p.velocity + perp(&b.from_parent) * p.omega;
                b.bias = -b.from_parent * (p.omega * p.omega);
            }
            JointKind::Translational => {
                b.axis = rotate(p.cos, p.sin, &self.axis);
                b.from_parent = rotate(p.cos, p.sin, &self.attachment) + b.axis * q;
                (b.angle, b.cos, b.sin) = (p.angle, p.cos, p.sin);
                b.omega = p.omega;
                b.velocity = p.velocity + perp(&b.from_parent) * p.omega + b.axis * qd;
                b.bias =
                    -b.from_parent * (p.omega * p.omega) + perp(&b.axis) * (2.0 * p.omega * qd);
            }
        }
        b.origin = p.origin + b.from_parent;
        b.mass_centre_offset = self.mass_centre_offset(b.cos, b.sin);
    }
}
