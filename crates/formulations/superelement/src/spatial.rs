//! The superelement formulation's spatial algebra: a chassis with six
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
//! α_e = ω̇ + k s̈ + β,                  β = ω × k ṡ + k' ṡ²
//! ```
//!
//! (a kinematic superelement of `k` coordinates moves at `Σ p'_a ṡ_a` and
//! `Σ k_a ṡ_a`, its `p'' ṡ²` and `k' ṡ²` at `σ²` along its rates'
//! direction, and gains a column `a` for each) and its Newton-Euler
//! equations projected on the partial velocities (`1`, `-p̃`, `p'` and
//! `0`, `1`, `k`) give its share of the mass matrix
//!
//! ```text
//! M_rr += m 1,   M_rω += -m p̃,   M_ωω += J - m p̃ p̃,
//! M_rs = m p',   M_ωs = m p × p' + J k,   M_ss = m |p'|² + kᵀ J k
//! (for columns a, b: M_{s_a s_b} = m p'_a · p'_b + k_aᵀ J k_b)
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

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use vehsim_kinematics::{Placement, euler};
use vehsim_model::{BodyMotions, Model, Wrench};

use crate::catalogue::{PathColumn, PathPose, SuperelementKind};
use crate::engine::{Algebra, Block, Rates, element_bodies};

/// One superelement of the catalogue: its type and its body.
#[derive(Debug, Clone, PartialEq)]
struct Element {
    kind: SuperelementKind,
    /// The body (its joint is the superelement's).
    body: usize,
    /// The mass centre from the joint origin (chassis frame at `s = 0`).
    centre: Vector3<f64>,
}

/// A body's mass and its inertia about its mass centre, chassis axes at
/// the reference configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SpatialInertia {
    mass: f64,
    inertia: Matrix3<f64>,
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

/// The chassis' pose and motion at a state.
pub(crate) struct Chassis {
    /// `W_B`, chassis axes to global.
    w_b: Matrix3<f64>,
    rb: Vector3<f64>,
    vb: Vector3<f64>,
    /// `ω`, chassis axes.
    omega: Vector3<f64>,
}

/// `M_BB`'s blocks (`M_rr = m_total 1`, `M_rω`, `M_ωω`) and the right-hand
/// side's, being summed.
pub(crate) struct Sums {
    m_rr: f64,
    m_rw: Matrix3<f64>,
    m_ww: Matrix3<f64>,
    rhs_r: Vector3<f64>,
    rhs_w: Vector3<f64>,
}

/// A spatial model's superelements and its bodies' motions.
#[derive(Debug, Clone)]
pub(crate) struct SpatialAlgebra {
    elements: Vec<Element>,
    /// Each body's frame at the reference configuration (model axes).
    reference: Vec<Matrix3<f64>>,
    frames: Vec<Matrix3<f64>>,
    centre: Vec<Vector3<f64>>,
    velocity: Vec<Vector3<f64>>,
    omega: Vec<Vector3<f64>>,
}

impl Algebra<6> for SpatialAlgebra {
    const CHASSIS_POSITIONS: usize = 7;

    type Chassis = Chassis;
    type Path = PathPose;
    type Column = PathColumn;
    type Inertia = SpatialInertia;
    type Sums = Sums;

    fn new(model: &Model, catalogue: &[(SuperelementKind, usize)]) -> Self {
        let tree = model.tree();
        let frames = tree.reference_frames();
        let elements = element_bodies(model, catalogue, &frames)
            .map(|(kind, body, centre)| Element { kind: *kind, body, centre })
            .collect();
        let n = tree.len();
        let zero = Vector3::zeros();
        Self {
            elements,
            reference: frames.iter().map(|f| f.rotation).collect(),
            frames: vec![Matrix3::identity(); n],
            centre: vec![zero; n],
            velocity: vec![zero; n],
            omega: vec![zero; n],
        }
    }

    fn inertia(model: &Model, i: usize, frame: &Placement) -> SpatialInertia {
        let w = frame.rotation;
        let body = &model.bodies()[i];
        SpatialInertia { mass: body.mass, inertia: w * body.inertia * w.transpose() }
    }

    fn path_of(pose: &PathPose) -> PathPose {
        *pose
    }

    fn column_of(column: &PathColumn) -> PathColumn {
        *column
    }

    #[inline]
    fn chassis(&mut self, q: &[f64], v: &[f64]) -> Chassis {
        let w_b = euler::rotation(&q[3..7]);
        let rb = Vector3::new(q[0], q[1], q[2]);
        let vb = Vector3::new(v[0], v[1], v[2]);
        let omega = Vector3::new(v[3], v[4], v[5]);
        self.frames[0] = w_b;
        self.centre[0] = rb;
        self.velocity[0] = vb;
        self.omega[0] = w_b * omega;
        Chassis { w_b, rb, vb, omega }
    }

    #[inline]
    fn catalogue_path(&self, e: usize, s: f64) -> (PathPose, PathColumn) {
        let el = &self.elements[e];
        el.kind.path(s, &el.centre).split()
    }

