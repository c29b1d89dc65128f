//! The arithmetic the articulated-body passes need, for planar and for
//! spatial motion: one algorithm ([`crate::passes`]), two representations.
//!
//! A *vector* is a motion of a body's origin (linear, angular) or a force
//! about it (force, moment); an *inertia* maps one to the other; an
//! *offset* is the vector `r_{p,i}` from a parent's origin to a child's.

use std::fmt::Debug;
use std::ops::{AddAssign, Mul, SubAssign};

use nalgebra::{Matrix3, Vector2, Vector3};

use crate::spatial::{Inertia, Pair};

/// Motions, forces and inertias about body origins.
pub trait Algebra {
    /// A motion or a force.
    type Vector: Copy + Debug + AddAssign + SubAssign + Mul<f64, Output = Self::Vector>;
    /// An inertia about an origin.
    type Inertia: Copy + Debug;
    /// The vector from a parent's origin to a child's.
    type Offset: Copy + Debug;

    /// The zero vector.
    fn zero() -> Self::Vector;
    /// `aᵀ b` (power of a force along a motion).
    fn dot(a: &Self::Vector, b: &Self::Vector) -> f64;
    /// `I x`.
    fn apply(inertia: &Self::Inertia, x: &Self::Vector) -> Self::Vector;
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
/// inertias, 2-D offsets.
#[derive(Debug, Clone, Copy)]
pub struct Planar;

impl Planar {
    /// The rigid body of mass `m`, moment of inertia `j` about its mass
    /// centre, mass centre `rho` from the origin:
    /// `[m 0 -m ρ_y; 0 m m ρ_x; -m ρ_y m ρ_x j + m |ρ|²]`.
    #[inline]
    pub fn rigid(m: f64, j: f64, rho: &Vector2<f64>) -> Matrix3<f64> {
        let (a, b) = (-m * rho.y, m * rho.x);
        Matrix3::new(m, 0.0, a, 0.0, m, b, a, b, j + m * rho.norm_squared())
    }
}

impl Algebra for Planar {
    type Vector = Vector3<f64>;
    type Inertia = Matrix3<f64>;
    type Offset = Vector2<f64>;

    #[inline]
    fn zero() -> Vector3<f64> {
        Vector3::zeros()
    }
    #[inline]
    fn dot(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        a.dot(b)
    }
    #[inline]
    fn apply(inertia: &Matrix3<f64>, x: &Vector3<f64>) -> Vector3<f64> {
        inertia * x
    }
    #[inline]
    fn remove(inertia: &mut Matrix3<f64>, u: &Vector3<f64>, d_inv: f64) {
        *inertia -= (u * d_inv) * u.transpose();
    }
    #[inline]
    fn motion_to_child(a: &Vector3<f64>, r: &Vector2<f64>) -> Vector3<f64> {
        Vector3::new(a.x - a.z * r.y, a.y + a.z * r.x, a.z)
    }
    #[inline]
    fn force_to_parent(f: &Vector3<f64>, r: &Vector2<f64>) -> Vector3<f64> {
        Vector3::new(f.x, f.y, f.z + r.x * f.y - r.y * f.x)
    }
    /// With `X = [1 0 -r_y; 0 1 r_x; 0 0 1]` and `I = [a b c; b d e; c e f]`:
    /// the 2 × 2 block is unchanged, `c' = c - a r_y + b r_x`,
    /// `e' = e - b r_y + d r_x`, `f' = f - r_y (c + c') + r_x (e + e')`.
    #[inline]
    fn add_shifted(parent: &mut Matrix3<f64>, child: &Matrix3<f64>, r: &Vector2<f64>) {
        let (a, b, d) = (child[(0, 0)], child[(0, 1)], child[(1, 1)]);
        let (c, e, f) = (child[(0, 2)], child[(1, 2)], child[(2, 2)]);
        let c2 = c - a * r.y + b * r.x;
        let e2 = e - b * r.y + d * r.x;
        let f2 = f - r.y * (c + c2) + r.x * (e + e2);
        *parent += Matrix3::new(a, b, c2, b, d, e2, c2, e2, f2);
    }
}

/// Spatial motion: [`Pair`]s and block [`Inertia`]s in 3-D.
#[derive(Debug, Clone, Copy)]
pub struct Spatial;

impl Algebra for Spatial {
    type Vector = Pair;
    type Inertia = Inertia;
    type Offset = Vector3<f64>;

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
