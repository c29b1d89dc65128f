//! The arithmetic the articulated-body passes need, for planar and for
//! spatial motion: one algorithm ([`crate::passes`]), two representations.
//!
//! A *vector* is a motion of a body's origin (linear, angular) or a force
//! about it (force, moment); an *inertia* maps one to the other; an
//! *offset* is the vector `r_{p,i}` from a parent's origin to a child's; a
//! *motion* is a joint's `S_i` (its motion per unit rate) in whatever form
//! makes `I S`, `Sᵀ f` cheapest: a planar joint's `S` has one or two
//! nonzero components, and the passes never multiply by the zeros.

use std::fmt::Debug;
use std::ops::{AddAssign, Mul, SubAssign};

use nalgebra::{Vector2, Vector3};

use crate::spatial::{Inertia, Pair};

/// Motions, forces and inertias about body origins.
pub trait Algebra {
    /// A motion or a force.
    type Vector: Copy + Debug + AddAssign + SubAssign + Mul<f64, Output = Self::Vector>;
    /// An inertia about an origin.
    type Inertia: Copy + Debug;
    /// The vector from a parent's origin to a child's.
    type Offset: Copy + Debug;
    /// A joint's motion per unit rate, `S_i`.
    type Motion: Copy + Debug;

    /// The zero vector.
    fn zero() -> Self::Vector;
    /// `aᵀ b` (power of a force along a motion).
    fn dot(a: &Self::Vector, b: &Self::Vector) -> f64;
    /// `I x`.
    fn apply(inertia: &Self::Inertia, x: &Self::Vector) -> Self::Vector;
    /// `I S`.
    fn apply_motion(inertia: &Self::Inertia, s: &Self::Motion) -> Self::Vector;
    /// `Sᵀ f` (a force's component along a joint's freedom).
    fn power(s: &Self::Motion, f: &Self::Vector) -> f64;
    /// `I c` for a joint's velocity product `c` (an algebra whose velocity
    /// products have structural zeros skips them).
    #[inline]
    fn apply_product(inertia: &Self::Inertia, c: &Self::Vector) -> Self::Vector {
        Self::apply(inertia, c)
    }
    /// `a += c` for a joint's velocity product `c`.
    #[inline]
    fn add_product(a: &mut Self::Vector, c: &Self::Vector) {
        *a += *c;
    }
    /// `S q̇`.
    fn along(s: &Self::Motion, rate: f64) -> Self::Vector;
    /// `I ← I - u uᵀ / d`.
    fn remove(inertia: &mut Self::Inertia, u: &Self::Vector, d_inv: f64);
    /// `X a`: the parent's origin motion seen at the child's origin `r` away.
    fn motion_to_child(a: &Self::Vector, r: &Self::Offset) -> Self::Vector;
    /// `Xᵀ f`: a force about the child's origin taken about the parent's.
    fn force_to_parent(f: &Self::Vector, r: &Self::Offset) -> Self::Vector;
    /// `parent ← parent + Xᵀ child X`.
    fn add_shifted(parent: &mut Self::Inertia, child: &Self::Inertia, r: &Self::Offset);
}

/// Planar motion: vectors `(v_x, v_y, ω)` / `(f_x, f_y, n)`, symmetric 3 × 3
/// inertias stored as their six distinct entries ([`PlanarInertia`]), 2-D
/// offsets, and joint motions by kind ([`PlanarMotion`]).
#[derive(Debug, Clone, Copy)]
pub struct Planar;

/// A planar inertia about a body's origin, rows and columns `(x, y, θ)`:
///
/// ```text
/// [xx xy xz]
/// [xy yy yz]
/// [xz yz zz]
/// ```
///
/// (`xz`, `yz` couple the linear and the angular motion about Z).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanarInertia {
    /// Force along x per acceleration along x.
    pub xx: f64,
    /// Force along x per acceleration along y (and along y per x).
    pub xy: f64,
    /// Force along x per angular acceleration (and moment per x).
    pub xz: f64,
    /// Force along y per acceleration along y.
    pub yy: f64,
    /// Force along y per angular acceleration (and moment per y).
    pub yz: f64,
    /// Moment per angular acceleration.
    pub zz: f64,
}

impl PlanarInertia {
    /// The rigid body of mass `m` and moment of inertia `j` about its
    /// origin, which is its mass centre: `diag(m, m, j)`.
    #[inline]
    pub fn centred(m: f64, j: f64) -> Self {
        Self { xx: m, xy: 0.0, xz: 0.0, yy: m, yz: 0.0, zz: j }
    }

    /// The rigid body of mass `m`, moment of inertia `j` about its mass
    /// centre, mass centre `rho` from the origin:
    /// `[m 0 -m ρ_y; 0 m m ρ_x; -m ρ_y m ρ_x j + m |ρ|²]`.
    #[inline]
    pub fn rigid(m: f64, j: f64, rho: &Vector2<f64>) -> Self {
        Self {
            xx: m,
            xy: 0.0,
            xz: -m * rho.y,
            yy: m,
            yz: m * rho.x,
            zz: j + m * rho.norm_squared(),
        }
    }
}

/// A planar joint's motion per unit rate `S_i`: a slide along the unit
/// axis `U_i` (`S = (U_x, U_y, 0)`) or a turn about ±Z (`S = (0, 0, σ)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanarMotion {
    /// A translational joint along this axis (global components).
    Slide(Vector2<f64>),
    /// A revolute joint about `σ Z`, `σ = ±1`.
    Turn(f64),
}

impl Algebra for Planar {
    type Vector = Vector3<f64>;
    type Inertia = PlanarInertia;
    type Offset = Vector2<f64>;
    type Motion = PlanarMotion;

