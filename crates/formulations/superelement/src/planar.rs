//! The superelement formulation's planar algebra: a chassis
//! `(x_B, y_B, θ_B)` carrying superelements in the X-Y plane, in the
//! closed form of `docs/superelement.md`.

use nalgebra::{Matrix3, Vector2, Vector3};
use vehsim_kinematics::Placement;
use vehsim_kinematics::angle::sin_cos;
use vehsim_kinematics::planar::{self, perp, rotate};
use vehsim_model::{BodyMotions, Model, Wrench};

use crate::catalogue::{PathColumn, PathPose, SuperelementKind};
use crate::engine::{Algebra, Block, Rates, element_bodies};

/// A point of a planar superelement's body on its path, in chassis
/// coordinates, without its columns: where it is, the body's angle, and
/// their velocity-product accelerations per `σ²` (`ṡ²` for one coordinate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlanarPath {
    /// Position `p(s)` relative to the chassis mass centre.
    pub(crate) p: Vector2<f64>,
    /// `p''(s)`.
    pub(crate) ddp: Vector2<f64>,
    /// The body's angle relative to the chassis, `φ(s)`.
    pub(crate) angle: f64,
    /// `φ''(s)` (zero for both types of the catalogue).
    pub(crate) ddangle: f64,
}

/// One column of a planar body's path Jacobian: `∂p/∂s_a` and `∂φ/∂s_a`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlanarColumn {
    /// `p'(s) = ∂p/∂s`.
    pub(crate) dp: Vector2<f64>,
    /// `φ'(s)`.
    pub(crate) dangle: f64,
}

impl PlanarPath {
    /// The planar form of a pose in 3-D whose motion lies in the X-Y
    /// plane (a kinematic superelement's body).
    pub(crate) fn of(pose: &PathPose) -> Self {
        let r = &pose.rotation;
        Self {
            p: Vector2::new(pose.p.x, pose.p.y),
            ddp: Vector2::new(pose.ddp.x, pose.ddp.y),
            angle: r[(1, 0)].atan2(r[(0, 0)]),
            ddangle: pose.dturn.z,
        }
    }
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
    /// frame at `s = 0`) at joint variable `s`, with its column.
    #[inline]
    pub(crate) fn path(&self, s: f64, rho: &Vector2<f64>) -> (PlanarPath, PlanarColumn) {
        match *self {
            Self::TranslationalStrut { attachment, axis } => (
                PlanarPath {
                    p: attachment + axis * s + rho,
                    ddp: Vector2::zeros(),
                    angle: 0.0,
                    ddangle: 0.0,
                },
                PlanarColumn { dp: axis, dangle: 0.0 },
            ),
            Self::TrailingArm { pivot, sign } => {
                let (sin, cos) = sin_cos(sign * s);
                let r = rotate(cos, sin, rho);
                (
                    PlanarPath { p: pivot + r, ddp: -r, angle: sign * s, ddangle: 0.0 },
                    PlanarColumn { dp: perp(&r) * sign, dangle: sign },
                )
            }
        }
    }
}

/// One superelement of the catalogue: its type and its body.
#[derive(Debug, Clone, PartialEq)]
struct Element {
    kind: PlanarKind,
    /// The body (its joint is the superelement's).
    body: usize,
    /// The mass centre from the joint origin (chassis frame at `s = 0`).
    centre: Vector2<f64>,
}

/// A body's mass and its moment of inertia about its mass centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlanarInertia {
    mass: f64,
    inertia: f64,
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

/// The chassis' pose and motion at a state.
pub(crate) struct Chassis {
    theta: f64,
    cos: f64,
    sin: f64,
    omega: f64,
    rb: Vector2<f64>,
    vb: Vector2<f64>,
}

impl Chassis {
    /// `A(θ_B) u`.
    #[inline]
    fn rotate(&self, u: &Vector2<f64>) -> Vector2<f64> {
        planar::rotate(self.cos, self.sin, u)
    }
}

