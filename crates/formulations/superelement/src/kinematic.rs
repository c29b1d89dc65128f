//! Kinematic superelements (McCullough and Haug's idea, solved from the
//! model): a subsystem hanging from the basebody whose loops close inside
//! it becomes a superelement in its one independent coordinate `s`, its
//! dependent coordinates `z_d` found by Newton's method on its closure
//! equations at every evaluation, so the vehicle stays a tree of
//! superelements on the chassis and no multiplier is carried
//! (`docs/superelement.md`, "Kinematic superelements").
//!
//! With the chassis held at its reference pose (the closure rows of a
//! subsystem do not depend on the chassis' motion: they are written in
//! chassis axes), `Φ(s, z_d) = 0` and, with `G = Φ_z` split into its
//! independent column `g_s` and dependent columns `G_d`,
//!
//! ```text
//! ż_d = Z ṡ,          Z = −G_d⁺ g_s
//! z̈_d = Z s̈ + c ṡ²,   c = −G_d⁺ b(z, ż)|ṡ=1
//! ```
//!
//! (`G_d⁺` the least-squares solution by Householder QR: `G_d` has full
//! column rank, and more rows than columns when rows are redundant, as in
//! Bricard's mechanism; QR's error grows with `cond(G_d)`, which a change
//! point raises, where the normal equations would square it). The
//! outward recursions at `ṡ = 1`, `s̈ = 0` then give each body's path in
//! the form of the catalogue's ([`PathPoint`]): its mass centre `p`, `p'`
//! (its velocity), `p''` (its acceleration), its rotation, `k` and `k'`.
//! The chassis-frame kinematics, each body's share of the mass matrix and
//! the elimination of `s̈` are then the catalogue's own.

use std::collections::BTreeMap;

use nalgebra::{DMatrix, Matrix3};
use vehsim_kinematics::{BodyAcceleration, KinematicState, KinematicTree};
use vehsim_linalg::{qr_in_place, qr_solve};
use vehsim_model::{DynamicsError, Model, partition_columns};
use vehsim_topology::escape;

use crate::catalogue::PathPoint;
use crate::formulation::SuperelementError;

/// Newton iterations of a kinematic superelement's closure solve.
const ITERATIONS: usize = 20;

/// The fraction of the model's loop tolerance at which a closure solve
/// stops at once; between it and the tolerance, Newton's method goes on
/// while it still halves the residual.
const POLISH: f64 = 1e-3;

/// The ratio of `R`'s smallest to largest diagonal entry below which `G_d`
/// is taken as singular (its condition number above about 1e12).
const RANK_TOLERANCE: f64 = 1e-12;

/// The largest `|∂z_d/∂s|` an element keeps its independent coordinate
/// at: past it, the dependent joint of the largest rate becomes the
/// independent one at the end of the step (a rocker nearing its limit,
/// where `G_d` becomes singular in the old partition while the mechanism
/// moves on). After the exchange every `|∂z_d/∂s|` is at most 1, so the
/// partition does not flip back at once.
const REPARTITION: f64 = 2.0;

/// A subsystem of the model that closes its loops inside itself: its
/// bodies, its coordinates and its closure rows (public view).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Subsystem {
    /// Its bodies, in body order.
    pub bodies: Vec<usize>,
    /// The body whose joint coordinate is the element's independent `s`.
    pub independent: usize,
    /// The cut constraints that close its loops (indices into the model's
    /// constraints).
    pub cuts: Vec<usize>,
}

/// One kinematic superelement and its workspace.
#[derive(Debug, Clone)]
pub(crate) struct KinematicElement {
    subsystem: Subsystem,
    /// The joints of `z_d` (joint `j` moves body `j + 1`).
    dependent: Vec<usize>,
    /// Its rows of the model's closure `Φ`.
    rows: Vec<usize>,
    /// `G_d` (its rows × its dependent columns), factored `Q R` in place.
    qr: Vec<f64>,
    tau: Vec<f64>,
    /// A right-hand side on its rows, then `Qᵀ` of it.
    y: Vec<f64>,
    /// `G_d⁺ r` of a right-hand side `r`.
    x: Vec<f64>,
    /// `Z = ∂z_d/∂s`.
    rate: Vec<f64>,
    /// `c`: `z̈_d` at `s̈ = 0` per `ṡ²`.
    curvature: Vec<f64>,
    /// The residual before the closure solve's last step.
    last: f64,
    /// `s`, `z_d`, `Z` and `c` at the end of the last step, for the
    /// predictor of the next step's closure solves.
    anchor: Anchor,
}

