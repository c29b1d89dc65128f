//! The superelement engine, written once for planar and spatial chassis
//! over an [`Algebra`]: each superelement placed on its path, the applied
//! forces, each element's closed-form terms, and every `s̈` eliminated
//! onto the chassis' `N × N` system (`docs/superelement.md`).

use std::sync::Arc;

use nalgebra::{SMatrix, SVector, Vector3};
use vehsim_kinematics::Placement;
use vehsim_model::{AppliedForces, Body, BodyMotions, DynamicsError, Model, Wrench};

use crate::SuperelementKind;

/// Each superelement's type with its body (body `e + 1` for `kinds[e]`):
/// the body's reference frame (`frames`, the tree's), its mass centre from
/// the joint origin in chassis axes at `s = 0`, and the body itself.
pub(crate) fn element_bodies<'a>(
    model: &'a Model,
    kinds: &'a [SuperelementKind],
    frames: &'a [Placement],
) -> impl Iterator<Item = (&'a SuperelementKind, &'a Placement, Vector3<f64>, &'a Body)> + 'a {
    let tree = model.tree();
    kinds.iter().enumerate().map(move |(e, kind)| {
        let (i, frame) = (e + 1, &frames[e + 1]);
        let centre = frame.transform_point(tree.mass_centre(i)) - frame.origin;
        (kind, frame, centre, &model.bodies()[i])
    })
}

/// One element's terms of the equations of motion at one state.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Terms<const N: usize> {
    /// Coupling column `M_{B,s}`.
    pub(crate) coupling: SVector<f64, N>,
    /// `M_{s,s}`.
    pub(crate) mass: f64,
    /// `Q_s - h_s`.
    pub(crate) rhs: f64,
}

/// What differs between a planar chassis (`N = 3`: `x_B, y_B, θ_B`) and a
/// spatial one (`N = 6`: `r_B` and the Euler parameters, `ṙ_B` global,
/// `ω` in chassis axes): the chassis' pose, where each element's body is
/// and how it moves, and the chassis' and the elements' shares of the
/// mass matrix and the right-hand side.
pub(crate) trait Algebra<const N: usize>: Sized {
    /// The chassis' position coordinates (`q` holds them before the
    /// elements' `s`).
    const CHASSIS_POSITIONS: usize;

    /// The chassis' pose and motion at a state.
    type Chassis;
    /// A superelement's body on its path at a state.
    type Path: Copy;
    /// The chassis' mass matrix and right-hand side being summed, before
    /// the elimination.
    type Sums;

    /// The algebra of `model`, whose bodies are the superelements `kinds`
    /// (body `e + 1` for `kinds[e]`), with its body-motion buffers.
    fn new(model: &Model, kinds: &[SuperelementKind]) -> Self;

    /// A path no state has set yet.
    fn rest() -> Self::Path;

    /// The chassis at `(q, v)`, its motion written for the force elements.
    fn chassis(&mut self, q: &[f64], v: &[f64]) -> Self::Chassis;

    /// Element `e` at joint variable `s` and rate `sd`: its path, and its
    /// body's motion written for the force elements.
    fn place(&mut self, chassis: &Self::Chassis, e: usize, s: f64, sd: f64) -> Self::Path;

    /// The bodies' motions last written, as the force elements see them.
    fn motions(&self) -> impl BodyMotions + '_;

    /// The chassis' own mass matrix and right-hand side under `wrench`.
    fn chassis_sums(&self, model: &Model, chassis: &Self::Chassis, wrench: &Wrench) -> Self::Sums;

    /// Element `e`'s shares added to `sums`, and its own terms, under the
    /// wrench `wrench` on its body and the force `tau` on its variable.
    #[allow(clippy::too_many_arguments)]
    fn element(
        &self,
        chassis: &Self::Chassis,
        e: usize,
        path: &Self::Path,
        sd: f64,
        wrench: &Wrench,
        tau: f64,
        sums: &mut Self::Sums,
    ) -> Terms<N>;

    /// The chassis' mass matrix `M_BB` and right-hand side from the sums.
    fn system(sums: Self::Sums) -> (SMatrix<f64, N, N>, SVector<f64, N>);

    /// The chassis' generalized accelerations from `a_B` into `qdd`.
    fn chassis_acceleration(chassis: &Self::Chassis, a_b: &SVector<f64, N>, qdd: &mut [f64]);
}

/// The superelement formulation of a model in one dimension, with its
/// workspace.
#[derive(Debug, Clone)]
pub(crate) struct Engine<A: Algebra<N>, const N: usize> {
    model: Arc<Model>,
    algebra: A,
    applied: AppliedForces,
    paths: Vec<A::Path>,
    terms: Vec<Terms<N>>,
}

impl<A: Algebra<N>, const N: usize> Engine<A, N> {
    /// The engine of `model`, whose bodies are the superelements `kinds`.
    pub(crate) fn new(model: Arc<Model>, kinds: &[SuperelementKind]) -> Self {
        let n = kinds.len();
        Self {
            algebra: A::new(&model, kinds),
            applied: model.new_applied_forces(),
            paths: vec![A::rest(); n],
            terms: vec![Terms { coupling: SVector::zeros(), mass: 0.0, rhs: 0.0 }; n],
            model,
        }
    }

    /// The applied forces of the last evaluation.
    pub(crate) fn forces(&self) -> &AppliedForces {
        &self.applied
    }

    /// Forward dynamics: `q̈` at `(q, q̇)` from the closed-form equations.
    ///
    /// # Errors
    /// When the chassis' condensed system or a superelement's mass is not
    /// positive definite.
    pub(crate) fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let (joint_q, joint_v) = (&q[A::CHASSIS_POSITIONS..], &v[N..]);
        // Positions and velocities of every body, for the force elements.
        let chassis = self.algebra.chassis(q, v);
        for (e, path) in self.paths.iter_mut().enumerate() {
            *path = self.algebra.place(&chassis, e, joint_q[e], joint_v[e]);
        }
        self.model.applied_forces(&self.algebra.motions(), joint_q, joint_v, &mut self.applied);

        // The chassis' own terms, then each superelement's closed-form
        // terms (Lagrange's equations of a body on the path p(s), Eq. 7).
        let mut sums = self.algebra.chassis_sums(&self.model, &chassis, &self.applied.bodies[0]);
        for (e, path) in self.paths.iter().enumerate() {
            let (wrench, tau) = (&self.applied.bodies[e + 1], self.applied.joints[e]);
            self.terms[e] =
                self.algebra.element(&chassis, e, path, joint_v[e], wrench, tau, &mut sums);
        }
        // Eliminate every s̈ (each couples to the chassis only):
        // (M_BB - Σ M_Bs M_Bsᵀ / M_ss) a_B = Q_B - Σ M_Bs Q_s / M_ss.
        let (mut condensed, mut rhs) = A::system(sums);
        for t in &self.terms {
            if t.mass.is_nan() || t.mass <= 0.0 {
                std::hint::cold_path();
                return Err(DynamicsError::Singular { matrix: "superelement mass" });
            }
            condensed -= t.coupling * t.coupling.transpose() / t.mass;
            rhs -= t.coupling * (t.rhs / t.mass);
        }
        let a_b = condensed
            .cholesky()
            .ok_or(DynamicsError::Singular { matrix: "condensed chassis mass matrix" })?
            .solve(&rhs);
        A::chassis_acceleration(&chassis, &a_b, qdd);
        for (e, t) in self.terms.iter().enumerate() {
            qdd[N + e] = (t.rhs - t.coupling.dot(&a_b)) / t.mass;
        }
        Ok(())
    }
}
