//! Body poses and the outward velocity recursion (the paper's Eqs. 28-29).

use nalgebra::{Matrix3, Vector3};

use crate::{JointKind, KinematicTree};

/// Pose and motion of one body, every vector in global components.
///
/// Filled by [`KinematicTree::update_positions`] (pose fields) and
/// [`KinematicTree::update_velocities`] (motion fields).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyKinematics {
    /// `W_i`: the orientation of the body frame (body to global).
    pub rotation: Matrix3<f64>,
    /// `r_i`: the origin of the body frame.
    pub origin: Vector3<f64>,
    /// `U_i`: the unit axis of joint `i` (zero for the basebody).
    pub axis: Vector3<f64>,
    /// `r_{p,i} = r_i - r_p`: from the parent's origin to this body's.
    pub from_parent: Vector3<f64>,
    /// `W_i ρ_i`: from the body's origin to its mass centre.
    pub mass_centre_offset: Vector3<f64>,
    /// `ω_i`: the angular velocity.
    pub angular_velocity: Vector3<f64>,
    /// `V_i`: the velocity of the body frame's origin.
    pub velocity: Vector3<f64>,
    /// `q̇_i`: the joint rate (zero for the basebody).
    pub joint_rate: f64,
    /// The velocity-product part of the origin's acceleration relative to the
    /// parent's motion: `ω_p × ṙ_{p,i} + ε_i ω_p × U_i q̇_i` (Eq. 30 with
    /// `q̈_i = 0` and the parent's accelerations zero).
    pub bias_linear: Vector3<f64>,
    /// The velocity-product part of the angular acceleration:
    /// `(1 - ε_i) ω_p × U_i q̇_i`.
    pub bias_angular: Vector3<f64>,
}

impl BodyKinematics {
    fn zero() -> Self {
        Self {
            rotation: Matrix3::identity(),
            origin: Vector3::zeros(),
            axis: Vector3::zeros(),
            from_parent: Vector3::zeros(),
            mass_centre_offset: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            velocity: Vector3::zeros(),
            joint_rate: 0.0,
            bias_linear: Vector3::zeros(),
            bias_angular: Vector3::zeros(),
        }
    }

    /// The position of the mass centre, `r_i + W_i ρ_i`.
    pub fn mass_centre(&self) -> Vector3<f64> {
        self.origin + self.mass_centre_offset
    }

    /// The velocity of the mass centre, `V_i + ω_i × W_i ρ_i`.
    pub fn mass_centre_velocity(&self) -> Vector3<f64> {
        self.velocity + self.angular_velocity.cross(&self.mass_centre_offset)
    }

    /// The velocity of a point fixed on the body, given in global position.
    pub fn point_velocity(&self, point: &Vector3<f64>) -> Vector3<f64> {
        self.velocity + self.angular_velocity.cross(&(point - self.origin))
    }
}

/// The acceleration of a body: of its frame's origin and angular.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyAcceleration {
    /// `V̇_i`: the acceleration of the body frame's origin.
    pub linear: Vector3<f64>,
    /// `ω̇_i`: the angular acceleration.
    pub angular: Vector3<f64>,
}

impl BodyAcceleration {
    /// No acceleration.
    pub fn zero() -> Self {
        Self { linear: Vector3::zeros(), angular: Vector3::zeros() }
    }

    /// The acceleration of the body's mass centre (Eq. 31):
    /// `V̇_i + ω̇_i × W_i ρ_i + ω_i × (ω_i × W_i ρ_i)`.
    pub fn of_mass_centre(&self, body: &BodyKinematics) -> Vector3<f64> {
        self.of_point(body, &body.mass_centre_offset)
    }

    /// The acceleration of the point of the body at `arm` from its origin
    /// (global components): `V̇_i + ω̇_i × a + ω_i × (ω_i × a)`.
    #[inline]
    pub fn of_point(&self, body: &BodyKinematics, arm: &Vector3<f64>) -> Vector3<f64> {
        let w = &body.angular_velocity;
        self.linear + self.angular.cross(arm) + w.cross(&w.cross(arm))
    }
}

/// The poses and motions of every body of a [`KinematicTree`]: the
/// workspace of the outward recursions, sized once for its tree.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicState {
    bodies: Vec<BodyKinematics>,
}

impl KinematicState {
    /// Body `i`'s kinematics.
    pub fn body(&self, i: usize) -> &BodyKinematics {
        &self.bodies[i]
    }

    /// Every body's kinematics, in body order.
    pub fn bodies(&self) -> &[BodyKinematics] {
        &self.bodies
    }
}

impl KinematicTree {
    /// A workspace for this tree's recursions (the basebody at rest at the origin).
    pub fn new_state(&self) -> KinematicState {
        KinematicState { bodies: vec![BodyKinematics::zero(); self.len()] }
    }

