//! The superelement engine, written once for planar and spatial chassis
//! over an [`Algebra`]: each superelement's bodies placed on their paths
//! (the catalogue's in closed form, a kinematic superelement's by its
//! loops' solve), the applied forces, each body's terms, and every `s̈`
//! eliminated onto the chassis' `N × N` system (`docs/superelement.md`).
//!
//! A superelement of `k` independent coordinates `s` (the catalogue's and
//! most kinematic ones have one) couples to the chassis by its `N × k`
//! block `M_Bs` and its `k × k` block `M_ss`; its `s̈` is eliminated by
//! `M_ss = L D Lᵀ` (unit `L`): with `W = L⁻¹ M_sB` and `y = L⁻¹ (Q_s − h_s)`,
//!
//! ```text
//! (M_BB − Wᵀ D⁻¹ W) a_B = (Q_B − h_B) − Wᵀ D⁻¹ y,     Lᵀ s̈ = D⁻¹ (y − W a_B)
//! ```
//!
//! which for `k = 1` is the paper's `M_BB − M_Bs M_Bsᵀ / M_ss` term by
//! term.

use std::sync::Arc;

use nalgebra::{SMatrix, SVector, Vector3};
use vehsim_kinematics::Placement;
use vehsim_linalg::BasebodyFactor;
use vehsim_model::{AppliedForces, BodyMotions, DynamicsError, Model, Wrench};

use crate::SuperelementKind;
use crate::catalogue::{PathColumn, PathPose};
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

    /// The terms as a block of one coordinate.
    #[inline(always)]
    fn block(&mut self) -> Block<'_, N> {
        Block {
            coupling: std::slice::from_mut(&mut self.coupling),
            mass: std::slice::from_mut(&mut self.mass),
            rhs: std::slice::from_mut(&mut self.rhs),
        }
    }
}

/// A superelement's terms on its `k` coordinates, being summed over its
/// bodies (the kinetic energy is a sum over the bodies), then eliminated
/// in place.
pub(crate) struct Block<'a, const N: usize> {
    /// `M_Bs`'s columns (then `W`'s rows).
    pub(crate) coupling: &'a mut [SVector<f64, N>],
    /// `M_ss`, `k × k` row-major (then `L` below its diagonal, `D` on it).
    pub(crate) mass: &'a mut [f64],
    /// `Q_s − h_s` (then `y`).
    pub(crate) rhs: &'a mut [f64],
}

impl<const N: usize> Block<'_, N> {
    /// The same block, borrowed again (for one body's call).
    #[inline(always)]
    pub(crate) fn reborrow(&mut self) -> Block<'_, N> {
        Block { coupling: self.coupling, mass: self.mass, rhs: self.rhs }
    }
}

/// A kinematic superelement's terms on its `k` coordinates, with the
/// workspace of its elimination.
#[derive(Debug, Clone)]
struct Blocks<const N: usize> {
    coupling: Vec<SVector<f64, N>>,
    mass: Vec<f64>,
    rhs: Vec<f64>,
    /// Zeros: no joint force through a body's call (the element's `Q_s`
    /// is added from its joints once).
    none: Vec<f64>,
    /// `s̈`.
    sdd: Vec<f64>,
}

impl<const N: usize> Blocks<N> {
    /// The terms of an element of `k` coordinates.
    fn new(k: usize) -> Self {
        Self {
            coupling: vec![SVector::zeros(); k],
            mass: vec![0.0; k * k],
            rhs: vec![0.0; k],
            none: vec![0.0; k],
            sdd: vec![0.0; k],
        }
    }

    /// The terms zeroed, as a block, with the zero joint forces.
    fn zeroed(&mut self) -> (Block<'_, N>, &[f64]) {
        self.coupling.fill(SVector::zeros());
        self.mass.fill(0.0);
        self.rhs.fill(0.0);
        (
            Block { coupling: &mut self.coupling, mass: &mut self.mass, rhs: &mut self.rhs },
            &self.none,
        )
    }

    /// The terms as a block, as they are.
    fn block(&mut self) -> Block<'_, N> {
        Block { coupling: &mut self.coupling, mass: &mut self.mass, rhs: &mut self.rhs }
    }
}

