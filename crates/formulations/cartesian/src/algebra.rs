//! What differs between a planar and a spatial Cartesian model, in one
//! trait, so that the engine ([`crate::engine`]) writes the paper's
//! section 2.1 once for both.
//!
//! A body has `B` velocity coordinates (`ẋ, ẏ, θ̇` in the plane; `ṙ, ω'`
//! in 3-D) and [`Algebra::POSITIONS`] position coordinates (`x, y, θ`;
//! `r` and four Euler parameters); a joint has `J` constraint rows (2; 5).
//! The algebra says how a body's pose is read from `Q, Q̇`, how a joint's
//! rows, value and forces follow from two poses, how the Newton-Euler
//! right-hand side of a body is formed, and how positions move (a
//! displacement, the Euler parameters' rate and normalization). The
//! engine holds everything else: the constraint sweep, Eq. (2), the
//! stabilization, the reactions and the read-outs.

use nalgebra::{SMatrix, SVector, Vector3};
use vehsim_kinematics::{JointKind, KinematicState, RowDirection, Side};
use vehsim_model::{BodyMotions, Model, Wrench};

use crate::formulation::JointReaction;

/// A joint between a parent and a child body, with what the algebra keeps
/// of its geometry (`local`, fixed in the two bodies).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Joint<L> {
    pub(crate) kind: JointKind,
    pub(crate) parent: usize,
    pub(crate) child: usize,
    pub(crate) local: L,
}

impl<L> Joint<L> {
    /// The joints of `model`'s tree in body order, one per non-basebody
    /// body, each with the geometry `local(parent, child)`.
    pub(crate) fn of_tree(model: &Model, mut local: impl FnMut(usize, usize) -> L) -> Vec<Self> {
        let tree = model.tree();
        (1..tree.len())
            .map(|child| {
                let parent = tree.topology().parent(child).expect("non-basebody body");
                Joint { kind: tree.joint(child).kind, parent, child, local: local(parent, child) }
            })
            .collect()
    }
}

/// The rows of one joint at a state (its Jacobian blocks are written in
/// place by [`Algebra::rows`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rows<const J: usize, C> {
    /// `Φ`.
    pub(crate) phi: SVector<f64, J>,
    /// `Φ̇ = Φ_Q Q̇`.
    pub(crate) phi_dot: SVector<f64, J>,
    /// `γ = -(Φ_Q Q̇)_Q Q̇`.
    pub(crate) gamma: SVector<f64, J>,
    /// The joint variable and its rate, from the same geometry.
    pub(crate) value: (f64, f64),
    /// What [`Algebra::joint_forces`] reuses of the geometry.
    pub(crate) cache: C,
}

/// A body's pose and motion, read from the state.
pub(crate) trait BodyPose: Copy {
    /// A pose that no state has set yet.
    fn rest() -> Self;

    /// Body `body`'s pose at `(Q, Q̇)`.
    fn at(q: &[f64], qd: &[f64], body: usize) -> Self;
}

/// What an [`Algebra`] makes of a model once: itself, the joints (one per
/// non-basebody body, in body order) and each body's mass diagonal.
pub(crate) struct Constants<A, L, const B: usize> {
    pub(crate) algebra: A,
    pub(crate) joints: Vec<Joint<L>>,
    pub(crate) mass: Vec<SVector<f64, B>>,
}

/// A model's constants in one dimension, and the operations that depend on
/// it. `B` velocities per body, `J` constraint rows per joint.
pub(crate) trait Algebra<const B: usize, const J: usize>: Sized {
    /// Position coordinates per body.
    const POSITIONS: usize;
    /// Revolute joint angles are read back continuous across ±π (the 3-D
    /// read-out wraps them; the plane's `θ_c - θ_p` never does).
    const UNWRAPS: bool;

    /// One body's pose and motion at a state.
    type Pose: BodyPose;
    /// A joint's geometry in its two bodies.
    type Local: Copy;
    /// What a joint's rows leave for its forces.
    type Cache: Copy + Default;

    /// The constants of `model`, its joints and its bodies' mass diagonals.
    fn new(model: &Model) -> Constants<Self, Self::Local, B>;

    /// A vector fixed on body `body`, global at the reference
    /// configuration, in the axes of the body's pose (a cut's arm from the
    /// mass centre, its directions).
    fn local_vector(&self, body: usize, v: &Vector3<f64>) -> Vector3<f64>;

    /// Body `body`'s pose at the reference configuration, at rest (a held
    /// basebody's).
    fn reference_pose(&self, model: &Model, body: usize) -> Self::Pose;

