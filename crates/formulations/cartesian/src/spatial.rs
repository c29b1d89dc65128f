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

use std::sync::Arc;

use nalgebra::{Matrix3, Quaternion, SMatrix, SVector, UnitQuaternion, Vector3};
use vehsim_kinematics::{JointKind, euler};
use vehsim_model::{AppliedForces, BodyMotions, DynamicsError, Model};

use crate::formulation::{CartesianOptions, JointReaction, Stabilization};
use crate::kkt::{Blocks, Kkt};

/// Six velocities per body, five constraints per joint.
type SpatialBlocks = Blocks<6, 5>;

type Row5 = SVector<f64, 5>;
type Jacobian = SMatrix<f64, 5, 6>;

/// A body's coordinates at a state: mass centre, principal axes `A`, and
/// their motion.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pose {
    r: Vector3<f64>,
    /// `A(p)`: principal axes to global.
    a: Matrix3<f64>,
    v: Vector3<f64>,
    /// `ω'`, principal axes.
    w_body: Vector3<f64>,
    /// `ω = A ω'`, global.
    w: Vector3<f64>,
}

impl Pose {
    fn identity() -> Self {
        let z = Vector3::zeros();
        Self { r: z, a: Matrix3::identity(), v: z, w_body: z, w: z }
    }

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

/// A joint between a parent and a child, in each body's principal axes.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Joint {
    kind: JointKind,
    parent: usize,
    child: usize,
    /// The joint point from the parent's mass centre (parent axes).
    on_parent: Vector3<f64>,
    /// The child's joint origin from its mass centre (child axes).
    on_child: Vector3<f64>,
    /// The joint axis `u` and two directions across it, `a` and `b`
    /// (`u = a × b`): in the parent's axes, and in the child's.
    parent_axes: [Vector3<f64>; 3],
    child_axes: [Vector3<f64>; 3],
}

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

