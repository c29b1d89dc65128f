//! The planar engine of the superelement formulation: a chassis
//! `(x_B, y_B, θ_B)` carrying superelements in the X-Y plane, in the
//! closed form of `docs/superelement.md`.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector2, Vector3};
use vehsim_kinematics::angle::sin_cos;
use vehsim_kinematics::planar::{self, perp, rotate};
use vehsim_model::{AppliedForces, BodyMotions, DynamicsError, Model};

use crate::SuperelementKind;

/// A point of a planar superelement's body on its path, in chassis coordinates:
/// where it is, how it moves with `s`, and the body's angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlanarPath {
    /// Position `p(s)` relative to the chassis mass centre.
    pub(crate) p: Vector2<f64>,
    /// `p'(s) = ∂p/∂s`.
    pub(crate) dp: Vector2<f64>,
    /// `p''(s)`.
    pub(crate) ddp: Vector2<f64>,
    /// The body's angle relative to the chassis, `φ(s)`.
    pub(crate) angle: f64,
    /// `φ'(s)`.
    pub(crate) dangle: f64,
}

/// A suspension superelement type in the plane (the planar special case of
/// [`SuperelementKind`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PlanarKind {
    /// The paper's suspension (Eqs. 4-7): a wheel assembly sliding along a
    /// fixed axis `u` of the chassis from its attachment point `s₀`,
    /// without rotating relative to it. A body point `ρ` from the joint
    /// origin moves as `p(d) = s₀ + u d + ρ`.
    TranslationalStrut {
        /// Attachment point `s₀`, chassis frame.
        attachment: Vector2<f64>,
        /// Unit axis `u`, chassis frame.
        axis: Vector2<f64>,
    },
    /// A trailing arm: one link pivoting about the chassis at `s₀` (axis
    /// along `σ Z`, `σ = ±1`), the wheel at its end. A body point `ρ` from
    /// the pivot (at `φ = 0`) moves as `p(φ) = s₀ + R(σ φ) ρ`.
    TrailingArm {
        /// The pivot, chassis frame.
        pivot: Vector2<f64>,
        /// `σ`: the axis along +Z (1) or -Z (-1).
        sign: f64,
    },
}

impl PlanarKind {
    /// The planar form of a catalogue type whose geometry lies in the X-Y
    /// plane (revolute axes along ±Z).
    pub(crate) fn of(kind: &SuperelementKind) -> Self {
        let planar = |v: &Vector3<f64>| Vector2::new(v.x, v.y);
        match kind {
            SuperelementKind::TranslationalStrut { attachment, axis } => {
                Self::TranslationalStrut { attachment: planar(attachment), axis: planar(axis) }
            }
            SuperelementKind::TrailingArm { pivot, axis } => {
                Self::TrailingArm { pivot: planar(pivot), sign: axis.z.signum() }
            }
        }
    }

    /// The path of the body point `rho` (from the joint origin, chassis
    /// frame at `s = 0`) at joint variable `s`.
    #[inline]
    pub(crate) fn path(&self, s: f64, rho: &Vector2<f64>) -> PlanarPath {
        match *self {
            Self::TranslationalStrut { attachment, axis } => PlanarPath {
                p: attachment + axis * s + rho,
                dp: axis,
                ddp: Vector2::zeros(),
                angle: 0.0,
                dangle: 0.0,
            },
            Self::TrailingArm { pivot, sign } => {
                let (sin, cos) = sin_cos(sign * s);
                let r = rotate(cos, sin, rho);
                PlanarPath {
                    p: pivot + r,
                    dp: perp(&r) * sign,
                    ddp: -r,
                    angle: sign * s,
                    dangle: sign,
                }
            }
        }
    }
}

/// One superelement of the model: its type and its body.
#[derive(Debug, Clone, PartialEq)]
struct Element {
    kind: PlanarKind,
    /// The mass centre from the joint origin (chassis frame at `s = 0`).
    centre: Vector2<f64>,
    mass: f64,
    inertia: f64,
}

/// Per-element terms of the equations of motion at one state.
#[derive(Debug, Clone, Copy)]
struct Terms {
    /// Coupling column `M_{B,s}`.
    coupling: Vector3<f64>,
    /// `M_{s,s}`.
    mass: f64,
    /// `Q_s - h_s`.
    rhs: f64,
}