/// A planar model's superelements and its bodies' motions: a chassis
/// `(x_B, y_B, θ_B)` carrying superelements in the plane.
#[derive(Debug, Clone)]
pub(crate) struct PlanarAlgebra {
    elements: Vec<Element>,
    reference: Vec<Matrix3<f64>>,
    heights: Vec<f64>,
    orientation: Vec<(f64, f64)>,
    centre: Vec<Vector3<f64>>,
    velocity: Vec<Vector3<f64>>,
    omega: Vec<f64>,
}

impl Algebra<3> for PlanarAlgebra {
    const CHASSIS_POSITIONS: usize = 3;

    type Chassis = Chassis;
    type Path = PlanarPath;
    type Column = PlanarColumn;
    type Inertia = PlanarInertia;
    type Sums = (Matrix3<f64>, Vector3<f64>);

    fn new(model: &Model, catalogue: &[(SuperelementKind, usize)]) -> Self {
        let tree = model.tree();
        let frames = tree.reference_frames();
        let planar = |v: Vector3<f64>| Vector2::new(v.x, v.y);
        let elements = element_bodies(model, catalogue, &frames)
            .map(|(kind, body, centre)| Element {
                kind: PlanarKind::of(kind),
                body,
                centre: planar(centre),
            })
            .collect();
        let n = tree.len();
        Self {
            elements,
            reference: frames.iter().map(|f| f.rotation).collect(),
            heights: (0..n).map(|i| frames[i].transform_point(tree.mass_centre(i)).z).collect(),
            orientation: vec![(1.0, 0.0); n],
            centre: vec![Vector3::zeros(); n],
            velocity: vec![Vector3::zeros(); n],
            omega: vec![0.0; n],
        }
    }

    fn inertia(model: &Model, i: usize, frame: &Placement) -> PlanarInertia {
        let body = &model.bodies()[i];
        PlanarInertia { mass: body.mass, inertia: body.moment_about_z(&frame.rotation) }
    }

    fn path_of(pose: &PathPose) -> PlanarPath {
        PlanarPath::of(pose)
    }

    fn column_of(column: &PathColumn) -> PlanarColumn {
        PlanarColumn { dp: Vector2::new(column.dp.x, column.dp.y), dangle: column.turn.z }
    }

    #[inline]
    fn chassis(&mut self, q: &[f64], v: &[f64]) -> Chassis {
        let (theta, omega) = (q[2], v[2]);
        let (sin, cos) = sin_cos(theta);
        let (rb, vb) = (Vector2::new(q[0], q[1]), Vector2::new(v[0], v[1]));
        self.orientation[0] = (cos, sin);
        self.centre[0] = Vector3::new(rb.x, rb.y, self.heights[0]);
        self.velocity[0] = Vector3::new(vb.x, vb.y, 0.0);
        self.omega[0] = omega;
        Chassis { theta, cos, sin, omega, rb, vb }
    }

    #[inline]
    fn catalogue_path(&self, e: usize, s: f64) -> (PlanarPath, PlanarColumn) {
        let el = &self.elements[e];
        el.kind.path(s, &el.centre)
    }

    #[inline(always)]
    fn place(
        &mut self,
        chassis: &Chassis,
        i: usize,
        path: &PlanarPath,
        columns: &[PlanarColumn],
        rates: &[f64],
    ) {
        let ap = chassis.rotate(&path.p);
        let c = chassis.rb + ap;
        let (mut cv, mut omega) = (chassis.vb + perp(&ap) * chassis.omega, chassis.omega);
        for (column, sd) in columns.iter().zip(rates) {
            cv += chassis.rotate(&column.dp) * *sd;
            omega += column.dangle * sd;
        }
        self.orientation[i] = if path.angle == 0.0 {
            (chassis.cos, chassis.sin)
        } else {
            let (s, c) = sin_cos(chassis.theta + path.angle);
            (c, s)
        };
        self.centre[i] = Vector3::new(c.x, c.y, self.heights[i]);
        self.velocity[i] = Vector3::new(cv.x, cv.y, 0.0);
        self.omega[i] = omega;
    }

