//! Forward dynamics in O(n): the articulated-body form of the paper's
//! recursive formula (section 3.6 and Fig. 8). See `docs/recursive.md` for
//! the derivation.
//!
//! Planar models run on the planar kinematics and planar algebra
//! (3-component motions); anything else on the 3-D ones, in the
//! basebody's axes ([`crate::spatial_engine`]). Both feed the same passes
//! ([`crate::passes`]).

use std::sync::Arc;

use nalgebra::{Matrix3, Vector2, Vector3};
use vehsim_integrate::SecondOrder;
use vehsim_kinematics::planar::{PlanarBody, PlanarTree, cross};
use vehsim_kinematics::{BodyAcceleration, BodyKinematics, JointKind, KinematicState};
use vehsim_linalg::Spd3;
use vehsim_model::{
    AppliedForces, DynamicsError, Formulation, LoopDynamics, Model, PlanarBodies, Stabilization,
    Wrench, relative,
};

use crate::algebra::{Planar, PlanarInertia, PlanarMotion};
use crate::passes::{JointTerms, Joints, Link, Passes, Quiet};
use crate::spatial::Pair;
use crate::spatial_engine::SpatialEngine;
use crate::strut::Strut;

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
    pub(crate) applied: AppliedForces,
    engine: Engine,
    /// 3-D workspace of the inverse dynamics.
    pub(crate) kinematics: KinematicState,
    pub(crate) wrench: Vec<Pair>,
    pub(crate) acceleration: Vec<BodyAcceleration>,
    /// The cut constraints' multipliers and projection, for a planar model
    /// with loops.
    loops: Option<Box<LoopDynamics>>,
}

#[derive(Debug, Clone)]
enum Engine {
    Planar(Box<PlanarEngine>),
    Spatial(Box<SpatialEngine>),
}

#[derive(Debug, Clone)]
struct PlanarEngine {
    tree: PlanarTree,
    state: Vec<PlanarBody>,
    reference: Vec<Matrix3<f64>>,
    /// Each body's moment of inertia about its mass centre, about Z.
    inertia: Vec<f64>,
    /// The links articulated in closed form, in body order.
    struts: Vec<Strut>,
    /// Body by body, whether it is one of `struts`.
    is_strut: Vec<bool>,
    passes: Passes<Planar>,
}

impl Recursive {
    /// The same with the loops' drift controlled by `stabilization`
    /// (projection after each step by default; a model without loops has
    /// none to control).
    pub fn with_stabilization(mut self, stabilization: Stabilization) -> Self {
        if let Some(loops) = self.loops.as_deref_mut() {
            loops.set_stabilization(stabilization);
        }
        self
    }

    /// The formulation of `model`, its buffers sized once.
    pub fn new(model: impl Into<Arc<Model>>) -> Self {
        let model = model.into();
        let tree = model.tree();
        let n = tree.len();
        let parent: Vec<usize> = (0..n).map(|i| tree.topology().parent(i).unwrap_or(0)).collect();
        let engine = match PlanarTree::new(tree) {
            Some(planar) => {
                let frames = tree.reference_frames();
                let inertia: Vec<f64> = model
                    .bodies()
                    .iter()
                    .zip(&frames)
                    .map(|(b, f)| b.moment_about_z(&f.rotation))
                    .collect();
                let mut passes = Passes::new(&parent, PlanarInertia::default());
                // With loops every link goes through the general passes,
                // which `M⁻¹`'s extra solves reuse.
                let loops = !model.loops().is_empty();
                let struts: Vec<Strut> = (1..n)
                    .filter(|&i| {
                        !loops
                            && planar.kind(i) == JointKind::Translational
                            && planar.is_centred(i)
                            && tree.topology().children(i).is_empty()
                    })
                    .map(|i| Strut::new(i, parent[i], model.bodies()[i].mass, inertia[i]))
                    .collect();
                let mut is_strut = vec![false; n];
                for s in &struts {
                    passes.condense(s.body);
                    is_strut[s.body] = true;
                }
                Engine::Planar(Box::new(PlanarEngine {
                    tree: planar,
                    state: vec![PlanarBody::default(); n],
                    reference: frames.iter().map(|f| f.rotation).collect(),
                    inertia,
                    struts,
                    is_strut,
                    passes,
                }))
            }
            None => Engine::Spatial(Box::new(SpatialEngine::new(&model))),
        };
        let loops = (!model.loops().is_empty()).then(|| Box::new(LoopDynamics::new(&model)));
        Self {
            loops,
            applied: model.new_applied_forces(),
            engine,
            kinematics: tree.new_state(),
            wrench: vec![Pair::zero(); n],
            acceleration: vec![BodyAcceleration::zero(); n],
            model,
        }
    }

