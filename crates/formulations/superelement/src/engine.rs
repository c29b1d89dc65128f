//! The superelement engine, written once for planar and spatial chassis
//! over an [`Algebra`]: each superelement's bodies placed on their paths
//! (the catalogue's in closed form, a kinematic superelement's by its
//! loops' solve), the applied forces, each body's terms, and every `s̈`
//! eliminated onto the chassis' `N × N` system (`docs/superelement.md`).

use std::sync::Arc;

use nalgebra::{SMatrix, SVector, Vector3};
use vehsim_kinematics::Placement;
use vehsim_model::{AppliedForces, BodyMotions, DynamicsError, Model, Wrench};

use crate::SuperelementKind;
use crate::catalogue::PathPoint;
use crate::kinematic::{KinematicElement, KinematicElements, Subsystem};

/// Each catalogue superelement's type with its body: the body's index, and
/// its mass centre from the joint origin in chassis axes at `s = 0`.
pub(crate) fn element_bodies<'a>(
    model: &'a Model,
    catalogue: &'a [(SuperelementKind, usize)],
    frames: &'a [Placement],
) -> impl Iterator<Item = (&'a SuperelementKind, usize, Vector3<f64>)> + 'a {
    let tree = model.tree();
    catalogue.iter().map(move |(kind, i)| {
        let frame = &frames[*i];
        (kind, *i, frame.transform_point(tree.mass_centre(*i)) - frame.origin)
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

impl<const N: usize> Terms<N> {
    /// No terms.
    fn zero() -> Self {
        Self { coupling: SVector::zeros(), mass: 0.0, rhs: 0.0 }
    }

    /// Another body's terms on the same `s` added (the kinetic energy is a
    /// sum over the bodies).
    fn add(&mut self, other: &Self) {
        self.coupling += other.coupling;
        self.mass += other.mass;
        self.rhs += other.rhs;
    }
}

/// What differs between a planar chassis (`N = 3`: `x_B, y_B, θ_B`) and a
/// spatial one (`N = 6`: `r_B` and the Euler parameters, `ṙ_B` global,
/// `ω` in chassis axes): the chassis' pose, where each body is and how it
/// moves on its path, and the chassis' and each body's shares of the mass
/// matrix and the right-hand side.
pub(crate) trait Algebra<const N: usize>: Sized {
    /// The chassis' position coordinates (`q` holds them before the
    /// joints').
    const CHASSIS_POSITIONS: usize;

    /// The chassis' pose and motion at a state.
    type Chassis;
    /// A body on its path at a state.
    type Path: Copy;
    /// A body's mass and inertia.
    type Inertia: Copy;
    /// The chassis' mass matrix and right-hand side being summed, before
    /// the elimination.
    type Sums;

    /// The algebra of `model`, whose catalogue superelements are
    /// `catalogue` (each type with its body), with its body-motion buffers.
    fn new(model: &Model, catalogue: &[(SuperelementKind, usize)]) -> Self;

    /// Body `i`'s mass and inertia, chassis axes at the reference, its
    /// reference frame `frame`.
    fn inertia(model: &Model, i: usize, frame: &Placement) -> Self::Inertia;

    /// A path no state has set yet.
    fn rest() -> Self::Path;

    /// A kinematic superelement's body path in this algebra's form.
    fn path_of(point: &PathPoint) -> Self::Path;

    /// The chassis at `(q, v)`, its motion written for the force elements.
    fn chassis(&mut self, q: &[f64], v: &[f64]) -> Self::Chassis;

    /// Catalogue superelement `e`'s path at joint variable `s`.
    fn catalogue_path(&self, e: usize, s: f64) -> Self::Path;

    /// Body `i` on `path` at rate `sd`: its motion written for the force
    /// elements.
    fn place(&mut self, chassis: &Self::Chassis, i: usize, path: &Self::Path, sd: f64);

    /// The bodies' motions last written, as the force elements see them.
    fn motions(&self) -> impl BodyMotions + '_;

    /// The chassis' own mass matrix and right-hand side under `wrench`.
    fn chassis_sums(&self, model: &Model, chassis: &Self::Chassis, wrench: &Wrench) -> Self::Sums;

    /// A body's shares added to `sums`, and its terms on `s`, under the
    /// wrench `wrench` on it and the force `tau` on `s`.
    #[allow(clippy::too_many_arguments)]
    fn body(
        chassis: &Self::Chassis,
        inertia: &Self::Inertia,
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

/// A catalogue superelement's body, its inertia, and its path and terms at
/// the last evaluation.
#[derive(Debug, Clone)]
struct Catalogued<P, I, const N: usize> {
    /// The body (on joint `body − 1`).
    body: usize,
    inertia: I,
    path: P,
    terms: Terms<N>,
}

/// The kinematic superelements with their bodies' inertias and paths.
#[derive(Debug, Clone)]
struct Kinematic<P, I, const N: usize> {
    elements: KinematicElements,
    /// Each body's inertia and path (entries of the elements' bodies used).
    bodies: Vec<(I, P)>,
    /// Each element's terms.
    terms: Vec<Terms<N>>,
}

/// The superelement formulation of a model in one dimension, with its
/// workspace.
#[derive(Debug, Clone)]
pub(crate) struct Engine<A: Algebra<N>, const N: usize> {
    model: Arc<Model>,
    algebra: A,
    applied: AppliedForces,
    /// The catalogue superelements, in body order.
    catalogue: Vec<Catalogued<A::Path, A::Inertia, N>>,
    kinematic: Option<Box<Kinematic<A::Path, A::Inertia, N>>>,
    /// The chassis held to the ground (a mechanism, a test rig).
    held: bool,
}

/// `M_BB − M_Bs M_Bsᵀ / M_ss` and `Q_B − M_Bs Q_s / M_ss`: one element's `s̈`
/// eliminated onto the chassis' system.
///
/// # Errors
/// When its `M_ss` is not positive.
#[inline]
fn eliminate<const N: usize>(
    t: &Terms<N>,
    condensed: &mut SMatrix<f64, N, N>,
    rhs: &mut SVector<f64, N>,
) -> Result<(), DynamicsError> {
    if t.mass.is_nan() || t.mass <= 0.0 {
        std::hint::cold_path();
        return Err(DynamicsError::Singular { matrix: "superelement mass" });
    }
    *condensed -= t.coupling * t.coupling.transpose() / t.mass;
    *rhs -= t.coupling * (t.rhs / t.mass);
    Ok(())
}

impl<A: Algebra<N>, const N: usize> Engine<A, N> {
    /// The engine of `model`, whose bodies are the catalogue superelements
    /// `catalogue` and the kinematic superelements `kinematic`.
    pub(crate) fn new(
        model: Arc<Model>,
        catalogue: &[(SuperelementKind, usize)],
        kinematic: Vec<KinematicElement>,
    ) -> Self {
        let frames = model.tree().reference_frames();
        let kinematic = (!kinematic.is_empty()).then(|| {
            let n = kinematic.len();
            Box::new(Kinematic {
                elements: KinematicElements::new(&model, kinematic),
                bodies: frames
                    .iter()
                    .enumerate()
                    .map(|(i, frame)| (A::inertia(&model, i, frame), A::rest()))
                    .collect(),
                terms: vec![Terms::zero(); n],
            })
        });
        Self {
            algebra: A::new(&model, catalogue),
            applied: model.new_applied_forces(),
            catalogue: catalogue
                .iter()
                .map(|&(_, body)| Catalogued {
                    body,
                    inertia: A::inertia(&model, body, &frames[body]),
                    path: A::rest(),
                    terms: Terms::zero(),
                })
                .collect(),
            kinematic,
            held: model.loops().closure().held_rows() > 0,
            model,
        }
    }

    /// The applied forces of the last evaluation.
    pub(crate) fn forces(&self) -> &AppliedForces {
        &self.applied
    }

    /// The time of the next evaluation (a rig's moving road).
    pub(crate) fn set_time(&mut self, t: f64) {
        self.applied.time = t;
    }

    /// Forward dynamics: `q̈` at `(q, q̇)` from the closed-form equations,
    /// each kinematic superelement's loops solved first.
    ///
    /// # Errors
    /// When the chassis' condensed system or a superelement's mass is not
    /// positive definite, or a kinematic superelement's loops do not
    /// close.
    pub(crate) fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let Self { model, algebra, applied, catalogue, kinematic, held } = self;
        let (joint_q, joint_v) = (&q[A::CHASSIS_POSITIONS..], &v[N..]);
        // Positions and velocities of every body, for the force elements.
        let chassis = algebra.chassis(q, v);
        for (e, c) in catalogue.iter_mut().enumerate() {
            let j = c.body - 1;
            c.path = algebra.catalogue_path(e, joint_q[j]);
            algebra.place(&chassis, c.body, &c.path, joint_v[j]);
        }
        if let Some(k) = kinematic.as_deref_mut() {
            k.elements.solve(model, joint_q, joint_v)?;
            for el in k.elements.elements() {
                let sd = joint_v[el.independent()];
                for &i in el.bodies() {
                    let path = A::path_of(&k.elements.path(i));
                    algebra.place(&chassis, i, &path, sd);
                    k.bodies[i].1 = path;
                }
            }
        }
        // The loops' consistent joint positions and rates, and the
        // kinematic superelements' fields apart.
        let (joint_q, joint_v, mut kinematic) = match kinematic.as_deref_mut() {
            None => (joint_q, joint_v, None),
            Some(Kinematic { elements, bodies, terms }) => {
                let elements = &*elements;
                (
                    elements.joint_positions(),
                    elements.joint_rates(),
                    Some((elements, &*bodies, terms)),
                )
            }
        };
        model.applied_forces(&algebra.motions(), joint_q, joint_v, applied);

        // The chassis' own terms, then each superelement's closed-form
        // terms (Lagrange's equations of a body on the path p(s), Eq. 7).
        let mut sums = algebra.chassis_sums(model, &chassis, &applied.bodies[0]);
        for c in catalogue.iter_mut() {
            let (j, w) = (c.body - 1, &applied.bodies[c.body]);
            c.terms =
                A::body(&chassis, &c.inertia, &c.path, joint_v[j], w, applied.joints[j], &mut sums);
        }
        if let Some((elements, bodies, terms)) = kinematic.as_mut() {
            // A kinematic superelement's terms: its bodies' sum.
            for (el, t) in elements.elements().iter().zip(terms.iter_mut()) {
                let sd = joint_v[el.independent()];
                *t = Terms::zero();
                for &i in el.bodies() {
                    let (inertia, path) = &bodies[i];
                    let w = &applied.bodies[i];
                    t.add(&A::body(&chassis, inertia, path, sd, w, 0.0, &mut sums));
                }
                t.rhs += el.joint_force(&applied.joints);
            }
        }
        // Eliminate every s̈ (each couples to the chassis only):
        // (M_BB - Σ M_Bs M_Bsᵀ / M_ss) a_B = Q_B - Σ M_Bs Q_s / M_ss.
        let (mut condensed, mut rhs) = A::system(sums);
        for c in catalogue.iter() {
            eliminate(&c.terms, &mut condensed, &mut rhs)?;
        }
        let kinematic = kinematic.map(|(elements, _, terms)| (elements, &*terms));
        for t in kinematic.iter().flat_map(|(_, terms)| terms.iter()) {
            eliminate(t, &mut condensed, &mut rhs)?;
        }
        // A held chassis does not move: its reactions take the rest.
        let a_b = if *held {
            SVector::zeros()
        } else {
            condensed
                .cholesky()
                .ok_or(DynamicsError::Singular { matrix: "condensed chassis mass matrix" })?
                .solve(&rhs)
        };
        A::chassis_acceleration(&chassis, &a_b, qdd);
        let joint_qdd = &mut qdd[N..];
        for c in catalogue.iter() {
            let t = &c.terms;
            joint_qdd[c.body - 1] = (t.rhs - t.coupling.dot(&a_b)) / t.mass;
        }
        if let Some((elements, terms)) = kinematic {
            for (el, t) in elements.elements().iter().zip(terms) {
                let sdd = (t.rhs - t.coupling.dot(&a_b)) / t.mass;
                el.accelerations(joint_v[el.independent()], sdd, joint_qdd);
            }
        }
        Ok(())
    }

    /// The kinematic superelements' dependent coordinates solved at the
    /// end of a step from the independent ones, their rates made
    /// consistent (`ż_d = Z ṡ`): the state is a function of `(s, ṡ)`.
    /// An element whose dependent joints move much faster than `s` takes
    /// the fastest as its new `s` for the next step (a rocker at its
    /// limit cannot be the independent coordinate through it).
    ///
    /// # Errors
    /// When a loop does not close.
    pub(crate) fn project(&mut self, q: &mut [f64], v: &mut [f64]) -> Result<(), DynamicsError> {
        if let Some(k) = self.kinematic.as_deref_mut() {
            let (joint_q, joint_v) = (&mut q[A::CHASSIS_POSITIONS..], &mut v[N..]);
            k.elements.solve(&self.model, joint_q, joint_v)?;
            if k.elements.repartition() {
                std::hint::cold_path();
                k.elements.solve(&self.model, joint_q, joint_v)?;
            }
            k.elements.anchor();
            joint_q.copy_from_slice(k.elements.joint_positions());
            joint_v.copy_from_slice(k.elements.joint_rates());
        }
        Ok(())
    }

    /// Forgets the last step's configuration (a new run starts).
    pub(crate) fn restart(&mut self) {
        if let Some(k) = self.kinematic.as_deref_mut() {
            k.elements.forget();
        }
    }

    /// The kinematic superelements' public view.
    pub(crate) fn subsystems(&self) -> Vec<Subsystem> {
        self.kinematic.as_deref().map_or_else(Vec::new, |k| {
            k.elements.elements().iter().map(|el| el.subsystem().clone()).collect()
        })
    }
}