    #[inline]
    fn motions(&self) -> impl BodyMotions + '_ {
        Motions {
            orientation: &self.orientation,
            reference: &self.reference,
            centre: &self.centre,
            velocity: &self.velocity,
            omega: &self.omega,
        }
    }

    /// `M_BB = diag(m, m, J)`, `Q_B` the chassis' applied wrench.
    #[inline]
    fn chassis_sums(&self, model: &Model, _chassis: &Chassis, w0: &Wrench) -> Self::Sums {
        let chassis = &model.bodies()[0];
        let m_bb = Matrix3::from_diagonal(&Vector3::new(
            chassis.mass,
            chassis.mass,
            chassis.inertia[(2, 2)],
        ));
        (m_bb, Vector3::new(w0.force.x, w0.force.y, w0.moment.z))
    }

    #[inline(always)]
    fn body(
        chassis: &Chassis,
        inertia: &PlanarInertia,
        path: &PlanarPath,
        columns: &[PlanarColumn],
        rates: Rates<'_>,
        w: &Wrench,
        tau: &[f64],
        (m_bb, rhs_b): &mut Self::Sums,
        terms: Block<'_, 3>,
    ) {
        let omega = chassis.omega;
        let (ap, addp) = (chassis.rotate(&path.p), chassis.rotate(&path.ddp));
        let eap = perp(&ap);
        let (m, j) = (inertia.mass, inertia.inertia);
        // M_BB += m [1 0 (EAp)x; 0 1 (EAp)y; . . |p|²] + J e₃e₃ᵀ
        m_bb[(0, 0)] += m;
        m_bb[(1, 1)] += m;
        m_bb[(0, 2)] += m * eap.x;
        m_bb[(2, 0)] += m * eap.x;
        m_bb[(1, 2)] += m * eap.y;
        m_bb[(2, 1)] += m * eap.y;
        m_bb[(2, 2)] += m * path.p.norm_squared() + j;
        // Velocity products: m times the mass centre's acceleration at q̈ = 0,
        // J times the angular one (φ'' ṡ², zero in the catalogue).
        let mut bias = -ap * (omega * omega);
        for (column, &sd) in columns.iter().zip(rates.s) {
            bias += perp(&chassis.rotate(&column.dp)) * (2.0 * omega * sd);
        }
        let bias = (bias + addp * rates.square) * m;
        let spin = j * path.ddangle * rates.square;
        // Applied: Q = J_cᵀ F + (angular Jacobian)ᵀ N, and τ on s.
        let f = Vector2::new(w.force.x, w.force.y);
        let qb = Vector3::new(f.x, f.y, eap.dot(&f) + w.moment.z - spin)
            - Vector3::new(bias.x, bias.y, eap.dot(&bias));
        *rhs_b += qb;
        // Each column: M_Bs = m [A p'; (EAp)·(A p')] + J [0; 0; φ'],
        // M_ss = m |p'|² + J φ'² (m p'_a·p'_b + J φ'_a φ'_b between two).
        let n = columns.len();
        for (a, (column, tau)) in columns.iter().zip(tau).enumerate() {
            let (adp, k) = (chassis.rotate(&column.dp), column.dangle);
            terms.coupling[a] += Vector3::new(m * adp.x, m * adp.y, m * eap.dot(&adp) + j * k);
            terms.mass[a * n + a] += m * column.dp.norm_squared() + j * k * k;
            for (b, other) in columns.iter().enumerate().skip(a + 1) {
                let mass = m * column.dp.dot(&other.dp) + j * k * other.dangle;
                terms.mass[a * n + b] += mass;
                terms.mass[b * n + a] += mass;
            }
            terms.rhs[a] += adp.dot(&f) + k * (w.moment.z - spin) + tau - adp.dot(&bias);
        }
    }

    #[inline]
    fn system(sums: Self::Sums) -> (Matrix3<f64>, Vector3<f64>) {
        sums
    }

    #[inline]
    fn chassis_acceleration(_chassis: &Chassis, a_b: &Vector3<f64>, qdd: &mut [f64]) {
        qdd[..3].copy_from_slice(a_b.as_slice());
    }
}
