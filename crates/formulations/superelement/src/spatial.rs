//! The spatial engine of the superelement formulation: a chassis with six
//! degrees of freedom (`r_B`, `e`; `ṙ_B` global, `ω` in chassis axes)
//! carrying superelements of the catalogue with any axis, in closed form
//! (`docs/spatial.md`).
//!
//! In chassis components, with the chassis' linear acceleration `a' =
//! W_Bᵀ r̈_B`, a superelement of mass `m` and inertia `J(s) = R J₀ Rᵀ`
//! about its mass centre at `p(s)` moves at
//!
//! ```text
//! v' = W_Bᵀ ṙ_B + ω × p + p' ṡ,        ω_e = ω + k ṡ
//! a_e = a' + ω̇ × p + p' s̈ + b,        b = ω × (ω × p) + 2 ω × p' ṡ + p'' ṡ²
//! α_e = ω̇ + k s̈ + β,                  β = ω × k ṡ
//! ```
//!
//! and its Newton-Euler equations projected on the partial velocities
//! (`1`, `-p̃`, `p'` and `0`, `1`, `k`) give its share of the mass matrix
//!
//! ```text
//! M_rr += m 1,   M_rω += -m p̃,   M_ωω += J - m p̃ p̃,
//! M_rs = m p',   M_ωs = m p × p' + J k,   M_ss = m |p'|² + kᵀ J k
//! ```
//!
//! and of the right-hand side (`F = f - m b`, `N = n - J β - ω_e × J ω_e`,
//! the applied force `f` and moment `n` in chassis components)
//!
//! ```text
//! Q_r += F,   Q_ω += p × F + N,   Q_s = p'·F + k·N + τ.
//! ```
//!
//! Every `s̈` is eliminated onto the chassis' 6 × 6 system, as in the plane.

use std::sync::Arc;

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use vehsim_kinematics::euler;
use vehsim_model::{AppliedForces, BodyMotions, DynamicsError, Model};

use crate::catalogue::{PathPoint, SuperelementKind};

/// One superelement: its type, mass centre, mass and inertia.
#[derive(Debug, Clone, PartialEq)]
struct Element {
    kind: SuperelementKind,
    /// The mass centre from the joint origin (chassis frame at `s = 0`).
    centre: Vector3<f64>,
    mass: f64,
    /// About the mass centre, chassis axes at `s = 0`.
    inertia: Matrix3<f64>,
}

/// Per-element terms of the equations of motion at one state.
#[derive(Debug, Clone, Copy)]
struct Terms {
    /// `M_{B,s}`, rows `(r, ω)`.
    coupling: Vector6<f64>,
    /// `M_{s,s}`.
    mass: f64,
    /// `Q_s - h_s`.
    rhs: f64,
}

/// The bodies' motion as the force elements see it.
struct Motions<'a> {
    /// Each body's frame (the kinematic tree's), global.
    frames: &'a [Matrix3<f64>],
    centre: &'a [Vector3<f64>],
    velocity: &'a [Vector3<f64>],
    omega: &'a [Vector3<f64>],
}

impl BodyMotions for Motions<'_> {
    fn to_global(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        self.frames[body] * v
    }
    fn to_body(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        self.frames[body].tr_mul(v)
    }
    fn mass_centre(&self, body: usize) -> Vector3<f64> {
        self.centre[body]
    }
    fn mass_centre_velocity(&self, body: usize) -> Vector3<f64> {
        self.velocity[body]
    }
    fn angular_velocity(&self, body: usize) -> Vector3<f64> {
        self.omega[body]
    }
}

/// The spatial engine with its workspace.
#[derive(Debug, Clone)]
pub(crate) struct Spatial {
    model: Arc<Model>,
    elements: Vec<Element>,
    /// Each body's frame at the reference configuration (model axes).
    reference: Vec<Matrix3<f64>>,
    applied: AppliedForces,
    frames: Vec<Matrix3<f64>>,
    centre: Vec<Vector3<f64>>,
    velocity: Vec<Vector3<f64>>,
    omega: Vec<Vector3<f64>>,
    paths: Vec<PathPoint>,
    terms: Vec<Terms>,
}

impl Spatial {
    /// The engine of a spatial model whose bodies are the superelements
    /// `kinds` (body `e + 1` for `kinds[e]`).
    pub(crate) fn new(model: Arc<Model>, kinds: &[SuperelementKind]) -> Self {
        let tree = model.tree();
        let frames = tree.reference_frames();
        let elements = kinds
            .iter()
            .enumerate()
            .map(|(e, kind)| {
                let (i, frame) = (e + 1, &frames[e + 1]);
                let b = &model.bodies()[i];
                let w = frame.rotation;
                Element {
                    kind: *kind,
                    centre: frame.transform_point(tree.mass_centre(i)) - frame.origin,
                    mass: b.mass,
                    inertia: w * b.inertia * w.transpose(),
                }
            })
            .collect();
        let n = tree.len();
        let zero = Vector3::zeros();
        let rest =
            PathPoint { p: zero, dp: zero, ddp: zero, rotation: Matrix3::identity(), turn: zero };
        Self {
            elements,
            reference: frames.iter().map(|f| f.rotation).collect(),
            applied: model.new_applied_forces(),
            frames: vec![Matrix3::identity(); n],
            centre: vec![zero; n],
            velocity: vec![zero; n],
            omega: vec![zero; n],
            paths: vec![rest; n - 1],
            terms: vec![Terms { coupling: Vector6::zeros(), mass: 0.0, rhs: 0.0 }; n - 1],
            model,
        }
    }

