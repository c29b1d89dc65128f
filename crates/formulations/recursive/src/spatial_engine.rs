//! The 3-D engine of the recursive formula: the articulated-body passes
//! with every vector in the *basebody's* axes.
//!
//! The passes are instantaneous linear algebra, so they hold in any
//! orthonormal basis; in the basebody's, the kinematics of every body
//! relative to it is that of a tree whose basebody sits at the origin,
//! unrotated, moving at its own velocity `(W_Bᵀ ṙ_B, ω_B)`. The basebody's
//! orientation `W_B` then enters only where the world does: gravity and
//! the tires (evaluated in global components and turned into the
//! basebody's axes), and the basebody's linear acceleration turned back,
//! `r̈_B = W_B a'_B`. A body that turns with the basebody (every joint
//! between them translational) has a constant inertia tensor in these
//! axes, so nothing is rotated per evaluation for it.
//!
//! Struts (leaf bodies at their mass centre on translational joints: the
//! full car's wheel assemblies) are articulated in closed form
//! ([`SpatialStrut`]), as in the plane, except in a model with loops,
//! whose `M⁻¹` solves reuse the general passes
//! ([`SpatialEngine::apply_inverse_mass`]).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use vehsim_kinematics::{Basebody, BodyAcceleration, JointKind, KinematicState, KinematicTree};
use vehsim_model::{AppliedForces, BodyMotions, DynamicsError, Model, Wrench, relative};

use crate::algebra::Spatial;
use crate::forward::net_wrench;
use crate::passes::{JointTerms, Joints, Link, Passes, Quiet};
use crate::spatial::{Inertia, Pair, StrutTravel};

/// A leaf body whose origin is its mass centre, on a translational joint
/// at the basebody (a wheel assembly on its strut): its kinematics and its
/// articulated-body steps in closed form, in the basebody's axes, where
/// its attachment `s`, axis `U` and inertia tensor `J` are constants
/// (`docs/recursive.md`, section 5, in 3-D):
///
/// ```text
/// r = s + U d,   v = v_B + ω × r + U ḋ,   c = ω × (ω × r) + 2 ω × U ḋ
/// D = m,   I S / D = (U, 0),   u = τ - Uᵀ p_lin
/// I^a = [m (1 - U Uᵀ)  0; 0  J],   p^a = p + I^a c + (U, 0) u,   q̈ = u / m - Uᵀ a_lin
/// ```
#[derive(Debug, Clone, Copy)]
pub(crate) struct SpatialStrut {
    pub(crate) body: usize,
    mass: f64,
    inverse_mass: f64,
    /// `s`: the joint origin (the mass centre at `d = 0`).
    attachment: Vector3<f64>,
    /// `U`.
    axis: Vector3<f64>,
    /// `J`, about the mass centre.
    inertia: Matrix3<f64>,
    /// Its inertia's terms in the travel ([`StrutTravel`]; the constant
    /// ones are in the engine's `base_inertia`).
    travel: StrutTravel,
    /// `d`, `r`, `c` and `u` of the last evaluation.
    d: f64,
    position: Vector3<f64>,
    bias: Vector3<f64>,
    effort: f64,
}

impl SpatialStrut {
    /// The kinematics at joint variable `d`, rate `rate`, the basebody
    /// moving at `(v, ω)`: `r` and `c`, and the mass centre's velocity `v`.
    #[inline]
    fn kinematics(&mut self, d: f64, rate: f64, body: &mut LocalBody, chassis: &LocalBody) {
        let w = chassis.angular;
        let r = self.attachment + self.axis * d;
        let u_rate = self.axis * rate;
        let w_r = w.cross(&r);
        (self.d, self.position) = (d, r);
        self.bias = w.cross(&w_r) + w.cross(&u_rate) * 2.0;
        body.centre = r;
        body.velocity = chassis.velocity + w_r + u_rate;
        body.angular = w;
    }