impl Joint {
    fn geometry(&self, p: &Pose, c: &Pose) -> Geometry {
        let arm_p = p.a * self.on_parent;
        let arm_c = c.a * self.on_child;
        Geometry {
            arm_p,
            arm_c,
            d: c.r + arm_c - p.r - arm_p,
            d_dot: c.v + c.w.cross(&arm_c) - p.v - p.w.cross(&arm_p),
            d_bias: c.w.cross(&c.w.cross(&arm_c)) - p.w.cross(&p.w.cross(&arm_p)),
            p: self.parent_axes.map(|x| p.a * x),
            c: self.child_axes.map(|x| c.a * x),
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
    fn rows<'a>(
        &self,
        p: &Pose,
        c: &Pose,
        d_parent: &'a mut Jacobian,
        d_child: &'a mut Jacobian,
    ) -> Rows<'a> {
        let g = self.geometry(p, c);
        let mut r = Rows::zero(d_parent, d_child);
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
    /// it ([`Rows::levers`]).
    fn forces(
        &self,
        p: &Pose,
        levers: &(Vector3<f64>, Vector3<f64>),
        tau: f64,
    ) -> [(Vector3<f64>, Vector3<f64>); 2] {
        let u = p.a * self.parent_axes[0];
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
struct Rows<'a> {
    phi: Row5,
    phi_dot: Row5,
    gamma: Row5,
    d_parent: &'a mut Jacobian,
    d_child: &'a mut Jacobian,
    value: (f64, f64),
    /// From the parent's and the child's mass centre to the child's joint
    /// origin (where a translational joint's force acts).
    levers: (Vector3<f64>, Vector3<f64>),
}

impl<'a> Rows<'a> {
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

/// The spatial Cartesian engine with its workspace.
#[derive(Debug, Clone)]
pub(crate) struct Spatial {
    model: Arc<Model>,
    options: CartesianOptions,
    joints: Vec<Joint>,
    /// Each body's kinematic frame in its principal axes (`C_i`).
    frames: Vec<Matrix3<f64>>,
    /// Each body's principal axes at the reference configuration (`P_i`,
    /// model axes) and their Euler parameters.
    principal: Vec<Matrix3<f64>>,
    principal_parameters: Vec<Quaternion<f64>>,
    /// Each body's principal moments.
    moments: Vec<Vector3<f64>>,
    blocks: SpatialBlocks,
    kkt: Kkt<6, 5>,
    applied: AppliedForces,
    poses: Vec<Pose>,
    joint_q: Vec<f64>,
    joint_qd: Vec<f64>,
    /// Each revolute joint's angle at the last read-out, for continuity
    /// across ±π.
    angles: Vec<f64>,
    body_rhs: Vec<SVector<f64, 6>>,
    joint_rhs: Vec<Row5>,
    phi: Vec<Row5>,
    /// Each joint's [`Rows::levers`] at the last evaluation.
    levers: Vec<(Vector3<f64>, Vector3<f64>)>,
    violation: (f64, f64),
}

impl Spatial {
    pub(crate) fn new(model: Arc<Model>, options: CartesianOptions) -> Self {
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
        let joints = (1..n)
            .map(|i| {
                let p = tree.topology().parent(i).expect("non-basebody body");
                let origin = frames[i].origin;
                let axes = [2, 0, 1].map(|k| frames[i].rotation.column(k).into_owned());
                Joint {
                    kind: tree.joint(i).kind,
                    parent: p,
                    child: i,
                    on_parent: principal[p].tr_mul(&(origin - centre(p))),
                    on_child: principal[i].tr_mul(&(origin - centre(i))),
                    parent_axes: axes.map(|x| principal[p].tr_mul(&x)),
                    child_axes: axes.map(|x| principal[i].tr_mul(&x)),
                }
            })
            .collect();
        let blocks = Blocks {
            parent: (0..n).map(|i| tree.topology().parent(i).unwrap_or(0)).collect(),
            mass: model
                .bodies()
                .iter()
                .zip(&moments)
                .map(|(b, m)| SVector::from([b.mass, b.mass, b.mass, m.x, m.y, m.z]))
                .collect(),
            d_parent: vec![Jacobian::zeros(); n],
            d_child: vec![Jacobian::zeros(); n],
        };
        let kkt = Kkt::new(options.solver, &blocks);
        Self {
            options,
            joints,
            frames: body_frames,
            principal_parameters: principal.iter().map(parameters).collect(),
            principal,
            moments,
            blocks,
            kkt,
            applied: model.new_applied_forces(),
            poses: vec![Pose::identity(); n],
            joint_q: vec![0.0; n - 1],
            joint_qd: vec![0.0; n - 1],
            angles: vec![0.0; n - 1],
            body_rhs: vec![SVector::zeros(); n],
            joint_rhs: vec![Row5::zeros(); n],
            phi: vec![Row5::zeros(); n],
            levers: vec![(Vector3::zeros(), Vector3::zeros()); n],
            violation: (0.0, 0.0),
            model,
        }
    }

    pub(crate) fn model(&self) -> &Model {
        &self.model
    }

    pub(crate) fn bodies(&self) -> usize {
        self.blocks.mass.len()
    }

    pub(crate) fn dimension(&self) -> usize {
        13 * self.bodies()
    }

    fn poses(&mut self, q: &[f64], qd: &[f64]) {
        for (i, s) in self.poses.iter_mut().enumerate() {
            *s = Pose::at(q, qd, i);
        }
    }

    /// Constraint rows and joint values at `(Q, Q̇)`; returns the largest
    /// `|Φ|` (the normalization constraints' too) and `|Φ_Q Q̇|`.
    fn constraints(&mut self, q: &[f64], qd: &[f64]) -> (f64, f64) {
        self.poses(q, qd);
        let (mut phi, mut phi_dot) = (normalization(q, self.bodies()), 0.0f64);
        for j in &self.joints {
            let (p, c) = (&self.poses[j.parent], &self.poses[j.child]);
            let (d_parent, d_child) = (&mut self.blocks.d_parent, &mut self.blocks.d_child);
            let rows = j.rows(p, c, &mut d_parent[j.child], &mut d_child[j.child]);
            self.levers[j.child] = rows.levers;
            self.joint_rhs[j.child] = match self.options.stabilization {
                Stabilization::Baumgarte { alpha, beta } => {
                    rows.gamma - rows.phi_dot * (2.0 * alpha) - rows.phi * (beta * beta)
                }
                Stabilization::Projection { .. } => rows.gamma,
            };
            self.phi[j.child] = rows.phi;
            self.joint_q[j.child - 1] = rows.value.0;
            self.joint_qd[j.child - 1] = rows.value.1;
            phi = phi.max(rows.phi.amax());
            phi_dot = phi_dot.max(rows.phi_dot.amax());
        }
        (phi, phi_dot)
    }

    /// The accelerations `(r̈_i, ω̇'_i)` at `(Q, Q̇)` into `qdd` (6 per body).
    pub(crate) fn accelerations(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        self.violation = self.constraints(q, qd);
        let motions = Motions { poses: &self.poses, frames: &self.frames };
        self.model.applied_forces(&motions, &self.joint_q, &self.joint_qd, &mut self.applied);
        for (i, w) in self.applied.bodies.iter().enumerate() {
            let pose = &self.poses[i];
            let wb = pose.w_body;
            let gyroscopic = wb.cross(&self.moments[i].component_mul(&wb));
            let n = pose.a.tr_mul(&w.moment) - gyroscopic;
            self.body_rhs[i] = SVector::from([w.force.x, w.force.y, w.force.z, n.x, n.y, n.z]);
        }
        for j in &self.joints {
            let (p, c) = (&self.poses[j.parent], &self.poses[j.child]);
            let tau = self.applied.joints[j.child - 1];
            let [(fp, np), (fc, nc)] = j.forces(p, &self.levers[j.child], tau);
            for (body, f, n, pose) in [(j.parent, fp, np, p), (j.child, fc, nc, c)] {
                let n = pose.a.tr_mul(&n);
                self.body_rhs[body] += SVector::from([f.x, f.y, f.z, n.x, n.y, n.z]);
            }
        }
        if !self.kkt.solve(&self.blocks, &mut self.body_rhs, &mut self.joint_rhs) {
            std::hint::cold_path();
            return Err(DynamicsError::Singular { matrix: "augmented matrix of Eq. (2)" });
        }
        for (i, a) in self.body_rhs.iter().enumerate() {
            qdd[6 * i..6 * i + 6].copy_from_slice(a.as_slice());
        }
        Ok(())
    }

    pub(crate) fn derivative(&mut self, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
        let (n7, n6) = (7 * self.bodies(), 6 * self.bodies());
        let (q, qd) = x.split_at(n7);
        let (dq, dqd) = dx.split_at_mut(n7);
        self.accelerations(q, qd, dqd)?;
        for i in 0..self.bodies() {
            let (k, j) = (7 * i, 6 * i);
            dq[k..k + 3].copy_from_slice(&qd[j..j + 3]);
            let p = [q[k + 3], q[k + 4], q[k + 5], q[k + 6]];
            dq[k + 3..k + 7].copy_from_slice(&euler::rate(&p, &[qd[j + 3], qd[j + 4], qd[j + 5]]));
        }
        if dqd[..n6].iter().all(|a| a.is_finite()) {
            Ok(())
        } else {
            Err(DynamicsError::NonFinite { what: "Cartesian acceleration" })
        }
    }

    pub(crate) fn reactions(&self) -> Vec<JointReaction> {
        self.joints
            .iter()
            .map(|j| {
                let lambda = -self.joint_rhs[j.child];
                let f = self.blocks.d_child[j.child].transpose() * lambda;
                let a = self.poses[j.child].a;
                JointReaction {
                    force: Vector3::new(f[0], f[1], f[2]),
                    moment: a * Vector3::new(f[3], f[4], f[5]),
                }
            })
            .collect()
    }

    pub(crate) fn violation(&self) -> (f64, f64) {
        self.violation
    }

    /// Normalizes every body's Euler parameters, then projects positions
    /// onto `Φ = 0` and velocities onto `Φ_Q Q̇ = 0`, mass-weighted.
    pub(crate) fn project(
        &mut self,
        x: &mut [f64],
        tolerance: f64,
    ) -> Result<(f64, f64), DynamicsError> {
        let (nb, n7) = (self.bodies(), 7 * self.bodies());
        normalize(&mut x[..n7], nb);
        let mut residual = f64::INFINITY;
        let mut velocity_residual = 0.0;
        for _ in 0..20 {
            let (q, qd) = x.split_at(n7);
            (residual, velocity_residual) = self.constraints(q, qd);
            if residual <= tolerance {
                break;
            }
            // [M Φᵀ; Φ 0] [δ; μ] = [0; -Φ]
            self.body_rhs.iter_mut().for_each(|b| *b = SVector::zeros());
            for (rhs, phi) in self.joint_rhs.iter_mut().zip(&self.phi) {
                *rhs = -phi;
            }
            if !self.kkt.solve(&self.blocks, &mut self.body_rhs, &mut self.joint_rhs) {
                return Err(DynamicsError::Singular { matrix: "constraint Jacobian (projection)" });
            }
            for (i, d) in self.body_rhs.iter().enumerate() {
                let k = 7 * i;
                for c in 0..3 {
                    x[k + c] += d[c];
                }
                let p = Quaternion::new(x[k + 3], x[k + 4], x[k + 5], x[k + 6]);
                let turn = UnitQuaternion::from_scaled_axis(Vector3::new(d[3], d[4], d[5]));
                let turned = p * turn.into_inner();
                x[k + 3..k + 7].copy_from_slice(&[turned.w, turned.i, turned.j, turned.k]);
            }
            normalize(&mut x[..n7], nb);
        }
        if residual.is_nan() || residual > tolerance {
            return Err(DynamicsError::Projection { residual });
        }
        if velocity_residual <= tolerance {
            return Ok((residual, velocity_residual));
        }
        // [M Φᵀ; Φ 0] [Q̇'; μ] = [M Q̇; 0]
        let qd = &x[n7..];
        for (i, m) in self.blocks.mass.iter().enumerate() {
            self.body_rhs[i] =
                m.component_mul(&SVector::<f64, 6>::from_column_slice(&qd[6 * i..6 * i + 6]));
        }
        self.joint_rhs.iter_mut().for_each(|j| *j = Row5::zeros());
        if !self.kkt.solve(&self.blocks, &mut self.body_rhs, &mut self.joint_rhs) {
            return Err(DynamicsError::Singular { matrix: "constraint Jacobian (projection)" });
        }
        for (i, v) in self.body_rhs.iter().enumerate() {
            x[n7 + 6 * i..n7 + 6 * i + 6].copy_from_slice(v.as_slice());
        }
        Ok((residual, 0.0))
    }

    /// The end of a step: every body's Euler parameters normalized, then
    /// the projection (returning its residual), or with Baumgarte
    /// stabilization the violation when `check` asks for it.
    pub(crate) fn step_end(
        &mut self,
        x: &mut [f64],
        check: bool,
    ) -> Result<Option<(f64, f64)>, DynamicsError> {
        match self.options.stabilization {
            Stabilization::Projection { tolerance } => self.project(x, tolerance).map(Some),
            Stabilization::Baumgarte { .. } => {
                let n7 = 7 * self.bodies();
                normalize(&mut x[..n7], self.bodies());
                let (q, qd) = x.split_at(n7);
                Ok(check.then(|| self.constraints(q, qd)))
            }
        }
    }

    /// `Q, Q̇` from the generalized state by the kinematics layer.
    pub(crate) fn initial_state(&mut self, q: &[f64], v: &[f64], state: &mut [f64]) {
        let tree = self.model.tree();
        let mut k = tree.new_state();
        tree.update(&mut k, q, v);
        let n7 = 7 * self.bodies();
        // Each body's rotation from its reference orientation, composed down
        // the tree (continuous in the joint angles): the chassis' `e`, a
        // translational joint's parent's, a revolute joint's parent's turned
        // about the joint axis (model axes).
        let frames = tree.reference_frames();
        let mut relative = vec![Quaternion::new(q[3], q[4], q[5], q[6]); self.bodies()];
        for i in 1..self.bodies() {
            let parent = relative[self.blocks.parent[i]];
            relative[i] = match tree.joint(i).kind {
                JointKind::Translational => parent,
                JointKind::Revolute => {
                    let axis = frames[i].z_axis();
                    let turn = UnitQuaternion::from_scaled_axis(axis * q[tree.q_index(i)]);
                    parent * turn.into_inner()
                }
            };
        }
        for i in 0..self.bodies() {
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
        for (joint, angle) in self.joints.iter().zip(&mut self.angles) {
            *angle = q[tree.q_index(joint.child)];
        }
    }

    /// The chassis' Euler parameters and body-axes angular velocity from
    /// its principal ones: `e = p_0 ⊗ π_0*`, `ω = P_0 ω'_0`.
    fn chassis(&self, p: Quaternion<f64>, w: Vector3<f64>) -> ([f64; 4], Vector3<f64>) {
        let e = p * self.principal_parameters[0].conjugate();
        ([e.w, e.i, e.j, e.k], self.principal[0] * w)
    }

    pub(crate) fn generalized(&mut self, state: &[f64], q: &mut [f64], v: &mut [f64]) {
        let n7 = 7 * self.bodies();
        let (sq, sqd) = state.split_at(n7);
        let p = Quaternion::new(sq[3], sq[4], sq[5], sq[6]);
        let (e, w) = self.chassis(p, Vector3::new(sqd[3], sqd[4], sqd[5]));
        q[..3].copy_from_slice(&sq[..3]);
        q[3..7].copy_from_slice(&e);
        v[..3].copy_from_slice(&sqd[..3]);
        v[3..6].copy_from_slice(w.as_slice());
        self.poses(sq, sqd);
        for (k, j) in self.joints.iter().enumerate() {
            let g = j.geometry(&self.poses[j.parent], &self.poses[j.child]);
            let (mut value, rate) = j.value_of(&g, &self.poses[j.parent], &self.poses[j.child]);
            if j.kind == JointKind::Revolute {
                let turns = ((self.angles[k] - value) / std::f64::consts::TAU).round();
                value += turns * std::f64::consts::TAU;
                self.angles[k] = value;
            }
            q[6 + j.child] = value;
            v[5 + j.child] = rate;
        }
    }

    pub(crate) fn generalized_acceleration(
        &mut self,
        state: &[f64],
        derivative: &[f64],
        a: &mut [f64],
    ) {
        let n7 = 7 * self.bodies();
        let (sq, sqd) = state.split_at(n7);
        let qdd = &derivative[n7..];
        a[..3].copy_from_slice(&qdd[..3]);
        let alpha = self.principal[0] * Vector3::new(qdd[3], qdd[4], qdd[5]);
        a[3..6].copy_from_slice(alpha.as_slice());
        self.poses(sq, sqd);
        for j in &self.joints {
            let (p, c) = (&self.poses[j.parent], &self.poses[j.child]);
            let (ap, ac) =
                (&qdd[6 * j.parent..6 * j.parent + 6], &qdd[6 * j.child..6 * j.child + 6]);
            a[5 + j.child] = j.acceleration(p, c, ap, ac);
        }
    }

    pub(crate) fn diagnostics(&mut self, state: &[f64], out: &mut [f64]) {
        let n7 = 7 * self.bodies();
        let (q, qd) = state.split_at(n7);
        self.poses(q, qd);
        let (mut phi, mut phi_dot) = (normalization(q, self.bodies()), 0.0f64);
        for j in &self.joints {
            let (r, r_dot) = j.residual(&self.poses[j.parent], &self.poses[j.child]);
            phi = phi.max(r);
            phi_dot = phi_dot.max(r_dot);
        }
        out[0] = phi;
        out[1] = phi_dot;
    }
}

/// The largest `|p_iᵀ p_i - 1|`: the normalization constraints' violation.
fn normalization(q: &[f64], bodies: usize) -> f64 {
    (0..bodies)
        .map(|i| (q[7 * i + 3..7 * i + 7].iter().map(|x| x * x).sum::<f64>() - 1.0).abs())
        .fold(0.0, f64::max)
}

/// Divides every body's Euler parameters by their norm.
fn normalize(q: &mut [f64], bodies: usize) {
    for i in 0..bodies {
        let p = &mut q[7 * i + 3..7 * i + 7];
        let norm = p.iter().map(|x| x * x).sum::<f64>().sqrt();
        p.iter_mut().for_each(|x| *x /= norm);
    }
}
