//! The Cartesian formulation in three dimensions (Nikravesh's Euler-parameter
//! form): every body's mass centre `r_i` and the Euler parameters `p_i` of
//! its central principal axes, velocities `ṙ_i` (global) and `ω'_i` (the
//! angular velocity in those axes), five constraints per joint, and the
//! Newton-Euler equations
//!
//! ```text
//! m_i r̈_i = f_i,   J'_i ω̇'_i = n'_i - ω'_i × J'_i ω'_i,   ṗ_i = ½ p_i ⊗ (0, ω'_i)
//! ```
//!
//! with `J'_i` diagonal, so `M = diag(m_i 1, J'_i)` is diagonal as in the
//! plane and Eq. (2) is solved by the same tree-sparse LDLᵀ in 6 × 6 and
//! 5 × 5 blocks. The normalization constraint `p_iᵀ p_i = 1` of each body
//! holds at the velocity level by construction (`d|p|²/dt = 0` for
//! `ṗ = ½ p ⊗ (0, ω')`); at the position level every step ends with `p_i`
//! divided by its norm, and the projection corrects rotations by
//! `p ← p ⊗ exp(½ (0, δπ'))`. `docs/spatial.md` derives the rows.

use nalgebra::{Matrix3, Quaternion, SMatrix, SVector, UnitQuaternion, Vector3};
use vehsim_kinematics::{JointKind, KinematicState, RowDirection, Side, euler};
use vehsim_model::{BodyMotions, Model, Wrench};

use crate::algebra::{Algebra, BodyPose, Constants, Joint, Rows};
use crate::formulation::JointReaction;

type Row5 = SVector<f64, 5>;
pub(crate) type Jacobian = SMatrix<f64, 5, 6>;

/// A body's coordinates at a state: mass centre, principal axes `A`, and
/// their motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pose {
    r: Vector3<f64>,
    /// `A(p)`: principal axes to global.
    a: Matrix3<f64>,
    v: Vector3<f64>,
    /// `ω'`, principal axes.
    w_body: Vector3<f64>,
    /// `ω = A ω'`, global.
    w: Vector3<f64>,
}

impl BodyPose for Pose {
    fn rest() -> Self {
        let z = Vector3::zeros();
        Self { r: z, a: Matrix3::identity(), v: z, w_body: z, w: z }
    }

    #[inline]
    fn at(q: &[f64], qd: &[f64], body: usize) -> Self {
        let (k, j) = (7 * body, 6 * body);
        let a = euler::rotation(&q[k + 3..k + 7]);
        let w_body = Vector3::new(qd[j + 3], qd[j + 4], qd[j + 5]);
        Self {
            r: Vector3::new(q[k], q[k + 1], q[k + 2]),
            a,
            v: Vector3::new(qd[j], qd[j + 1], qd[j + 2]),
            w_body,
            w: a * w_body,
        }
    }
}

/// A joint's geometry in each body's principal axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Local {
    /// The joint point from the parent's mass centre (parent axes).
    on_parent: Vector3<f64>,
    /// The child's joint origin from its mass centre (child axes).
    on_child: Vector3<f64>,
    /// The joint axis `u` and two directions across it, `a` and `b`
    /// (`u = a × b`): in the parent's axes, and in the child's.
    parent_axes: [Vector3<f64>; 3],
    child_axes: [Vector3<f64>; 3],
}

/// A spatial joint between a parent and a child body.
pub(crate) type SpatialJoint = Joint<Local>;

/// From the parent's and the child's mass centre to the child's joint
/// origin (where a translational joint's force acts), global components.
pub(crate) type Levers = (Vector3<f64>, Vector3<f64>);