/// The bodies' motion as the force elements see it; body frames are
/// `A(θ_i) W_i^ref`, with `(cos θ_i, sin θ_i)` in `orientation`.
struct Motions<'a> {
    orientation: &'a [(f64, f64)],
    reference: &'a [Matrix3<f64>],
    centre: &'a [Vector3<f64>],
    velocity: &'a [Vector3<f64>],
    omega: &'a [f64],
}

impl BodyMotions for Motions<'_> {
    fn to_global(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        let (cos, sin) = self.orientation[body];
        planar::to_global(cos, sin, &self.reference[body], v)
    }
    fn to_body(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        let (cos, sin) = self.orientation[body];
        planar::to_body(cos, sin, &self.reference[body], v)
    }
    fn mass_centre(&self, body: usize) -> Vector3<f64> {
        self.centre[body]
    }
    fn mass_centre_velocity(&self, body: usize) -> Vector3<f64> {
        self.velocity[body]
    }
    fn angular_velocity(&self, body: usize) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.omega[body])
    }
}

/// The planar engine: a chassis `(x_B, y_B, θ_B)` carrying superelements
/// in the plane.
#[derive(Debug, Clone)]
pub(crate) struct Planar {
    model: Arc<Model>,
    elements: Vec<Element>,
    reference: Vec<Matrix3<f64>>,
    heights: Vec<f64>,
    applied: AppliedForces,
    orientation: Vec<(f64, f64)>,
    centre: Vec<Vector3<f64>>,
    velocity: Vec<Vector3<f64>>,
    omega: Vec<f64>,
    paths: Vec<PlanarPath>,
    terms: Vec<Terms>,
}

impl Planar {
    /// The engine of a planar model whose bodies are the superelements
    /// `kinds` (body `e + 1` for `kinds[e]`).
    pub(crate) fn new(model: Arc<Model>, kinds: &[SuperelementKind]) -> Self {
        let tree = model.tree();
        let frames = tree.reference_frames();
        let planar = |v: Vector3<f64>| Vector2::new(v.x, v.y);
        let elements = kinds
            .iter()
            .enumerate()
            .map(|(e, kind)| {
                let (i, frame) = (e + 1, &frames[e + 1]);
                let b = &model.bodies()[i];
                Element {
                    kind: PlanarKind::of(kind),
                    centre: planar(frame.transform_point(tree.mass_centre(i)) - frame.origin),
                    mass: b.mass,
                    inertia: b.moment_about_z(&frame.rotation),
                }
            })
            .collect();
        let n = tree.len();
        Self {
            elements,
            reference: frames.iter().map(|f| f.rotation).collect(),
            heights: (0..n).map(|i| frames[i].transform_point(tree.mass_centre(i)).z).collect(),
            applied: model.new_applied_forces(),
            orientation: vec![(1.0, 0.0); n],
            centre: vec![Vector3::zeros(); n],
            velocity: vec![Vector3::zeros(); n],
            omega: vec![0.0; n],
            paths: vec![
                PlanarPath {
                    p: Vector2::zeros(),
                    dp: Vector2::zeros(),
                    ddp: Vector2::zeros(),
                    angle: 0.0,
                    dangle: 0.0
                };
                n - 1
            ],
            terms: vec![Terms { coupling: Vector3::zeros(), mass: 0.0, rhs: 0.0 }; n - 1],
            model,
        }
    }

    /// Forward dynamics: `q̈` at `(q, q̇)` from the closed-form equations.
    ///
    /// # Errors
    /// When the chassis' condensed 3 × 3 system or a superelement's mass is
    /// not positive definite.
    pub(crate) fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let (theta, omega) = (q[2], v[2]);
        let (sin, cos) = sin_cos(theta);
        let rotate = |u: &Vector2<f64>| planar::rotate(cos, sin, u);
        let chassis = &self.model.bodies()[0];
        let (rb, vb) = (Vector2::new(q[0], q[1]), Vector2::new(v[0], v[1]));