/// A kinematic superelement's configuration at the end of a step.
#[derive(Debug, Clone)]
struct Anchor {
    /// Whether a step has set it since the run started.
    set: bool,
    s: f64,
    z: Vec<f64>,
    rate: Vec<f64>,
    curvature: Vec<f64>,
}

impl KinematicElement {
    /// The element's public description.
    pub(crate) fn subsystem(&self) -> &Subsystem {
        &self.subsystem
    }

    /// Its bodies, in body order.
    pub(crate) fn bodies(&self) -> &[usize] {
        &self.subsystem.bodies
    }

    /// The joint of its independent coordinate (joint `j` moves body
    /// `j + 1`).
    pub(crate) fn independent(&self) -> usize {
        self.subsystem.independent - 1
    }

    /// `max |Φ|` over its rows.
    fn residual(&self, phi: &[f64]) -> f64 {
        self.rows.iter().map(|&r| phi[r].abs()).fold(0.0, f64::max)
    }

    /// Factors `G_d` of `g` (columns offset by the chassis' `nvb`) by QR.
    fn factor(&mut self, g: &DMatrix<f64>, nvb: usize) -> Result<(), DynamicsError> {
        let m = self.rows.len();
        for (column, &d) in self.qr.chunks_exact_mut(m).zip(&self.dependent) {
            for (x, &r) in column.iter_mut().zip(&self.rows) {
                *x = g[(r, nvb + d)];
            }
        }
        let n = self.dependent.len();
        let inverse_condition = qr_in_place(&mut self.qr, m, n, &mut self.tau);
        if inverse_condition.is_nan() || inverse_condition < RANK_TOLERANCE {
            std::hint::cold_path();
            return Err(DynamicsError::Singular {
                matrix: "closure Jacobian of a kinematic superelement's dependent coordinates",
            });
        }
        Ok(())
    }

    /// `x = G_d⁺ r` for the rows' right-hand side `r(row)`, after
    /// [`factor`](Self::factor).
    fn solve(&mut self, r: impl Fn(usize) -> f64) {
        for (y, &row) in self.y.iter_mut().zip(&self.rows) {
            *y = r(row);
        }
        let (m, n) = (self.rows.len(), self.dependent.len());
        qr_solve(&self.qr, m, n, &self.tau, &mut self.y);
        self.x.copy_from_slice(&self.y[..n]);
    }

    /// `Q_s` of the joint forces `tau` (one per joint): `τ_s + Zᵀ τ_d`.
    pub(crate) fn joint_force(&self, tau: &[f64]) -> f64 {
        self.dependent
            .iter()
            .zip(&self.rate)
            .fold(tau[self.independent()], |f, (&d, z)| f + z * tau[d])
    }

    /// The joint accelerations for `s̈ = sdd` at rate `sd` into `qdd`
    /// (one per joint): `s̈`, and `Z s̈ + c ṡ²` on the dependent joints.
    pub(crate) fn accelerations(&self, sd: f64, sdd: f64, qdd: &mut [f64]) {
        qdd[self.independent()] = sdd;
        for ((&d, z), c) in self.dependent.iter().zip(&self.rate).zip(&self.curvature) {
            qdd[d] = z * sdd + c * (sd * sd);
        }
    }
}

/// Every kinematic superelement of a model, with the tree's workspace at
/// the chassis' reference pose.
#[derive(Debug, Clone)]
pub(crate) struct KinematicElements {
    elements: Vec<KinematicElement>,
    state: KinematicState,
    scratch: Vec<BodyAcceleration>,
    /// The bodies' accelerations at `ṡ = 1`, `s̈ = 0`.
    accelerations: Vec<BodyAcceleration>,
    /// Each body's frame at the reference configuration.
    reference: Vec<Matrix3<f64>>,
    /// Tree positions: the chassis at its reference, the joints solved.
    q: Vec<f64>,
    /// Tree velocities: the chassis at rest, every element at `ṡ = 1`.
    v: Vec<f64>,
    /// Tree accelerations: `c` on every element's dependent joints.
    a: Vec<f64>,
    /// The joints' rates, `Z ṡ` on the dependent ones.
    joint_v: Vec<f64>,
    phi: Vec<f64>,
    g: DMatrix<f64>,
    b: Vec<f64>,
    tolerance: f64,
}