    /// Poses of every body from the generalized positions `q` (length
    /// [`nq`](Self::nq)): the orientations `W_i`, origins `r_i` and joint
    /// axes `U_i`, outward from the basebody (section 3.4, tree analysis
    /// steps 1-2 of Fig. 8).
    ///
    /// # Panics
    /// If `q` has the wrong length.
    pub fn update_positions(&self, state: &mut KinematicState, q: &[f64]) {
        assert_eq!(q.len(), self.nq(), "generalized positions");
        let base = self.basebody();
        let (w, r) = base.pose(&q[..base.nq()]);
        let b = &mut state.bodies[0];
        b.rotation = w;
        b.origin = r;
        let topology = self.topology();
        for i in 1..self.len() {
            let p = topology.parent(i).expect("non-basebody body");
            let joint = self.joint(i);
            let qi = q[self.q_index(i)];
            let parent = state.bodies[p];
            let axis = parent.rotation * self.joint_axis(i);
            let joint_frame = parent.rotation * joint.placement.rotation;
            let (rotation, offset) = match joint.kind {
                JointKind::Revolute => {
                    let (s, c) = qi.sin_cos();
                    let (x, y) = (joint_frame.column(0), joint_frame.column(1));
                    let rotation = Matrix3::from_columns(&[x * c + y * s, y * c - x * s, axis]);
                    (rotation, parent.rotation * joint.placement.origin)
                }
                JointKind::Translational => {
                    (joint_frame, parent.rotation * joint.placement.origin + axis * qi)
                }
            };
            let b = &mut state.bodies[i];
            b.rotation = rotation;
            b.axis = axis;
            b.from_parent = offset;
            b.origin = parent.origin + offset;
            b.mass_centre_offset = rotation * self.mass_centre(i);
        }
    }

    /// Motions of every body from the generalized velocities `v` (length
    /// [`nv`](Self::nv)), after [`update_positions`](Self::update_positions):
    /// the outward recursion of Eqs. (28)-(29),
    ///
    /// ```text
    /// ω_i = ω_p + (1 - ε_i) U_i q̇_i
    /// V_i = V_p + ω_p × r_{p,i} + ε_i U_i q̇_i
    /// ```
    ///
    /// and the velocity-product terms of Eq. (30) that the acceleration
    /// recursion and `Ṫ q̇` need.
    ///
    /// # Panics
    /// If `v` has the wrong length.
    pub fn update_velocities(&self, state: &mut KinematicState, v: &[f64]) {
        assert_eq!(v.len(), self.nv(), "generalized velocities");
        let base = self.basebody();
        let b = &mut state.bodies[0];
        let (vb, wb) = base.motion(&b.rotation, &v[..base.nv()]);
        b.velocity = vb;
        b.angular_velocity = wb;
        let topology = self.topology();
        for i in 1..self.len() {
            let p = topology.parent(i).expect("non-basebody body");
            let (wp, vp) = (state.bodies[p].angular_velocity, state.bodies[p].velocity);
            let b = &mut state.bodies[i];
            let qd = v[self.v_index(i)];
            let u_qd = b.axis * qd;
            let w_x_u = wp.cross(&u_qd);
            let relative = wp.cross(&b.from_parent);
            b.joint_rate = qd;
            match self.joint(i).kind {
                JointKind::Revolute => {
                    b.angular_velocity = wp + u_qd;
                    b.velocity = vp + relative;
                    b.bias_linear = wp.cross(&relative);
                    b.bias_angular = w_x_u;
                }
                JointKind::Translational => {
                    b.angular_velocity = wp;
                    b.velocity = vp + relative + u_qd;
                    b.bias_linear = wp.cross(&(relative + u_qd)) + w_x_u;
                    b.bias_angular = Vector3::zeros();
                }
            }
        }
    }

    /// [`update_positions`](Self::update_positions) then
    /// [`update_velocities`](Self::update_velocities).
    pub fn update(&self, state: &mut KinematicState, q: &[f64], v: &[f64]) {
        self.update_positions(state, q);
        self.update_velocities(state, v);
    }

    /// The outward acceleration recursion of Eq. (30) for the generalized
    /// accelerations `vdot`, after [`update`](Self::update):
    ///
    /// ```text
    /// ω̇_i = ω̇_p + (1 - ε_i) U_i q̈_i + (1 - ε_i) ω_p × U_i q̇_i
    /// V̇_i = V̇_p + ω̇_p × r_{p,i} + ω_p × ṙ_{p,i} + ε_i (ω_p × U_i q̇_i + U_i q̈_i)
    /// ```
    ///
    /// # Panics
    /// If `vdot` or `out` has the wrong length.
    pub fn accelerations(
        &self,
        state: &KinematicState,
        vdot: &[f64],
        out: &mut [BodyAcceleration],
    ) {
        assert_eq!(vdot.len(), self.nv(), "generalized accelerations");
        self.outward_accelerations(state, Some(vdot), out);
    }

    /// The outward pass of Eq. (30); `vdot = None` stands for zero
    /// generalized accelerations (the velocity-product terms alone).
    pub(crate) fn outward_accelerations(
        &self,
        state: &KinematicState,
        vdot: Option<&[f64]>,
        out: &mut [BodyAcceleration],
    ) {
        assert_eq!(out.len(), self.len(), "one acceleration per body");
        out[0] = match vdot {
            Some(vdot) => {
                let (linear, angular) = self.basebody().motion(&state.bodies[0].rotation, vdot);
                BodyAcceleration { linear, angular }
            }
            None => BodyAcceleration::zero(),
        };
        for i in 1..self.len() {
            let p = self.topology().parent(i).expect("non-basebody body");
            let b = &state.bodies[i];
            let parent = out[p];
            let mut a = BodyAcceleration {
                linear: parent.linear + parent.angular.cross(&b.from_parent) + b.bias_linear,
                angular: parent.angular + b.bias_angular,
            };
            if let Some(vdot) = vdot {
                let u_qdd = b.axis * vdot[self.v_index(i)];
                match self.joint(i).kind {
                    JointKind::Revolute => a.angular += u_qdd,
                    JointKind::Translational => a.linear += u_qdd,
                }
            }
            out[i] = a;
        }
    }
}
