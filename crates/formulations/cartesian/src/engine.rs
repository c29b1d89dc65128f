//! The Cartesian engine, written once for planar and spatial models over
//! an [`Algebra`]: the constraint sweep, Eq. (2), the stabilization, the
//! reactions and the read-outs of the generalized coordinates.

use std::sync::Arc;

use nalgebra::{SMatrix, SVector};
use vehsim_kinematics::JointKind;
use vehsim_model::{AppliedForces, DynamicsError, Model};

use crate::algebra::{Algebra, BodyPose, Constants, Joint};
use crate::cuts::Cuts;
use crate::formulation::{CartesianOptions, JointReaction, Stabilization};
use crate::kkt::{Blocks, Invert, Kkt};

/// The Cartesian formulation of a [`Model`] in one dimension, with its
/// workspace: `B` velocities per body, `J` constraint rows per joint.
#[derive(Debug, Clone)]
pub(crate) struct Engine<A: Algebra<B, J>, const B: usize, const J: usize> {
    model: Arc<Model>,
    options: CartesianOptions,
    algebra: A,
    joints: Vec<Joint<A::Local>>,
    blocks: Blocks<B, J>,
    kkt: Kkt<B, J>,
    applied: AppliedForces,
    /// Each body's pose at the last evaluation.
    poses: Vec<A::Pose>,
    joint_q: Vec<f64>,
    joint_qd: Vec<f64>,
    /// Each revolute joint's angle at the last read-out, for continuity
    /// across ±π (where the algebra [`UNWRAPS`](Algebra::UNWRAPS)).
    angles: Vec<f64>,
    body_rhs: Vec<SVector<f64, B>>,
    joint_rhs: Vec<SVector<f64, J>>,
    /// `Φ` of each joint at the last [`constraints`](Self::constraints).
    phi: Vec<SVector<f64, J>>,
    /// What each joint's rows left for its forces.
    cache: Vec<A::Cache>,
    violation: (f64, f64),
    /// The cut constraints and a held basebody, for a model with loops.
    cuts: Option<Box<Cuts<A::Pose, B, J>>>,
    /// The states the last two projections left, each with its `(|Φ|,
    /// |Φ_Q Q̇|)` when the projection's last constraint evaluation was at
    /// that very state (empty when not): the
    /// [`diagnostics`](Self::diagnostics) of a run's row without
    /// evaluating the constraints again. Two, because a run writes the
    /// row of a step's start after the step, whose projection came one
    /// step before.
    projected: [(Vec<f64>, (f64, f64)); 2],
    /// Which of the two the next projection overwrites.
    older: usize,
}