    #[inline]
    fn zero() -> Vector3<f64> {
        Vector3::zeros()
    }
    #[inline]
    fn dot(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        a.dot(b)
    }
    #[inline]
    fn apply(i: &PlanarInertia, x: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            i.xx * x.x + i.xy * x.y + i.xz * x.z,
            i.xy * x.x + i.yy * x.y + i.yz * x.z,
            i.xz * x.x + i.yz * x.y + i.zz * x.z,
        )
    }
    /// A planar joint's velocity product `c_i` has no angular part
    /// (`PlanarJoints::joint` builds it so), so its third column of `I` is
    /// not multiplied by the zero.
    #[inline]
    fn apply_product(i: &PlanarInertia, c: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(i.xx * c.x + i.xy * c.y, i.xy * c.x + i.yy * c.y, i.xz * c.x + i.yz * c.y)
    }
    #[inline]
    fn add_product(a: &mut Vector3<f64>, c: &Vector3<f64>) {
        a.x += c.x;
        a.y += c.y;
    }
    #[inline]
    fn apply_motion(i: &PlanarInertia, s: &PlanarMotion) -> Vector3<f64> {
        match *s {
            PlanarMotion::Slide(u) => Vector3::new(
                i.xx * u.x + i.xy * u.y,
                i.xy * u.x + i.yy * u.y,
                i.xz * u.x + i.yz * u.y,
            ),
            PlanarMotion::Turn(sign) => Vector3::new(i.xz, i.yz, i.zz) * sign,
        }
    }
    #[inline]
    fn power(s: &PlanarMotion, f: &Vector3<f64>) -> f64 {
        match *s {
            PlanarMotion::Slide(u) => u.x * f.x + u.y * f.y,
            PlanarMotion::Turn(sign) => sign * f.z,
        }
    }
    #[inline]
    fn along(s: &PlanarMotion, rate: f64) -> Vector3<f64> {
        match *s {
            PlanarMotion::Slide(u) => Vector3::new(u.x * rate, u.y * rate, 0.0),
            PlanarMotion::Turn(sign) => Vector3::new(0.0, 0.0, sign * rate),
        }
    }
    #[inline]
    fn remove(i: &mut PlanarInertia, u: &Vector3<f64>, d_inv: f64) {
        let w = u * d_inv;
        i.xx -= w.x * u.x;
        i.xy -= w.x * u.y;
        i.xz -= w.x * u.z;
        i.yy -= w.y * u.y;
        i.yz -= w.y * u.z;
        i.zz -= w.z * u.z;
    }
    #[inline]
    fn motion_to_child(a: &Vector3<f64>, r: &Vector2<f64>) -> Vector3<f64> {
        Vector3::new(a.x - a.z * r.y, a.y + a.z * r.x, a.z)
    }
    #[inline]
    fn force_to_parent(f: &Vector3<f64>, r: &Vector2<f64>) -> Vector3<f64> {
        Vector3::new(f.x, f.y, f.z + r.x * f.y - r.y * f.x)
    }
    /// With `X = [1 0 -r_y; 0 1 r_x; 0 0 1]`: the linear block is
    /// unchanged, `xz' = xz - xx r_y + xy r_x`, `yz' = yz - xy r_y + yy r_x`,
    /// `zz' = zz - r_y (xz + xz') + r_x (yz + yz')`.
    #[inline]
    fn add_shifted(parent: &mut PlanarInertia, c: &PlanarInertia, r: &Vector2<f64>) {
        let xz = c.xz - c.xx * r.y + c.xy * r.x;
        let yz = c.yz - c.xy * r.y + c.yy * r.x;
        parent.xx += c.xx;
        parent.xy += c.xy;
        parent.yy += c.yy;
        parent.xz += xz;
        parent.yz += yz;
        parent.zz += c.zz - r.y * (c.xz + xz) + r.x * (c.yz + yz);
    }
}

/// Spatial motion: [`Pair`]s and block [`Inertia`]s in 3-D.
#[derive(Debug, Clone, Copy)]
pub struct Spatial;

impl Algebra for Spatial {
    type Vector = Pair;
    type Inertia = Inertia;
    type Offset = Vector3<f64>;
    type Motion = Pair;

    #[inline]
    fn zero() -> Pair {
        Pair::zero()
    }
    #[inline]
    fn dot(a: &Pair, b: &Pair) -> f64 {
        a.dot(b)
    }
    #[inline]
    fn apply(inertia: &Inertia, x: &Pair) -> Pair {
        inertia.apply(x)
    }
    #[inline]
    fn apply_motion(inertia: &Inertia, s: &Pair) -> Pair {
        inertia.apply(s)
    }
    #[inline]
    fn power(s: &Pair, f: &Pair) -> f64 {
        s.dot(f)
    }
    #[inline]
    fn along(s: &Pair, rate: f64) -> Pair {
        *s * rate
    }
    #[inline]
    fn remove(inertia: &mut Inertia, u: &Pair, d_inv: f64) {
        inertia.remove(u, d_inv);
    }
    #[inline]
    fn motion_to_child(a: &Pair, r: &Vector3<f64>) -> Pair {
        Pair { linear: a.linear + a.angular.cross(r), angular: a.angular }
    }
    #[inline]
    fn force_to_parent(f: &Pair, r: &Vector3<f64>) -> Pair {
        f.force_to_parent(r)
    }
    #[inline]
    fn add_shifted(parent: &mut Inertia, child: &Inertia, r: &Vector3<f64>) {
        parent.add_shifted(child, r);
    }
}