/// The joint's points and directions at a state, global components.
struct Geometry {
    /// `A_p s_p`, `A_c s_c`: from each mass centre to the joint.
    arm_p: Vector3<f64>,
    arm_c: Vector3<f64>,
    /// `d = P_c - P_p`, its rate and its velocity-product acceleration.
    d: Vector3<f64>,
    d_dot: Vector3<f64>,
    d_bias: Vector3<f64>,
    /// The parent's `u, a, b` and the child's.
    p: [Vector3<f64>; 3],
    c: [Vector3<f64>; 3],
}

/// One constraint row `Φ = x_p · y_c` between a parent direction and a
/// child direction (Nikravesh's dot-1): value, Jacobian blocks on the
/// angular velocities `ω'_p`, `ω'_c`, rate and `γ`.
fn dot1(
    x: &Vector3<f64>,
    y: &Vector3<f64>,
    p: &Pose,
    c: &Pose,
) -> (f64, Vector3<f64>, Vector3<f64>, f64, f64) {
    let n = x.cross(y);
    let (wx, wy) = (p.w.cross(x), c.w.cross(y));
    let gamma = -(p.w.cross(&wx).dot(y) + 2.0 * wx.dot(&wy) + x.dot(&c.w.cross(&wy)));
    (x.dot(y), p.a.tr_mul(&n), -c.a.tr_mul(&n), (p.w - c.w).dot(&n), gamma)
}

impl SpatialJoint {
    fn geometry(&self, p: &Pose, c: &Pose) -> Geometry {
        let arm_p = p.a * self.local.on_parent;
        let arm_c = c.a * self.local.on_child;
        Geometry {
            arm_p,
            arm_c,
            d: c.r + arm_c - p.r - arm_p,
            d_dot: c.v + c.w.cross(&arm_c) - p.v - p.w.cross(&arm_p),
            d_bias: c.w.cross(&c.w.cross(&arm_c)) - p.w.cross(&p.w.cross(&arm_p)),
            p: self.local.parent_axes.map(|x| p.a * x),
            c: self.local.child_axes.map(|x| c.a * x),
        }
    }