    #[inline(always)]
    fn place(
        &mut self,
        c: &Chassis,
        i: usize,
        path: &PathPose,
        columns: &[PathColumn],
        rates: &[f64],
    ) {
        let (mut velocity, mut omega) = (c.omega.cross(&path.p), c.omega);
        for (column, sd) in columns.iter().zip(rates) {
            velocity += column.dp * *sd;
            omega += column.turn * *sd;
        }
        self.frames[i] = if turns(path) {
            c.w_b * path.rotation * self.reference[i]
        } else {
            c.w_b * self.reference[i]
        };
        self.centre[i] = c.rb + c.w_b * path.p;
        self.velocity[i] = c.vb + c.w_b * velocity;
        self.omega[i] = c.w_b * omega;
    }

    #[inline]
    fn motions(&self) -> impl BodyMotions + '_ {
        Motions {
            frames: &self.frames,
            centre: &self.centre,
            velocity: &self.velocity,
            omega: &self.omega,
        }
    }

    /// `M_BB = diag(m 1, J)`, the chassis' wrench and gyroscopic moment.
    #[inline]
    fn chassis_sums(&self, model: &Model, c: &Chassis, w0: &Wrench) -> Sums {
        let chassis = &model.bodies()[0];
        let j_c = &chassis.inertia;
        Sums {
            m_rr: chassis.mass,
            m_rw: Matrix3::zeros(),
            m_ww: *j_c,
            rhs_r: c.w_b.tr_mul(&w0.force),
            rhs_w: c.w_b.tr_mul(&w0.moment) - c.omega.cross(&(j_c * c.omega)),
        }
    }

    #[inline(always)]
    fn body(
        c: &Chassis,
        inertia: &SpatialInertia,
        path: &PathPose,
        columns: &[PathColumn],
        rates: Rates<'_>,
        w: &Wrench,
        tau: &[f64],
        sums: &mut Sums,
        terms: Block<'_, 6>,
    ) {
        let omega = c.omega;
        let p = path.p;
        let m = inertia.mass;
        let j = if turns(path) {
            path.rotation * inertia.inertia * path.rotation.transpose()
        } else {
            inertia.inertia
        };
        let px = p.cross_matrix();
        // Mass matrix shares.
        sums.m_rr += m;
        sums.m_rw -= px * m;
        sums.m_ww += j - px * px * m;
        // Velocity products and applied forces, chassis components.
        let (mut bias, mut w_e, mut beta) =
            (omega.cross(&omega.cross(&p)), omega, Vector3::zeros());
        for (column, &sd) in columns.iter().zip(rates.s) {
            bias += omega.cross(&column.dp) * (2.0 * sd);
            w_e += column.turn * sd;
            beta += omega.cross(&column.turn) * sd;
        }
        let bias = bias + path.ddp * rates.square;
        let beta = beta + path.dturn * rates.square;
        let f = c.w_b.tr_mul(&w.force) - bias * m;
        let n = c.w_b.tr_mul(&w.moment) - j * beta - w_e.cross(&(j * w_e));
        sums.rhs_r += f;
        sums.rhs_w += p.cross(&f) + n;
        // Each column's coupling, mass and right-hand side.
        let k = columns.len();
        for (a, (column, tau)) in columns.iter().zip(tau).enumerate() {
            let (dp, jk) = (column.dp, j * column.turn);
            let ms = p.cross(&dp) * m + jk;
            terms.coupling[a] += Vector6::new(m * dp.x, m * dp.y, m * dp.z, ms.x, ms.y, ms.z);
            terms.mass[a * k + a] += m * dp.norm_squared() + column.turn.dot(&jk);
            for (b, other) in columns.iter().enumerate().skip(a + 1) {
                let mass = m * dp.dot(&other.dp) + other.turn.dot(&jk);
                terms.mass[a * k + b] += mass;
                terms.mass[b * k + a] += mass;
            }
            terms.rhs[a] += dp.dot(&f) + column.turn.dot(&n) + tau;
        }
    }

    #[inline]
    fn system(s: Sums) -> (Matrix6<f64>, Vector6<f64>) {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * s.m_rr));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&s.m_rw);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&s.m_rw.transpose());
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&s.m_ww);
        let (r, w) = (s.rhs_r, s.rhs_w);
        (m, Vector6::new(r.x, r.y, r.z, w.x, w.y, w.z))
    }

    /// `r̈_B = W_B a'`, `ω̇`.
    #[inline]
    fn chassis_acceleration(c: &Chassis, a_b: &Vector6<f64>, qdd: &mut [f64]) {
        let linear = c.w_b * Vector3::new(a_b[0], a_b[1], a_b[2]);
        qdd[..3].copy_from_slice(linear.as_slice());
        qdd[3..6].copy_from_slice(&a_b.as_slice()[3..6]);
    }
}

/// Whether a body turns relative to the chassis (`R ≠ 1`). A strut's body
/// does not, and its products with `R` are skipped: the same values (a
/// product with the identity is exact) for 2 of the 3 × 3 products per body
/// and evaluation (`docs/performance.md`).
#[inline]
fn turns(path: &PathPose) -> bool {
    path.rotation != Matrix3::identity()
}
