//! Suspension struts in closed form: the articulated-body steps of a leaf
//! body whose origin is its mass centre, on a translational joint (a wheel
//! assembly on its strut, as in the paper vehicle).
//!
//! Such a body has no subtree, so its articulated inertia is its rigid
//! inertia `diag(m, m, J)`, and its joint's motion is `S = (U, 0)` with
//! `U` a unit vector. The general steps of [`crate::passes`] then reduce to
//! (`docs/recursive.md`, sections 3 and 5):
//!
//! ```text
//! D = Sᵀ I S = m,    I S / D = (U, 0),    u = τ - Uᵀ p_lin
//! I^a = I - I S Sᵀ I / D = [m (1 - U Uᵀ)  0]
//!                          [0             J]
//! p^a = p + I^a c + (U, 0) u
//! q̈ = u / m - Uᵀ a_lin       (a = X a_p + c, the strut's origin)
//! ```
//!
//! with the same shift to the parent as the general pass. The planar
//! engine evaluates these for its struts in registers, and the general
//! passes skip them ([`Passes::condense`]): the strut's rigid inertia is
//! never stored and loaded back, and the products with its structural
//! zeros (which IEEE arithmetic does not let the compiler drop) are not
//! computed. Property tests check the engine against the velocity
//! transformation on random trees with and without struts.

use nalgebra::{Vector2, Vector3};
use vehsim_kinematics::planar::PlanarBody;
use vehsim_model::Wrench;

use crate::algebra::{Algebra, Planar, PlanarInertia};
use crate::passes::Passes;

/// One strut: its body, its constant inertia, and the joint force `u` of
/// the last inward step (for the outward one).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Strut {
    /// The body (a leaf on a translational joint, its origin its mass centre).
    pub(crate) body: usize,
    parent: usize,
    mass: f64,
    /// `1 / m`.
    inverse_mass: f64,
    /// About Z, at the mass centre.
    moment: f64,
    /// `u = τ - Uᵀ p_lin` of the last inward step.
    effort: f64,
}

impl Strut {
    /// The strut of `body` (child of `parent`), of mass `mass` and moment
    /// of inertia `moment` about Z at its mass centre.
    pub(crate) fn new(body: usize, parent: usize, mass: f64, moment: f64) -> Self {
        Self { body, parent, mass, inverse_mass: 1.0 / mass, moment, effort: 0.0 }
    }

    /// The inward step: with `b` the body's kinematics, `w` the applied
    /// wrench on it and `tau` the force of the springs and dampers on its
    /// joint, adds `Xᵀ I^a X` and `Xᵀ p^a` to the parent's link. The bias
    /// force is `p = -w` (no velocity products: `ρ = 0`).
    #[inline]
    pub(crate) fn articulate(
        &mut self,
        b: &PlanarBody,
        w: &Wrench,
        tau: f64,
        passes: &mut Passes<Planar>,
    ) {
        let bias = Vector3::new(-w.force.x, -w.force.y, -w.moment.z);
        let (u, c, m) = (b.axis, b.bias, self.mass);
        self.effort = tau - (u.x * bias.x + u.y * bias.y);
        let reduced = PlanarInertia {
            xx: m - m * u.x * u.x,
            xy: -m * u.x * u.y,
            xz: 0.0,
            yy: m - m * u.y * u.y,
            yz: 0.0,
            zz: self.moment,
        };
        let passed = Vector3::new(
            bias.x + reduced.xx * c.x + reduced.xy * c.y + u.x * self.effort,
            bias.y + reduced.xy * c.x + reduced.yy * c.y + u.y * self.effort,
            bias.z,
        );
        let parent = &mut passes.links[self.parent];
        parent.bias += Planar::force_to_parent(&passed, &b.from_parent);
        Planar::add_shifted(&mut parent.inertia, &reduced, &b.from_parent);
    }