impl<A: Algebra<B, J>, const B: usize, const J: usize> Engine<A, B, J>
where
    SMatrix<f64, B, B>: Invert,
    SMatrix<f64, J, J>: Invert,
{
    pub(crate) fn new(model: Arc<Model>, options: CartesianOptions) -> Self {
        let tree = model.tree();
        let n = tree.len();
        let Constants { algebra, joints, mass } = A::new(&model);
        let blocks = Blocks {
            parent: (0..n).map(|i| tree.topology().parent(i).unwrap_or(0)).collect(),
            mass,
            d_parent: vec![SMatrix::zeros(); n],
            d_child: vec![SMatrix::zeros(); n],
        };
        let kkt = Kkt::new(options.solver, &blocks);
        let cuts = Cuts::new(&model, &algebra).map(Box::new);
        Self {
            cuts,
            options,
            algebra,
            joints,
            blocks,
            kkt,
            applied: model.new_applied_forces(),
            poses: vec![A::Pose::rest(); n],
            joint_q: vec![0.0; n - 1],
            joint_qd: vec![0.0; n - 1],
            angles: vec![0.0; n - 1],
            body_rhs: vec![SVector::zeros(); n],
            joint_rhs: vec![SVector::zeros(); n],
            phi: vec![SVector::zeros(); n],
            cache: vec![A::Cache::default(); n],
            violation: (0.0, 0.0),
            // Room for a state each: a run's projections allocate nothing.
            projected: std::array::from_fn(|_| {
                (Vec::with_capacity((A::POSITIONS + B) * n), (0.0, 0.0))
            }),
            older: 0,
            model,
        }
    }

    pub(crate) fn model(&self) -> &Model {
        &self.model
    }

    /// The applied forces of the last evaluation.
    pub(crate) fn forces(&self) -> &AppliedForces {
        &self.applied
    }

    fn bodies(&self) -> usize {
        self.blocks.mass.len()
    }

    /// The number of position coordinates, `Q`'s length.
    fn positions(&self) -> usize {
        A::POSITIONS * self.bodies()
    }

    pub(crate) fn dimension(&self) -> usize {
        (A::POSITIONS + B) * self.bodies()
    }

    /// Every body's pose and motion from `Q`, `Q̇`, into the workspace.
    fn poses(&mut self, q: &[f64], qd: &[f64]) {
        for (i, s) in self.poses.iter_mut().enumerate() {
            *s = A::Pose::at(q, qd, i);
        }
    }

    /// Constraint rows and joint values at `(Q, Q̇)`; returns the largest
    /// `|Φ|` (the positions' own constraints' too) and `|Φ_Q Q̇|`.
    fn constraints(&mut self, q: &[f64], qd: &[f64]) -> (f64, f64) {
        self.poses(q, qd);
        let (mut phi, mut phi_dot) = (A::normalization(q), 0.0f64);
        for j in &self.joints {
            let (p, c) = (&self.poses[j.parent], &self.poses[j.child]);
            let (d_parent, d_child) = (&mut self.blocks.d_parent, &mut self.blocks.d_child);
            let rows = A::rows(j, p, c, &mut d_parent[j.child], &mut d_child[j.child]);
            self.cache[j.child] = rows.cache;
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
        if let Some(cuts) = &mut self.cuts {
            let (c, c_dot) = cuts.evaluate::<A>(&self.poses, &qd[..B], self.options.stabilization);
            phi = phi.max(c);
            phi_dot = phi_dot.max(c_dot);
        }
        (phi, phi_dot)
    }

    /// The accelerations `Q̈` at `(Q, Q̇)`, written into `qdd` (`B` per
    /// body); the multipliers stay in the workspace for
    /// [`reactions`](Self::reactions).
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
        {
            let motions = self.algebra.motions(&self.poses);
            self.model.applied_forces(&motions, &self.joint_q, &self.joint_qd, &mut self.applied);
        }
        for (i, w) in self.applied.bodies.iter().enumerate() {
            self.body_rhs[i] = self.algebra.body_force(i, &self.poses[i], w);
        }
        for j in &self.joints {
            let (p, c) = (&self.poses[j.parent], &self.poses[j.child]);
            let tau = self.applied.joints[j.child - 1];
            let [on_parent, on_child] = A::joint_forces(j, p, c, &self.cache[j.child], tau);
            self.body_rhs[j.parent] += on_parent;
            self.body_rhs[j.child] += on_child;
        }
        if !self.solve() {
            std::hint::cold_path();
            return Err(DynamicsError::Singular { matrix: "augmented matrix of Eq. (2)" });
        }
        for (i, a) in self.body_rhs.iter().enumerate() {
            qdd[B * i..B * i + B].copy_from_slice(a.as_slice());
        }
        Ok(())
    }

    /// The state derivative `[Q̇ as position rates, Q̈]`.
    pub(crate) fn derivative(
        &mut self,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
    ) -> Result<(), DynamicsError> {
        self.applied.time = t;
        let np = self.positions();
        let (q, qd) = x.split_at(np);
        let (dq, dqd) = dx.split_at_mut(np);
        self.accelerations(q, qd, dqd)?;
        A::position_rate(q, qd, dq);
        if dqd.iter().all(|a| a.is_finite()) {
            Ok(())
        } else {
            Err(DynamicsError::NonFinite { what: "Cartesian acceleration" })
        }
    }

    /// The reaction of every joint on its child body at the last
    /// evaluation (index `i - 1` for body `i`): `Φ_Qᵀ λ` restricted to the
    /// child, with `λ = -μ` of Eq. (2).
    /// Eq. (2) solved in place of `body_rhs` and `joint_rhs`, and the
    /// solution corrected by the cut rows toward their target
    /// ([`Cuts::correct`]); false when singular.
    #[inline]
    fn solve(&mut self) -> bool {
        if !self.kkt.solve(&self.blocks, &mut self.body_rhs, &mut self.joint_rhs) {
            return false;
        }
        match &mut self.cuts {
            Some(cuts) => {
                cuts.correct(&mut self.kkt, &self.blocks, &mut self.body_rhs, &mut self.joint_rhs)
            }
            None => true,
        }
    }

    pub(crate) fn reactions(&self) -> Vec<JointReaction> {
        self.joints
            .iter()
            .map(|j| {
                let lambda = -self.joint_rhs[j.child];
                let f = self.blocks.d_child[j.child].transpose() * lambda;
                A::reaction(&self.poses[j.child], &f)
            })
            .collect()
    }

    /// The largest `|Φ|` and `|Φ_Q Q̇|` at the last evaluation.
    pub(crate) fn violation(&self) -> (f64, f64) {
        self.violation
    }

    /// Restores the positions' own constraints, then projects positions
    /// onto `Φ = 0` and velocities onto `Φ_Q Q̇ = 0`, mass-weighted, with
    /// the same solver as Eq. (2); returns the largest `|Φ|` and `|Φ_Q Q̇|`
    /// left (the velocities' is 0 once projected: round-off).
    ///
    /// # Errors
    /// When Newton does not reach `tolerance` in 20 iterations.
    pub(crate) fn project(
        &mut self,
        x: &mut [f64],
        tolerance: f64,
    ) -> Result<(f64, f64), DynamicsError> {
        let np = self.positions();
        A::normalize(&mut x[..np]);
        let mut residual = f64::INFINITY;
        let mut velocity_residual = 0.0;
        for _ in 0..20 {
            let (q, qd) = x.split_at(np);
            (residual, velocity_residual) = self.constraints(q, qd);
            if residual <= tolerance {
                break;
            }
            // [M Φᵀ; Φ 0] [ΔQ; μ] = [0; -Φ]
            self.body_rhs.iter_mut().for_each(|b| *b = SVector::zeros());
            for (rhs, phi) in self.joint_rhs.iter_mut().zip(&self.phi) {
                *rhs = -phi;
            }
            if let Some(cuts) = &mut self.cuts {
                cuts.target_positions();
            }
            if !self.solve() {
                return Err(DynamicsError::Singular { matrix: "constraint Jacobian (projection)" });
            }
            for (q, d) in x[..np].chunks_exact_mut(A::POSITIONS).zip(&self.body_rhs) {
                A::displace(q, d);
            }
            A::normalize(&mut x[..np]);
        }
        if residual.is_nan() || residual > tolerance {
            return Err(DynamicsError::Projection { residual });
        }
        // Velocities only when they drift too (Φ_Q was evaluated at the
        // final positions by the last `constraints` call).
        let (state, violation) = &mut self.projected[self.older];
        self.older = 1 - self.older;
        state.clear();
        if velocity_residual <= tolerance {
            // The last evaluation was at the state left: its violation is
            // the state's (cut constraints measure theirs otherwise).
            if self.cuts.is_none() {
                state.extend_from_slice(x);
                *violation = (residual, velocity_residual);
            }
            return Ok((residual, velocity_residual));
        }
        // [M Φᵀ; Φ 0] [Q̇'; μ] = [M Q̇; 0]
        let qd = &x[np..];
        for (i, m) in self.blocks.mass.iter().enumerate() {
            self.body_rhs[i] = m.component_mul(&SVector::from_column_slice(&qd[B * i..B * i + B]));
        }
        self.joint_rhs.iter_mut().for_each(|j| *j = SVector::zeros());
        if let Some(cuts) = &mut self.cuts {
            cuts.target_velocities();
        }
        if !self.solve() {
            return Err(DynamicsError::Singular { matrix: "constraint Jacobian (projection)" });
        }
        for (i, v) in self.body_rhs.iter().enumerate() {
            x[np + B * i..np + B * i + B].copy_from_slice(v.as_slice());
        }
        Ok((residual, 0.0))
    }

    /// The end of a step: the projection (returning its residual), or with
    /// Baumgarte stabilization the positions' own constraints restored and
    /// the violation when `check` asks for it.
    pub(crate) fn step_end(
        &mut self,
        x: &mut [f64],
        check: bool,
    ) -> Result<Option<(f64, f64)>, DynamicsError> {
        match self.options.stabilization {
            Stabilization::Projection { tolerance } => self.project(x, tolerance).map(Some),
            Stabilization::Baumgarte { .. } => {
                let np = self.positions();
                A::normalize(&mut x[..np]);
                let (q, qd) = x.split_at(np);
                Ok(check.then(|| self.constraints(q, qd)))
            }
        }
    }

    /// `Q, Q̇` from the generalized state by the kinematics layer:
    /// consistent with the constraints to round-off.
    pub(crate) fn initial_state(&mut self, q: &[f64], v: &[f64], state: &mut [f64]) {
        let tree = self.model.tree();
        let mut kinematics = tree.new_state();
        tree.update(&mut kinematics, q, v);
        self.algebra.initial_state(&self.model, &self.blocks.parent, &kinematics, q, state);
        for (joint, angle) in self.joints.iter().zip(&mut self.angles) {
            *angle = q[tree.q_index(joint.child)];
        }
    }

    /// The generalized positions and velocities of a state.
    pub(crate) fn generalized(&mut self, state: &[f64], q: &mut [f64], v: &mut [f64]) {
        let np = self.positions();
        let (sq, sqd) = state.split_at(np);
        self.algebra.basebody_generalized(&sq[..A::POSITIONS], &sqd[..B], q, v);
        self.poses(sq, sqd);
        let tree = self.model.tree();
        for (joint, angle) in self.joints.iter().zip(&mut self.angles) {
            let (p, c) = (&self.poses[joint.parent], &self.poses[joint.child]);
            let (mut value, rate) = A::value(joint, p, c);
            if A::UNWRAPS && joint.kind == JointKind::Revolute {
                let turns = ((*angle - value) / std::f64::consts::TAU).round();
                value += turns * std::f64::consts::TAU;
                *angle = value;
            }
            q[tree.q_index(joint.child)] = value;
            v[tree.v_index(joint.child)] = rate;
        }
    }

    /// The generalized accelerations of a state and its derivative.
    pub(crate) fn generalized_acceleration(
        &mut self,
        state: &[f64],
        derivative: &[f64],
        a: &mut [f64],
    ) {
        let np = self.positions();
        let (sq, sqd) = state.split_at(np);
        let qdd = &derivative[np..];
        let acc = |i: usize| SVector::<f64, B>::from_column_slice(&qdd[B * i..B * i + B]);
        self.algebra.basebody_acceleration(&acc(0), a);
        self.poses(sq, sqd);
        let tree = self.model.tree();
        for j in &self.joints {
            let (p, c) = (&self.poses[j.parent], &self.poses[j.child]);
            a[tree.v_index(j.child)] = A::acceleration(j, p, c, &acc(j.parent), &acc(j.child));
        }
    }

    /// The largest `|Φ|` and `|Φ_Q Q̇|` of a state, into `out`.
    pub(crate) fn diagnostics(&mut self, state: &[f64], out: &mut [f64]) {
        let same = |s: &[f64]| {
            s.len() == state.len() && s.iter().zip(state).all(|(a, b)| a.to_bits() == b.to_bits())
        };
        if let Some((_, violation)) = self.projected.iter().find(|(s, _)| same(s)) {
            (out[0], out[1]) = *violation;
            return;
        }
        let np = self.positions();
        let (q, qd) = state.split_at(np);
        self.poses(q, qd);
        let (mut phi, mut phi_dot) = (A::normalization(q), 0.0f64);
        for j in &self.joints {
            let (r, r_dot) = A::residual(j, &self.poses[j.parent], &self.poses[j.child]);
            phi = phi.max(r);
            phi_dot = phi_dot.max(r_dot);
        }
        if let Some(cuts) = &self.cuts {
            let (c, c_dot) = cuts.residual::<A>(&self.poses, &qd[..B]);
            phi = phi.max(c);
            phi_dot = phi_dot.max(c_dot);
        }
        out[0] = phi;
        out[1] = phi_dot;
    }
}