    /// Forward dynamics: the generalized accelerations at `(q, q̇)` under the
    /// model's applied forces, written into `qdd`. With loops, the tree's
    /// accelerations corrected by the cut constraints' multipliers
    /// ([`LoopDynamics`]), `M⁻¹` applied to each constraint row by the
    /// passes again with the articulated inertias kept (never formed).
    ///
    /// # Errors
    /// When a joint or the basebody has no inertia to accelerate, or an
    /// acceleration comes out NaN or infinite.
    pub fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let tree = match &mut self.engine {
            Engine::Planar(e) => e.forward_dynamics(&self.model, &mut self.applied, q, v, qdd),
            Engine::Spatial(e) => e.forward_dynamics(&self.model, &mut self.applied, q, v, qdd),
        };
        // A tree's result passes straight through (no re-wrapping of the
        // error on the evaluation's path).
        if self.loops.is_none() {
            return tree;
        }
        tree?;
        self.close_loops(q, v, qdd)
    }

    /// The tree's accelerations corrected by the cut constraints'
    /// multipliers; out of line, so that a tree's evaluation does not
    /// carry it.
    #[inline(never)]
    fn close_loops(&mut self, q: &[f64], v: &[f64], qdd: &mut [f64]) -> Result<(), DynamicsError> {
        if let Some(loops) = &mut self.loops {
            let (model, engine) = (&self.model, &mut self.engine);
            loops.constrain(model, q, v, qdd, |x| engine.apply_inverse_mass(model, x))?;
            relative::finite_accelerations(qdd)?;
        }
        Ok(())
    }
}

impl Engine {
    /// `x ← M⁻¹ x` at the positions of the last forward dynamics, by the
    /// passes with the articulated inertias kept (never formed).
    fn apply_inverse_mass(&mut self, model: &Model, x: &mut [f64]) -> Result<(), DynamicsError> {
        match self {
            Engine::Planar(e) => e.apply_inverse_mass(x),
            Engine::Spatial(e) => e.apply_inverse_mass(model.tree(), x),
        }
    }
}

impl Link<Planar> {
    /// A body's rigid inertia about its origin, and its bias force: the
    /// velocity products (`-m ω² ρ`, no moment about the origin) minus the
    /// applied wrench `w` taken about the origin. A body whose origin is
    /// its mass centre (`ρ = 0`, which the kinematics writes exactly) has
    /// no offset terms to compute.
    #[inline]
    fn set_rigid(&mut self, mass: f64, moment: f64, b: &PlanarBody, w: &Wrench) {
        let rho = b.mass_centre_offset;
        let f = Vector2::new(w.force.x, w.force.y);
        if rho == Vector2::zeros() {
            self.inertia = PlanarInertia::centred(mass, moment);
            self.bias = Vector3::new(-f.x, -f.y, -w.moment.z);
        } else {
            self.inertia = PlanarInertia::rigid(mass, moment, &rho);
            let centripetal = -rho * (mass * b.omega * b.omega);
            self.bias = Vector3::new(
                centripetal.x - f.x,
                centripetal.y - f.y,
                -(w.moment.z + cross(&rho, &f)),
            );
        }
    }
}