    /// The inward step: with `w` the applied wrench on the strut's body
    /// and `tau` its joint's force, adds `Xᵀ I^a X` (its terms in the
    /// travel: the rest is in the basebody's link from the start) and
    /// `Xᵀ p^a` to the basebody's link. The bias force is the gyroscopic
    /// moment minus the applied wrench (`ρ = 0`: no centripetal force).
    #[inline]
    fn articulate(&mut self, omega: &Vector3<f64>, w: &Wrench, tau: f64, base: &mut Link<Spatial>) {
        let (u, c, m) = (self.axis, self.bias, self.mass);
        let bias_linear = -w.force;
        self.effort = tau - u.dot(&bias_linear);
        let linear = bias_linear + (c - u * u.dot(&c)) * m + u * self.effort;
        let angular = omega.cross(&(self.inertia * omega)) - w.moment;
        let r = self.position;
        base.bias.linear += linear;
        base.bias.angular += angular + r.cross(&linear);
        base.inertia.add_travel(self.d, &self.travel);
    }

    /// The outward step, the basebody's acceleration known: `q̈`.
    #[inline]
    fn accelerate(&self, base: &Pair) -> f64 {
        let linear = base.linear + base.angular.cross(&self.position) + self.bias;
        self.effort * self.inverse_mass - self.axis.dot(&linear)
    }
}

/// What the force elements read of one body, in the basebody's axes: its
/// frame, mass centre, the mass centre's velocity and the angular velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LocalBody {
    frame: Matrix3<f64>,
    centre: Vector3<f64>,
    velocity: Vector3<f64>,
    angular: Vector3<f64>,
}

impl LocalBody {
    fn rest(frame: Matrix3<f64>) -> Self {
        let z = Vector3::zeros();
        Self { frame, centre: z, velocity: z, angular: z }
    }
}

/// The bodies' motion in global components for the force elements, from
/// their motion in the basebody's axes.
struct Moving<'a> {
    bodies: &'a [LocalBody],
    rotation: Matrix3<f64>,
    origin: Vector3<f64>,
}

impl BodyMotions for Moving<'_> {
    #[inline]
    fn to_global(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * (self.bodies[body].frame * v)
    }
    #[inline]
    fn to_body(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        self.bodies[body].frame.tr_mul(&self.rotation.tr_mul(v))
    }
    #[inline]
    fn mass_centre(&self, body: usize) -> Vector3<f64> {
        self.origin + self.rotation * self.bodies[body].centre
    }
    #[inline]
    fn mass_centre_velocity(&self, body: usize) -> Vector3<f64> {
        self.rotation * self.bodies[body].velocity
    }
    #[inline]
    fn angular_velocity(&self, body: usize) -> Vector3<f64> {
        self.rotation * self.bodies[body].angular
    }
}

/// The 3-D joints as the passes see them.
struct SpatialJoints<'a> {
    tree: &'a KinematicTree,
    state: &'a KinematicState,
}

impl Joints<Spatial> for SpatialJoints<'_> {
    #[inline]
    fn joint(&self, i: usize) -> JointTerms<Spatial> {
        let k = self.state.body(i);
        let (axis, zero) = (k.axis, Vector3::zeros());
        JointTerms {
            motion: match self.tree.joint(i).kind {
                JointKind::Translational => Pair { linear: axis, angular: zero },
                JointKind::Revolute => Pair { linear: zero, angular: axis },
            },
            velocity_product: Pair { linear: k.bias_linear, angular: k.bias_angular },
            offset: k.from_parent,
        }
    }
}

/// The 3-D engine's workspace.
#[derive(Debug, Clone)]
pub(crate) struct SpatialEngine {
    /// The generalized positions and velocities with the basebody at the
    /// origin, unrotated, moving at its velocity in its own axes.
    local_q: Vec<f64>,
    local_v: Vec<f64>,
    /// The kinematics of the bodies the general passes articulate (all
    /// bodies, updated only when there is one that is not a strut).
    state: KinematicState,
    general: bool,
    /// Each body's inertia tensor about its mass centre in the basebody's
    /// axes, where it is constant (the body turns with the basebody).
    fixed: Vec<Option<Matrix3<f64>>>,
    /// Each body's motion in the basebody's axes, for the force elements.
    bodies: Vec<LocalBody>,
    /// The applied wrenches in the basebody's axes.
    wrenches: Vec<Wrench>,
    struts: Vec<SpatialStrut>,
    is_strut: Vec<bool>,
    /// The basebody's link's inertia before the inward steps: its rigid
    /// inertia and the struts' at zero travel.
    base_inertia: Inertia,
    passes: Passes<Spatial>,
    /// `W_B` of the last evaluation.
    rotation: Matrix3<f64>,
}

