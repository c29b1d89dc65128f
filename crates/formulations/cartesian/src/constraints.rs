//! The joints as algebraic constraints on absolute coordinates (the paper's
//! section 2.1 (2)): `Φ(Q) = 0`, its Jacobian `Φ_Q`, the acceleration
//! right-hand side `γ = -(Φ_Q Q̇)_Q Q̇`, and the joint variables read back
//! from `Q`, `Q̇`, `Q̈`.
//!
//! Planar bodies: `Q_i = (x_i, y_i, θ_i)` of the mass centre and the angle
//! from the body's reference orientation, so a vector fixed in body `i` and
//! written `v` in reference (model) coordinates is `A(θ_i) v` globally.

use nalgebra::{Matrix2x3, Vector2, Vector3};
use vehsim_kinematics::JointKind;
use vehsim_kinematics::planar::{cross, perp, rotate};

use crate::algebra::{BodyPose, Joint};

/// One body's absolute coordinates and their rates, with `cos θ`, `sin θ`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Planar {
    pub(crate) r: Vector2<f64>,
    pub(crate) theta: f64,
    pub(crate) cos: f64,
    pub(crate) sin: f64,
    pub(crate) v: Vector2<f64>,
    pub(crate) omega: f64,
}

impl BodyPose for Planar {
    fn rest() -> Self {
        Self::default()
    }

    #[inline]
    fn at(q: &[f64], qd: &[f64], body: usize) -> Self {
        let k = 3 * body;
        let (sin, cos) = vehsim_kinematics::angle::sin_cos(q[k + 2]);
        Self {
            r: Vector2::new(q[k], q[k + 1]),
            theta: q[k + 2],
            cos,
            sin,
            v: Vector2::new(qd[k], qd[k + 1]),
            omega: qd[k + 2],
        }
    }
}

impl Planar {
    /// `A(θ) v`.
    #[inline]
    pub(crate) fn rotate(&self, v: &Vector2<f64>) -> Vector2<f64> {
        rotate(self.cos, self.sin, v)
    }
}

/// A joint's geometry in its two bodies, reference coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Local {
    /// The joint point from the parent's mass centre.
    pub(crate) on_parent: Vector2<f64>,
    /// The child's joint origin from the child's mass centre.
    pub(crate) on_child: Vector2<f64>,
    /// The translational axis in the parent's reference coordinates (unit).
    pub(crate) axis: Vector2<f64>,
}

/// A planar joint between a parent and a child body.
pub(crate) type JointConstraint = Joint<Local>;

/// `Φ`, `Φ_Q` (the two blocks), `Φ̇ = Φ_Q Q̇` and `γ` of one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JointRows {
    pub(crate) phi: Vector2<f64>,
    pub(crate) phi_dot: Vector2<f64>,
    pub(crate) gamma: Vector2<f64>,
    /// `∂Φ/∂Q_parent`.
    pub(crate) d_parent: Matrix2x3<f64>,
    /// `∂Φ/∂Q_child`.
    pub(crate) d_child: Matrix2x3<f64>,
    /// The joint variable and its rate (from the same geometry).
    pub(crate) value: JointValue,
}

/// The joint variable, its rate and (when asked) its acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JointValue {
    pub(crate) q: f64,
    pub(crate) qd: f64,
}

/// Points and directions of a joint at a state.
struct Geometry {
    /// `A_p s_p`, `A_c s_c`.
    arm_p: Vector2<f64>,
    arm_c: Vector2<f64>,
    /// `w = P_c - P_p` and its rate.
    w: Vector2<f64>,
    w_dot: Vector2<f64>,
    /// The axis `u_p = A_p u` and its rate.
    u: Vector2<f64>,
    u_dot: Vector2<f64>,
}

impl JointConstraint {
    fn geometry(&self, p: &Planar, c: &Planar) -> Geometry {
        let arm_p = p.rotate(&self.local.on_parent);
        let arm_c = c.rotate(&self.local.on_child);
        let w = c.r + arm_c - p.r - arm_p;
        let w_dot = c.v + perp(&arm_c) * c.omega - p.v - perp(&arm_p) * p.omega;
        let u = p.rotate(&self.local.axis);
        Geometry { arm_p, arm_c, w, w_dot, u, u_dot: perp(&u) * p.omega }
    }