    /// The five rows of the joint at a state: `Φ`, `Φ̇ = Φ_Q Q̇`, `γ`, and
    /// the Jacobian blocks on the parent's and the child's velocities
    /// `(ṙ, ω')`.
    ///
    /// Translational: `u_p·a_c = u_p·b_c = a_p·b_c = 0` (no relative
    /// rotation) and `a_p·d = b_p·d = 0` (no offset across the axis).
    /// Revolute: `d = 0` (the joint points coincide) and
    /// `u_p·a_c = u_p·b_c = 0` (the axes stay parallel).
    ///
    /// The Jacobian blocks go straight into `d_parent`, `d_child` (their
    /// structural zeros are never written: they stay as they were made).
    #[inline]
    fn rows<'a>(
        &self,
        p: &Pose,
        c: &Pose,
        d_parent: &'a mut Jacobian,
        d_child: &'a mut Jacobian,
    ) -> Writer<'a> {
        let g = self.geometry(p, c);
        let mut r = Writer::zero(d_parent, d_child);
        let [u, a, b] = g.p;
        let [_, ac, bc] = g.c;
        match self.kind {
            JointKind::Translational => {
                r.angular(0, &u, &ac, p, c);
                r.angular(1, &u, &bc, p, c);
                r.angular(2, &a, &bc, p, c);
                // x_p · d for x = a, b.
                for (k, x) in [(3, a), (4, b)] {
                    let wx = p.w.cross(&x);
                    r.phi[k] = x.dot(&g.d);
                    r.phi_dot[k] = wx.dot(&g.d) + x.dot(&g.d_dot);
                    r.gamma[k] =
                        -(p.w.cross(&wx).dot(&g.d) + 2.0 * wx.dot(&g.d_dot) + x.dot(&g.d_bias));
                    let jp = p.a.tr_mul(&x.cross(&(g.d + g.arm_p)));
                    let jc = c.a.tr_mul(&g.arm_c.cross(&x));
                    r.d_parent.fixed_view_mut::<1, 3>(k, 0).copy_from(&(-x).transpose());
                    r.d_parent.fixed_view_mut::<1, 3>(k, 3).copy_from(&jp.transpose());
                    r.d_child.fixed_view_mut::<1, 3>(k, 0).copy_from(&x.transpose());
                    r.d_child.fixed_view_mut::<1, 3>(k, 3).copy_from(&jc.transpose());
                }
            }
            JointKind::Revolute => {
                for k in 0..3 {
                    r.phi[k] = g.d[k];
                    r.phi_dot[k] = g.d_dot[k];
                    r.gamma[k] = -g.d_bias[k];
                }
                let id = Matrix3::identity();
                // ḋ = v_c - S̃_c A_c ω'_c - v_p + S̃_p A_p ω'_p.
                r.d_parent.fixed_view_mut::<3, 3>(0, 0).copy_from(&-id);
                r.d_parent.fixed_view_mut::<3, 3>(0, 3).copy_from(&(g.arm_p.cross_matrix() * p.a));
                r.d_child.fixed_view_mut::<3, 3>(0, 0).copy_from(&id);
                r.d_child.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-g.arm_c.cross_matrix() * c.a));
                r.angular(3, &u, &ac, p, c);
                r.angular(4, &u, &bc, p, c);
            }
        }
        r.value = self.value_of(&g, p, c);
        r.levers = (g.arm_p + g.d, g.arm_c);
        r
    }

    /// `Φ` and `Φ̇` without the Jacobian (a state's violation).
    fn residual(&self, p: &Pose, c: &Pose) -> (f64, f64) {
        let (mut d_parent, mut d_child) = (Jacobian::zeros(), Jacobian::zeros());
        let r = self.rows(p, c, &mut d_parent, &mut d_child);
        (r.phi.amax(), r.phi_dot.amax())
    }

    /// The joint variable (the angle wrapped to (-π, π]) and its rate.
    fn value_of(&self, g: &Geometry, p: &Pose, c: &Pose) -> (f64, f64) {
        let [u, a, _] = g.p;
        match self.kind {
            JointKind::Translational => (u.dot(&g.d), p.w.cross(&u).dot(&g.d) + u.dot(&g.d_dot)),
            JointKind::Revolute => {
                let ac = g.c[1];
                (a.cross(&ac).dot(&u).atan2(a.dot(&ac)), (c.w - p.w).dot(&u))
            }
        }
    }

    /// The joint acceleration from the bodies' accelerations `(r̈, ω̇')`.
    fn acceleration(&self, p: &Pose, c: &Pose, ap: &[f64], ac: &[f64]) -> f64 {
        let g = self.geometry(p, c);
        let u = g.p[0];
        let (alpha_p, alpha_c) =
            (p.a * Vector3::new(ap[3], ap[4], ap[5]), c.a * Vector3::new(ac[3], ac[4], ac[5]));
        match self.kind {
            JointKind::Translational => {
                let d_ddot = Vector3::new(ac[0], ac[1], ac[2]) + alpha_c.cross(&g.arm_c)
                    - Vector3::new(ap[0], ap[1], ap[2])
                    - alpha_p.cross(&g.arm_p)
                    + g.d_bias;
                let u_dot = p.w.cross(&u);
                let u_ddot = alpha_p.cross(&u) + p.w.cross(&u_dot);
                u_ddot.dot(&g.d) + 2.0 * u_dot.dot(&g.d_dot) + u.dot(&d_ddot)
            }
            JointKind::Revolute => (alpha_c - alpha_p).dot(&u) + (c.w - p.w).dot(&p.w.cross(&u)),
        }
    }

    /// The forces of a generalized force `tau` on the joint variable:
    /// `(force, moment about the mass centre)` on the parent and on the
    /// child, global components. A torque pair for a revolute joint; for a
    /// translational one `τ u_p` on the child's joint origin and `-τ u_p`
    /// on the parent at the same point, `levers` from each mass centre to
    /// it ([`Writer::levers`]).
    fn forces(&self, p: &Pose, levers: &Levers, tau: f64) -> [(Vector3<f64>, Vector3<f64>); 2] {
        let u = p.a * self.local.parent_axes[0];
        let z = Vector3::zeros();
        match self.kind {
            JointKind::Revolute => [(z, -u * tau), (z, u * tau)],
            JointKind::Translational => {
                let f = u * tau;
                [(-f, -levers.0.cross(&f)), (f, levers.1.cross(&f))]
            }
        }
    }
}