/// A superelement's independent rates `ṡ` as a body's terms use them,
/// with `σ² = |ṡ|²`, the scale of its paths' velocity-product
/// accelerations ([`PathPose`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rates<'a> {
    /// `ṡ`, one per column of the path.
    pub(crate) s: &'a [f64],
    /// `σ²`.
    pub(crate) square: f64,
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
    /// A body on its path at a state, without its columns.
    type Path: Copy;
    /// One column of a body's path Jacobian.
    type Column: Copy;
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

    /// A kinematic superelement's body pose in this algebra's form.
    fn path_of(pose: &PathPose) -> Self::Path;

    /// A kinematic superelement's body column in this algebra's form.
    fn column_of(column: &PathColumn) -> Self::Column;

    /// The chassis at `(q, v)`, its motion written for the force elements.
    fn chassis(&mut self, q: &[f64], v: &[f64]) -> Self::Chassis;

    /// Catalogue superelement `e`'s path and its column at joint variable
    /// `s`.
    fn catalogue_path(&self, e: usize, s: f64) -> (Self::Path, Self::Column);

    /// Body `i` on `path` moving at `Σ columns[a] rates[a]` relative to the
    /// chassis: its motion written for the force elements.
    fn place(
        &mut self,
        chassis: &Self::Chassis,
        i: usize,
        path: &Self::Path,
        columns: &[Self::Column],
        rates: &[f64],
    );

    /// The bodies' motions last written, as the force elements see them.
    fn motions(&self) -> impl BodyMotions + '_;

    /// The chassis' own mass matrix and right-hand side under `wrench`.
    fn chassis_sums(&self, model: &Model, chassis: &Self::Chassis, wrench: &Wrench) -> Self::Sums;

    /// A body's shares added to `sums`, and its terms on the element's `k`
    /// coordinates (one per column) added to `terms`, under the wrench
    /// `wrench` on it and the forces `tau` on `s`.
    #[allow(clippy::too_many_arguments)]
    fn body(
        chassis: &Self::Chassis,
        inertia: &Self::Inertia,
        path: &Self::Path,
        columns: &[Self::Column],
        rates: Rates<'_>,
        wrench: &Wrench,
        tau: &[f64],
        sums: &mut Self::Sums,
        terms: Block<'_, N>,
    );

    /// The chassis' mass matrix `M_BB` and right-hand side from the sums.
    fn system(sums: Self::Sums) -> (SMatrix<f64, N, N>, SVector<f64, N>);

    /// The chassis' generalized accelerations from `a_B` into `qdd`.
    fn chassis_acceleration(chassis: &Self::Chassis, a_b: &SVector<f64, N>, qdd: &mut [f64]);
}

/// A catalogue superelement's body, its inertia, and its path, column and
/// terms at the last evaluation.
#[derive(Debug, Clone)]
struct Catalogued<P, C, I, const N: usize> {
    /// The body (on joint `body − 1`).
    body: usize,
    inertia: I,
    path: P,
    column: C,
    terms: Terms<N>,
}

/// The kinematic superelements with their bodies' inertias, paths and
/// columns.
#[derive(Debug, Clone)]
struct Kinematic<P, C, I, const N: usize> {
    elements: KinematicElements,
    /// Each body's inertia and path (entries of the elements' bodies used).
    bodies: Vec<(I, P)>,
    /// Each body's columns, where [`KinematicElements::columns`] has them.
    columns: Vec<C>,
    /// Each element's terms.
    terms: Vec<Blocks<N>>,
}

/// The kinematic superelements of an algebra's engine.
type KinematicOf<A, const N: usize> =
    Kinematic<<A as Algebra<N>>::Path, <A as Algebra<N>>::Column, <A as Algebra<N>>::Inertia, N>;

/// The superelement formulation of a model in one dimension, with its
/// workspace.
#[derive(Debug, Clone)]
pub(crate) struct Engine<A: Algebra<N>, const N: usize> {
    model: Arc<Model>,
    algebra: A,
    applied: AppliedForces,
    /// The catalogue superelements, in body order.
    catalogue: Vec<Catalogued<A::Path, A::Column, A::Inertia, N>>,
    kinematic: Option<Box<KinematicOf<A, N>>>,
    /// The chassis held to the ground (a mechanism, a test rig).
    held: bool,
}

/// A kinematic superelement's terms added to `terms`: the sum of its
/// bodies' (each on its pose and its `columns_of(body)`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn element_terms<'c, A: Algebra<N>, const N: usize>(
    chassis: &A::Chassis,
    element: &KinematicElement,
    bodies: &[(A::Inertia, A::Path)],
    columns_of: impl Fn(usize) -> &'c [A::Column],
    rates: Rates<'_>,
    applied: &AppliedForces,
    tau: &[f64],
    sums: &mut A::Sums,
    mut terms: Block<'_, N>,
) where
    A::Column: 'c,
{
    for &i in element.bodies() {
        let (inertia, path) = &bodies[i];
        let w = &applied.bodies[i];
        A::body(chassis, inertia, path, columns_of(i), rates, w, tau, sums, terms.reborrow());
    }
}