/// A planar state as the force elements see it.
impl PlanarEngine {
    fn forward_dynamics(
        &mut self,
        model: &Model,
        applied: &mut AppliedForces,
        q: &[f64],
        v: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        // Outward: every body's kinematics (Eqs. 28-30), then the loads.
        self.tree.update(&mut self.state, q, v);
        let motions = PlanarBodies { state: &self.state, reference: &self.reference };
        model.applied_forces(&motions, &q[3..], &v[3..], applied);
        // The rigid terms of the links the passes articulate (a strut takes
        // its bias straight from the applied wrench, in closed form).
        let bodies = self.state.iter().zip(model.bodies()).zip(&self.inertia);
        let links = self.passes.links.iter_mut().zip(&self.is_strut);
        for (((link, &strut), ((b, body), &j)), w) in links.zip(bodies).zip(&applied.bodies) {
            if !strut {
                link.set_rigid(body.mass, j, b, w);
            }
        }
        for s in &mut self.struts {
            let i = s.body;
            s.articulate(
                &self.state[i],
                &applied.bodies[i],
                applied.joints[i - 1],
                &mut self.passes,
            );
        }
        let joints = PlanarJoints { tree: &self.tree, state: &self.state };
        self.passes.inward(&joints, &applied.joints)?;
        // The basebody: all three planar freedoms, I^A a = -p^A.
        let base = &mut self.passes.links[0];
        let a0 = solve_spd3(&base.inertia, &-base.bias)
            .ok_or(DynamicsError::Singular { matrix: "articulated inertia of the basebody" })?;
        base.acceleration = a0;
        qdd[..3].copy_from_slice(a0.as_slice());
        let mut probe = self.passes.outward(&joints, &mut qdd[3..]);
        for s in &self.struts {
            let qdd_i = s.accelerate(&self.state[s.body], &self.passes);
            qdd[2 + s.body] = qdd_i;
            probe += qdd_i * 0.0;
        }
        relative::finite(probe + a0.x * 0.0 + a0.y * 0.0 + a0.z * 0.0)
    }
}

impl PlanarEngine {
    /// `x ← M⁻¹ x` at the positions of the last
    /// [`forward_dynamics`](Self::forward_dynamics): the forces alone
    /// through the passes ([`Passes::inward_forces`]), the basebody's
    /// articulated inertia solved, and outward without velocity products.
    fn apply_inverse_mass(&mut self, x: &mut [f64]) -> Result<(), DynamicsError> {
        for link in &mut self.passes.links {
            link.bias = Vector3::zeros();
        }
        let (base, joints) = x.split_at_mut(3);
        self.passes.links[0].bias = -Vector3::new(base[0], base[1], base[2]);
        let tree = PlanarJoints { tree: &self.tree, state: &self.state };
        self.passes.inward_forces(&tree, joints);
        let root = &mut self.passes.links[0];
        let a0 = solve_spd3(&root.inertia, &-root.bias)
            .ok_or(DynamicsError::Singular { matrix: "articulated inertia of the basebody" })?;
        root.acceleration = a0;
        base.copy_from_slice(a0.as_slice());
        let probe = self.passes.outward(&Quiet(&tree), joints);
        relative::finite(probe)
    }
}

/// The planar joints as the passes see them.
struct PlanarJoints<'a> {
    tree: &'a PlanarTree,
    state: &'a [PlanarBody],
}