/// The rows of one joint at a state (its Jacobian blocks written in place).
struct Writer<'a> {
    phi: Row5,
    phi_dot: Row5,
    gamma: Row5,
    d_parent: &'a mut Jacobian,
    d_child: &'a mut Jacobian,
    value: (f64, f64),
    /// From the parent's and the child's mass centre to the child's joint
    /// origin (where a translational joint's force acts).
    levers: Levers,
}

impl<'a> Writer<'a> {
    /// Row `k` as the dot-1 constraint `x_p · y_c = 0` ([`dot1`]).
    fn angular(&mut self, k: usize, x: &Vector3<f64>, y: &Vector3<f64>, p: &Pose, c: &Pose) {
        let (phi, jp, jc, rate, gamma) = dot1(x, y, p, c);
        self.phi[k] = phi;
        self.phi_dot[k] = rate;
        self.gamma[k] = gamma;
        self.d_parent.fixed_view_mut::<1, 3>(k, 3).copy_from(&jp.transpose());
        self.d_child.fixed_view_mut::<1, 3>(k, 3).copy_from(&jc.transpose());
    }

    fn zero(d_parent: &'a mut Jacobian, d_child: &'a mut Jacobian) -> Self {
        let z = Row5::zeros();
        let zero = Vector3::zeros();
        Self {
            phi: z,
            phi_dot: z,
            gamma: z,
            d_parent,
            d_child,
            value: (0.0, 0.0),
            levers: (zero, zero),
        }
    }
}

/// The bodies' absolute coordinates as the force elements see them: a
/// body's frame (the kinematic tree's) is `A_i C_i`, with `C_i` its
/// orientation in its principal axes.
struct Motions<'a> {
    poses: &'a [Pose],
    frames: &'a [Matrix3<f64>],
}

impl BodyMotions for Motions<'_> {
    fn to_global(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        self.poses[body].a * (self.frames[body] * v)
    }
    fn to_body(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        self.frames[body].tr_mul(&self.poses[body].a.tr_mul(v))
    }
    fn mass_centre(&self, body: usize) -> Vector3<f64> {
        self.poses[body].r
    }
    fn mass_centre_velocity(&self, body: usize) -> Vector3<f64> {
        self.poses[body].v
    }
    fn angular_velocity(&self, body: usize) -> Vector3<f64> {
        self.poses[body].w
    }
}

/// The principal axes of an inertia tensor `tensor` (model axes) as a
/// proper rotation `P` (columns the axes) and the principal moments; the
/// model's own axes when the tensor is already diagonal in them.
fn principal_axes(tensor: &Matrix3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let scale = tensor.abs().max();
    let off = tensor[(0, 1)].abs().max(tensor[(0, 2)].abs()).max(tensor[(1, 2)].abs());
    if off <= 1e-15 * scale {
        return (Matrix3::identity(), tensor.diagonal());
    }
    let eigen = tensor.symmetric_eigen();
    let mut axes = eigen.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.set_column(2, &(-axes.column(2)));
    }
    (axes, eigen.eigenvalues)
}

/// Euler parameters (scalar first) of a rotation matrix.
fn parameters(r: &Matrix3<f64>) -> Quaternion<f64> {
    let q = UnitQuaternion::from_matrix(r);
    *q.quaternion()
}