    /// Forward dynamics: `q̈` at `(q, q̇)` from the closed-form equations.
    pub(crate) fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let w_b = euler::rotation(&q[3..7]);
        let rb = Vector3::new(q[0], q[1], q[2]);
        let vb = Vector3::new(v[0], v[1], v[2]);
        let omega = Vector3::new(v[3], v[4], v[5]);
        let chassis = &self.model.bodies()[0];

        // Positions and velocities of every body, for the force elements.
        self.frames[0] = w_b;
        self.centre[0] = rb;
        self.velocity[0] = vb;
        self.omega[0] = w_b * omega;
        for (e, el) in self.elements.iter().enumerate() {
            let (s, sd) = (q[7 + e], v[6 + e]);
            let path = el.kind.path(s, &el.centre);
            let i = e + 1;
            self.frames[i] = w_b * path.rotation * self.reference[i];
            self.centre[i] = rb + w_b * path.p;
            self.velocity[i] = vb + w_b * (omega.cross(&path.p) + path.dp * sd);
            self.omega[i] = w_b * (omega + path.turn * sd);
            self.paths[e] = path;
        }
        let motions = Motions {
            frames: &self.frames,
            centre: &self.centre,
            velocity: &self.velocity,
            omega: &self.omega,
        };
        self.model.applied_forces(&motions, &q[7..], &v[6..], &mut self.applied);

        // The chassis: M_BB = diag(m 1, J), its wrench and gyroscopic moment.
        let w0 = &self.applied.bodies[0];
        let j_c = &chassis.inertia;
        // M_BB's blocks: M_rr = m_total 1, M_rω, M_ωω.
        let (mut m_rr, mut m_rw, mut m_ww) = (chassis.mass, Matrix3::zeros(), *j_c);
        let mut rhs_r = w_b.tr_mul(&w0.force);
        let mut rhs_w = w_b.tr_mul(&w0.moment) - omega.cross(&(j_c * omega));
        for (e, el) in self.elements.iter().enumerate() {
            let path = &self.paths[e];
            let sd = v[6 + e];
            let (p, dp, k) = (path.p, path.dp, path.turn);
            let m = el.mass;
            let j = path.rotation * el.inertia * path.rotation.transpose();
            let px = p.cross_matrix();
            // Mass matrix shares.
            m_rr += m;
            m_rw -= px * m;
            m_ww += j - px * px * m;
            let jk = j * k;
            let ms = p.cross(&dp) * m + jk;
            let coupling = Vector6::new(m * dp.x, m * dp.y, m * dp.z, ms.x, ms.y, ms.z);
            let mass = m * dp.norm_squared() + k.dot(&jk);
            // Velocity products and applied forces, chassis components.
            let bias = omega.cross(&omega.cross(&p))
                + omega.cross(&dp) * (2.0 * sd)
                + path.ddp * (sd * sd);
            let w_e = omega + k * sd;
            let beta = omega.cross(&k) * sd;
            let w = &self.applied.bodies[e + 1];
            let f = w_b.tr_mul(&w.force) - bias * m;
            let n = w_b.tr_mul(&w.moment) - j * beta - w_e.cross(&(j * w_e));
            rhs_r += f;
            rhs_w += p.cross(&f) + n;
            let rhs = dp.dot(&f) + k.dot(&n) + self.applied.joints[e];
            self.terms[e] = Terms { coupling, mass, rhs };
        }
        // Eliminate every s̈ (each couples to the chassis only).
        let mut condensed = Matrix6::zeros();
        condensed.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * m_rr));
        condensed.fixed_view_mut::<3, 3>(0, 3).copy_from(&m_rw);
        condensed.fixed_view_mut::<3, 3>(3, 0).copy_from(&m_rw.transpose());
        condensed.fixed_view_mut::<3, 3>(3, 3).copy_from(&m_ww);
        let mut rhs = Vector6::new(rhs_r.x, rhs_r.y, rhs_r.z, rhs_w.x, rhs_w.y, rhs_w.z);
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
        let linear = w_b * Vector3::new(a_b[0], a_b[1], a_b[2]);
        qdd[..3].copy_from_slice(linear.as_slice());
        qdd[3..6].copy_from_slice(&a_b.as_slice()[3..6]);
        for (e, t) in self.terms.iter().enumerate() {
            qdd[6 + e] = (t.rhs - t.coupling.dot(&a_b)) / t.mass;
        }
        Ok(())
    }
}