/// `M_BB − Wᵀ D⁻¹ W` and `Q_B − Wᵀ D⁻¹ y`: one element's `s̈` eliminated
/// onto the chassis' system, its block factored in place (`M_ss = L D Lᵀ`,
/// `W = L⁻¹ M_sB`, `y = L⁻¹ (Q_s − h_s)`; for one coordinate `W = M_sB`,
/// `D = M_ss`, `y = Q_s − h_s`).
///
/// # Errors
/// When its `M_ss` is not positive definite.
#[inline(always)]
fn eliminate<const N: usize>(
    t: Block<'_, N>,
    condensed: &mut SMatrix<f64, N, N>,
    rhs: &mut SVector<f64, N>,
) -> Result<(), DynamicsError> {
    let Block { coupling, mass, rhs: y } = t;
    let k = y.len();
    for a in 0..k {
        let (done, row) = coupling.split_at_mut(a);
        for b in 0..a {
            let l = (0..b).fold(mass[a * k + b], |l, c| {
                l - mass[a * k + c] * mass[b * k + c] * mass[c * k + c]
            });
            let l = l / mass[b * k + b];
            mass[a * k + b] = l;
            row[0] -= done[b] * l;
            y[a] -= l * y[b];
        }
        let d = (0..a).fold(mass[a * k + a], |d, b| {
            let l = mass[a * k + b];
            d - l * l * mass[b * k + b]
        });
        if d.is_nan() || d <= 0.0 {
            std::hint::cold_path();
            return Err(DynamicsError::Singular { matrix: "superelement mass" });
        }
        mass[a * k + a] = d;
        let w = &row[0];
        // One division per element row, not one per entry of `w wᵀ` (36
        // for each strut of the full car): 400 -> 387 ns an evaluation
        // (medians of 7), though 195 instructions more.
        let inv = 1.0 / d;
        *condensed -= (w * inv) * w.transpose();
        *rhs -= w * (y[a] * inv);
    }
    Ok(())
}

