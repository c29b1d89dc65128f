//! Generalized applied forces `Q = Tᵀ f + τ` and mechanical energy.

use nalgebra::Vector3;

use vehsim_kinematics::{JointKind, KinematicState};

use crate::{AppliedForces, BodyMotions, Model};

/// Workspace for the generalized applied forces of a model in its
/// generalized coordinates: `Q = Tᵀ f + τ`, with `T` the velocity
/// transformation matrix (Eq. 10), `f` the Cartesian applied forces (weight
/// and tires, at the mass centres) and `τ` the spring and damper forces on
/// the joint variables. No inertia terms: at rest, `Q = 0` is static
/// equilibrium.
///
/// `Tᵀ f` is never formed as a product: a joint's column of `T` in body
/// `i`'s rows is `(U_j × (c_i − r_j), U_j)` (revolute) or `(U_j, 0)`
/// (translational), so its entry of `Tᵀ f` is `U_j` dotted with the moment
/// about `r_j` (or the resultant) of the wrenches on the bodies it
/// carries. One inward sweep sums them, each subtree's total shifted to
/// its parent's joint origin, and the basebody's entries follow from the
/// whole tree's total about its origin: O(n) for any tree, where the dense
/// `T` costs O(n²) to fill and multiply (a 1000-wheel comb's equilibrium
/// evaluates it thousands of times).
#[derive(Debug, Clone)]
pub struct GeneralizedForces {
    state: KinematicState,
    /// Each body's subtree's resultant and moment about its joint origin
    /// (the basebody's: about its origin).
    subtree: Vec<(Vector3<f64>, Vector3<f64>)>,
    applied: AppliedForces,
}

impl GeneralizedForces {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        let tree = model.tree();
        Self {
            state: tree.new_state(),
            subtree: vec![(Vector3::zeros(), Vector3::zeros()); tree.len()],
            applied: model.new_applied_forces(),
        }
    }

    /// Writes `Q(q, q̇)` into `out` (length [`Model::dof`]).
    pub fn evaluate(&mut self, model: &Model, q: &[f64], v: &[f64], out: &mut [f64]) {
        let tree = model.tree();
        tree.update(&mut self.state, q, v);
        let base = tree.basebody();
        let (nq0, nv0) = (base.nq(), base.nv());
        model.applied_forces(&self.state, &q[nq0..], &v[nv0..], &mut self.applied);
        for (i, (w, total)) in self.applied.bodies.iter().zip(&mut self.subtree).enumerate() {
            let b = self.state.body(i);
            *total = (w.force, w.moment + (b.mass_centre() - b.origin).cross(&w.force));
        }
        // Children before parents: each joint's entry, then its subtree's
        // total onto its parent's joint origin.
        let topology = tree.topology();
        for i in (1..tree.len()).rev() {
            let (force, moment) = self.subtree[i];
            out[tree.v_index(i)] = self.joint_entry(model, i, &force, &moment);
            let p = topology.parent(i).expect("non-basebody body");
            let moment = self.shifted(i, p, &force, &moment);
            let parent = &mut self.subtree[p];
            parent.0 += force;
            parent.1 += moment;
        }
        let (force, moment) = self.subtree[0];
        self.basebody_entries(model, &force, &moment, &mut out[..nv0]);
        for (o, tau) in out[nv0..].iter_mut().zip(&self.applied.joints) {
            *o += tau;
        }
    }

    /// Joint `i`'s entry of `Tᵀ f` for a wrench `(force, moment)` (the
    /// moment about its origin) on the bodies it carries.
    #[inline]
    fn joint_entry(
        &self,
        model: &Model,
        i: usize,
        force: &Vector3<f64>,
        moment: &Vector3<f64>,
    ) -> f64 {
        let axis = &self.state.body(i).axis;
        match model.tree().joint(i).kind {
            JointKind::Revolute => axis.dot(moment),
            JointKind::Translational => axis.dot(force),
        }
    }

    /// A wrench's moment about body `i`'s origin taken about its parent
    /// `p`'s.
    #[inline]
    fn shifted(
        &self,
        i: usize,
        p: usize,
        force: &Vector3<f64>,
        moment: &Vector3<f64>,
    ) -> Vector3<f64> {
        let arm = self.state.body(i).origin - self.state.body(p).origin;
        moment + arm.cross(force)
    }

    /// The basebody's entries of `Tᵀ f` for the whole tree's wrench
    /// `(force, moment)` about its origin.
    fn basebody_entries(
        &self,
        model: &Model,
        force: &Vector3<f64>,
        moment: &Vector3<f64>,
        out: &mut [f64],
    ) {
        let rotation = self.state.body(0).rotation;
        for (k, o) in out.iter_mut().enumerate() {
            let (linear, angular) = model.tree().basebody().motion_column(&rotation, k);
            *o = linear.dot(force) + angular.dot(moment);
        }
    }

    /// The wrench body `i`'s subtree put on its parent at the last
    /// evaluation (`i >= 1`): its resultant and its moment about the
    /// parent's origin.
    pub(crate) fn onto_parent(&self, model: &Model, i: usize) -> (Vector3<f64>, Vector3<f64>) {
        let p = model.tree().topology().parent(i).expect("non-basebody body");
        let (force, moment) = self.subtree[i];
        (force, self.shifted(i, p, &force, &moment))
    }

    /// The generalized forces of a wrench `(force, moment about body
    /// `p`'s origin)` applied at body `p`, carried inward to the basebody
    /// through the kinematics of the last evaluation: written into `out`
    /// at `p`'s joint, its ancestors' and the basebody's entries, the
    /// others left as they are. Each entry is linear in the wrench, so the
    /// derivative of a subtree's wrench carries as the derivative of the
    /// generalized forces it causes (the structured stiffness of
    /// [`Model::static_equilibrium`]).
    pub(crate) fn carry(
        &self,
        model: &Model,
        mut p: usize,
        force: &Vector3<f64>,
        moment: &Vector3<f64>,
        out: &mut [f64],
    ) {
        let tree = model.tree();
        let mut moment = *moment;
        while let Some(parent) = tree.topology().parent(p) {
            out[tree.v_index(p)] = self.joint_entry(model, p, force, &moment);
            moment = self.shifted(p, parent, force, &moment);
            p = parent;
        }
        self.basebody_entries(model, force, &moment, &mut out[..tree.basebody().nv()]);
    }

    /// The kinematic state of the last evaluation.
    pub fn kinematics(&self) -> &KinematicState {
        &self.state
    }

    /// The applied forces of the last evaluation.
    pub fn applied(&self) -> &AppliedForces {
        &self.applied
    }
}

