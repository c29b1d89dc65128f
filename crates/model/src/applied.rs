//! The applied forces of a model at a state: gravity and tires on the
//! bodies, springs and dampers along the joints. Shared by every
//! formulation, so each evaluates the same force laws the same way.

use nalgebra::{Matrix3, Vector3};

use vehsim_kinematics::KinematicState;
use vehsim_kinematics::planar::{self, PlanarBody};

use crate::{Model, Tire};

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

/// A planar kinematic state ([`vehsim_kinematics::planar`]) as the force
/// elements see it: body frames are `A(θ_i) W_i^ref`, with `reference`
/// holding each body's reference orientation `W_i^ref`.
#[derive(Debug, Clone, Copy)]
pub struct PlanarBodies<'a> {
    /// The bodies' planar poses and motions.
    pub state: &'a [PlanarBody],
    /// Each body's reference orientation.
    pub reference: &'a [Matrix3<f64>],
}

impl BodyMotions for PlanarBodies<'_> {
    #[inline]
    fn to_global(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        let b = &self.state[body];
        planar::to_global(b.cos, b.sin, &self.reference[body], v)
    }
    #[inline]
    fn to_body(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        let b = &self.state[body];
        planar::to_body(b.cos, b.sin, &self.reference[body], v)
    }
    #[inline]
    fn mass_centre(&self, body: usize) -> Vector3<f64> {
        let c = self.state[body].mass_centre();
        Vector3::new(c.x, c.y, 0.0)
    }
    #[inline]
    fn mass_centre_velocity(&self, body: usize) -> Vector3<f64> {
        let v = self.state[body].mass_centre_velocity();
        Vector3::new(v.x, v.y, 0.0)
    }
    #[inline]
    fn angular_velocity(&self, body: usize) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.state[body].omega)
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

    /// Evaluates every force element at a state: [`loads_on_body`](Self::loads_on_body)
    /// for every body.
    ///
    /// `joint_positions[i - 1]` and `joint_rates[i - 1]` are the variable and
    /// rate of the joint of body `i`.
    pub fn applied_forces<M: BodyMotions + ?Sized>(
        &self,
        motions: &M,
        joint_positions: &[f64],
        joint_rates: &[f64],
        out: &mut AppliedForces,
    ) {
        let (w, _) = self.loads_on_body(0, motions, 0.0, 0.0, &mut out.tires);
        out.bodies[0] = w;
        for (i, ((q, qd), (body, tau))) in joint_positions
            .iter()
            .zip(joint_rates)
            .zip(out.bodies[1..].iter_mut().zip(out.joints.iter_mut()))
            .enumerate()
        {
            (*body, *tau) = self.loads_on_body(i + 1, motions, *q, *qd, &mut out.tires);
        }
    }

    /// The applied loads on body `i` at a state: its wrench at the mass
    /// centre (weight, and its tires: the spec's point follower pushing the
    /// wheel centre up, with a moment when the wheel centre is not the mass
    /// centre) and the generalized force of the springs and dampers on its
    /// joint, `τ = -F_s(q - L0) - F_d(q̇)` (`q`, `q̇`: the joint's variable and
    /// rate; ignored for the basebody). Each tire's force goes to
    /// `tire_forces[k]` (`k` in the model's tire order).
    ///
    /// Only body `i`'s motion is read, so a formulation can evaluate the
    /// loads body by body as its outward pass reaches them.
    #[inline]
    pub fn loads_on_body<M: BodyMotions + ?Sized>(
        &self,
        i: usize,
        motions: &M,
        q: f64,
        qd: f64,
        tire_forces: &mut [f64],
    ) -> (Wrench, f64) {
        let loads = &self.loads()[i];
        let mut w =
            Wrench { force: Vector3::new(0.0, -loads.weight, 0.0), moment: Vector3::zeros() };
        for &k in &loads.tires {
            let tire = &self.tires()[k];
            let (mut centre, mut velocity) =
                (motions.mass_centre(i), motions.mass_centre_velocity(i));
            // A wheel centre away from the mass centre moves with the body's
            // rotation and its force has a moment; at the mass centre (the
            // paper's wheels) neither.
            let arm = if tire.at_mass_centre {
                Vector3::zeros()
            } else {
                let arm = motions.to_global(i, &tire.offset);
                centre += arm;
                velocity += motions.angular_velocity(i).cross(&arm);
                arm
            };
            let f = tire.law.vertical_force(
                self.road(),
                [centre.x, centre.y],
                [velocity.x, velocity.y],
            );
            tire_forces[k] = f;
            w.force.y += f;
            if !tire.at_mass_centre {
                w.moment += arm.cross(&Vector3::new(0.0, f, 0.0));
            }
        }
        let mut tau = 0.0;
        for &s in &loads.springs {
            tau -= self.springs()[s].law.force_at(q);
        }
        for &d in &loads.dampers {
            tau -= self.dampers()[d].law.force(qd);
        }
        (w, tau)
    }

    /// The wheel centre of `tire` at a state (global).
    pub fn tire_centre<M: BodyMotions + ?Sized>(&self, tire: &Tire, motions: &M) -> Vector3<f64> {
        motions.mass_centre(tire.body) + motions.to_global(tire.body, &tire.offset)
    }
}