impl KinematicElements {
    /// The kinematic superelements of `model` (`elements` from [`cover`]).
    pub(crate) fn new(model: &Model, elements: Vec<KinematicElement>) -> Self {
        let tree = model.tree();
        let rows = model.loops().closure().rows();
        let mut q = vec![0.0; tree.nq()];
        q[..tree.basebody().nq()].copy_from_slice(tree.basebody().origin_coordinates());
        Self {
            elements,
            state: tree.new_state(),
            scratch: vec![BodyAcceleration::zero(); tree.len()],
            accelerations: vec![BodyAcceleration::zero(); tree.len()],
            reference: tree.reference_frames().iter().map(|f| f.rotation).collect(),
            q,
            v: vec![0.0; tree.nv()],
            a: vec![0.0; tree.nv()],
            joint_v: vec![0.0; tree.nv() - tree.basebody().nv()],
            phi: vec![0.0; rows],
            g: DMatrix::zeros(rows, tree.nv()),
            b: vec![0.0; rows],
            tolerance: model.loops().tolerance(),
        }
    }

    /// The elements.
    pub(crate) fn elements(&self) -> &[KinematicElement] {
        &self.elements
    }

    /// Every element at the joint positions `joint_q` and rates `joint_v`
    /// (their independent entries read, the dependent ones a warm start):
    /// `z_d` by Newton's method, `Z`, `c` and every body's path at
    /// `ṡ = 1`, and the joints' consistent rates.
    ///
    /// # Errors
    /// [`DynamicsError::Projection`] when a closure does not converge,
    /// [`DynamicsError::Singular`] when `G_d` loses rank (a mechanism at a
    /// change point, or locked).
    pub(crate) fn solve(
        &mut self,
        model: &Model,
        joint_q: &[f64],
        joint_v: &[f64],
    ) -> Result<(), DynamicsError> {
        self.positions(model, joint_q)?;
        self.rates(model, joint_v);
        Ok(())
    }

    /// `z_d` solved for the independent coordinates of `joint_q` from its
    /// dependent ones, and `G_dᵀ G_d` factored there.
    fn positions(&mut self, model: &Model, joint_q: &[f64]) -> Result<(), DynamicsError> {
        let tree = model.tree();
        let closure = model.loops().closure();
        let (nqb, nvb) = (tree.basebody().nq(), tree.basebody().nv());
        self.q[nqb..].copy_from_slice(joint_q);
        for el in &mut self.elements {
            el.last = f64::INFINITY;
            // The warm start: the step's start carried along the path to
            // second order, z_d(s₀) + Z Δs + ½ c Δs² (c = dZ/ds). Near a
            // change point, where the branches of the loop's solutions
            // cross, the stage's own z_d (RK4's first-order extrapolation)
            // can lie nearer the other branch; this one is off by O(Δs³).
            let a = &el.anchor;
            if a.set {
                let ds = joint_q[el.independent()] - a.s;
                for (((&d, z), zs), c) in
                    el.dependent.iter().zip(&a.z).zip(&a.rate).zip(&a.curvature)
                {
                    self.q[nqb + d] = z + ds * (zs + 0.5 * c * ds);
                }
            }
        }
        for iteration in 0..=ITERATIONS {
            tree.update_positions(&mut self.state, &self.q);
            closure.residual(tree, &self.state, &mut self.phi);
            closure.jacobian(tree, &self.state, &mut self.g);
            let mut converged = true;
            for el in &mut self.elements {
                el.factor(&self.g, nvb)?;
                let residual = el.residual(&self.phi);
                // Newton's quadratic convergence taken to round-off: past
                // the model's tolerance until the residual stops falling
                // (z_d's error is the residual over G_d's smallest
                // singular value, which is what the dynamics sees).
                let done = residual <= POLISH * self.tolerance
                    || residual <= self.tolerance && residual > 0.5 * el.last;
                if !done {
                    if iteration == ITERATIONS || residual.is_nan() {
                        std::hint::cold_path();
                        return Err(DynamicsError::Projection { residual });
                    }
                    converged = false;
                    el.last = residual;
                    let phi = &self.phi;
                    el.solve(|r| phi[r]);
                    for (&d, dx) in el.dependent.iter().zip(&el.x) {
                        self.q[nqb + d] -= dx;
                    }
                }
            }
            if converged {
                return Ok(());
            }
        }
        unreachable!("the last iteration returns")
    }

