//! Kinematic superelements (McCullough and Haug's idea, solved from the
//! model): a subsystem hanging from the basebody whose loops close inside
//! it becomes a superelement in its `k` independent coordinates `s` (one
//! for a suspension corner; two for a corner on a rig's sprung mass, or
//! two corners an anti-roll bar ties), its dependent coordinates `z_d`
//! found by Newton's method on its closure equations at every evaluation,
//! so the vehicle stays a tree of superelements on the chassis and no
//! multiplier is carried (`docs/superelement.md`, "Kinematic
//! superelements").
//!
//! With the chassis held at its reference pose (the closure rows of a
//! subsystem do not depend on the chassis' motion: they are written in
//! chassis axes), `Φ(s, z_d) = 0` and, with `G = Φ_z` split into its
//! independent columns `G_s` and dependent columns `G_d`,
//!
//! ```text
//! ż_d = Z ṡ,           Z = −G_d⁺ G_s
//! z̈_d = Z s̈ + c σ²,    c = −G_d⁺ b(z, ż)|ṡ=u
//! ```
//!
//! with `σ = |ṡ|` and `u = ṡ / σ` its direction (`u = 1` for one
//! coordinate, so `c σ² = c ṡ²`): the velocity product `b` is quadratic in
//! the rates.
//!
//! (`G_d⁺` the least-squares solution by Householder QR: `G_d` has full
//! column rank, and more rows than columns when rows are redundant, as in
//! Bricard's mechanism; QR's error grows with `cond(G_d)`, which a change
//! point raises, where the normal equations would square it). The
//! outward recursions at each unit `ṡ_a` give each body's columns
//! ([`PathColumn`]: its mass centre's `∂p/∂s_a` and its `k_a`), and at
//! `ṡ = u`, `s̈ = 0` its velocity-product accelerations per `σ²`
//! ([`PathPose`]: with its mass centre `p` and its rotation). The
//! chassis-frame kinematics, each body's share of the mass matrix and the
//! elimination of `s̈` are then the catalogue's own, in `k` columns.

use std::collections::BTreeMap;
use std::ops::Range;

use nalgebra::{DMatrix, Matrix3};
use vehsim_kinematics::{BodyAcceleration, KinematicState, KinematicTree};
use vehsim_linalg::{qr_in_place, qr_solve};
use vehsim_model::{DynamicsError, Model, partition_columns};
use vehsim_topology::escape;

use crate::catalogue::{PathColumn, PathPose};
use crate::engine::Rates;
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

/// The largest `|∂z_d/∂s_a|` an element keeps its independent coordinates
/// at: past it, the dependent joint of the largest rate becomes the
/// independent one in `s_a`'s place at the end of the step (a rocker
/// nearing its limit, where `G_d` becomes singular in the old partition
/// while the mechanism moves on). After the exchange that rate is
/// `1 / |∂z_d/∂s_a|` < 1/2, so the partition does not flip back at once.
const REPARTITION: f64 = 2.0;

/// A subsystem of the model that closes its loops inside itself: its
/// bodies, its coordinates and its closure rows (public view).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Subsystem {
    /// Its bodies, in body order.
    pub bodies: Vec<usize>,
    /// The bodies whose joint coordinates are the element's independent
    /// `s` (one for a suspension corner).
    pub independent: Vec<usize>,
    /// The cut constraints that close its loops (indices into the model's
    /// constraints).
    pub cuts: Vec<usize>,
}

/// One kinematic superelement and its workspace.
#[derive(Debug, Clone)]
pub(crate) struct KinematicElement {
    subsystem: Subsystem,
    /// The joints of `s` (joint `j` moves body `j + 1`).
    free: Vec<usize>,
    /// The joints of `z_d`.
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
    /// `Z = ∂z_d/∂s` (column-major: column `a` is `∂z_d/∂s_a`).
    rate: Vec<f64>,
    /// `c`: `z̈_d` at `s̈ = 0` per `σ²`, along `u`.
    curvature: Vec<f64>,
    /// `ṡ` of the last solve.
    speeds: Vec<f64>,
    /// `σ² = |ṡ|²` of the last solve.
    square: f64,
    /// `u = ṡ / σ` of the last solve (`u = 1` for one coordinate; the
    /// first axis when at rest).
    direction: Vec<f64>,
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
    s: Vec<f64>,
    z: Vec<f64>,
    rate: Vec<f64>,
    curvature: Vec<f64>,
    direction: Vec<f64>,
}