    /// The side of a cut ([`Side`]) whose point is `arm` from the mass
    /// centre of the body at `pose` (pose axes), its orientation the
    /// pose's axes, its accelerations those of `Q̈ = 0`.
    fn side(pose: &Self::Pose, arm: &Vector3<f64>) -> Side;

    /// A cut row's Jacobian block on the velocities of the body at `pose`
    /// whose point `point` (global) the row's `d` acts at: the row's rate
    /// is `d · (ṗ, ω)`.
    fn row_block(pose: &Self::Pose, point: &Vector3<f64>, d: &RowDirection) -> SVector<f64, B>;

    /// A held basebody's rows: its displacement from `reference` (its mass
    /// centre's, and its rotation vector in its own axes), first-order
    /// exact at zero, the identity's Jacobian on its velocities.
    fn held(reference: &Self::Pose, now: &Self::Pose) -> SVector<f64, B>;

    /// Joint `j`'s rows at the poses of its parent `p` and child `c`; the
    /// Jacobian blocks on the parent's and the child's velocities go into
    /// `d_parent`, `d_child` (entries that are structurally zero are never
    /// written: they stay as they were made).
    fn rows(
        j: &Joint<Self::Local>,
        p: &Self::Pose,
        c: &Self::Pose,
        d_parent: &mut SMatrix<f64, J, B>,
        d_child: &mut SMatrix<f64, J, B>,
    ) -> Rows<J, Self::Cache>;

    /// The largest `|Φ|` and `|Φ̇|` of a joint (a state's violation).
    fn residual(j: &Joint<Self::Local>, p: &Self::Pose, c: &Self::Pose) -> (f64, f64);

    /// The joint variable and its rate.
    fn value(j: &Joint<Self::Local>, p: &Self::Pose, c: &Self::Pose) -> (f64, f64);

    /// The joint's acceleration from its bodies' accelerations.
    fn acceleration(
        j: &Joint<Self::Local>,
        p: &Self::Pose,
        c: &Self::Pose,
        ap: &SVector<f64, B>,
        ac: &SVector<f64, B>,
    ) -> f64;

    /// The generalized forces on the parent's and the child's coordinates
    /// of a force `tau` on the joint variable.
    fn joint_forces(
        j: &Joint<Self::Local>,
        p: &Self::Pose,
        c: &Self::Pose,
        cache: &Self::Cache,
        tau: f64,
    ) -> [SVector<f64, B>; 2];

    /// The bodies at `poses` as the force elements see them.
    fn motions<'a>(&'a self, poses: &'a [Self::Pose]) -> impl BodyMotions + 'a;

    /// Body `i`'s right-hand side of the Newton-Euler equations under
    /// `wrench` (global components, about its mass centre).
    fn body_force(&self, i: usize, pose: &Self::Pose, wrench: &Wrench) -> SVector<f64, B>;

    /// A joint's reaction on its child from the generalized force `f`
    /// (`Φ_Qᵀ λ` restricted to the child).
    fn reaction(child: &Self::Pose, f: &SVector<f64, B>) -> JointReaction;

    /// `Q̇` as the positions' rate (the Euler parameters' `ṗ = ½ p ⊗ (0,
    /// ω')` in 3-D).
    fn position_rate(q: &[f64], qd: &[f64], dq: &mut [f64]);

    /// Moves one body's positions by the displacement `d` (a projection's
    /// Newton step).
    fn displace(q: &mut [f64], d: &SVector<f64, B>);

    /// Restores the positions' own constraints (the Euler parameters'
    /// norm) of every body in `Q`, if the algebra has any.
    fn normalize(_q: &mut [f64]) {}

    /// The largest violation of those constraints in `Q`.
    fn normalization(_q: &[f64]) -> f64 {
        0.0
    }

    /// `Q, Q̇` of the generalized positions `q` whose kinematics (bodies'
    /// poses and motions) are `kinematics` (consistent with the
    /// constraints to round-off); `parents[i]` is body `i`'s parent.
    fn initial_state(
        &self,
        model: &Model,
        parents: &[usize],
        kinematics: &KinematicState,
        q: &[f64],
        state: &mut [f64],
    );

    /// The basebody's generalized positions and velocities (`q`, `v` up to
    /// the first joint's) from its Cartesian ones.
    fn basebody_generalized(&self, q_body: &[f64], qd_body: &[f64], q: &mut [f64], v: &mut [f64]);

    /// The basebody's generalized accelerations from its Cartesian ones.
    fn basebody_acceleration(&self, qdd_body: &SVector<f64, B>, a: &mut [f64]);
}
