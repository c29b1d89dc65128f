//! Spatial quantities in absolute components, referred to a body's frame
//! origin: the paper's notation (section 3), where every vector is in global
//! components and forces and moments are taken about the link origins.
//!
//! A motion is the pair (linear velocity or acceleration of the origin,
//! angular velocity or acceleration); a force the pair (force, moment about
//! the origin). Inertias map motions to forces in 3 × 3 blocks,
//!
//! ```text
//! [f]   [M   H] [a]
//! [n] = [Hᵀ  J] [α]
//! ```
//!
//! and move between origins with the shift `X = [1 -r̃; 0 1]` from an origin
//! to another `r` away: motions `a' = a + α × r`, forces `n' = n + r × f`
//! going back (Eq. 34's `r_{k,k+1} × f_{k+1}`), inertias `Xᵀ I X`.

use nalgebra::{Matrix3, Vector3};
use vehsim_linalg::Spd6;

/// A force and a moment about a body's origin, or a linear and an angular
/// motion of it, in global components.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// Force, or linear velocity / acceleration of the origin.
    pub linear: Vector3<f64>,
    /// Moment about the origin, or angular velocity / acceleration.
    pub angular: Vector3<f64>,
}

impl Pair {
    /// Zero.
    pub fn zero() -> Self {
        Self { linear: Vector3::zeros(), angular: Vector3::zeros() }
    }

    /// The dot product of a force and a motion: power, or `Sᵀ f`.
    #[inline]
    pub fn dot(&self, other: &Pair) -> f64 {
        self.linear.dot(&other.linear) + self.angular.dot(&other.angular)
    }

    /// A force at a child's origin, taken about its parent's origin `r`
    /// behind it (`r` from parent to child): `(f, n + r × f)`.
    #[inline]
    pub fn force_to_parent(&self, r: &Vector3<f64>) -> Pair {
        Pair { linear: self.linear, angular: self.angular + r.cross(&self.linear) }
    }
}

impl std::ops::AddAssign for Pair {
    #[inline]
    fn add_assign(&mut self, o: Pair) {
        self.linear += o.linear;
        self.angular += o.angular;
    }
}

impl std::ops::SubAssign for Pair {
    #[inline]
    fn sub_assign(&mut self, o: Pair) {
        self.linear -= o.linear;
        self.angular -= o.angular;
    }
}

impl std::ops::Mul<f64> for Pair {
    type Output = Pair;
    #[inline]
    fn mul(self, s: f64) -> Pair {
        Pair { linear: self.linear * s, angular: self.angular * s }
    }
}

/// A rigid or articulated inertia about a body's origin, in global
/// components, as the blocks `M, H, J` (`M`, `J` symmetric).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// Force per linear acceleration.
    pub m: Matrix3<f64>,
    /// Force per angular acceleration (`Hᵀ`: moment per linear acceleration).
    pub h: Matrix3<f64>,
    /// Moment per angular acceleration.
    pub j: Matrix3<f64>,
}

impl Inertia {
    /// The rigid body of mass `m`, mass centre at `rho` from the origin and
    /// inertia `inertia` about the mass centre (global components):
    /// `M = m 1`, `H = -m ρ̃`, `J = I_c - m ρ̃ ρ̃`.
    pub fn rigid(mass: f64, rho: &Vector3<f64>, inertia: &Matrix3<f64>) -> Self {
        let r = rho.cross_matrix();
        Self { m: Matrix3::identity() * mass, h: r * -mass, j: inertia - r * r * mass }
    }

    /// `I x`.
    #[inline]
    pub fn apply(&self, x: &Pair) -> Pair {
        Pair {
            linear: self.m * x.linear + self.h * x.angular,
            angular: self.h.tr_mul(&x.linear) + self.j * x.angular,
        }
    }

