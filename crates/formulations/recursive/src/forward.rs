//! Forward dynamics in O(n): the articulated-body form of the paper's
//! recursive formula (section 3.6 and Fig. 8). See `docs/recursive.md` for
//! the derivation.

use std::sync::Arc;

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use vehsim_integrate::OdeSystem;
use vehsim_kinematics::{Basebody, BodyAcceleration, BodyKinematics, JointKind, KinematicState};
use vehsim_model::{AppliedForces, DynamicsError, Formulation, Model, Wrench, relative};

use crate::spatial::{Inertia, Pair};

/// What the inward pass keeps of each joint for the outward one.
#[derive(Debug, Clone, Copy)]
struct JointTerms {
    /// `U_i = I_i^A S_i`.
    u: Pair,
    /// `1 / D_i`, `D_i = S_iᵀ U_i`.
    d_inv: f64,
    /// `u_i = τ_i - S_iᵀ p_i^A`.
    effort: f64,
}

/// The recursive formula of a [`Model`]: forward dynamics of a moving
/// basebody carrying trees of links, in O(n) operations, with its workspace.
///
/// 1. Outward: poses, velocities and the velocity-product accelerations of
///    every body (Eqs. 28-30, the kinematics layer).
/// 2. Inward: each body's articulated inertia `I^A` and bias force `p^A`
///    about its origin; a joint passes `I^A - U Uᵀ/D` and
///    `p^A + I^a c + U u/D` to its parent, shifted by `r_{k,k+1}`.
/// 3. Basebody: `(S_Bᵀ I_B^A S_B) q̈_B = -S_Bᵀ p_B^A` (Eq. 35 with the trees'
///    articulated inertias).
/// 4. Outward: `a_i = X_i a_p + c_i`, `q̈_i = (u_i - U_iᵀ a_i) / D_i`,
///    `a_i += S_i q̈_i`.
#[derive(Debug, Clone)]
pub struct Recursive {
    pub(crate) model: Arc<Model>,
    pub(crate) kinematics: KinematicState,
    pub(crate) applied: AppliedForces,
    inertia: Vec<Inertia>,
    /// Bias forces `p^A` (forward) or joint wrenches `(f_k, n_k)` (inverse).
    pub(crate) bias: Vec<Pair>,
    joints: Vec<JointTerms>,
    pub(crate) acceleration: Vec<BodyAcceleration>,
}

impl Recursive {
    /// The formulation of `model`, its buffers sized once.
    pub fn new(model: impl Into<Arc<Model>>) -> Self {
        let model = model.into();
        let tree = model.tree();
        let n = tree.len();
        Self {
            kinematics: tree.new_state(),
            applied: model.new_applied_forces(),
            inertia: vec![
                Inertia { m: Matrix3::zeros(), h: Matrix3::zeros(), j: Matrix3::zeros() };
                n
            ],
            bias: vec![Pair::zero(); n],
            joints: vec![JointTerms { u: Pair::zero(), d_inv: 0.0, effort: 0.0 }; n],
            acceleration: vec![BodyAcceleration::zero(); n],
            model,
        }
    }

    /// The kinematic state of the last evaluation.
    pub fn kinematics(&self) -> &KinematicState {
        &self.kinematics
    }

    /// Forward dynamics: the generalized accelerations at `(q, q̇)` under the
    /// model's applied forces, written into `qdd`.
    ///
    /// # Errors
    /// When a joint or the basebody has no inertia to accelerate.
    pub fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let model = &*self.model;
        let tree = model.tree();
        let base = tree.basebody();
        tree.update(&mut self.kinematics, q, v);
        model.applied_forces(&self.kinematics, &q[base.nq()..], &v[base.nv()..], &mut self.applied);

        // Each body's rigid inertia and bias force about its origin:
        // velocity products minus the applied wrench (moved from the mass centre).
        let rest = BodyAcceleration::zero();
        for (i, body) in model.bodies().iter().enumerate() {
            let k = self.kinematics.body(i);
            let inertia_c = k.rotation * body.inertia * k.rotation.transpose();
            self.inertia[i] = Inertia::rigid(body.mass, &k.mass_centre_offset, &inertia_c);
            self.bias[i] = net_wrench(body.mass, &inertia_c, k, &rest, &self.applied.bodies[i]);
        }

        // Inward: articulated inertias and bias forces, leaves first.
        for i in (1..tree.len()).rev() {
            let k = self.kinematics.body(i);
            let ia = &self.inertia[i];
            let pa = self.bias[i];
            let axis = k.axis;
            let (u, s_p) = match tree.joint(i).kind {
                JointKind::Translational => (
                    Pair { linear: ia.m * axis, angular: ia.h.tr_mul(&axis) },
                    axis.dot(&pa.linear),
                ),
                JointKind::Revolute => {
                    (Pair { linear: ia.h * axis, angular: ia.j * axis }, axis.dot(&pa.angular))
                }
            };
            let d = match tree.joint(i).kind {
                JointKind::Translational => axis.dot(&u.linear),
                JointKind::Revolute => axis.dot(&u.angular),
            };
            if d.is_nan() || d <= 0.0 {
                return Err(DynamicsError::Singular { matrix: "articulated inertia of a joint" });
            }
            let d_inv = 1.0 / d;
            let effort = self.applied.joints[i - 1] - s_p;
            self.joints[i] = JointTerms { u, d_inv, effort };
            // p^a = p^A + I^A c + U (u - Uᵀ c) / D, then I^a = I^A - U Uᵀ / D.
            let c = Pair { linear: k.bias_linear, angular: k.bias_angular };
            let mut passed = pa;
            passed += ia.apply(&c);
            passed += u * ((effort - u.dot(&c)) * d_inv);
            let mut articulated = *ia;
            articulated.remove(&u, d_inv);
            let p = tree.topology().parent(i).expect("non-basebody body");
            let r = k.from_parent;
            self.bias[p] += passed.force_to_parent(&r);
            self.inertia[p].add_shifted(&articulated, &r);
        }