    /// `Z`, `c` and the bodies' accelerations at `ṡ = 1`, `s̈ = 0`, after
    /// [`positions`](Self::positions); the joints' rates from `joint_v`.
    fn rates(&mut self, model: &Model, joint_v: &[f64]) {
        let tree = model.tree();
        let closure = model.loops().closure();
        let nvb = tree.basebody().nv();
        self.joint_v.copy_from_slice(joint_v);
        for el in &mut self.elements {
            let (g, s) = (&self.g, nvb + el.independent());
            el.solve(|r| -g[(r, s)]);
            el.rate.copy_from_slice(&el.x);
            // ṡ = 1, s̈ = 0 (the independent joint may have been a
            // dependent one before a repartition).
            self.v[s] = 1.0;
            self.a[s] = 0.0;
            let sd = joint_v[el.independent()];
            for (&d, z) in el.dependent.iter().zip(&el.rate) {
                self.v[nvb + d] = *z;
                self.joint_v[d] = z * sd;
            }
        }
        tree.update_velocities(&mut self.state, &self.v);
        closure.velocity_product(tree, &self.state, &mut self.scratch, &mut self.b);
        for el in &mut self.elements {
            let b = &self.b;
            el.solve(|r| -b[r]);
            el.curvature.copy_from_slice(&el.x);
            for (&d, c) in el.dependent.iter().zip(&el.curvature) {
                self.a[nvb + d] = *c;
            }
        }
        tree.accelerations(&self.state, &self.a, &mut self.accelerations);
    }

    /// Makes the dependent joint of the largest rate `|Z_d|` the
    /// independent one of each element whose largest rate is above
    /// [`REPARTITION`] at the last [`solve`](Self::solve) (generalized
    /// coordinate partitioning, Wehage and Haug, redone as the mechanism
    /// moves); returns whether any element changed, its warm start
    /// forgotten. A [`solve`](Self::solve) at the same state then gives
    /// the new partition's `Z`, `c` and paths.
    pub(crate) fn repartition(&mut self) -> bool {
        let mut changed = false;
        for el in &mut self.elements {
            let Some((k, z)) =
                el.rate.iter().copied().enumerate().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            else {
                continue;
            };
            if z.abs() > REPARTITION {
                let old = el.independent();
                el.subsystem.independent = el.dependent[k] + 1;
                el.dependent[k] = old;
                el.anchor.set = false;
                changed = true;
            }
        }
        changed
    }

    /// Every element's configuration of the last [`solve`](Self::solve)
    /// kept as the warm start of the next step's solves.
    pub(crate) fn anchor(&mut self) {
        let nqb = self.q.len() - self.joint_v.len();
        for el in &mut self.elements {
            let s = self.q[nqb + el.independent()];
            let a = &mut el.anchor;
            a.s = s;
            for (z, &d) in a.z.iter_mut().zip(&el.dependent) {
                *z = self.q[nqb + d];
            }
            a.rate.copy_from_slice(&el.rate);
            a.curvature.copy_from_slice(&el.curvature);
            a.set = true;
        }
    }

    /// Forgets the last step (a new run starts).
    pub(crate) fn forget(&mut self) {
        for el in &mut self.elements {
            el.anchor.set = false;
        }
    }

    /// The joints' positions of the last [`solve`](Self::solve).
    pub(crate) fn joint_positions(&self) -> &[f64] {
        &self.q[self.q.len() - self.joint_v.len()..]
    }

    /// The joints' rates of the last [`solve`](Self::solve).
    pub(crate) fn joint_rates(&self) -> &[f64] {
        &self.joint_v
    }

    /// Body `i`'s path (chassis frame, per `ṡ` and `ṡ²`) at the last
    /// [`solve`](Self::solve).
    pub(crate) fn path(&self, i: usize) -> PathPoint {
        let (body, base) = (self.state.body(i), self.state.body(0));
        let a = &self.accelerations[i];
        PathPoint {
            p: body.mass_centre() - base.origin,
            dp: body.mass_centre_velocity(),
            ddp: a.of_mass_centre(body),
            rotation: body.rotation * self.reference[i].transpose(),
            turn: body.angular_velocity,
            dturn: a.angular,
        }
    }
}

/// Which subsystem (basebody child) each body hangs in: `root[i]` for
/// `i ≥ 1`, `usize::MAX` for the basebody.
fn roots(tree: &KinematicTree) -> Vec<usize> {
    let topology = tree.topology();
    let mut root = vec![usize::MAX; tree.len()];
    for i in 1..tree.len() {
        let p = topology.parent(i).expect("non-basebody body");
        root[i] = if p == 0 { i } else { root[p] };
    }
    root
}