impl SpatialEngine {
    pub(crate) fn new(model: &Model) -> Self {
        let tree = model.tree();
        let n = tree.len();
        let parent: Vec<usize> = (0..n).map(|i| tree.topology().parent(i).unwrap_or(0)).collect();
        let frames = tree.reference_frames();
        // A body turns with the basebody when every joint on its path is
        // translational.
        let mut turns_with_basebody = vec![true; n];
        for i in 1..n {
            turns_with_basebody[i] =
                turns_with_basebody[parent[i]] && tree.joint(i).kind == JointKind::Translational;
        }
        let fixed: Vec<Option<Matrix3<f64>>> = (0..n)
            .map(|i| {
                let w = frames[i].rotation;
                turns_with_basebody[i].then(|| w * model.bodies()[i].inertia * w.transpose())
            })
            .collect();
        let zero = Inertia { m: Matrix3::zeros(), h: Matrix3::zeros(), j: Matrix3::zeros() };
        let mut passes = Passes::new(&parent, zero);
        // With loops every link goes through the general passes, which
        // `M⁻¹`'s extra solves reuse.
        let loops = !model.loops().is_empty();
        let struts: Vec<SpatialStrut> = (1..n)
            .filter(|&i| {
                !loops
                    && parent[i] == 0
                    && tree.joint(i).kind == JointKind::Translational
                    && *tree.mass_centre(i) == Vector3::zeros()
                    && tree.topology().children(i).is_empty()
            })
            .map(|i| {
                let (mass, axis, attachment) =
                    (model.bodies()[i].mass, frames[i].z_axis(), frames[i].origin);
                SpatialStrut {
                    body: i,
                    mass,
                    inverse_mass: 1.0 / mass,
                    attachment,
                    axis,
                    inertia: fixed[i].expect("a strut turns with the basebody"),
                    travel: StrutTravel::new(mass, &axis, &attachment),
                    d: 0.0,
                    position: Vector3::zeros(),
                    bias: Vector3::zeros(),
                    effort: 0.0,
                }
            })
            .collect();
        let mut is_strut = vec![false; n];
        // The basebody's rigid inertia (its origin is its mass centre) and
        // the struts' articulated inertias at zero travel: constants in its
        // axes.
        let inertia_b = fixed[0].expect("the basebody turns with itself");
        let mut base_inertia = Inertia {
            m: Matrix3::identity() * model.bodies()[0].mass,
            h: Matrix3::zeros(),
            j: inertia_b,
        };
        for s in &struts {
            passes.condense(s.body);
            is_strut[s.body] = true;
            base_inertia.add_strut(s.mass, &s.axis, &s.inertia, &s.attachment);
        }
        let mut local_q = vec![0.0; tree.nq()];
        let base = tree.basebody();
        local_q[..base.nq()].copy_from_slice(base.origin_coordinates());
        Self {
            local_q,
            local_v: vec![0.0; tree.nv()],
            state: tree.new_state(),
            general: struts.len() + 1 < n,
            fixed,
            bodies: frames.iter().map(|f| LocalBody::rest(f.rotation)).collect(),
            wrenches: vec![Wrench::zero(); n],
            struts,
            is_strut,
            base_inertia,
            passes,
            rotation: Matrix3::identity(),
        }
    }

