//! The applied forces of a model at a state: gravity and tires on the
//! bodies, springs and dampers along the joints. Shared by every
//! formulation, so each evaluates the same force laws the same way.

use nalgebra::{Matrix3, Vector3};

use vehsim_kinematics::planar::{self, PlanarBody};
use vehsim_kinematics::{BasebodyFrame, KinematicState};

use crate::{BodyPoint, Model, Space, Tire};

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

/// A kinematic state in the basebody's axes
/// ([`KinematicTree::update_in_basebody_axes`](vehsim_kinematics::KinematicTree::update_in_basebody_axes))
/// as the force elements see it: turned into global components by the
/// basebody's frame.
#[derive(Debug, Clone, Copy)]
pub struct BasebodyAxes<'a> {
    /// The bodies' poses and motions relative to the basebody, in its axes.
    pub state: &'a KinematicState,
    /// The basebody's pose in the world.
    pub frame: &'a BasebodyFrame,
}

impl BodyMotions for BasebodyAxes<'_> {
    #[inline]
    fn to_global(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        self.frame.rotation * (self.state.body(body).rotation * v)
    }
    #[inline]
    fn to_body(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        self.state.body(body).rotation.tr_mul(&self.frame.rotation.tr_mul(v))
    }
    #[inline]
    fn mass_centre(&self, body: usize) -> Vector3<f64> {
        self.frame.origin + self.frame.rotation * self.state.body(body).mass_centre()
    }
    #[inline]
    fn mass_centre_velocity(&self, body: usize) -> Vector3<f64> {
        self.frame.rotation * self.state.body(body).mass_centre_velocity()
    }
    #[inline]
    fn angular_velocity(&self, body: usize) -> Vector3<f64> {
        self.frame.rotation * self.state.body(body).angular_velocity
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

    /// The wrench in the axes of a frame whose axes are `rotation` (global
    /// components): `(Rᵀ F, Rᵀ N)`.
    #[inline]
    pub fn in_axes(&self, rotation: &Matrix3<f64>) -> Self {
        Self { force: rotation.tr_mul(&self.force), moment: rotation.tr_mul(&self.moment) }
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
    /// The time the forces are evaluated at, s: where a test rig's road
    /// has moved to under its tires ([`Model::belt_speed`]). Each
    /// formulation sets it from the integrator's time; 0 elsewhere.
    pub time: f64,
}

impl AppliedForces {
    /// Copies `other` (of the same model) into these buffers, allocating
    /// nothing (`clone_from` would allocate anew).
    ///
    /// # Panics
    /// If the two are not of the same model's sizes.
    pub fn copy_from(&mut self, other: &Self) {
        self.bodies.copy_from_slice(&other.bodies);
        self.joints.copy_from_slice(&other.joints);
        self.tires.copy_from_slice(&other.tires);
        self.time = other.time;
    }
}

impl Model {
    /// Buffers for [`applied_forces`](Self::applied_forces).
    pub fn new_applied_forces(&self) -> AppliedForces {
        AppliedForces {
            bodies: vec![Wrench::zero(); self.bodies().len()],
            joints: vec![0.0; self.bodies().len() - 1],
            tires: vec![0.0; self.tires().len()],
            time: 0.0,
        }
    }

    /// The speed at which the road moves under the tires of a model whose
    /// basebody is held (a test rig: its `[run] speed`, the road advancing
    /// `speed · t` under each wheel); 0 for a moving basebody, which
    /// carries its tires along the road itself.
    #[inline]
    pub fn belt_speed(&self) -> f64 {
        if self.loops().closure().held_rows() > 0 { self.run().speed } else { 0.0 }
    }

    /// Evaluates every force element at a state: weight and tires on the
    /// bodies (the wrench at each mass centre; a tire is the spec's point
    /// follower pushing the wheel centre up on its track's profile, with a
    /// moment when the wheel centre is not the mass centre), springs and
    /// dampers along the joints
    /// (`τ = -F_s(q - L0) - F_d(q̇)`), and each tire's force in `out.tires`.
    ///
    /// `joint_positions[i - 1]` and `joint_rates[i - 1]` are the variable and
    /// rate of the joint of body `i`. One pass over each kind of element, in
    /// the model's order.
    #[inline]
    pub fn applied_forces<M: BodyMotions + ?Sized>(
        &self,
        motions: &M,
        joint_positions: &[f64],
        joint_rates: &[f64],
        out: &mut AppliedForces,
    ) {
        let space = self.space();
        for (w, loads) in out.bodies.iter_mut().zip(self.loads()) {
            *w = Wrench { force: space.vertical(-loads.weight), moment: Vector3::zeros() };
        }
        let belt = self.belt_speed();
        for (tire, force) in self.tires().iter().zip(out.tires.iter_mut()) {
            let i = tire.body;
            let (mut centre, mut velocity) =
                (motions.mass_centre(i), motions.mass_centre_velocity(i));
            // A wheel centre away from the mass centre moves with the body's
            // rotation and its force has a moment; at the mass centre (the
            // paper's wheels) neither.
            let arm = (!tire.at_mass_centre).then(|| motions.to_global(i, &tire.offset));
            if let Some(arm) = arm {
                centre += arm;
                velocity += motions.angular_velocity(i).cross(&arm);
            }
            // A rig's road moves under it (`belt` is 0 otherwise).
            let (mut at, mut rate) = self.on_road(&centre, &velocity);
            at[0] += belt * out.time;
            rate[0] += belt;
            let f = tire.law.vertical_force(self.ground().track(tire.track), at, rate);
            *force = f;
            let w = &mut out.bodies[i];
            match space {
                Space::Planar => w.force.y += f,
                Space::Spatial => w.force.z += f,
            }
            if let Some(arm) = arm {
                w.moment += arm.cross(&space.vertical(f));
            }
        }
        out.joints.fill(0.0);
        for s in self.springs() {
            out.joints[s.body - 1] -= s.law.force_at(joint_positions[s.body - 1]);
        }
        for d in self.dampers() {
            out.joints[d.body - 1] -= d.law.force(joint_rates[d.body - 1]);
        }
        if !(self.actuators().is_empty()
            && self.point_springs().is_empty()
            && self.point_dampers().is_empty())
        {
            self.point_elements(motions, out);
        }
    }

    /// The actuators' and point-to-point springs' share of
    /// [`applied_forces`](Self::applied_forces); out of line, so that a
    /// vehicle without them does not carry it.
    #[inline(never)]
    fn point_elements<M: BodyMotions + ?Sized>(&self, motions: &M, out: &mut AppliedForces) {
        for a in self.actuators() {
            out.joints[a.body - 1] += a.force;
        }
        for s in self.point_springs() {
            let (pa, va) = point_motion(motions, &s.a);
            let (pb, vb) = point_motion(motions, &s.b);
            let e = pb - pa;
            let l = e.norm();
            let along = e / l;
            // Pushing the points apart: on b along `e`, on a against it.
            let push = -s.law.force_at(l) - s.damping * along.dot(&(vb - va));
            push_apart(motions, out, (&s.a, pa), (&s.b, pb), along * push);
        }
        for d in self.point_dampers() {
            let (pa, va) = point_motion(motions, &d.a);
            let (pb, vb) = point_motion(motions, &d.b);
            let along = (pb - pa).normalize();
            let push = -d.law.force(along.dot(&(vb - va)));
            push_apart(motions, out, (&d.a, pa), (&d.b, pb), along * push);
        }
    }

    /// A point and its velocity as a road sees them: `[distance along the
    /// road, height]` and the rates of both (the global X and Y of a planar
    /// model; the distance along the heading and Z of a spatial one).
    #[inline]
    pub fn on_road(&self, point: &Vector3<f64>, velocity: &Vector3<f64>) -> ([f64; 2], [f64; 2]) {
        match self.space() {
            Space::Planar => ([point.x, point.y], [velocity.x, velocity.y]),
            Space::Spatial => {
                let g = self.ground();
                (
                    [g.distance(point.x, point.y), point.z],
                    [g.distance(velocity.x, velocity.y), velocity.z],
                )
            }
        }
    }

    /// The global position of a force element's point at a state.
    pub fn point_of<M: BodyMotions + ?Sized>(
        &self,
        point: &BodyPoint,
        motions: &M,
    ) -> Vector3<f64> {
        point_motion(motions, point).0
    }

    /// The wheel centre of `tire` at a state (global).
    pub fn tire_centre<M: BodyMotions + ?Sized>(&self, tire: &Tire, motions: &M) -> Vector3<f64> {
        motions.mass_centre(tire.body) + motions.to_global(tire.body, &tire.offset)
    }
}

/// `force` on the point `b` (along `b − a`: pushing the points apart) and
/// its reaction on `a`, each with its moment about its body's mass centre
/// (a ground point takes nothing).
#[inline]
fn push_apart<M: BodyMotions + ?Sized>(
    motions: &M,
    out: &mut AppliedForces,
    a: (&BodyPoint, Vector3<f64>),
    b: (&BodyPoint, Vector3<f64>),
    force: Vector3<f64>,
) {
    for ((point, p), f) in [(b, force), (a, -force)] {
        if let Some(i) = point.body {
            let w = &mut out.bodies[i];
            w.force += f;
            w.moment += (p - motions.mass_centre(i)).cross(&f);
        }
    }
}

/// The global position and velocity of a force element's point.
#[inline]
fn point_motion<M: BodyMotions + ?Sized>(
    motions: &M,
    point: &BodyPoint,
) -> (Vector3<f64>, Vector3<f64>) {
    match point.body {
        Some(i) => {
            let arm = motions.to_global(i, &point.offset);
            (
                motions.mass_centre(i) + arm,
                motions.mass_centre_velocity(i) + motions.angular_velocity(i).cross(&arm),
            )
        }
        None => (point.offset, Vector3::zeros()),
    }
}