    /// `x` with `I x = f`, by the 3 × 3 blocks ([`Spd6`]: two divisions, no
    /// square root). With nalgebra's 6 × 6 Cholesky (six square roots and
    /// 27 divisions in one chain) the full car's evaluation took 360 ns and
    /// 4 817 instructions, with this 255 ns and 4 407
    /// (`docs/performance.md`). `None` unless `I` is positive definite.
    #[inline]
    pub fn solve(&self, f: &Pair) -> Option<Pair> {
        let (linear, angular) = Spd6::new(&self.m, &self.h, &self.j)?.solve(&f.linear, &f.angular);
        Some(Pair { linear, angular })
    }

    /// `I - u uᵀ / d`: the articulated inertia a joint passes to its parent
    /// (before the shift), with `u = I S` and `d = Sᵀ I S`.
    #[inline]
    pub fn remove(&mut self, u: &Pair, d_inv: f64) {
        let (l, a) = (u.linear * d_inv, u.angular);
        self.m -= l * u.linear.transpose();
        self.h -= l * a.transpose();
        self.j -= a * d_inv * a.transpose();
    }

    /// Adds `Xᵀ I^a X` of a strut's articulated inertia, `r` from this
    /// origin to the strut's: `I^a = [m (1 - U Uᵀ)  0; 0  J]` (a body of
    /// mass `m` at its origin on a translational joint along the unit
    /// `U`, inertia tensor `J`). With `M_c = m (1 - U Uᵀ)`,
    /// `uᵀ r̃ = (U × r)ᵀ` and `r̃ r̃ = r rᵀ - |r|² 1`, [`add_shifted`](Self::add_shifted)
    /// reduces to
    ///
    /// ```text
    /// M += M_c,   H += -m r̃ + m U (U × r)ᵀ,   J += J - m (r rᵀ - |r|² 1 + w wᵀ),  w = r × U
    /// ```
    ///
    /// (no matrix product).
    #[inline]
    pub fn add_strut(&mut self, mass: f64, u: &Vector3<f64>, j: &Matrix3<f64>, r: &Vector3<f64>) {
        let mu = u * mass;
        let w = r.cross(u);
        let mr = r * mass;
        let rr = r.norm_squared() * mass;
        // The symmetric blocks entry by entry: the products once, mirrored.
        for a in 0..3 {
            for b in a..3 {
                let identity = if a == b { 1.0 } else { 0.0 };
                let m = mass * identity - mu[a] * u[b];
                let jab = j[(a, b)] - mr[a] * r[b] - mass * w[a] * w[b] + rr * identity;
                self.m[(a, b)] += m;
                self.j[(a, b)] += jab;
                if a != b {
                    self.m[(b, a)] += m;
                    self.j[(b, a)] += jab;
                }
            }
        }
        // H += -m r̃ + m U (U × r)ᵀ = -m r̃ - m U wᵀ.
        for a in 0..3 {
            for b in 0..3 {
                self.h[(a, b)] -= mu[a] * w[b];
            }
        }
        subtract_cross_matrix(&mut self.h, &mr);
    }

    /// Adds the part of a strut's `Xᵀ I^a X` ([`add_strut`](Self::add_strut))
    /// that changes with its travel `d`: `add_strut` at `r = s + d U`
    /// equals `add_strut` at `s`, once, plus this at `d` (to round-off).
    #[inline]
    pub(crate) fn add_travel(&mut self, d: f64, travel: &StrutTravel) {
        let d2 = d * d;
        let (j1, j2) = (&travel.j1, &travel.j2);
        for a in 0..3 {
            for b in a..3 {
                let jab = d * j1[(a, b)] + d2 * j2[(a, b)];
                self.j[(a, b)] += jab;
                if a != b {
                    self.j[(b, a)] += jab;
                }
            }
        }
        // -d m Ũ.
        subtract_cross_matrix(&mut self.h, &(travel.mu * d));
    }