/// A spatial model's constants: each body's mass centre and the Euler
/// parameters of its central principal axes, velocities `(ṙ_i, ω'_i)`,
/// five constraints per joint; the state is the 7 positions then the 6
/// velocities of every body.
#[derive(Debug, Clone)]
pub(crate) struct SpatialAlgebra {
    /// Each body's kinematic frame in its principal axes (`C_i`).
    frames: Vec<Matrix3<f64>>,
    /// Each body's principal axes at the reference configuration (`P_i`,
    /// model axes) and their Euler parameters.
    principal: Vec<Matrix3<f64>>,
    principal_parameters: Vec<Quaternion<f64>>,
    /// Each body's principal moments.
    moments: Vec<Vector3<f64>>,
}

impl SpatialAlgebra {
    /// The chassis' Euler parameters and body-axes angular velocity from
    /// its principal ones: `e = p_0 ⊗ π_0*`, `ω = P_0 ω'_0`.
    fn chassis(&self, p: Quaternion<f64>, w: Vector3<f64>) -> ([f64; 4], Vector3<f64>) {
        let e = p * self.principal_parameters[0].conjugate();
        ([e.w, e.i, e.j, e.k], self.principal[0] * w)
    }
}

impl Algebra<6, 5> for SpatialAlgebra {
    const POSITIONS: usize = 7;
    const UNWRAPS: bool = true;

    type Pose = Pose;
    type Local = Local;
    type Cache = Levers;

    fn local_vector(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        // At the reference configuration the principal axes are `P_i`.
        self.principal[body].tr_mul(v)
    }

    fn reference_pose(&self, model: &Model, body: usize) -> Pose {
        let tree = model.tree();
        let c = tree.reference_frames()[body].transform_point(tree.mass_centre(body));
        Pose { r: c, a: self.principal[body], ..Pose::rest() }
    }

    fn side(pose: &Pose, arm: &Vector3<f64>) -> Side {
        let arm = pose.a * arm;
        Side {
            point: pose.r + arm,
            velocity: pose.v + pose.w.cross(&arm),
            rotation: pose.a,
            angular: pose.w,
            // ω̇ = A ω̇' (ω × A ω' = 0): no angular velocity product.
            acceleration: pose.w.cross(&pose.w.cross(&arm)),
            angular_acceleration: Vector3::zeros(),
        }
    }

    fn row_block(pose: &Pose, point: &Vector3<f64>, d: &RowDirection) -> SVector<f64, 6> {
        // d · (ṙ + ω × arm, ω) with ω = A ω': ω' · Aᵀ (arm × d_lin + d_ang).
        let turn = pose.a.tr_mul(&((point - pose.r).cross(&d.linear) + d.angular));
        SVector::<f64, 6>::new(d.linear.x, d.linear.y, d.linear.z, turn.x, turn.y, turn.z)
    }

