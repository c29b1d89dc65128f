//! A chassis carrying suspension superelements: the closed-form equations
//! of motion (`docs/superelement.md`) and their solve.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector2, Vector3};
use vehsim_integrate::OdeSystem;
use vehsim_kinematics::JointKind;
use vehsim_kinematics::angle::sin_cos;
use vehsim_kinematics::planar::{self, perp};
use vehsim_model::{AppliedForces, BodyMotions, DynamicsError, Formulation, Model, relative};

use crate::catalogue::{PathPoint, SuperelementKind};

/// Why a model is not a chassis carrying superelements of the catalogue.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SuperelementError {
    /// A body that is not one body on one joint at the chassis.
    #[error(
        "the superelement method does not cover body '{body}': {reason}; its catalogue \
         (translational strut, trailing arm) has one body on one joint at the basebody"
    )]
    NotCovered {
        /// The body.
        body: String,
        /// What about it is outside the catalogue.
        reason: String,
    },
    /// The model's motion leaves the X-Y plane.
    #[error("the superelement method needs a planar model")]
    NotPlanar,
}

/// One superelement of the model: its type and its body.
#[derive(Debug, Clone, PartialEq)]
struct Element {
    kind: SuperelementKind,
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

/// The suspension superelement formulation (the paper's section 2.2): a
/// planar chassis carrying superelements of the catalogue, one per
/// non-chassis body, each in closed form and assembled as many times as
/// the model repeats it. State `[q, q̇]`, `q = (x_B, y_B, θ_B, s_1, ...)`.
#[derive(Debug, Clone)]
pub struct Superelement {
    model: Arc<Model>,
    elements: Vec<Element>,
    reference: Vec<Matrix3<f64>>,
    heights: Vec<f64>,
    applied: AppliedForces,
    orientation: Vec<(f64, f64)>,
    centre: Vec<Vector3<f64>>,
    velocity: Vec<Vector3<f64>>,
    omega: Vec<f64>,
    paths: Vec<PathPoint>,
    terms: Vec<Terms>,
}

impl Superelement {
    /// The formulation of a chassis carrying superelements.
    ///
    /// # Errors
    /// A body that is not a single body on one joint at the chassis (names
    /// it), or a model that is not planar.
    pub fn new(model: impl Into<Arc<Model>>) -> Result<Self, SuperelementError> {
        let model = model.into();
        let tree = model.tree();
        if !tree.is_planar() {
            return Err(SuperelementError::NotPlanar);
        }
        let topology = tree.topology();
        let frames = tree.reference_frames();
        let planar = |v: Vector3<f64>| Vector2::new(v.x, v.y);
        let mut elements = Vec::with_capacity(tree.len() - 1);
        for (i, frame) in frames.iter().enumerate().skip(1) {
            let body = topology.body_name(i).to_owned();
            let parent = topology.parent(i).expect("non-basebody body");
            if parent != 0 {
                return Err(SuperelementError::NotCovered {
                    body,
                    reason: format!(
                        "it hangs from '{}', not from the basebody '{}'",
                        topology.body_name(parent),
                        topology.body_name(0)
                    ),
                });
            }
            if let Some(&child) = topology.children(i).first() {
                return Err(SuperelementError::NotCovered {
                    body,
                    reason: format!(
                        "it carries body '{}' (a chain of more than one link)",
                        topology.body_name(child)
                    ),
                });
            }
            let origin = planar(frame.origin);
            let kind = match tree.joint(i).kind {
                JointKind::Translational => SuperelementKind::TranslationalStrut {
                    attachment: origin,
                    axis: planar(frame.z_axis()),
                },
                JointKind::Revolute => SuperelementKind::TrailingArm { pivot: origin },
            };
            let b = &model.bodies()[i];
            elements.push(Element {
                kind,
                centre: planar(frame.transform_point(tree.mass_centre(i))) - origin,
                mass: b.mass,
                inertia: b.moment_about_z(&frame.rotation),
            });
        }
        let n = tree.len();
        Ok(Self {
            elements,
            reference: frames.iter().map(|f| f.rotation).collect(),
            heights: (0..n).map(|i| frames[i].transform_point(tree.mass_centre(i)).z).collect(),
            applied: model.new_applied_forces(),
            orientation: vec![(1.0, 0.0); n],
            centre: vec![Vector3::zeros(); n],
            velocity: vec![Vector3::zeros(); n],
            omega: vec![0.0; n],
            paths: vec![
                PathPoint {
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
        })
    }

    /// The superelement types, one per non-chassis body in body order.
    pub fn kinds(&self) -> Vec<SuperelementKind> {
        self.elements.iter().map(|e| e.kind).collect()
    }

    /// Forward dynamics: `q̈` at `(q, q̇)` from the closed-form equations.
    ///
    /// # Errors
    /// When the chassis' condensed 3 × 3 system or a superelement's mass is
    /// not positive definite.
    pub fn forward_dynamics(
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

impl OdeSystem for Superelement {
    type Error = DynamicsError;

    fn dimension(&self) -> usize {
        relative::dimension(&self.model)
    }

    fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
        relative::derivative(self, x, dx, Self::forward_dynamics)
    }

    fn project(&mut self, _t: f64, x: &mut [f64]) -> Result<(), DynamicsError> {
        relative::normalize(&self.model, x);
        Ok(())
    }
}

impl Formulation for Superelement {
    fn name(&self) -> &'static str {
        "superelement"
    }

    fn model(&self) -> &Model {
        &self.model
    }
}