    /// Adds `Xᵀ I X` of a child's inertia `child`, `r` from this origin to
    /// the child's: `M += M_c`, `H += H_c - M_c r̃`,
    /// `J += J_c - H_cᵀ r̃ + r̃ H_c - r̃ M_c r̃`.
    #[inline]
    pub fn add_shifted(&mut self, child: &Inertia, r: &Vector3<f64>) {
        let rx = r.cross_matrix();
        let mr = child.m * rx;
        let h = child.h - mr;
        self.m += child.m;
        self.h += h;
        // J_c - H_cᵀ r̃ + r̃ H_c - r̃ M_c r̃ = J_c + r̃ (H_c - M_c r̃) - H_cᵀ r̃
        self.j += child.j + rx * h - child.h.tr_mul(&rx);
    }
}

/// `h -= ṽ` (`ṽ x = v × x`), its six off-diagonal entries in place.
#[inline]
fn subtract_cross_matrix(h: &mut Matrix3<f64>, v: &Vector3<f64>) {
    h[(0, 1)] += v.z;
    h[(0, 2)] -= v.y;
    h[(1, 0)] -= v.z;
    h[(1, 2)] += v.x;
    h[(2, 0)] += v.y;
    h[(2, 1)] -= v.x;
}

/// The coefficients of a strut's `Xᵀ I^a X` in its travel `d` along the
/// unit axis `U`, its origin at `r = s + d U` from its parent's: with
/// `w = r × U = s × U` constant, [`Inertia::add_strut`]'s terms are
///
/// ```text
/// M: constant,   H: constant - d m Ũ,
/// J: constant + d J₁ + d² J₂,   J₁ = -m (s Uᵀ + U sᵀ - 2 (s·U) 1),   J₂ = m (1 - U Uᵀ)
/// ```
///
/// (from `r rᵀ - |r|² 1 = s sᵀ - |s|² 1 + d J₁/(-m) + d² (U Uᵀ - 1)`): the
/// constants are added once, at the model's load, and an evaluation adds
/// only the travel's terms ([`Inertia::add_travel`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct StrutTravel {
    /// `m U`.
    mu: Vector3<f64>,
    j1: Matrix3<f64>,
    j2: Matrix3<f64>,
}

impl StrutTravel {
    /// The strut of mass `mass` on the unit axis `u` through `s`.
    pub(crate) fn new(mass: f64, u: &Vector3<f64>, s: &Vector3<f64>) -> Self {
        let (su, uu) = (s * u.transpose(), u * u.transpose());
        let id = Matrix3::identity();
        Self {
            mu: u * mass,
            j1: (su + su.transpose() - id * (2.0 * s.dot(u))) * -mass,
            j2: (id - uu) * mass,
        }
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    fn vector() -> impl Strategy<Value = Vector3<f64>> {
        proptest::array::uniform3(-2.0..2.0f64).prop_map(Vector3::from)
    }

    proptest! {
        /// A strut's inertia at travel `d` is its inertia at zero travel
        /// plus the travel's terms; fails if either of `J₁`, `J₂` or the
        /// `H` term is dropped or mis-signed.
        #[test]
        fn the_travel_terms_complete_the_strut(
            mass in 1.0..100.0f64,
            axis in vector().prop_filter("an axis", |u| u.norm() > 0.1),
            s in vector(),
            d in -0.5..0.5f64,
            j in proptest::array::uniform6(0.1..10.0f64),
        ) {
            let u = axis.normalize();
            let j = Matrix3::new(j[0], j[3], j[4], j[3], j[1], j[5], j[4], j[5], j[2]);
            let zero = Inertia { m: Matrix3::zeros(), h: Matrix3::zeros(), j: Matrix3::zeros() };
            let mut direct = zero;
            direct.add_strut(mass, &u, &j, &(s + u * d));
            let mut split = zero;
            split.add_strut(mass, &u, &j, &s);
            split.add_travel(d, &StrutTravel::new(mass, &u, &s));
            let scale = mass * (1.0 + s.norm_squared()) + j.norm();
            for (a, b) in [(direct.m, split.m), (direct.h, split.h), (direct.j, split.j)] {
                prop_assert!((a - b).norm() <= 1e-12 * scale, "{a} against {b}");
            }
        }
    }
}
