//! Generalized applied forces `Q = Tᵀ f + τ` and mechanical energy.

use nalgebra::{DMatrix, DVector};

use vehsim_kinematics::{CartesianLayout, KinematicState};

use crate::{AppliedForces, BodyMotions, Model};

/// Workspace for the generalized applied forces of a model in its
/// generalized coordinates: `Q = Tᵀ f + τ`, with `T` the velocity
/// transformation matrix (Eq. 10), `f` the Cartesian applied forces (weight
/// and tires, at the mass centres) and `τ` the spring and damper forces on
/// the joint variables. No inertia terms: at rest, `Q = 0` is static
/// equilibrium.
#[derive(Debug, Clone)]
pub struct GeneralizedForces {
    state: KinematicState,
    layout: CartesianLayout,
    transform: DMatrix<f64>,
    cartesian: DVector<f64>,
    applied: AppliedForces,
}

impl GeneralizedForces {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Self {
        let tree = model.tree();
        let layout = tree.cartesian_layout();
        Self {
            state: tree.new_state(),
            layout,
            transform: DMatrix::zeros(tree.cartesian_len(layout), tree.nv()),
            cartesian: DVector::zeros(tree.cartesian_len(layout)),
            applied: model.new_applied_forces(),
        }
    }

    /// Writes `Q(q, q̇)` into `out` (length [`Model::dof`]).
    pub fn evaluate(&mut self, model: &Model, q: &[f64], v: &[f64], out: &mut [f64]) {
        let tree = model.tree();
        tree.update(&mut self.state, q, v);
        tree.velocity_transform(&self.state, self.layout, &mut self.transform);
        let nq0 = tree.basebody().nq();
        let nv0 = tree.basebody().nv();
        model.applied_forces(&self.state, &q[nq0..], &v[nv0..], &mut self.applied);
        let rows = self.layout.rows_per_body();
        for (w, chunk) in
            self.applied.bodies.iter().zip(self.cartesian.as_mut_slice().chunks_exact_mut(rows))
        {
            self.layout.write(&w.force, &w.moment, chunk);
        }
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.transform.column(k).dot(&self.cartesian);
        }
        for (o, tau) in out[nv0..].iter_mut().zip(&self.applied.joints) {
            *o += tau;
        }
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
    /// variable of body `i`'s joint). With dampers and tire damping off it
    /// is conserved: a check on every formulation.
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
        for tire in self.tires() {
            let centre = self.tire_centre(tire, motions);
            let (at, _) = self.on_road(&centre, &nalgebra::Vector3::zeros());
            let (pen, _) = tire.law.penetration(self.ground().track(tire.track), at, [0.0, 0.0]);
            potential += tire.law.potential_energy(pen);
        }
        Energy { kinetic, potential }
    }
}