        // Positions and velocities of every body, for the force elements.
        self.orientation[0] = (cos, sin);
        self.centre[0] = Vector3::new(rb.x, rb.y, self.heights[0]);
        self.velocity[0] = Vector3::new(vb.x, vb.y, 0.0);
        self.omega[0] = omega;
        for (e, el) in self.elements.iter().enumerate() {
            let (s, sd) = (q[3 + e], v[3 + e]);
            let path = el.kind.path(s, &el.centre);
            let (ap, adp) = (rotate(&path.p), rotate(&path.dp));
            let c = rb + ap;
            let cv = vb + perp(&ap) * omega + adp * sd;
            let i = e + 1;
            self.orientation[i] = if path.angle == 0.0 {
                (cos, sin)
            } else {
                let (s, c) = sin_cos(theta + path.angle);
                (c, s)
            };
            self.centre[i] = Vector3::new(c.x, c.y, self.heights[i]);
            self.velocity[i] = Vector3::new(cv.x, cv.y, 0.0);
            self.omega[i] = omega + path.dangle * sd;
            self.paths[e] = path;
        }
        let motions = Motions {
            orientation: &self.orientation,
            reference: &self.reference,
            centre: &self.centre,
            velocity: &self.velocity,
            omega: &self.omega,
        };
        self.model.applied_forces(&motions, &q[3..], &v[3..], &mut self.applied);

        // The chassis: M_BB = diag(m, m, J), Q_B its applied wrench.
        let w0 = &self.applied.bodies[0];
        let mut m_bb = Matrix3::from_diagonal(&Vector3::new(
            chassis.mass,
            chassis.mass,
            chassis.inertia[(2, 2)],
        ));
        let mut rhs_b = Vector3::new(w0.force.x, w0.force.y, w0.moment.z);
        // Each superelement's closed-form terms (Lagrange's equations of T,
        // Eq. 7, for a body on the path p(s), docs/superelement.md).
        for (e, el) in self.elements.iter().enumerate() {
            let path = &self.paths[e];
            let sd = v[3 + e];
            let (ap, adp, addp) = (rotate(&path.p), rotate(&path.dp), rotate(&path.ddp));
            let eap = perp(&ap);
            let (m, j, k) = (el.mass, el.inertia, path.dangle);
            // M_BB += m [1 0 (EAp)x; 0 1 (EAp)y; . . |p|²] + J e₃e₃ᵀ
            m_bb[(0, 0)] += m;
            m_bb[(1, 1)] += m;
            m_bb[(0, 2)] += m * eap.x;
            m_bb[(2, 0)] += m * eap.x;
            m_bb[(1, 2)] += m * eap.y;
            m_bb[(2, 1)] += m * eap.y;
            m_bb[(2, 2)] += m * path.p.norm_squared() + j;
            // M_Bs = m [A p'; (EAp)·(A p')] + J [0; 0; φ'],  M_ss = m |p'|² + J φ'²
            let coupling = Vector3::new(m * adp.x, m * adp.y, m * eap.dot(&adp) + j * k);
            let mass = m * path.dp.norm_squared() + j * k * k;
            // Velocity products: m times the mass centre's acceleration at q̈ = 0.
            let bias =
                (-ap * (omega * omega) + perp(&adp) * (2.0 * omega * sd) + addp * (sd * sd)) * m;
            // Applied: Q = J_cᵀ F + (angular Jacobian)ᵀ N, and τ on s.
            let w = &self.applied.bodies[e + 1];
            let f = Vector2::new(w.force.x, w.force.y);
            let qb = Vector3::new(f.x, f.y, eap.dot(&f) + w.moment.z)
                - Vector3::new(bias.x, bias.y, eap.dot(&bias));
            rhs_b += qb;
            let rhs = adp.dot(&f) + k * w.moment.z + self.applied.joints[e] - adp.dot(&bias);
            self.terms[e] = Terms { coupling, mass, rhs };
        }
        // Eliminate every s̈ (each couples to the chassis only):
        // (M_BB - Σ M_Bs M_Bsᵀ / M_ss) a_B = Q_B - Σ M_Bs Q_s / M_ss.
        let mut condensed = m_bb;
        let mut rhs = rhs_b;
        for t in &self.terms {
            if t.mass.is_nan() || t.mass <= 0.0 {
                std::hint::cold_path();
                return Err(DynamicsError::Singular { matrix: "superelement mass" });
            }
            condensed -= t.coupling * t.coupling.transpose() / t.mass;
            rhs -= t.coupling * (t.rhs / t.mass);
        }
        let a_b = condensed
            .cholesky()
            .ok_or(DynamicsError::Singular { matrix: "condensed chassis mass matrix" })?
            .solve(&rhs);
        qdd[..3].copy_from_slice(a_b.as_slice());
        for (e, t) in self.terms.iter().enumerate() {
            qdd[3 + e] = (t.rhs - t.coupling.dot(&a_b)) / t.mass;
        }
        Ok(())
    }
}