    /// The outward step, the parent's acceleration known: `q̈`.
    #[inline]
    pub(crate) fn accelerate(&self, b: &PlanarBody, passes: &Passes<Planar>) -> f64 {
        let a = Planar::motion_to_child(&passes.links[self.parent].acceleration, &b.from_parent);
        let a = Vector2::new(a.x + b.bias.x, a.y + b.bias.y);
        self.effort * self.inverse_mass - b.axis.dot(&a)
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::algebra::PlanarMotion;
    use crate::passes::{JointTerms, Joints};

    /// One strut's joint, as the general passes read it.
    struct OneJoint(PlanarBody);

    impl Joints<Planar> for OneJoint {
        fn joint(&self, _i: usize) -> JointTerms<Planar> {
            JointTerms {
                motion: PlanarMotion::Slide(self.0.axis),
                velocity_product: Vector3::new(self.0.bias.x, self.0.bias.y, 0.0),
                offset: self.0.from_parent,
            }
        }
    }

    /// `a` and `b` to 1e-12 of the larger of them and of the `terms`
    /// they sum: terms that cancel leave round-off of their own size
    /// (0.63 out of terms of about 1e4 once, 1.8e-12 apart).
    fn close(a: f64, b: f64, terms: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()).max(terms))
    }

    proptest! {
        /// The closed form gives the parent the articulated inertia and
        /// bias force of the general inward step, and the acceleration of
        /// the general outward step.
        #[test]
        fn matches_the_general_passes(
            (m, j, angle) in (1.0..500.0f64, 0.1..50.0f64, -3.2..3.2f64),
            (r, c) in ([-2.0..2.0f64, -2.0..2.0f64], [-50.0..50.0f64, -50.0..50.0f64]),
            (bias, tau) in ([-1e4..1e4f64, -1e4..1e4f64, -1e3..1e3f64], -1e4..1e4f64),
            base in [-20.0..20.0f64, -20.0..20.0f64, -5.0..5.0f64],
        ) {
            let b = PlanarBody {
                axis: Vector2::new(angle.cos(), angle.sin()),
                from_parent: Vector2::from(r),
                bias: Vector2::from(c),
                ..PlanarBody::default()
            };
            let bias = Vector3::from(bias);
            // The general passes on a basebody and the strut, whose bias
            // force is minus the applied wrench.
            let mut general = Passes::new(&[0, 0], PlanarInertia::default());
            general.links[1].inertia = PlanarInertia::centred(m, j);
            general.links[1].bias = bias;
            general.inward(&OneJoint(b), &[tau]).unwrap();
            // The closed form.
            let mut closed = Passes::new(&[0, 0], PlanarInertia::default());
            let mut strut = Strut::new(1, 0, m, j);
            let w = Wrench {
                force: Vector3::new(-bias.x, -bias.y, 0.0),
                moment: Vector3::new(0.0, 0.0, -bias.z),
            };
            strut.articulate(&b, &w, tau, &mut closed);
            let (g, k) = (&general.links[0], &closed.links[0]);
            // The size of the terms each entry sums.
            let arm = 1.0 + Vector2::from(r).norm();
            let inertia = (m * arm * arm + j, [
                (g.inertia.xx, k.inertia.xx), (g.inertia.xy, k.inertia.xy),
                (g.inertia.xz, k.inertia.xz), (g.inertia.yy, k.inertia.yy),
                (g.inertia.yz, k.inertia.yz), (g.inertia.zz, k.inertia.zz),
            ]);
            let forces = (bias.abs().max() + m * Vector2::from(c).norm() + tau.abs()) * arm;
            let force = (forces, [(g.bias.x, k.bias.x), (g.bias.y, k.bias.y), (g.bias.z, k.bias.z)]);
            for (terms, pairs) in [(inertia.0, &inertia.1[..]), (force.0, &force.1[..])] {
                for &(a, e) in pairs {
                    prop_assert!(close(a, e, terms), "{a} against {e} (terms {terms})");
                }
            }
            // Outward from the same basebody acceleration.
            let a0 = Vector3::from(base);
            general.links[0].acceleration = a0;
            closed.links[0].acceleration = a0;
            let mut qdd = [0.0];
            general.outward(&OneJoint(b), &mut qdd);
            let q = strut.accelerate(&b, &closed);
            // `q̈`'s terms: the effort over the mass, the parent's and the
            // velocity products' accelerations at the strut.
            let terms = (tau.abs() + bias.x.abs() + bias.y.abs()) / m
                + a0.norm() * (1.0 + Vector2::from(r).norm())
                + Vector2::from(c).norm();
            prop_assert!(close(qdd[0], q, terms), "{} against {q} (terms {terms})", qdd[0]);
        }
    }
}
