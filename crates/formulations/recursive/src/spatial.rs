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
        self.h[(0, 1)] += mr.z;
        self.h[(0, 2)] -= mr.y;
        self.h[(1, 0)] -= mr.z;
        self.h[(1, 2)] += mr.x;
        self.h[(2, 0)] += mr.y;
        self.h[(2, 1)] -= mr.x;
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