/// The kinematic superelements of `model`: every set of the basebody's
/// subsystems its cut constraints tie together, each with one degree of
/// freedom, and the bodies they cover. The subsystems no cut touches are
/// left to the catalogue.
///
/// # Errors
/// A cut to the ground while the basebody moves (its loop runs through
/// the basebody's own motion), a subsystem locked by its loops or with
/// more than one degree of freedom.
pub(crate) fn cover(
    model: &Model,
) -> Result<(Vec<KinematicElement>, Vec<bool>), SuperelementError> {
    let tree = model.tree();
    let topology = tree.topology();
    let loops = model.loops();
    let closure = loops.closure();
    let held = closure.held_rows() > 0;
    let root = roots(tree);
    // Union-find over the subsystems (by their root body).
    let mut parent: Vec<usize> = (0..tree.len()).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut cut_group = Vec::with_capacity(closure.cuts().len());
    for (k, cut) in closure.cuts().iter().enumerate() {
        let name = escape(&loops.cut_names()[k]).to_string();
        let mut sides = Vec::with_capacity(2);
        for side in [&cut.a, &cut.b] {
            match side.body {
                None if !held => {
                    return Err(SuperelementError::Constraint {
                        constraint: name,
                        reason: "it ties a body to the ground while the basebody moves, a loop \
                                 through the basebody's own motion"
                            .into(),
                    });
                }
                None | Some(0) => {}
                Some(i) => sides.push(root[i]),
            }
        }
        let Some(&first) = sides.first() else {
            return Err(SuperelementError::Constraint {
                constraint: name,
                reason: "it closes no loop of a subsystem hanging from the basebody".into(),
            });
        };
        for &other in &sides[1..] {
            let (a, b) = (find(&mut parent, first), find(&mut parent, other));
            parent[a.max(b)] = a.min(b);
        }
        cut_group.push(first);
    }
    let mut groups: BTreeMap<usize, (Vec<usize>, Vec<usize>)> = BTreeMap::new();
    for (k, &r) in cut_group.iter().enumerate() {
        groups.entry(find(&mut parent, r)).or_default().1.push(k);
    }
    let mut covered = vec![false; tree.len()];
    for i in 1..tree.len() {
        let g = find(&mut parent, root[i]);
        if let Some((bodies, _)) = groups.get_mut(&g) {
            bodies.push(i);
            covered[i] = true;
        }
    }
    // The Jacobian at the initial configuration (the tree's reference
    // without one), with the chassis at its reference pose.
    let mut qz = loops.initial().map_or_else(|| vec![0.0; tree.nq()], |i| i.q.clone());
    qz[..tree.basebody().nq()].copy_from_slice(tree.basebody().origin_coordinates());
    let mut state = tree.new_state();
    tree.update_positions(&mut state, &qz);
    let mut g = DMatrix::zeros(closure.rows(), tree.nv());
    closure.jacobian(tree, &state, &mut g);
    let mut offsets = Vec::with_capacity(closure.cuts().len());
    let mut row = closure.held_rows();
    for k in 0..closure.cuts().len() {
        offsets.push(row);
        row += closure.cut_rows(k);
    }
    let nvb = tree.basebody().nv();
    let elements = groups
        .into_values()
        .map(|(bodies, cuts)| {
            let rows: Vec<usize> =
                cuts.iter().flat_map(|&k| offsets[k]..offsets[k] + closure.cut_rows(k)).collect();
            let joints: Vec<usize> = bodies.iter().map(|&i| i - 1).collect();
            // The subsystem's rows over its joints' columns, split into the
            // free (independent) and the determined joints.
            let block = g.select_rows(&rows);
            let columns: Vec<usize> = joints.iter().map(|&j| nvb + j).collect();
            let partition = partition_columns(&block, &columns);
            let name = |i: usize| escape(topology.body_name(i)).to_string();
            let listed = bodies.iter().map(|&i| name(i)).collect::<Vec<_>>().join(", ");
            let mobility = partition.free.len();
            if mobility != 1 {
                let reason = match mobility {
                    0 => format!("its subsystem ({listed}) is locked by its loops"),
                    m => format!(
                        "its subsystem ({listed}) has {m} degrees of freedom; a kinematic \
                         superelement has one"
                    ),
                };
                return Err(SuperelementError::NotCovered { body: name(bodies[0]), reason });
            }
            // The first joint whose coordinate the others do not determine.
            let independent = partition.free[0] - nvb;
            let dependent: Vec<usize> = partition.determined.iter().map(|&c| c - nvb).collect();
            let (m, n) = (rows.len(), dependent.len());
            Ok(KinematicElement {
                subsystem: Subsystem { bodies, independent: independent + 1, cuts },
                rows,
                qr: vec![0.0; m * n],
                tau: vec![0.0; n],
                y: vec![0.0; m],
                x: vec![0.0; n],
                rate: vec![0.0; n],
                curvature: vec![0.0; n],
                last: f64::INFINITY,
                anchor: Anchor {
                    set: false,
                    s: 0.0,
                    z: vec![0.0; n],
                    rate: vec![0.0; n],
                    curvature: vec![0.0; n],
                },
                dependent,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((elements, covered))
}