/// Kinetic and potential energy of a model at a state, J.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// `Σ ½ m |v_c|² + ½ ωᵀ I ω`.
    pub kinetic: f64,
    /// Gravity, springs and tires.
    pub potential: f64,
}

impl Energy {
    /// Kinetic plus potential.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential
    }
}

impl Model {
    /// The mechanical energy at a state (`joint_positions[i - 1]` is the
    /// variable of body `i`'s joint): kinetic, gravity, the springs (along
    /// joints and between points), the tires, and `-τ q` of each constant
    /// joint force. With dampers and tire damping off it is conserved: a
    /// check on every formulation.
    pub fn energy<M: BodyMotions + ?Sized>(&self, motions: &M, joint_positions: &[f64]) -> Energy {
        let g = self.gravity();
        let mut kinetic = 0.0;
        let mut potential = 0.0;
        for (i, body) in self.bodies().iter().enumerate() {
            let v = motions.mass_centre_velocity(i);
            let w = motions.to_body(i, &motions.angular_velocity(i));
            kinetic += 0.5 * body.mass * v.norm_squared() + 0.5 * w.dot(&(body.inertia * w));
            potential +=
                g.potential_energy(body.mass, self.space().height(&motions.mass_centre(i)));
        }
        for s in self.springs() {
            potential += s.law.potential_energy(joint_positions[s.body - 1] - s.law.free_length);
        }
        for s in self.point_springs() {
            let (a, b) = (self.point_of(&s.a, motions), self.point_of(&s.b, motions));
            potential += s.law.potential_energy((b - a).norm() - s.law.free_length());
        }
        // A constant joint force is the gradient of `-τ q`.
        for a in self.actuators() {
            potential -= a.force * joint_positions[a.body - 1];
        }
        for tire in self.tires() {
            let centre = self.tire_centre(tire, motions);
            let (at, _) = self.on_road(&centre, &nalgebra::Vector3::zeros());
            let (pen, _) = tire.law.penetration(self.ground().track(tire.track), at, [0.0, 0.0]);
            potential += tire.law.potential_energy(pen);
        }
        Energy { kinetic, potential }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector};
    use proptest::prelude::*;

    use super::*;
    use crate::strategies::{planar_model, spatial_model, spatial_vehicle, with_state};

    /// `Tᵀ f + τ` by the dense `T` of the kinematics layer (Eq. 10).
    fn dense(model: &Model, q: &[f64], v: &[f64]) -> Vec<f64> {
        let tree = model.tree();
        let layout = tree.cartesian_layout();
        let mut state = tree.new_state();
        tree.update(&mut state, q, v);
        let mut t = DMatrix::zeros(tree.cartesian_len(layout), tree.nv());
        tree.velocity_transform(&state, layout, &mut t);
        let (nq0, nv0) = (tree.basebody().nq(), tree.basebody().nv());
        let mut applied = model.new_applied_forces();
        model.applied_forces(&state, &q[nq0..], &v[nv0..], &mut applied);
        let rows = layout.rows_per_body();
        let mut f = DVector::zeros(tree.cartesian_len(layout));
        for (w, chunk) in applied.bodies.iter().zip(f.as_mut_slice().chunks_exact_mut(rows)) {
            layout.write(&w.force, &w.moment, chunk);
        }
        let mut out: Vec<f64> = (0..tree.nv()).map(|k| t.column(k).dot(&f)).collect();
        for (o, tau) in out[nv0..].iter_mut().zip(&applied.joints) {
            *o += tau;
        }
        out
    }

    fn check(model: &Model, q: &[f64], v: &[f64]) -> Result<(), TestCaseError> {
        let expected = dense(model, q, v);
        let mut forces = GeneralizedForces::new(model);
        let mut got = vec![0.0; model.dof()];
        forces.evaluate(model, q, v, &mut got);
        let scale = expected.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        for (k, (a, b)) in got.iter().zip(&expected).enumerate() {
            prop_assert!((a - b).abs() <= 1e-10 * scale, "Q[{}]: {} against {} (Tᵀf)", k, a, b);
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The inward sweep gives `Tᵀ f + τ` on planar trees, spatial
        /// trees (planar or spatial basebody) and spatial vehicles on
        /// their tires, at any state.
        #[test]
        fn the_inward_sweep_is_the_transposed_velocity_transformation(
            (model, q, v) in prop_oneof![
                with_state(planar_model(8)),
                with_state(spatial_model(8)),
                with_state(spatial_vehicle(8, true)),
            ]
        ) {
            check(&model, &q, &v)?;
        }
    }
}