/// `s̈` from the chassis' `a_B` after [`eliminate`]: `Lᵀ s̈ = D⁻¹ (y − W a_B)`.
#[inline(always)]
fn accelerations<const N: usize>(t: Block<'_, N>, a_b: &SVector<f64, N>, sdd: &mut [f64]) {
    let Block { coupling, mass, rhs: y } = t;
    let k = y.len();
    for a in (0..k).rev() {
        let x = (y[a] - coupling[a].dot(a_b)) / mass[a * k + a];
        sdd[a] = (a + 1..k).fold(x, |x, b| x - mass[b * k + a] * sdd[b]);
    }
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
        let rest = A::path_of(&PathPose::REST);
        let kinematic = (!kinematic.is_empty()).then(|| {
            let terms = kinematic.iter().map(|el| Blocks::new(el.coordinates())).collect();
            let elements = KinematicElements::new(&model, kinematic);
            Box::new(Kinematic {
                bodies: frames
                    .iter()
                    .enumerate()
                    .map(|(i, frame)| (A::inertia(&model, i, frame), rest))
                    .collect(),
                columns: vec![A::column_of(&PathColumn::ZERO); elements.columns().len()],
                elements,
                terms,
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
                    path: rest,
                    column: A::column_of(&PathColumn::ZERO),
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
            (c.path, c.column) = algebra.catalogue_path(e, joint_q[j]);
            let (column, rate) =
                (std::slice::from_ref(&c.column), std::slice::from_ref(&joint_v[j]));
            algebra.place(&chassis, c.body, &c.path, column, rate);
        }
        if let Some(k) = kinematic.as_deref_mut() {
            k.elements.solve(model, joint_q, joint_v)?;
            for (c, column) in k.columns.iter_mut().zip(k.elements.columns()) {
                *c = A::column_of(column);
            }
            for el in k.elements.elements() {
                for &i in el.bodies() {
                    let path = A::path_of(&k.elements.pose(i));
                    let columns = &k.columns[k.elements.columns_of(i)];
                    algebra.place(&chassis, i, &path, columns, el.rates().s);
                    k.bodies[i].1 = path;
                }
            }
        }
        // The loops' consistent joint positions and rates, and the
        // kinematic superelements' fields apart.
        let (joint_q, joint_v, mut kinematic) = match kinematic.as_deref_mut() {
            None => (joint_q, joint_v, None),
            Some(Kinematic { elements, bodies, columns, terms }) => {
                let elements = &*elements;
                (
                    elements.joint_positions(),
                    elements.joint_rates(),
                    Some((elements, &*bodies, &*columns, terms)),
                )
            }
        };
        model.applied_forces(&algebra.motions(), joint_q, joint_v, applied);

        // The chassis' own terms, then each superelement's closed-form
        // terms (Lagrange's equations of a body on the path p(s), Eq. 7).
        let mut sums = algebra.chassis_sums(model, &chassis, &applied.bodies[0]);
        for c in catalogue.iter_mut() {
            let (j, w) = (c.body - 1, &applied.bodies[c.body]);
            let sd = &joint_v[j];
            let rates = Rates { s: std::slice::from_ref(sd), square: sd * sd };
            let column = std::slice::from_ref(&c.column);
            let tau = std::slice::from_ref(&applied.joints[j]);
            let mut terms = Terms::zero();
            A::body(&chassis, &c.inertia, &c.path, column, rates, w, tau, &mut sums, terms.block());
            c.terms = terms;
        }
        if let Some((elements, bodies, columns, terms)) = kinematic.as_mut() {
            // A kinematic superelement's terms: its bodies' sum. One
            // coordinate (a suspension corner) is the common case: there
            // the lengths are known to the compiler, and the column loops
            // unrolled.
            for (el, t) in elements.elements().iter().zip(terms.iter_mut()) {
                let (mut block, none) = t.zeroed();
                let columns_of = |i: usize| &columns[elements.columns_of(i)];
                let rates = el.rates();
                if let ([sd], [tau]) = (rates.s, none) {
                    let mut one = Terms::zero();
                    let first = |i: usize| std::slice::from_ref(&columns_of(i)[0]);
                    let rates = Rates { s: std::slice::from_ref(sd), square: rates.square };
                    let tau = std::slice::from_ref(tau);
                    let terms = one.block();
                    element_terms::<A, N>(
                        &chassis, el, bodies, first, rates, applied, tau, &mut sums, terms,
                    );
                    (block.coupling[0], block.mass[0], block.rhs[0]) =
                        (one.coupling, one.mass, one.rhs);
                } else {
                    let terms = block.reborrow();
                    element_terms::<A, N>(
                        &chassis, el, bodies, columns_of, rates, applied, none, &mut sums, terms,
                    );
                }
                for (a, rhs) in block.rhs.iter_mut().enumerate() {
                    *rhs += el.joint_force(a, &applied.joints);
                }
            }
        }
        // Eliminate every s̈ (each couples to the chassis only):
        // (M_BB - Σ M_Bs M_ss⁻¹ M_sB) a_B = Q_B - Σ M_Bs M_ss⁻¹ Q_s.
        let (mut condensed, mut rhs) = A::system(sums);
        for c in catalogue.iter_mut() {
            eliminate(c.terms.block(), &mut condensed, &mut rhs)?;
        }
        let mut kinematic = kinematic.map(|(elements, _, _, terms)| (elements, terms));
        for t in kinematic.iter_mut().flat_map(|(_, terms)| terms.iter_mut()) {
            eliminate(t.block(), &mut condensed, &mut rhs)?;
        }
        // A held chassis does not move: its reactions take the rest.
        let a_b = if *held {
            SVector::zeros()
        } else {
            // By blocks and adjugates, no square root ([`BasebodyFactor`]:
            // nalgebra's 6 × 6 Cholesky made the full car's evaluation
            // 505 ns and 6 406 instructions against 398 ns and 5 959).
            BasebodyFactor::new(&condensed)
                .ok_or(DynamicsError::Singular { matrix: "condensed chassis mass matrix" })?
                .solve(&rhs)
        };
        A::chassis_acceleration(&chassis, &a_b, qdd);
        let joint_qdd = &mut qdd[N..];
        for c in catalogue.iter_mut() {
            let j = c.body - 1;
            accelerations(c.terms.block(), &a_b, std::slice::from_mut(&mut joint_qdd[j]));
        }
        if let Some((elements, terms)) = kinematic {
            for (el, t) in elements.elements().iter().zip(terms.iter_mut()) {
                let Blocks { coupling, mass, rhs, sdd, .. } = t;
                accelerations(Block { coupling, mass, rhs }, &a_b, sdd);
                el.accelerations(sdd, joint_qdd);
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