    pub(crate) fn forward_dynamics(
        &mut self,
        model: &Model,
        applied: &mut AppliedForces,
        q: &[f64],
        v: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let tree = model.tree();
        let base = tree.basebody();
        let (nqb, nvb) = (base.nq(), base.nv());
        let (w, origin) = base.pose(&q[..nqb]);
        self.rotation = w;
        // The basebody's motion in its own axes.
        let (linear, angular) = base.motion(&w, &v[..nvb]);
        let chassis = &mut self.bodies[0];
        chassis.velocity = w.tr_mul(&linear);
        chassis.angular = w.tr_mul(&angular);
        let chassis = *chassis;
        // The kinematics relative to the basebody: struts in closed form,
        // the other bodies by the outward recursions.
        for s in &mut self.struts {
            let k = s.body;
            s.kinematics(q[nqb + k - 1], v[nvb + k - 1], &mut self.bodies[k], &chassis);
        }
        if self.general {
            self.local_q[nqb..].copy_from_slice(&q[nqb..]);
            match base {
                Basebody::Planar => self.local_v[..3].copy_from_slice(&[
                    chassis.velocity.x,
                    chassis.velocity.y,
                    chassis.angular.z,
                ]),
                Basebody::Spatial => {
                    self.local_v[..3].copy_from_slice(chassis.velocity.as_slice());
                    self.local_v[3..6].copy_from_slice(&v[3..6]);
                }
            }
            self.local_v[nvb..].copy_from_slice(&v[nvb..]);
            tree.update(&mut self.state, &self.local_q, &self.local_v);
            for (i, body) in self.bodies.iter_mut().enumerate().skip(1) {
                if !self.is_strut[i] {
                    let k = self.state.body(i);
                    *body = LocalBody {
                        frame: k.rotation,
                        centre: k.mass_centre(),
                        velocity: k.mass_centre_velocity(),
                        angular: k.angular_velocity,
                    };
                }
            }
        }
        // The loads, in global components, turned into the basebody's axes.
        let moving = Moving { bodies: &self.bodies, rotation: w, origin };
        model.applied_forces(&moving, &q[nqb..], &v[nvb..], applied);
        for (local, global) in self.wrenches.iter_mut().zip(&applied.bodies) {
            *local = Wrench { force: w.tr_mul(&global.force), moment: w.tr_mul(&global.moment) };
        }
        // The basebody's rigid terms (its origin is its mass centre) and
        // the struts' constant ones.
        let inertia_b = self.fixed[0].expect("the basebody turns with itself");
        let (link, wb) = (&mut self.passes.links[0], &self.wrenches[0]);
        let omega = chassis.angular;
        link.inertia = self.base_inertia;
        link.bias =
            Pair { linear: -wb.force, angular: omega.cross(&(inertia_b * omega)) - wb.moment };
        for s in &mut self.struts {
            let i = s.body;
            s.articulate(
                &omega,
                &self.wrenches[i],
                applied.joints[i - 1],
                &mut self.passes.links[0],
            );
        }
        if self.general {
            self.general_inward(model, &applied.joints)?;
        }
        let a0 = solve_basebody(base, &w, &self.passes.links[0], &mut qdd[..nvb])?;
        self.passes.links[0].acceleration = a0;
        let mut probe = 0.0;
        if self.general {
            let joints = SpatialJoints { tree, state: &self.state };
            probe = self.passes.outward(&joints, &mut qdd[nvb..]);
        }
        for s in &self.struts {
            let qdd_i = s.accelerate(&a0);
            qdd[nvb + s.body - 1] = qdd_i;
            probe += qdd_i * 0.0;
        }
        relative::finite(qdd[..nvb].iter().fold(probe, |sum, a| sum + a * 0.0))
    }

    /// `x ← M⁻¹ x` at the positions of the last
    /// [`forward_dynamics`](Self::forward_dynamics) of a model without
    /// struts (one with loops): the forces alone through the passes
    /// ([`Passes::inward_forces`]), the basebody's articulated inertia
    /// solved, and outward without velocity products. The basebody's
    /// generalized force is its global force (a planar one's `F_x, F_y`)
    /// and its moment in its own axes (`M_z`), turned into the basebody's
    /// axes as its velocities are.
    pub(crate) fn apply_inverse_mass(
        &mut self,
        tree: &KinematicTree,
        x: &mut [f64],
    ) -> Result<(), DynamicsError> {
        debug_assert!(self.struts.is_empty(), "M⁻¹ through the general passes only");
        let base = tree.basebody();
        for link in &mut self.passes.links {
            link.bias = Pair::zero();
        }
        let (xb, joints) = x.split_at_mut(base.nv());
        let (force, moment) = match base {
            Basebody::Spatial => {
                (Vector3::new(xb[0], xb[1], xb[2]), Vector3::new(xb[3], xb[4], xb[5]))
            }
            Basebody::Planar => (Vector3::new(xb[0], xb[1], 0.0), Vector3::new(0.0, 0.0, xb[2])),
        };
        let w = self.rotation;
        self.passes.links[0].bias = Pair { linear: -w.tr_mul(&force), angular: -moment };
        let tree_joints = SpatialJoints { tree, state: &self.state };
        self.passes.inward_forces(&tree_joints, joints);
        let a0 = solve_basebody(base, &w, &self.passes.links[0], xb)?;
        self.passes.links[0].acceleration = a0;
        let probe = self.passes.outward(&Quiet(&tree_joints), joints);
        relative::finite(probe)
    }