        // The basebody, with the trees' articulated inertias.
        let a0 = solve_basebody(base, &self.inertia[0], &self.bias[0], &mut qdd[..base.nv()])?;
        self.acceleration[0] = a0;

        // Outward: accelerations and joint accelerations.
        for i in 1..tree.len() {
            let k = self.kinematics.body(i);
            let p = tree.topology().parent(i).expect("non-basebody body");
            let ap = self.acceleration[p];
            let mut a = Pair {
                linear: ap.linear + ap.angular.cross(&k.from_parent) + k.bias_linear,
                angular: ap.angular + k.bias_angular,
            };
            let jt = &self.joints[i];
            let qdd_i = (jt.effort - jt.u.dot(&a)) * jt.d_inv;
            match tree.joint(i).kind {
                JointKind::Translational => a.linear += k.axis * qdd_i,
                JointKind::Revolute => a.angular += k.axis * qdd_i,
            }
            self.acceleration[i] = BodyAcceleration { linear: a.linear, angular: a.angular };
            qdd[tree.v_index(i)] = qdd_i;
        }
        Ok(())
    }
}

/// The wrench about body `k`'s origin that the rest of the system must
/// exert on it for acceleration `a`, beyond the applied wrench `applied`
/// (Eq. 32): `F = m V̇_C - F^ext`, `n = I ω̇ + ω × I ω - N^ext + ρ × F`.
/// At zero acceleration it is the velocity-product bias force of the
/// articulated-body inward pass.
pub(crate) fn net_wrench(
    mass: f64,
    inertia_c: &Matrix3<f64>,
    k: &BodyKinematics,
    a: &BodyAcceleration,
    applied: &Wrench,
) -> Pair {
    let w = k.angular_velocity;
    let f = a.of_mass_centre(k) * mass - applied.force;
    let n = inertia_c * a.angular + w.cross(&(inertia_c * w)) - applied.moment
        + k.mass_centre_offset.cross(&f);
    Pair { linear: f, angular: n }
}

/// Solves the basebody's equation `(S_Bᵀ I^A S_B) q̈_B = -S_Bᵀ p^A` and
/// returns its acceleration; the trees' reactions are inside `I^A`, `p^A`.
fn solve_basebody(
    base: Basebody,
    inertia: &Inertia,
    bias: &Pair,
    qdd: &mut [f64],
) -> Result<BodyAcceleration, DynamicsError> {
    let singular = DynamicsError::Singular { matrix: "articulated inertia of the basebody" };
    match base {
        Basebody::Planar => {
            // Rows and columns (x, y, θ): linear x, y and angular z.
            let (m, h, j) = (&inertia.m, &inertia.h, &inertia.j);
            let k = Matrix3::new(
                m[(0, 0)],
                m[(0, 1)],
                h[(0, 2)],
                m[(1, 0)],
                m[(1, 1)],
                h[(1, 2)],
                h[(0, 2)],
                h[(1, 2)],
                j[(2, 2)],
            );
            let rhs = -Vector3::new(bias.linear.x, bias.linear.y, bias.angular.z);
            let x = k.cholesky().ok_or(singular)?.solve(&rhs);
            qdd.copy_from_slice(x.as_slice());
            Ok(BodyAcceleration {
                linear: Vector3::new(x[0], x[1], 0.0),
                angular: Vector3::new(0.0, 0.0, x[2]),
            })
        }
        Basebody::Spatial => {
            let mut k = Matrix6::zeros();
            k.fixed_view_mut::<3, 3>(0, 0).copy_from(&inertia.m);
            k.fixed_view_mut::<3, 3>(0, 3).copy_from(&inertia.h);
            k.fixed_view_mut::<3, 3>(3, 0).copy_from(&inertia.h.transpose());
            k.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia.j);
            let rhs = -Vector6::new(
                bias.linear.x,
                bias.linear.y,
                bias.linear.z,
                bias.angular.x,
                bias.angular.y,
                bias.angular.z,
            );
            let x = k.cholesky().ok_or(singular)?.solve(&rhs);
            qdd.copy_from_slice(x.as_slice());
            Ok(BodyAcceleration {
                linear: Vector3::new(x[0], x[1], x[2]),
                angular: Vector3::new(x[3], x[4], x[5]),
            })
        }
    }
}

impl OdeSystem for Recursive {
    type Error = DynamicsError;

    fn dimension(&self) -> usize {
        relative::dimension(&self.model)
    }

    fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), DynamicsError> {
        let nq = self.model.nq();
        let (q, v) = x.split_at(nq);
        self.forward_dynamics(q, v, &mut dx[nq..])?;
        relative::complete_derivative(&self.model, x, dx)
    }
}

impl Formulation for Recursive {
    fn name(&self) -> &'static str {
        "recursive"
    }

    fn model(&self) -> &Model {
        &self.model
    }

    fn initial_state(
        &mut self,
        q: &[f64],
        v: &[f64],
        state: &mut [f64],
    ) -> Result<(), DynamicsError> {
        relative::initial_state(&self.model, q, v, state);
        Ok(())
    }

    fn generalized(&mut self, state: &[f64], q: &mut [f64], v: &mut [f64]) {
        relative::generalized(&self.model, state, q, v);
    }

    fn generalized_acceleration(&mut self, _state: &[f64], derivative: &[f64], a: &mut [f64]) {
        relative::generalized_acceleration(&self.model, derivative, a);
    }
}