impl Joints<Planar> for PlanarJoints<'_> {
    #[inline]
    fn joint(&self, i: usize) -> JointTerms<Planar> {
        let b = &self.state[i];
        JointTerms {
            motion: match self.tree.kind(i) {
                JointKind::Translational => PlanarMotion::Slide(b.axis),
                JointKind::Revolute => PlanarMotion::Turn(self.tree.sign(i)),
            },
            velocity_product: Vector3::new(b.bias.x, b.bias.y, 0.0),
            offset: b.from_parent,
        }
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

/// Solves the 3 × 3 symmetric positive definite `k x = b` by its adjugate
/// ([`Spd3`]; `None` when `k` is not positive definite): the planar
/// basebody's equation.
#[inline]
fn solve_spd3(k: &PlanarInertia, b: &Vector3<f64>) -> Option<Vector3<f64>> {
    let PlanarInertia { xx, xy, xz, yy, yz, zz } = *k;
    Some(Spd3::from_upper(xx, xy, xz, yy, yz, zz)?.apply(b))
}

/// `forward_dynamics` checks the accelerations itself, in its outward pass.
impl SecondOrder for Recursive {
    type Error = DynamicsError;
    type Configuration = Model;

    fn configuration(&self) -> &Model {
        &self.model
    }

    #[inline]
    fn acceleration(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        a: &mut [f64],
    ) -> Result<(), DynamicsError> {
        self.applied.time = t;
        self.forward_dynamics(q, v, a)
    }

    /// The Euler parameters normalized and, with loops, the state projected
    /// onto `Φ = 0`, `Φ_q q̇ = 0`.
    fn end_step(&mut self, q: &mut [f64], v: &mut [f64]) -> Result<(), DynamicsError> {
        let (model, loops, engine) = (&self.model, self.loops.as_deref_mut(), &mut self.engine);
        // The articulated inertias of the step's last evaluation.
        relative::end_step(model, loops, q, v, |x| engine.apply_inverse_mass(model, x))
    }
}

impl Formulation for Recursive {
    fn name(&self) -> &'static str {
        "recursive"
    }

    fn model(&self) -> &Model {
        &self.model
    }

    fn forces(&self) -> &AppliedForces {
        &self.applied
    }

    fn diagnostic_names(&self) -> &[&'static str] {
        relative::loop_diagnostic_names(self.loops.as_deref())
    }

    fn diagnostics(&mut self, state: &[f64], out: &mut [f64]) {
        relative::loop_diagnostics(&self.model, self.loops.as_deref_mut(), state, out);
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Matrix3;
    use proptest::prelude::*;

    use super::*;

    fn dense(k: &PlanarInertia) -> Matrix3<f64> {
        Matrix3::new(k.xx, k.xy, k.xz, k.xy, k.yy, k.yz, k.xz, k.yz, k.zz)
    }

    fn inertia(m: &Matrix3<f64>) -> PlanarInertia {
        PlanarInertia {
            xx: m[(0, 0)],
            xy: m[(0, 1)],
            xz: m[(0, 2)],
            yy: m[(1, 1)],
            yz: m[(1, 2)],
            zz: m[(2, 2)],
        }
    }

    proptest! {
        /// On symmetric positive definite matrices (`AᵀA + I`, entries of
        /// `A` up to 100) the adjugate solve agrees with a Cholesky solve.
        #[test]
        fn solves_positive_definite_systems(
            a in proptest::array::uniform9(-100.0..100.0f64),
            b in proptest::array::uniform3(-1e4..1e4f64),
        ) {
            let a = Matrix3::from_row_slice(&a);
            let k = a.transpose() * a + Matrix3::identity();
            let b = Vector3::from(b);
            let x = solve_spd3(&inertia(&k), &b).expect("positive definite");
            let expected = k.cholesky().expect("positive definite").solve(&b);
            let scale = k.norm() * expected.norm() + b.norm();
            prop_assert!((k * x - b).norm() <= 1e-9 * scale, "residual {}", (k * x - b).norm());
        }
    }

    #[test]
    fn rejects_what_is_not_positive_definite() {
        // det > 0 with two negative eigenvalues; indefinite; singular; NaN.
        for diagonal in [[-1.0, -1.0, 1.0], [1.0, -1.0, -1.0], [1.0, 1.0, -1.0], [1.0, 1.0, 0.0]] {
            let k = inertia(&Matrix3::from_diagonal(&Vector3::from(diagonal)));
            assert_eq!(solve_spd3(&k, &Vector3::new(1.0, 2.0, 3.0)), None, "{diagonal:?}");
        }
        let nan = PlanarInertia { xy: f64::NAN, ..PlanarInertia::centred(1.0, 1.0) };
        assert_eq!(solve_spd3(&nan, &Vector3::new(1.0, 2.0, 3.0)), None);
        // The paper vehicle's chassis alone: diag(m, m, J).
        let k = PlanarInertia::centred(1427.25, 6917.6);
        let x = solve_spd3(&k, &Vector3::new(1427.25, -2.0 * 1427.25, 6917.6)).unwrap();
        assert!((dense(&k) * x - Vector3::new(1427.25, -2.0 * 1427.25, 6917.6)).norm() < 1e-9);
        assert!((x - Vector3::new(1.0, -2.0, 1.0)).norm() < 1e-15);
    }
}
