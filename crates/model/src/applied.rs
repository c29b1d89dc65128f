//! The applied forces of a model at a state: gravity and tires on the
//! bodies, springs and dampers along the joints. Shared by every
//! formulation, so each evaluates the same force laws the same way.

use nalgebra::Vector3;
use vehsim_forces::Road;
use vehsim_kinematics::KinematicState;

use crate::Model;

/// The motion of every body, as a formulation knows it: the seam between a
/// formulation's own coordinates and the force elements.
///
/// The relative-coordinate formulations pass their [`KinematicState`]; the
/// Cartesian one its bodies' absolute coordinates.
pub trait BodyMotions {
    /// A vector in body `body`'s frame, in global components: `W_i v`.
    fn to_global(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64>;
    /// A global vector in body `body`'s frame: `W_iᵀ v`.
    fn to_body(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64>;
    /// The mass centre's position.
    fn mass_centre(&self, body: usize) -> Vector3<f64>;
    /// The mass centre's velocity.
    fn mass_centre_velocity(&self, body: usize) -> Vector3<f64>;
    /// The angular velocity.
    fn angular_velocity(&self, body: usize) -> Vector3<f64>;
}

impl BodyMotions for KinematicState {
    #[inline]
    fn to_global(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        self.body(body).rotation * v
    }
    #[inline]
    fn to_body(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        self.body(body).rotation.tr_mul(v)
    }
    #[inline]
    fn mass_centre(&self, body: usize) -> Vector3<f64> {
        self.body(body).mass_centre()
    }
    #[inline]
    fn mass_centre_velocity(&self, body: usize) -> Vector3<f64> {
        self.body(body).mass_centre_velocity()
    }
    #[inline]
    fn angular_velocity(&self, body: usize) -> Vector3<f64> {
        self.body(body).angular_velocity
    }
}

/// A force and a moment about the mass centre, global components.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Force, N.
    pub force: Vector3<f64>,
    /// Moment about the body's mass centre, N·m.
    pub moment: Vector3<f64>,
}

impl Wrench {
    /// No force.
    pub fn zero() -> Self {
        Self { force: Vector3::zeros(), moment: Vector3::zeros() }
    }
}

/// The applied forces at one state, in buffers sized once for a model.
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedForces {
    /// External wrench on each body at its mass centre: weight and tires.
    pub bodies: Vec<Wrench>,
    /// Generalized force of the force elements on each joint variable
    /// (`joints[i - 1]` for body `i`): `-F_s - F_d` of Eq. (34)'s `τ`.
    pub joints: Vec<f64>,
    /// The vertical force of each tire, N, in the model's tire order.
    pub tires: Vec<f64>,
}

impl Model {
    /// Buffers for [`applied_forces`](Self::applied_forces).
    pub fn new_applied_forces(&self) -> AppliedForces {
        AppliedForces {
            bodies: vec![Wrench::zero(); self.bodies().len()],
            joints: vec![0.0; self.bodies().len() - 1],
            tires: vec![0.0; self.tires().len()],
        }
    }

    /// Evaluates every force element at a state.
    ///
    /// `joint_positions[i - 1]` and `joint_rates[i - 1]` are the variable and
    /// rate of the joint of body `i`. Gravity acts at each mass centre; a
    /// tire pushes its wheel centre up with the force of the spec's point
    /// follower (moment about the mass centre included when the wheel centre
    /// is elsewhere); springs and dampers give `τ = -F_s(q - L0) - F_d(q̇)`.
    pub fn applied_forces<M: BodyMotions + ?Sized>(
        &self,
        motions: &M,
        joint_positions: &[f64],
        joint_rates: &[f64],
        out: &mut AppliedForces,
    ) {
        let g = self.gravity();
        for (w, body) in out.bodies.iter_mut().zip(self.bodies()) {
            w.force = Vector3::from(g.force(body.mass));
            w.moment = Vector3::zeros();
        }
        for (k, tire) in self.tires().iter().enumerate() {
            let b = tire.body;
            let (mut centre, mut velocity) =
                (motions.mass_centre(b), motions.mass_centre_velocity(b));
            // A wheel centre away from the mass centre moves with the body's
            // rotation and its force has a moment; at the mass centre (the
            // paper's wheels) neither.
            let arm = if tire.at_mass_centre {
                Vector3::zeros()
            } else {
                let arm = motions.to_global(b, &tire.offset);
                centre += arm;
                velocity += motions.angular_velocity(b).cross(&arm);
                arm
            };
            let f = tire.law.vertical_force(
                self.road(),
                [centre.x, centre.y],
                [velocity.x, velocity.y],
            );
            out.tires[k] = f;
            let w = &mut out.bodies[b];
            w.force.y += f;
            if !tire.at_mass_centre {
                w.moment += arm.cross(&Vector3::new(0.0, f, 0.0));
            }
        }
        out.joints.fill(0.0);
        for s in self.springs() {
            out.joints[s.body - 1] -= s.law.force_at(joint_positions[s.body - 1]);
        }
        for d in self.dampers() {
            out.joints[d.body - 1] -= d.law.force(joint_rates[d.body - 1]);
        }
    }

    /// The road height under every tire at a state (for output).
    pub fn road_under_tires<M: BodyMotions + ?Sized>(&self, motions: &M, out: &mut [f64]) {
        for (o, tire) in out.iter_mut().zip(self.tires()) {
            let centre =
                motions.mass_centre(tire.body) + motions.to_global(tire.body, &tire.offset);
            *o = self.road().height(centre.x);
        }
    }
}
