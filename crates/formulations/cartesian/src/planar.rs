//! The Cartesian formulation's planar algebra (the paper's section 2.1):
//! `(x, y, θ)` per body, two constraints per joint ([`crate::constraints`]).

use nalgebra::{Matrix2x3, Matrix3, SVector, Vector2, Vector3};
use vehsim_kinematics::{JointKind, KinematicState, RowDirection, Side, planar};
use vehsim_model::{BodyMotions, Model, Wrench};

use crate::algebra::{Algebra, Constants, Joint, Rows};
use crate::constraints::{JointConstraint, Local, Planar as Pose};
use crate::formulation::JointReaction;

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

/// A planar model's constants: every body has its own `(x, y, θ)` of its
/// mass centre (θ from its reference orientation), every joint two
/// constraints; the state is `[Q, Q̇]`.
#[derive(Debug, Clone)]
pub(crate) struct PlanarAlgebra {
    /// Each body's reference orientation and mass-centre height.
    reference: Vec<Matrix3<f64>>,
    heights: Vec<f64>,
}

impl Algebra<3, 2> for PlanarAlgebra {
    const POSITIONS: usize = 3;
    const UNWRAPS: bool = false;

    type Pose = Pose;
    type Local = Local;
    type Cache = ();

    fn new(model: &Model) -> Constants<Self, Local, 3> {
        let tree = model.tree();
        let n = tree.len();
        let frames = tree.reference_frames();
        let centre = |i: usize| frames[i].transform_point(tree.mass_centre(i));
        let planar = |v: Vector3<f64>| Vector2::new(v.x, v.y);
        let joints = Joint::of_tree(model, |p, i| {
            let origin = frames[i].origin;
            Local {
                on_parent: planar(origin - centre(p)),
                on_child: planar(origin - centre(i)),
                axis: planar(frames[i].z_axis()),
            }
        });
        let mass = model
            .bodies()
            .iter()
            .zip(&frames)
            .map(|(b, f)| Vector3::new(b.mass, b.mass, b.moment_about_z(&f.rotation)))
            .collect();
        let algebra = Self {
            reference: frames.iter().map(|f| f.rotation).collect(),
            heights: (0..n).map(|i| centre(i).z).collect(),
        };
        Constants { algebra, joints, mass }
    }

    fn local_vector(&self, _body: usize, v: &Vector3<f64>) -> Vector3<f64> {
        // The plane's poses turn reference coordinates by `A(θ)`.
        *v
    }

    fn reference_pose(&self, model: &Model, body: usize) -> Pose {
        let tree = model.tree();
        let c = tree.reference_frames()[body].transform_point(tree.mass_centre(body));
        Pose { r: Vector2::new(c.x, c.y), cos: 1.0, ..Pose::default() }
    }

    fn side(pose: &Pose, arm: &Vector3<f64>) -> Side {
        let (c, s) = (pose.cos, pose.sin);
        let rotation = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
        let arm = rotation * arm;
        let spin = Vector3::new(0.0, 0.0, pose.omega);
        Side {
            point: Vector3::new(pose.r.x, pose.r.y, 0.0) + arm,
            velocity: Vector3::new(pose.v.x, pose.v.y, 0.0) + spin.cross(&arm),
            rotation,
            angular: spin,
            acceleration: -arm * (pose.omega * pose.omega),
            angular_acceleration: Vector3::zeros(),
        }
    }

    fn row_block(pose: &Pose, point: &Vector3<f64>, d: &RowDirection) -> Vector3<f64> {
        // ṗ = ṙ + θ̇ e_z × arm: d · ṗ has θ̇ (arm × d)_z.
        let arm = Vector2::new(point.x - pose.r.x, point.y - pose.r.y);
        let l = Vector2::new(d.linear.x, d.linear.y);
        Vector3::new(l.x, l.y, planar::cross(&arm, &l) + d.angular.z)
    }

    fn held(reference: &Pose, now: &Pose) -> Vector3<f64> {
        let r = now.r - reference.r;
        Vector3::new(r.x, r.y, now.theta - reference.theta)
    }

    #[inline]
    fn rows(
        j: &JointConstraint,
        p: &Pose,
        c: &Pose,
        d_parent: &mut Matrix2x3<f64>,
        d_child: &mut Matrix2x3<f64>,
    ) -> Rows<2, ()> {
        let rows = j.rows(p, c);
        *d_parent = rows.d_parent;
        *d_child = rows.d_child;
        Rows {
            phi: rows.phi,
            phi_dot: rows.phi_dot,
            gamma: rows.gamma,
            value: (rows.value.q, rows.value.qd),
            cache: (),
        }
    }

    fn residual(j: &JointConstraint, p: &Pose, c: &Pose) -> (f64, f64) {
        let (r, r_dot) = j.residual(p, c);
        (r.amax(), r_dot.amax())
    }

    fn value(j: &JointConstraint, p: &Pose, c: &Pose) -> (f64, f64) {
        let value = j.value(p, c);
        (value.q, value.qd)
    }

    fn acceleration(
        j: &JointConstraint,
        p: &Pose,
        c: &Pose,
        ap: &Vector3<f64>,
        ac: &Vector3<f64>,
    ) -> f64 {
        j.acceleration(p, c, ap, ac)
    }

    #[inline]
    fn joint_forces(
        j: &JointConstraint,
        p: &Pose,
        c: &Pose,
        _cache: &(),
        tau: f64,
    ) -> [Vector3<f64>; 2] {
        let (on_parent, on_child) = j.forces(p, c, tau);
        [on_parent, on_child]
    }

    #[inline]
    fn motions<'a>(&'a self, poses: &'a [Pose]) -> impl BodyMotions + 'a {
        Motions { bodies: poses, reference: &self.reference, heights: &self.heights }
    }

    #[inline]
    fn body_force(&self, _i: usize, _pose: &Pose, w: &Wrench) -> Vector3<f64> {
        Vector3::new(w.force.x, w.force.y, w.moment.z)
    }

    fn reaction(_child: &Pose, f: &Vector3<f64>) -> JointReaction {
        JointReaction { force: Vector3::new(f.x, f.y, 0.0), moment: Vector3::new(0.0, 0.0, f.z) }
    }

    #[inline]
    fn position_rate(_q: &[f64], qd: &[f64], dq: &mut [f64]) {
        dq.copy_from_slice(qd);
    }

    fn displace(q: &mut [f64], d: &SVector<f64, 3>) {
        for k in 0..3 {
            q[k] += d[k];
        }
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
        let n3 = 3 * n;
        for i in 0..n {
            let b = k.body(i);
            // Angles accumulate down the tree (no wrapping into (-π, π]):
            // θ_i = θ_parent + φ_i for a revolute joint, θ_parent otherwise.
            let theta = match i {
                0 => q[2],
                _ => {
                    let parent = state[3 * parents[i] + 2];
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

    fn basebody_generalized(&self, q_body: &[f64], qd_body: &[f64], q: &mut [f64], v: &mut [f64]) {
        q[..3].copy_from_slice(q_body);
        v[..3].copy_from_slice(qd_body);
    }

    fn basebody_acceleration(&self, qdd_body: &Vector3<f64>, a: &mut [f64]) {
        a[..3].copy_from_slice(qdd_body.as_slice());
    }
}