    /// The two constraint rows of the joint.
    ///
    /// Revolute: the joint points coincide, `Φ = P_p - P_c`. Translational:
    /// no relative rotation, `Φ₁ = θ_c - θ_p`, and no offset across the
    /// axis, `Φ₂ = n_p · (P_c - P_p)` with `n_p = e_z × u_p`.
    #[inline]
    pub(crate) fn rows(&self, p: &Planar, c: &Planar) -> JointRows {
        let g = self.geometry(p, c);
        let (phi, phi_dot) = self.residual_of(&g, p, c);
        match self.kind {
            JointKind::Revolute => {
                let (pp, pc) = (perp(&g.arm_p), perp(&g.arm_c));
                JointRows {
                    phi,
                    phi_dot,
                    // γ = -(Φ_Q Q̇)_Q Q̇ = ω_p² A_p s_p - ω_c² A_c s_c
                    gamma: g.arm_p * (p.omega * p.omega) - g.arm_c * (c.omega * c.omega),
                    d_parent: Matrix2x3::new(1.0, 0.0, pp.x, 0.0, 1.0, pp.y),
                    d_child: Matrix2x3::new(-1.0, 0.0, -pc.x, 0.0, -1.0, -pc.y),
                    value: Self::revolute_value(p, c),
                }
            }
            JointKind::Translational => {
                let n = perp(&g.u);
                let n_dot = perp(&g.u_dot);
                let (pp, pc) = (perp(&g.arm_p), perp(&g.arm_c));
                // ∂n_p/∂θ_p = e_z × n_p = -u_p.
                let dtheta_p = -g.u.dot(&g.w) - n.dot(&pp);
                let gamma = p.omega * p.omega * n.dot(&g.w) - 2.0 * n_dot.dot(&g.w_dot)
                    + n.dot(&(g.arm_c * (c.omega * c.omega) - g.arm_p * (p.omega * p.omega)));
                JointRows {
                    phi,
                    phi_dot,
                    gamma: Vector2::new(0.0, gamma),
                    d_parent: Matrix2x3::new(0.0, 0.0, -1.0, -n.x, -n.y, dtheta_p),
                    d_child: Matrix2x3::new(0.0, 0.0, 1.0, n.x, n.y, n.dot(&pc)),
                    value: Self::translational_value(&g),
                }
            }
        }
    }

    /// `Φ` and `Φ̇ = Φ_Q Q̇` of the joint, without the Jacobian (the
    /// constraint violation of a state).
    pub(crate) fn residual(&self, p: &Planar, c: &Planar) -> (Vector2<f64>, Vector2<f64>) {
        self.residual_of(&self.geometry(p, c), p, c)
    }

    fn residual_of(&self, g: &Geometry, p: &Planar, c: &Planar) -> (Vector2<f64>, Vector2<f64>) {
        match self.kind {
            JointKind::Revolute => (-g.w, -g.w_dot),
            JointKind::Translational => {
                let (n, n_dot) = (perp(&g.u), perp(&g.u_dot));
                (
                    Vector2::new(c.theta - p.theta, n.dot(&g.w)),
                    Vector2::new(c.omega - p.omega, n_dot.dot(&g.w) + n.dot(&g.w_dot)),
                )
            }
        }
    }

    /// The joint variable and its rate: `φ = θ_c - θ_p` (revolute) or
    /// `d = u_p · (P_c - P_p)` (translational).
    pub(crate) fn value(&self, p: &Planar, c: &Planar) -> JointValue {
        match self.kind {
            JointKind::Revolute => Self::revolute_value(p, c),
            JointKind::Translational => Self::translational_value(&self.geometry(p, c)),
        }
    }

    fn revolute_value(p: &Planar, c: &Planar) -> JointValue {
        JointValue { q: c.theta - p.theta, qd: c.omega - p.omega }
    }

    fn translational_value(g: &Geometry) -> JointValue {
        JointValue { q: g.u.dot(&g.w), qd: g.u_dot.dot(&g.w) + g.u.dot(&g.w_dot) }
    }

    /// The joint acceleration from the bodies' accelerations `(ẍ, ÿ, θ̈)`.
    pub(crate) fn acceleration(
        &self,
        p: &Planar,
        c: &Planar,
        ap: &Vector3<f64>,
        ac: &Vector3<f64>,
    ) -> f64 {
        match self.kind {
            JointKind::Revolute => ac.z - ap.z,
            JointKind::Translational => {
                let g = self.geometry(p, c);
                let w_ddot = Vector2::new(ac.x, ac.y) + perp(&g.arm_c) * ac.z
                    - g.arm_c * (c.omega * c.omega)
                    - Vector2::new(ap.x, ap.y)
                    - perp(&g.arm_p) * ap.z
                    + g.arm_p * (p.omega * p.omega);
                let u_ddot = perp(&g.u) * ap.z - g.u * (p.omega * p.omega);
                u_ddot.dot(&g.w) + 2.0 * g.u_dot.dot(&g.w_dot) + g.u.dot(&w_ddot)
            }
        }
    }

    /// The Cartesian forces of a generalized force `tau` on the joint
    /// variable: `(F_x, F_y, N_z)` on the parent and on the child. A torque
    /// pair for a revolute joint; for a translational one `τ u_p` on the
    /// child's joint origin and `-τ u_p` on the parent's point there.
    pub(crate) fn forces(&self, p: &Planar, c: &Planar, tau: f64) -> (Vector3<f64>, Vector3<f64>) {
        match self.kind {
            JointKind::Revolute => (Vector3::new(0.0, 0.0, -tau), Vector3::new(0.0, 0.0, tau)),
            JointKind::Translational => {
                let g = self.geometry(p, c);
                let f = g.u * tau;
                let on_child = Vector3::new(f.x, f.y, cross(&g.arm_c, &f));
                let on_parent = Vector3::new(-f.x, -f.y, -cross(&(g.arm_p + g.w), &f));
                (on_parent, on_child)
            }
        }
    }
}