    fn held(reference: &Pose, now: &Pose) -> SVector<f64, 6> {
        let r = now.r - reference.r;
        // The rotation vector in the body's axes, to first order.
        let w = reference.a.tr_mul(&now.a);
        let turn =
            Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]) * 0.5;
        SVector::<f64, 6>::new(r.x, r.y, r.z, turn.x, turn.y, turn.z)
    }

    fn new(model: &Model) -> Constants<Self, Local, 6> {
        let tree = model.tree();
        let n = tree.len();
        let frames = tree.reference_frames();
        let centre = |i: usize| frames[i].transform_point(tree.mass_centre(i));
        let mut principal = Vec::with_capacity(n);
        let mut moments = Vec::with_capacity(n);
        let mut body_frames = Vec::with_capacity(n);
        for (i, body) in model.bodies().iter().enumerate() {
            let w = frames[i].rotation;
            let (p, m) = principal_axes(&(w * body.inertia * w.transpose()));
            principal.push(p);
            moments.push(m);
            body_frames.push(p.transpose() * w);
        }
        let joints = Joint::of_tree(model, |p, i| {
            let origin = frames[i].origin;
            let axes = [2, 0, 1].map(|k| frames[i].rotation.column(k).into_owned());
            Local {
                on_parent: principal[p].tr_mul(&(origin - centre(p))),
                on_child: principal[i].tr_mul(&(origin - centre(i))),
                parent_axes: axes.map(|x| principal[p].tr_mul(&x)),
                child_axes: axes.map(|x| principal[i].tr_mul(&x)),
            }
        });
        let mass = model
            .bodies()
            .iter()
            .zip(&moments)
            .map(|(b, m)| SVector::from([b.mass, b.mass, b.mass, m.x, m.y, m.z]))
            .collect();
        let algebra = Self {
            frames: body_frames,
            principal_parameters: principal.iter().map(parameters).collect(),
            principal,
            moments,
        };
        Constants { algebra, joints, mass }
    }

    #[inline]
    fn rows(
        j: &SpatialJoint,
        p: &Pose,
        c: &Pose,
        d_parent: &mut Jacobian,
        d_child: &mut Jacobian,
    ) -> Rows<5, Levers> {
        let r = j.rows(p, c, d_parent, d_child);
        Rows { phi: r.phi, phi_dot: r.phi_dot, gamma: r.gamma, value: r.value, cache: r.levers }
    }

    fn residual(j: &SpatialJoint, p: &Pose, c: &Pose) -> (f64, f64) {
        j.residual(p, c)
    }

    fn value(j: &SpatialJoint, p: &Pose, c: &Pose) -> (f64, f64) {
        j.value_of(&j.geometry(p, c), p, c)
    }

    fn acceleration(
        j: &SpatialJoint,
        p: &Pose,
        c: &Pose,
        ap: &SVector<f64, 6>,
        ac: &SVector<f64, 6>,
    ) -> f64 {
        j.acceleration(p, c, ap.as_slice(), ac.as_slice())
    }

    #[inline]
    fn joint_forces(
        j: &SpatialJoint,
        p: &Pose,
        c: &Pose,
        levers: &Levers,
        tau: f64,
    ) -> [SVector<f64, 6>; 2] {
        let [(fp, np), (fc, nc)] = j.forces(p, levers, tau);
        // Moments in each body's principal axes.
        let (np, nc) = (p.a.tr_mul(&np), c.a.tr_mul(&nc));
        [
            SVector::from([fp.x, fp.y, fp.z, np.x, np.y, np.z]),
            SVector::from([fc.x, fc.y, fc.z, nc.x, nc.y, nc.z]),
        ]
    }

    #[inline]
    fn motions<'a>(&'a self, poses: &'a [Pose]) -> impl BodyMotions + 'a {
        Motions { poses, frames: &self.frames }
    }

    /// `(f_i, n'_i - ω'_i × J'_i ω'_i)`.
    #[inline]
    fn body_force(&self, i: usize, pose: &Pose, w: &Wrench) -> SVector<f64, 6> {
        let wb = pose.w_body;
        let gyroscopic = wb.cross(&self.moments[i].component_mul(&wb));
        let n = pose.a.tr_mul(&w.moment) - gyroscopic;
        SVector::from([w.force.x, w.force.y, w.force.z, n.x, n.y, n.z])
    }

    fn reaction(child: &Pose, f: &SVector<f64, 6>) -> JointReaction {
        JointReaction {
            force: Vector3::new(f[0], f[1], f[2]),
            moment: child.a * Vector3::new(f[3], f[4], f[5]),
        }
    }

    #[inline]
    fn position_rate(q: &[f64], qd: &[f64], dq: &mut [f64]) {
        for ((dq, q), qd) in dq.chunks_exact_mut(7).zip(q.chunks_exact(7)).zip(qd.chunks_exact(6)) {
            dq[..3].copy_from_slice(&qd[..3]);
            let p = [q[3], q[4], q[5], q[6]];
            dq[3..7].copy_from_slice(&euler::rate(&p, &[qd[3], qd[4], qd[5]]));
        }
    }

    /// The mass centre moved by `d[..3]`, the principal axes turned by
    /// `p ← p ⊗ exp(½ (0, δπ'))`.
    fn displace(x: &mut [f64], d: &SVector<f64, 6>) {
        for c in 0..3 {
            x[c] += d[c];
        }
        let p = Quaternion::new(x[3], x[4], x[5], x[6]);
        let turn = UnitQuaternion::from_scaled_axis(Vector3::new(d[3], d[4], d[5]));
        let turned = p * turn.into_inner();
        x[3..7].copy_from_slice(&[turned.w, turned.i, turned.j, turned.k]);
    }

    /// Every body's Euler parameters divided by their norm.
    fn normalize(q: &mut [f64]) {
        for body in q.chunks_exact_mut(7) {
            let p = &mut body[3..7];
            let norm = p.iter().map(|x| x * x).sum::<f64>().sqrt();
            p.iter_mut().for_each(|x| *x /= norm);
        }
    }

    /// The largest `|p_iᵀ p_i - 1|`.
    fn normalization(q: &[f64]) -> f64 {
        q.chunks_exact(7)
            .map(|body| (body[3..7].iter().map(|x| x * x).sum::<f64>() - 1.0).abs())
            .fold(0.0, f64::max)
    }

    fn initial_state(
        &self,
        model: &Model,
        parents: &[usize],
        k: &KinematicState,
        q: &[f64],
        state: &mut [f64],
    ) {
        let tree = model.tree();
        let n = tree.len();
        let n7 = 7 * n;
        // Each body's rotation from its reference orientation, composed down
        // the tree (continuous in the joint angles): the chassis' `e`, a
        // translational joint's parent's, a revolute joint's parent's turned
        // about the joint axis (model axes).
        let frames = tree.reference_frames();
        let mut relative = vec![Quaternion::new(q[3], q[4], q[5], q[6]); n];
        for i in 1..n {
            let parent = relative[parents[i]];
            relative[i] = match tree.joint(i).kind {
                JointKind::Translational => parent,
                JointKind::Revolute => {
                    let axis = frames[i].z_axis();
                    let turn = UnitQuaternion::from_scaled_axis(axis * q[tree.q_index(i)]);
                    parent * turn.into_inner()
                }
            };
        }
        for i in 0..n {
            let b = k.body(i);
            let p = relative[i] * self.principal_parameters[i];
            let p = p / p.norm();
            let c = b.mass_centre();
            let cv = b.mass_centre_velocity();
            let a = euler::rotation(&[p.w, p.i, p.j, p.k]);
            let w = a.tr_mul(&b.angular_velocity);
            state[7 * i..7 * i + 7].copy_from_slice(&[c.x, c.y, c.z, p.w, p.i, p.j, p.k]);
            state[n7 + 6 * i..n7 + 6 * i + 6].copy_from_slice(&[cv.x, cv.y, cv.z, w.x, w.y, w.z]);
        }
    }

    fn basebody_generalized(&self, q_body: &[f64], qd_body: &[f64], q: &mut [f64], v: &mut [f64]) {
        let p = Quaternion::new(q_body[3], q_body[4], q_body[5], q_body[6]);
        let (e, w) = self.chassis(p, Vector3::new(qd_body[3], qd_body[4], qd_body[5]));
        q[..3].copy_from_slice(&q_body[..3]);
        q[3..7].copy_from_slice(&e);
        v[..3].copy_from_slice(&qd_body[..3]);
        v[3..6].copy_from_slice(w.as_slice());
    }

    fn basebody_acceleration(&self, qdd_body: &SVector<f64, 6>, a: &mut [f64]) {
        a[..3].copy_from_slice(&qdd_body.as_slice()[..3]);
        let alpha = self.principal[0] * Vector3::new(qdd_body[3], qdd_body[4], qdd_body[5]);
        a[3..6].copy_from_slice(alpha.as_slice());
    }
}