    /// The rigid terms and the inward pass of the bodies that are not
    /// struts.
    fn general_inward(&mut self, model: &Model, tau: &[f64]) -> Result<(), DynamicsError> {
        let rest = BodyAcceleration::zero();
        let links = self.passes.links.iter_mut().zip(&self.is_strut).zip(&self.fixed);
        for (i, ((link, &strut), fixed)) in links.enumerate().skip(1) {
            if strut {
                continue;
            }
            let k = self.state.body(i);
            let body = &model.bodies()[i];
            let inertia_c = match fixed {
                Some(j) => *j,
                None => k.rotation * body.inertia * k.rotation.transpose(),
            };
            link.inertia = Inertia::rigid(body.mass, &k.mass_centre_offset, &inertia_c);
            link.bias = net_wrench(body.mass, &inertia_c, k, &rest, &self.wrenches[i]);
        }
        let joints = SpatialJoints { tree: model.tree(), state: &self.state };
        self.passes.inward(&joints, tau)
    }
}

/// Solves the basebody's equation `(S_Bᵀ I^A S_B) q̈_B = -S_Bᵀ p^A` in the
/// basebody's axes and returns its acceleration there; writes `q̈_B`.
///
/// A spatial basebody's freedoms in its own axes are the identity: the
/// unknowns are `a'_B = W_Bᵀ r̈_B` and `ω̇`, and `r̈_B = W_B a'_B`. A planar
/// one's are the global `ẍ, ÿ` (the columns `W_Bᵀ e_x`, `W_Bᵀ e_y`) and
/// `θ̈` about Z.
fn solve_basebody(
    base: Basebody,
    w: &Matrix3<f64>,
    link: &Link<Spatial>,
    qdd: &mut [f64],
) -> Result<Pair, DynamicsError> {
    let singular = DynamicsError::Singular { matrix: "articulated inertia of the basebody" };
    let (inertia, bias) = (&link.inertia, &link.bias);
    match base {
        Basebody::Spatial => {
            let Pair { linear: a, angular: alpha } = inertia
                .solve(&Pair { linear: -bias.linear, angular: -bias.angular })
                .ok_or(singular)?;
            qdd[..3].copy_from_slice((w * a).as_slice());
            qdd[3..6].copy_from_slice(alpha.as_slice());
            Ok(Pair { linear: a, angular: alpha })
        }
        Basebody::Planar => {
            let mut k = Matrix6::zeros();
            k.fixed_view_mut::<3, 3>(0, 0).copy_from(&inertia.m);
            k.fixed_view_mut::<3, 3>(0, 3).copy_from(&inertia.h);
            k.fixed_view_mut::<3, 3>(3, 0).copy_from(&inertia.h.transpose());
            k.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia.j);
            let rhs =
                -Vector6::from_iterator(bias.linear.iter().chain(bias.angular.iter()).copied());
            // S_B: 6 × 3, columns (Wᵀ e_x, 0), (Wᵀ e_y, 0), (0, e_z).
            let mut s = nalgebra::Matrix6x3::zeros();
            s.fixed_view_mut::<3, 1>(0, 0).copy_from(&w.row(0).transpose());
            s.fixed_view_mut::<3, 1>(0, 1).copy_from(&w.row(1).transpose());
            s[(5, 2)] = 1.0;
            let reduced = s.transpose() * k * s;
            let x = reduced.cholesky().ok_or(singular)?.solve(&(s.transpose() * rhs));
            qdd.copy_from_slice(x.as_slice());
            let a = s * x;
            Ok(Pair {
                linear: Vector3::new(a[0], a[1], a[2]),
                angular: Vector3::new(a[3], a[4], a[5]),
            })
        }
    }
}