impl Anchor {
    /// No anchor, for `k` independent and `n` dependent coordinates.
    fn new(k: usize, n: usize) -> Self {
        Self {
            set: false,
            s: vec![0.0; k],
            z: vec![0.0; n],
            rate: vec![0.0; n * k],
            curvature: vec![0.0; n],
            direction: vec![0.0; k],
        }
    }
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

    /// Its number of independent coordinates, `k`.
    pub(crate) fn coordinates(&self) -> usize {
        self.free.len()
    }

    /// Its rates `ṡ` at the last solve, with `σ²`.
    pub(crate) fn rates(&self) -> Rates<'_> {
        Rates { s: &self.speeds, square: self.square }
    }

    /// Column `a` of `Z`.
    fn rate(&self, a: usize) -> &[f64] {
        let n = self.dependent.len();
        &self.rate[a * n..(a + 1) * n]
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

    /// `Z = −G_d⁺ G_s` from the Jacobian `g` (columns offset by the
    /// chassis' `nvb`), after [`factor`](Self::factor).
    fn column_rates(&mut self, g: &DMatrix<f64>, nvb: usize) {
        let n = self.dependent.len();
        for a in 0..self.free.len() {
            let s = nvb + self.free[a];
            self.solve(|r| -g[(r, s)]);
            self.rate[a * n..(a + 1) * n].copy_from_slice(&self.x);
        }
    }

    /// The dependent joint of the largest rate `|Z_da|` exchanged with
    /// `s_a` when that rate is above [`REPARTITION`] (its warm start
    /// forgotten); whether it was.
    fn exchange(&mut self) -> bool {
        let n = self.dependent.len();
        let Some((k, z)) =
            self.rate.iter().copied().enumerate().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        else {
            return false;
        };
        if z.abs() <= REPARTITION {
            return false;
        }
        let (a, d) = (k / n, k % n);
        let old = self.free[a];
        self.free[a] = self.dependent[d];
        self.subsystem.independent[a] = self.free[a] + 1;
        self.dependent[d] = old;
        self.anchor.set = false;
        true
    }

    /// The tree velocities of its joints at unit `ṡ_a` (all zero for
    /// `a ≥ k`) into `v` (the chassis' `nvb` first).
    fn unit_velocities(&self, a: usize, nvb: usize, v: &mut [f64]) {
        for (b, &j) in self.free.iter().enumerate() {
            v[nvb + j] = if a == b { 1.0 } else { 0.0 };
        }
        let n = self.dependent.len();
        for (i, &d) in self.dependent.iter().enumerate() {
            v[nvb + d] = if a < self.free.len() { self.rate[a * n + i] } else { 0.0 };
        }
    }

    /// `u = ṡ / σ` from the last rates (`u = 1` for one coordinate, the
    /// first axis at rest).
    fn set_direction(&mut self) {
        let sigma = self.square.sqrt();
        if self.free.len() == 1 {
            self.direction[0] = 1.0;
        } else if sigma > 0.0 {
            for (u, s) in self.direction.iter_mut().zip(&self.speeds) {
                *u = s / sigma;
            }
        } else {
            self.direction.fill(0.0);
            self.direction[0] = 1.0;
        }
    }

    /// The tree velocities of its joints at `ṡ = u` into `v`.
    fn direction_velocities(&self, nvb: usize, v: &mut [f64]) {
        for (&j, u) in self.free.iter().zip(&self.direction) {
            v[nvb + j] = *u;
        }
        let n = self.dependent.len();
        for (i, &d) in self.dependent.iter().enumerate() {
            v[nvb + d] = self
                .direction
                .iter()
                .enumerate()
                .fold(0.0, |x, (a, u)| x + self.rate[a * n + i] * u);
        }
    }

    /// `Q_{s_a}` of the joint forces `tau` (one per joint): `τ_{s_a} +
    /// (∂z_d/∂s_a)ᵀ τ_d`.
    pub(crate) fn joint_force(&self, a: usize, tau: &[f64]) -> f64 {
        self.dependent.iter().zip(self.rate(a)).fold(tau[self.free[a]], |f, (&d, z)| f + z * tau[d])
    }

    /// The joint accelerations for `s̈ = sdd` at the last solve's rates into
    /// `qdd` (one per joint): `s̈`, and `Z s̈ + c σ²` on the dependent joints.
    pub(crate) fn accelerations(&self, sdd: &[f64], qdd: &mut [f64]) {
        for (&j, &sdd) in self.free.iter().zip(sdd) {
            qdd[j] = sdd;
        }
        let n = self.dependent.len();
        for (i, (&d, c)) in self.dependent.iter().zip(&self.curvature).enumerate() {
            let zs = sdd.iter().enumerate().fold(0.0, |x, (a, s)| x + self.rate[a * n + i] * s);
            qdd[d] = zs + c * self.square;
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
    /// The bodies' accelerations at `ṡ = u`, `s̈ = 0`.
    accelerations: Vec<BodyAcceleration>,
    /// Every element's bodies' columns, body `i`'s at `offsets[i]..offsets[i + 1]`.
    columns: Vec<PathColumn>,
    offsets: Vec<usize>,
    /// Whether an element has more than one coordinate (the bodies'
    /// velocities along `u` need a pass of their own).
    several: bool,
    /// Each body's frame at the reference configuration.
    reference: Vec<Matrix3<f64>>,
    /// Tree positions: the chassis at its reference, the joints solved.
    q: Vec<f64>,
    /// Tree velocities: the chassis at rest, every element at one unit
    /// rate, then at `ṡ = u`.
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
        let mut k = vec![0; tree.len()];
        for el in &elements {
            for &i in el.bodies() {
                k[i] = el.coordinates();
            }
        }
        let offsets: Vec<usize> = std::iter::once(0)
            .chain(k.iter().scan(0, |sum, k| {
                *sum += k;
                Some(*sum)
            }))
            .collect();
        Self {
            several: elements.iter().any(|el| el.coordinates() > 1),
            elements,
            state: tree.new_state(),
            scratch: vec![BodyAcceleration::zero(); tree.len()],
            accelerations: vec![BodyAcceleration::zero(); tree.len()],
            columns: vec![PathColumn::ZERO; offsets[tree.len()]],
            offsets,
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

    /// Every body's columns, body `i`'s at [`columns_of`](Self::columns_of).
    pub(crate) fn columns(&self) -> &[PathColumn] {
        &self.columns
    }

    /// Where body `i`'s columns are in [`columns`](Self::columns) (none
    /// outside the elements).
    pub(crate) fn columns_of(&self, i: usize) -> Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }

    /// Every element at the joint positions `joint_q` and rates `joint_v`
    /// (their independent entries read, the dependent ones a warm start):
    /// `z_d` by Newton's method, `Z`, `c`, every body's pose and columns,
    /// and the joints' consistent rates.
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
            // With several coordinates, c is the curvature along the
            // step's direction u: z_d(s₀) + Z Δs + ½ c (u·Δs)².
            let a = &el.anchor;
            if a.set && el.free.len() == 1 {
                let ds = joint_q[el.free[0]] - a.s[0];
                for (((&d, z), zs), c) in
                    el.dependent.iter().zip(&a.z).zip(&a.rate).zip(&a.curvature)
                {
                    self.q[nqb + d] = z + ds * (zs + 0.5 * c * ds);
                }
            } else if a.set {
                let n = el.dependent.len();
                let ds = |a_: usize| joint_q[el.free[a_]] - a.s[a_];
                let along = (0..el.free.len()).fold(0.0, |t, b| t + a.direction[b] * ds(b));
                for (i, (&d, c)) in el.dependent.iter().zip(&a.curvature).enumerate() {
                    let linear = (0..el.free.len()).fold(0.0, |x, b| x + a.rate[b * n + i] * ds(b));
                    self.q[nqb + d] = a.z[i] + linear + 0.5 * c * along * along;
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

    /// `Z`, the bodies' columns, `c` and the bodies' accelerations at
    /// `ṡ = u`, `s̈ = 0`, after [`positions`](Self::positions); the joints'
    /// rates from `joint_v`.
    fn rates(&mut self, model: &Model, joint_v: &[f64]) {
        let tree = model.tree();
        let closure = model.loops().closure();
        let nvb = tree.basebody().nv();
        self.joint_v.copy_from_slice(joint_v);
        let mut passes = 0;
        for el in &mut self.elements {
            let n = el.dependent.len();
            el.column_rates(&self.g, nvb);
            for &j in &el.free {
                // s̈ = 0 (the independent joint may have been a dependent
                // one before a repartition).
                self.a[nvb + j] = 0.0;
            }
            for (a, sd) in el.speeds.iter_mut().enumerate() {
                *sd = joint_v[el.free[a]];
            }
            el.square = el.speeds.iter().fold(0.0, |x, s| x + s * s);
            for (i, &d) in el.dependent.iter().enumerate() {
                self.joint_v[d] =
                    el.speeds.iter().enumerate().fold(0.0, |x, (a, s)| x + el.rate[a * n + i] * s);
            }
            passes = passes.max(el.free.len());
        }
        // One velocity pass per column: each element at its unit ṡ_a.
        for a in 0..passes {
            for el in &self.elements {
                el.unit_velocities(a, nvb, &mut self.v);
            }
            tree.update_velocities(&mut self.state, &self.v);
            for el in self.elements.iter().filter(|el| a < el.free.len()) {
                for &i in el.bodies() {
                    let body = self.state.body(i);
                    self.columns[self.offsets[i] + a] =
                        PathColumn { dp: body.mass_centre_velocity(), turn: body.angular_velocity };
                }
            }
        }
        // The velocity products at ṡ = u: for one coordinate, the pass of
        // its unit rate (u = 1), which the last pass left when every
        // element has one.
        if self.several {
            for el in &mut self.elements {
                el.set_direction();
                el.direction_velocities(nvb, &mut self.v);
            }
            tree.update_velocities(&mut self.state, &self.v);
        }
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
        self.elements.iter_mut().fold(false, |changed, el| el.exchange() | changed)
    }

    /// Every element's configuration of the last [`solve`](Self::solve)
    /// kept as the warm start of the next step's solves.
    pub(crate) fn anchor(&mut self) {
        let nqb = self.q.len() - self.joint_v.len();
        for el in &mut self.elements {
            let a = &mut el.anchor;
            for (s, &j) in a.s.iter_mut().zip(&el.free) {
                *s = self.q[nqb + j];
            }
            for (z, &d) in a.z.iter_mut().zip(&el.dependent) {
                *z = self.q[nqb + d];
            }
            a.rate.copy_from_slice(&el.rate);
            a.curvature.copy_from_slice(&el.curvature);
            a.direction.copy_from_slice(&el.direction);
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

    /// Body `i`'s pose (chassis frame, its accelerations per `σ²`) at the
    /// last [`solve`](Self::solve).
    pub(crate) fn pose(&self, i: usize) -> PathPose {
        let (body, base) = (self.state.body(i), self.state.body(0));
        let a = &self.accelerations[i];
        PathPose {
            p: body.mass_centre() - base.origin,
            rotation: body.rotation * self.reference[i].transpose(),
            ddp: a.of_mass_centre(body),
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
/// subsystems its cut constraints tie together, each with its degrees of
/// freedom as its independent coordinates, and the bodies they cover. The
/// subsystems no cut touches are left to the catalogue.
///
/// # Errors
/// A cut to the ground while the basebody moves (its loop runs through
/// the basebody's own motion), a subsystem locked by its loops.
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
            if partition.free.is_empty() {
                let reason = format!("its subsystem ({listed}) is locked by its loops");
                return Err(SuperelementError::NotCovered { body: name(bodies[0]), reason });
            }
            // The joints whose coordinates the others do not determine.
            let free: Vec<usize> = partition.free.iter().map(|&c| c - nvb).collect();
            let dependent: Vec<usize> = partition.determined.iter().map(|&c| c - nvb).collect();
            let (m, n, k) = (rows.len(), dependent.len(), free.len());
            let mut element = KinematicElement {
                subsystem: Subsystem {
                    bodies,
                    independent: free.iter().map(|j| j + 1).collect(),
                    cuts,
                },
                rows,
                qr: vec![0.0; m * n],
                tau: vec![0.0; n],
                y: vec![0.0; m],
                x: vec![0.0; n],
                rate: vec![0.0; n * k],
                curvature: vec![0.0; n],
                speeds: vec![0.0; k],
                square: 0.0,
                direction: vec![0.0; k],
                last: f64::INFINITY,
                anchor: Anchor::new(k, n),
                free,
                dependent,
            };
            // The first free joints need not be good independent ones (a
            // dependent joint the loops barely move, |Z| in the
            // thousands): the repartition's rule applied at the initial
            // configuration until it holds.
            for _ in 0..=n * k {
                element.factor(&g, nvb).map_err(|e| SuperelementError::NotCovered {
                    body: name(element.subsystem.bodies[0]),
                    reason: format!("its subsystem ({listed}): {e} at the initial configuration"),
                })?;
                element.column_rates(&g, nvb);
                if !element.exchange() {
                    break;
                }
            }
            Ok(element)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((elements, covered))
}
