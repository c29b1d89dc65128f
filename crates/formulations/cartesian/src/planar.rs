//! The Cartesian formulation of planar models (the paper's section 2.1):
//! `(x, y, θ)` per body, two constraints per joint ([`crate::constraints`]).

use std::sync::Arc;

use nalgebra::{Matrix3, Vector2, Vector3};
use vehsim_kinematics::{JointKind, planar};
use vehsim_model::{AppliedForces, BodyMotions, DynamicsError, Model};

use crate::constraints::{JointConstraint, Planar as Pose};
use crate::formulation::{CartesianOptions, JointReaction, Stabilization};
use crate::kkt::{Blocks, Kkt};

/// The planar system's blocks: `(x, y, θ)` per body, two rows per joint.
type PlanarBlocks = Blocks<3, 2>;

/// The bodies' absolute coordinates as the force elements see them; body
/// frames are `A(θ_i) W_i^ref`.
struct Motions<'a> {
    bodies: &'a [Pose],
    reference: &'a [Matrix3<f64>],
    heights: &'a [f64],
}

impl BodyMotions for Motions<'_> {
    fn to_global(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        let b = &self.bodies[body];
        planar::to_global(b.cos, b.sin, &self.reference[body], v)
    }
    fn to_body(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        let b = &self.bodies[body];
        planar::to_body(b.cos, b.sin, &self.reference[body], v)
    }
    fn mass_centre(&self, body: usize) -> Vector3<f64> {
        let b = &self.bodies[body];
        Vector3::new(b.r.x, b.r.y, self.heights[body])
    }
    fn mass_centre_velocity(&self, body: usize) -> Vector3<f64> {
        let b = &self.bodies[body];
        Vector3::new(b.v.x, b.v.y, 0.0)
    }
    fn angular_velocity(&self, body: usize) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.bodies[body].omega)
    }
}

/// The Cartesian formulation of a planar [`Model`] (the paper's section
/// 2.1): every body has its own `(x, y, θ)`, every joint contributes two
/// constraints, and the mixed system of Eq. (2) gives the accelerations
/// and the Lagrange multipliers at each evaluation. The state is `[Q, Q̇]`.
#[derive(Debug, Clone)]
pub(crate) struct Planar {
    model: Arc<Model>,
    options: CartesianOptions,
    joints: Vec<JointConstraint>,
    /// Each body's reference orientation and mass-centre height.
    reference: Vec<Matrix3<f64>>,
    heights: Vec<f64>,
    blocks: PlanarBlocks,
    kkt: Kkt<3, 2>,
    applied: AppliedForces,
    /// Each body's coordinates at the last evaluation.
    states: Vec<Pose>,
    joint_q: Vec<f64>,
    joint_qd: Vec<f64>,
    body_rhs: Vec<Vector3<f64>>,
    joint_rhs: Vec<Vector2<f64>>,
    /// `Φ` of each joint at the last [`constraints`](Self::constraints).
    phi: Vec<Vector2<f64>>,
    violation: (f64, f64),
}

impl Planar {
    /// The engine of a planar model (its tree [`is_planar`](vehsim_kinematics::KinematicTree::is_planar)).
    pub(crate) fn new(model: Arc<Model>, options: CartesianOptions) -> Self {
        let tree = model.tree();
        let n = tree.len();
        let frames = tree.reference_frames();
        let centre = |i: usize| frames[i].transform_point(tree.mass_centre(i));
        let planar = |v: Vector3<f64>| Vector2::new(v.x, v.y);
        let joints = (1..n)
            .map(|i| {
                let p = tree.topology().parent(i).expect("non-basebody body");
                let origin = frames[i].origin;
                JointConstraint {
                    kind: tree.joint(i).kind,
                    parent: p,
                    child: i,
                    on_parent: planar(origin - centre(p)),
                    on_child: planar(origin - centre(i)),
                    axis: planar(frames[i].z_axis()),
                }
            })
            .collect();
        let blocks = Blocks {
            parent: (0..n).map(|i| tree.topology().parent(i).unwrap_or(0)).collect(),
            mass: model
                .bodies()
                .iter()
                .zip(&frames)
                .map(|(b, f)| Vector3::new(b.mass, b.mass, b.moment_about_z(&f.rotation)))
                .collect(),
            d_parent: vec![Default::default(); n],
            d_child: vec![Default::default(); n],
        };
        let kkt = Kkt::new(options.solver, &blocks);
        Self {
            options,
            joints,
            reference: frames.iter().map(|f| f.rotation).collect(),
            heights: (0..n).map(|i| centre(i).z).collect(),
            blocks,
            kkt,
            applied: model.new_applied_forces(),
            states: vec![Pose::default(); n],
            joint_q: vec![0.0; n - 1],
            joint_qd: vec![0.0; n - 1],
            body_rhs: vec![Vector3::zeros(); n],
            joint_rhs: vec![Vector2::zeros(); n],
            phi: vec![Vector2::zeros(); n],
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

    /// Every body's pose and motion from `Q`, `Q̇`, into the workspace.
    fn poses(&mut self, q: &[f64], qd: &[f64]) {
        for (i, s) in self.states.iter_mut().enumerate() {
            *s = Pose::at(q, qd, i);
        }
    }

    /// Constraint rows and joint values at `(Q, Q̇)`; returns the largest
    /// `|Φ|` and `|Φ_Q Q̇|`.
    fn constraints(&mut self, q: &[f64], qd: &[f64]) -> (f64, f64) {
        self.poses(q, qd);
        let (mut phi, mut phi_dot) = (0.0f64, 0.0f64);
        for j in &self.joints {
            let (p, c) = (&self.states[j.parent], &self.states[j.child]);
            let rows = j.rows(p, c);
            self.blocks.d_parent[j.child] = rows.d_parent;
            self.blocks.d_child[j.child] = rows.d_child;
            let gamma = match self.options.stabilization {
                Stabilization::Baumgarte { alpha, beta } => {
                    rows.gamma - rows.phi_dot * (2.0 * alpha) - rows.phi * (beta * beta)
                }
                Stabilization::Projection { .. } => rows.gamma,
            };
            self.joint_rhs[j.child] = gamma;
            self.phi[j.child] = rows.phi;
            self.joint_q[j.child - 1] = rows.value.q;
            self.joint_qd[j.child - 1] = rows.value.qd;
            phi = phi.max(rows.phi.amax());
            phi_dot = phi_dot.max(rows.phi_dot.amax());
        }
        (phi, phi_dot)
    }

    /// The accelerations `Q̈` at `(Q, Q̇)`, written into `qdd` (3 per body);
    /// the multipliers stay in the workspace for [`reactions`](Self::reactions).
    ///
    /// # Errors
    /// A singular system.
    pub(crate) fn accelerations(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        self.violation = self.constraints(q, qd);
        let motions =
            Motions { bodies: &self.states, reference: &self.reference, heights: &self.heights };
        self.model.applied_forces(&motions, &self.joint_q, &self.joint_qd, &mut self.applied);
        for (i, w) in self.applied.bodies.iter().enumerate() {
            self.body_rhs[i] = Vector3::new(w.force.x, w.force.y, w.moment.z);
        }
        for j in &self.joints {
            let (p, c) = (&self.states[j.parent], &self.states[j.child]);
            let (on_parent, on_child) = j.forces(p, c, self.applied.joints[j.child - 1]);
            self.body_rhs[j.parent] += on_parent;
            self.body_rhs[j.child] += on_child;
        }
        if !self.kkt.solve(&self.blocks, &mut self.body_rhs, &mut self.joint_rhs) {
            std::hint::cold_path();
            return Err(DynamicsError::Singular { matrix: "augmented matrix of Eq. (2)" });
        }
        for (i, a) in self.body_rhs.iter().enumerate() {
            qdd[3 * i..3 * i + 3].copy_from_slice(a.as_slice());
        }
        Ok(())
    }

    /// The reaction of every joint on its child body at the last
    /// evaluation (index `i - 1` for body `i`): `Φ_Qᵀ λ` restricted to the
    /// child, with `λ = -μ` of Eq. (2).
    pub(crate) fn reactions(&self) -> Vec<JointReaction> {
        self.joints
            .iter()
            .map(|j| {
                let lambda = -self.joint_rhs[j.child];
                let f = self.blocks.d_child[j.child].transpose() * lambda;
                JointReaction {
                    force: Vector3::new(f.x, f.y, 0.0),
                    moment: Vector3::new(0.0, 0.0, f.z),
                }
            })
            .collect()
    }

    /// The largest `|Φ|` and `|Φ_Q Q̇|` at the last evaluation.
    pub(crate) fn violation(&self) -> (f64, f64) {
        self.violation
    }

    /// Projects positions onto `Φ = 0` and velocities onto `Φ_Q Q̇ = 0`,
    /// mass-weighted, with the same solver as Eq. (2); returns the largest
    /// `|Φ|` and `|Φ_Q Q̇|` left (the velocities' is 0 once projected:
    /// round-off).
    ///
    /// # Errors
    /// When Newton does not reach `tolerance` in 20 iterations.
    pub(crate) fn project(
        &mut self,
        x: &mut [f64],
        tolerance: f64,
    ) -> Result<(f64, f64), DynamicsError> {
        let n3 = 3 * self.bodies();
        let mut residual = f64::INFINITY;
        let mut velocity_residual = 0.0;
        for _ in 0..20 {
            let (q, qd) = x.split_at(n3);
            (residual, velocity_residual) = self.constraints(q, qd);
            if residual <= tolerance {
                break;
            }
            // [M Φᵀ; Φ 0] [ΔQ; μ] = [0; -Φ]
            self.body_rhs.iter_mut().for_each(|b| *b = Vector3::zeros());
            for (rhs, phi) in self.joint_rhs.iter_mut().zip(&self.phi) {
                *rhs = -phi;
            }
            if !self.kkt.solve(&self.blocks, &mut self.body_rhs, &mut self.joint_rhs) {
                return Err(DynamicsError::Singular { matrix: "constraint Jacobian (projection)" });
            }
            for (i, d) in self.body_rhs.iter().enumerate() {
                for k in 0..3 {
                    x[3 * i + k] += d[k];
                }
            }
        }
        if residual.is_nan() || residual > tolerance {
            return Err(DynamicsError::Projection { residual });
        }
        // Velocities only when they drift too (Φ_Q was evaluated at the
        // final positions by the last `constraints` call).
        if velocity_residual <= tolerance {
            return Ok((residual, velocity_residual));
        }
        // [M Φᵀ; Φ 0] [Q̇'; μ] = [M Q̇; 0]
        let (_, qd) = x.split_at(n3);
        for (i, m) in self.blocks.mass.iter().enumerate() {
            self.body_rhs[i] = m.component_mul(&Vector3::from_column_slice(&qd[3 * i..3 * i + 3]));
        }
        self.joint_rhs.iter_mut().for_each(|j| *j = Vector2::zeros());
        if !self.kkt.solve(&self.blocks, &mut self.body_rhs, &mut self.joint_rhs) {
            return Err(DynamicsError::Singular { matrix: "constraint Jacobian (projection)" });
        }
        for (i, v) in self.body_rhs.iter().enumerate() {
            x[n3 + 3 * i..n3 + 3 * i + 3].copy_from_slice(v.as_slice());
        }
        Ok((residual, 0.0))
    }

    pub(crate) fn dimension(&self) -> usize {
        6 * self.bodies()
    }

    pub(crate) fn derivative(&mut self, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
        let n3 = 3 * self.bodies();
        let (q, qd) = x.split_at(n3);
        self.accelerations(q, qd, &mut dx[n3..])?;
        dx[..n3].copy_from_slice(qd);
        if dx[n3..].iter().all(|a| a.is_finite()) {
            Ok(())
        } else {
            Err(DynamicsError::NonFinite { what: "Cartesian acceleration" })
        }
    }

    /// Stabilizes the step's state (projection) and returns its violation,
    /// or (Baumgarte, `check` false) nothing.
    pub(crate) fn step_end(
        &mut self,
        x: &mut [f64],
        check: bool,
    ) -> Result<Option<(f64, f64)>, DynamicsError> {
        match self.options.stabilization {
            Stabilization::Projection { tolerance } => self.project(x, tolerance).map(Some),
            Stabilization::Baumgarte { .. } if check => {
                let (q, qd) = x.split_at(3 * self.bodies());
                Ok(Some(self.constraints(q, qd)))
            }
            Stabilization::Baumgarte { .. } => Ok(None),
        }
    }

    /// `Q, Q̇` from the generalized state by the kinematics layer: consistent
    /// with the constraints to round-off.
    pub(crate) fn initial_state(&mut self, q: &[f64], v: &[f64], state: &mut [f64]) {
        let tree = self.model.tree();
        let mut k = tree.new_state();
        tree.update(&mut k, q, v);
        let n3 = 3 * self.bodies();
        for i in 0..self.bodies() {
            let b = k.body(i);
            // Angles accumulate down the tree (no wrapping into (-π, π]):
            // θ_i = θ_parent + φ_i for a revolute joint, θ_parent otherwise.
            let theta = match i {
                0 => q[2],
                _ => {
                    let parent = state[3 * self.blocks.parent[i] + 2];
                    match tree.joint(i).kind {
                        JointKind::Revolute => parent + q[tree.q_index(i)],
                        JointKind::Translational => parent,
                    }
                }
            };
            let c = b.mass_centre();
            let cv = b.mass_centre_velocity();
            state[3 * i..3 * i + 3].copy_from_slice(&[c.x, c.y, theta]);
            state[n3 + 3 * i..n3 + 3 * i + 3].copy_from_slice(&[cv.x, cv.y, b.angular_velocity.z]);
        }
    }

    pub(crate) fn generalized(&mut self, state: &[f64], q: &mut [f64], v: &mut [f64]) {
        let n3 = 3 * self.bodies();
        let (sq, sqd) = state.split_at(n3);
        q[..3].copy_from_slice(&sq[..3]);
        v[..3].copy_from_slice(&sqd[..3]);
        self.poses(sq, sqd);
        for j in &self.joints {
            let value = j.value(&self.states[j.parent], &self.states[j.child]);
            q[2 + j.child] = value.q;
            v[2 + j.child] = value.qd;
        }
    }

    pub(crate) fn generalized_acceleration(
        &mut self,
        state: &[f64],
        derivative: &[f64],
        a: &mut [f64],
    ) {
        let n3 = 3 * self.bodies();
        let (sq, sqd) = state.split_at(n3);
        let qdd = &derivative[n3..];
        a[..3].copy_from_slice(&qdd[..3]);
        let acc = |i: usize| Vector3::new(qdd[3 * i], qdd[3 * i + 1], qdd[3 * i + 2]);
        self.poses(sq, sqd);
        for j in &self.joints {
            let (p, c) = (&self.states[j.parent], &self.states[j.child]);
            a[2 + j.child] = j.acceleration(p, c, &acc(j.parent), &acc(j.child));
        }
    }

    pub(crate) fn diagnostics(&mut self, state: &[f64], out: &mut [f64]) {
        let n3 = 3 * self.bodies();
        let (q, qd) = state.split_at(n3);
        self.poses(q, qd);
        let (mut phi, mut phi_dot) = (0.0f64, 0.0f64);
        for j in &self.joints {
            let (r, r_dot) = j.residual(&self.states[j.parent], &self.states[j.child]);
            phi = phi.max(r.amax());
            phi_dot = phi_dot.max(r_dot.amax());
        }
        out[0] = phi;
        out[1] = phi_dot;
    }
}
