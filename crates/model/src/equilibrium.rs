//! Static equilibrium: the initial state of the reference run.

use nalgebra::{DMatrix, Vector3};
use vehsim_forces::Road;
use vehsim_kinematics::euler;

use crate::{GeneralizedForces, Model, Space};

/// Settings of the equilibrium solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquilibriumOptions {
    /// Converged when every generalized force is below this, N (N·m for
    /// angles), or below the rounding floor of the model's forces
    /// (`16 ε m g` with `m` the total mass) when that is larger.
    pub tolerance: f64,
    /// Newton iterations before giving up.
    pub max_iterations: usize,
    /// How the finite-difference stiffness is made.
    pub stiffness: StiffnessColumns,
}

impl Default for EquilibriumOptions {
    fn default() -> Self {
        Self { tolerance: 1e-10, max_iterations: 60, stiffness: StiffnessColumns::ByDepth }
    }
}

/// How [`Model::static_equilibrium`] makes its finite-difference
/// stiffness `K = ∂R/∂u` (central differences either way).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StiffnessColumns {
    /// On a tree whose forces each act on one body, the joints of one
    /// depth perturbed together: `2 (basebody unknowns + depth)`
    /// residuals, 6 for a comb of any size. Models with loops or with
    /// springs and dampers between two bodies' points take
    /// [`OneAtATime`](Self::OneAtATime).
    #[default]
    ByDepth,
    /// Every unknown perturbed by itself: `2 m` residuals (the reference
    /// `ByDepth` is tested against).
    OneAtATime,
}

/// A static equilibrium found by [`Model::static_equilibrium`].
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The generalized positions, in the order of [`Model::coordinates`].
    pub q: Vec<f64>,
    /// The generalized forces left at `q`, one per degree of freedom (in
    /// the order of [`Model::dof_names`]; the held coordinates' too).
    pub forces: Vec<f64>,
    /// The largest generalized force over the solved coordinates.
    pub residual: f64,
    /// The coordinates solved for, by name, each with the generalized
    /// force left on it (with loops, on the constraint manifold: `Rᵀ Q`;
    /// a spatial basebody's `z_B`, `roll_B`, `pitch_B` as the vertical
    /// force and the moments about the global X and Y axes).
    pub unknowns: Vec<(String, f64)>,
    /// Newton iterations used.
    pub iterations: usize,
    /// The vertical force of each tire, N.
    pub tire_forces: Vec<f64>,
}

/// Why no static equilibrium was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    /// Newton's method stopped above the tolerance.
    #[error(
        "static equilibrium not found: after {iterations} iterations the generalized force on {coordinate} is still {residual:.3e} (tolerance {tolerance:.0e})"
    )]
    NotConverged {
        /// Iterations used.
        iterations: usize,
        /// The largest remaining `|Q_k|`.
        residual: f64,
        /// The coordinate it is on.
        coordinate: String,
        /// The tolerance asked for.
        tolerance: f64,
    },
    /// The loops could not be charted or closed on the way (a loop that
    /// misses, a basebody the loops tie to the ground).
    #[error("static equilibrium not found: {0}")]
    Loop(#[source] crate::ModelError),
    /// The stiffness matrix is singular: some coordinate has no restoring
    /// force (e.g. a body with no spring and no tire under it).
    #[error(
        "static equilibrium not found: no restoring force on {coordinate} (the stiffness matrix is singular)"
    )]
    Singular {
        /// A coordinate without stiffness.
        coordinate: String,
    },
}

/// What the equilibrium holds, and how its unknowns make the positions.
///
/// Planar: `x_B` held, the unknowns are `y_B, θ_B` and the joints, and
/// their equations the generalized forces on them. Spatial: `x_B, y_B`
/// and the yaw held, the unknowns `z_B`, roll, pitch and the joints, and
/// their equations the vertical force, the moments about the global X and
/// Y axes (`W_B Q_ω`, the generalized forces of the body-axes `ω` turned
/// global) and the joints' forces. The forces are vertical, so the
/// horizontal forces and the moment about Z vanish whatever the unknowns.
/// A basebody fixed to the ground (a mechanism): held at the origin, the
/// unknowns the joints.
#[derive(Debug, Clone, Copy)]
enum Held {
    Planar { x: f64 },
    Spatial { x: f64, y: f64, yaw: f64 },
    Fixed { origin: &'static [f64], nv: usize },
}

impl Held {
    fn new(model: &Model, distance: f64) -> Self {
        if model.loops().closure().held_rows() > 0 {
            let basebody = model.tree().basebody();
            return Held::Fixed { origin: basebody.origin_coordinates(), nv: basebody.nv() };
        }
        match model.space() {
            Space::Planar => Held::Planar { x: distance },
            Space::Spatial => {
                let yaw = model.run().heading;
                Held::Spatial { x: distance * yaw.cos(), y: distance * yaw.sin(), yaw }
            }
        }
    }

    /// Degrees of freedom held.
    fn held(self) -> usize {
        match self {
            Held::Planar { .. } => 1,
            Held::Spatial { .. } => 3,
            Held::Fixed { nv, .. } => nv,
        }
    }

    /// The basebody's unknowns (its joints' come after them).
    fn basebody_unknowns(self) -> usize {
        match self {
            Held::Planar { .. } => 2,
            Held::Spatial { .. } => 3,
            Held::Fixed { .. } => 0,
        }
    }

    /// Tree velocities `w` of a unit change of the basebody's unknown `k`
    /// at positions `q` (the directions [`equations`](Self::equations)
    /// takes the forces on).
    fn direction(self, q: &[f64], k: usize, w: &mut [f64]) {
        w.fill(0.0);
        match self {
            Held::Planar { .. } => w[k + 1] = 1.0,
            Held::Spatial { .. } if k == 0 => w[2] = 1.0,
            Held::Spatial { .. } => {
                // A turn about the global X (k = 1) or Y axis, in body axes.
                let axis = euler::rotation(&q[3..7]).transpose().column(k - 1).into_owned();
                w[3..6].copy_from_slice(axis.as_slice());
            }
            Held::Fixed { .. } => unreachable!("a fixed basebody has no unknowns"),
        }
    }

    /// The positions of unknowns `u`.
    fn positions(self, u: &[f64], q: &mut [f64]) {
        match self {
            Held::Planar { x } => {
                q[0] = x;
                q[1..].copy_from_slice(u);
            }
            Held::Spatial { x, y, yaw } => {
                q[..3].copy_from_slice(&[x, y, u[0]]);
                q[3..7].copy_from_slice(&euler::from_roll_pitch_yaw(u[1], u[2], yaw));
                q[7..].copy_from_slice(&u[3..]);
            }
            Held::Fixed { origin, .. } => {
                q[..origin.len()].copy_from_slice(origin);
                q[origin.len()..].copy_from_slice(u);
            }
        }
    }

    /// The unknowns of positions `q`.
    fn unknowns(self, q: &[f64]) -> Vec<f64> {
        match self {
            Held::Planar { .. } => q[1..].to_vec(),
            Held::Spatial { .. } => {
                let [roll, pitch, _] = euler::roll_pitch_yaw(&q[3..7]);
                [q[2], roll, pitch].into_iter().chain(q[7..].iter().copied()).collect()
            }
            Held::Fixed { origin, .. } => q[origin.len()..].to_vec(),
        }
    }

    /// The equations: the generalized forces `forces` at positions `q` on
    /// the unknowns.
    fn equations(self, q: &[f64], forces: &[f64], out: &mut [f64]) {
        match self {
            Held::Planar { .. } => out.copy_from_slice(&forces[1..]),
            Held::Spatial { .. } => {
                let moment =
                    euler::rotation(&q[3..7]) * Vector3::new(forces[3], forces[4], forces[5]);
                out[..3].copy_from_slice(&[forces[2], moment.x, moment.y]);
                out[3..].copy_from_slice(&forces[6..]);
            }
            Held::Fixed { nv, .. } => out.copy_from_slice(&forces[nv..]),
        }
    }

    /// The name of unknown `k` in messages.
    fn name(self, model: &Model, k: usize) -> String {
        match self {
            Held::Planar { .. } => model.dof_names()[k + 1].clone(),
            Held::Spatial { .. } => match k {
                0 => "z_B".into(),
                1 => "roll_B".into(),
                2 => "pitch_B".into(),
                _ => model.dof_names()[k + 3].clone(),
            },
            Held::Fixed { nv, .. } => model.dof_names()[k + nv].clone(),
        }
    }
}

/// The equilibrium's equations `R(u) = 0` and what evaluating them needs:
/// the unknowns `u` (the basebody's, then the chart's independent joints)
/// placed into the tree's positions, the generalized forces on them.
struct Problem<'m> {
    model: &'m Model,
    held: Held,
    chart: crate::Chart,
    /// The tree's unknowns (as `held` reads them), and which are solved
    /// for and which placed on the loops.
    tree_unknowns: Vec<f64>,
    solved: Vec<usize>,
    dependent: Vec<usize>,
    /// The positions of the last evaluation.
    q: Vec<f64>,
    forces: GeneralizedForces,
    zero: Vec<f64>,
    generalized: Vec<f64>,
    all: Vec<f64>,
    directions: DMatrix<f64>,
    /// The stiffness' pattern, when it is a tree's made a depth at a time.
    structure: Option<TreeStiffness>,
    /// The stiffness' workspace.
    plus: Vec<f64>,
    minus: Vec<f64>,
    trial: Vec<f64>,
    carried: Vec<f64>,
    equations: Vec<f64>,
    pushed: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// The system kept for the dense LU, behind the tree's elimination.
    saved: Vec<f64>,
}

impl<'m> Problem<'m> {
    /// The equations of `model` with its basebody held at `x_b`, at the
    /// first guess placed on the loops.
    fn new(
        model: &'m Model,
        x_b: f64,
        options: &EquilibriumOptions,
    ) -> Result<Self, EquilibriumError> {
        let n = model.dof();
        let held = Held::new(model, x_b);
        let mut forces = GeneralizedForces::new(model);
        let mut q = model.first_guess(held, &mut forces);
        let chart = model.chart(&q).map_err(EquilibriumError::Loop)?;
        chart.place(model, &mut q).map_err(EquilibriumError::Loop)?;
        let tree_unknowns = held.unknowns(&q);
        let nvb = model.tree().basebody().nv();
        let joint = |v: usize| held.basebody_unknowns() + v - nvb;
        let solved: Vec<usize> = (0..held.basebody_unknowns())
            .chain(chart.independent().iter().filter(|&&v| v >= nvb).map(|&v| joint(v)))
            .collect();
        let dependent: Vec<usize> = chart.dependent().iter().map(|&v| joint(v)).collect();
        let on_loops = !dependent.is_empty();
        let m = solved.len();
        // A tree whose forces act on one body each (no loops, no springs
        // or dampers between points of two bodies): the stiffness a depth
        // at a time.
        let structure = (options.stiffness == StiffnessColumns::ByDepth
            && model.loops().is_empty()
            && model.point_springs().is_empty()
            && model.point_dampers().is_empty()
            && m + 1 == held.basebody_unknowns() + model.tree().len())
        .then(|| TreeStiffness::new(model, held.basebody_unknowns()));
        Ok(Self {
            model,
            held,
            chart,
            all: vec![0.0; tree_unknowns.len()],
            tree_unknowns,
            solved,
            dependent,
            q,
            forces,
            zero: vec![0.0; n],
            generalized: vec![0.0; n],
            // The unknowns' directions on the loops' manifold (none
            // without loops: not n × m of zeros for a large tree).
            directions: DMatrix::zeros(if on_loops { n } else { 0 }, m),
            structure,
            plus: vec![0.0; m],
            minus: vec![0.0; m],
            trial: vec![0.0; m],
            carried: vec![0.0; n],
            equations: vec![0.0; m],
            pushed: Vec::new(),
            saved: Vec::new(),
        })
    }

    /// Unknown `k`'s name in messages.
    fn name(&self, k: usize) -> String {
        self.held.name(self.model, self.solved[k])
    }

    /// The equations at unknowns `u` into `out`, their largest magnitude
    /// (infinite where the loops do not close).
    fn residual(&mut self, u: &[f64], out: &mut [f64]) -> f64 {
        let (model, held) = (self.model, self.held);
        for (&k, &x) in self.solved.iter().zip(u) {
            self.tree_unknowns[k] = x;
        }
        held.positions(&self.tree_unknowns, &mut self.q);
        if !self.dependent.is_empty() {
            if self.chart.place(model, &mut self.q).is_err() {
                out.fill(f64::INFINITY);
                return f64::INFINITY;
            }
            // The next placement starts from this one.
            self.tree_unknowns.copy_from_slice(&held.unknowns(&self.q));
        }
        self.forces.evaluate(model, &self.q, &self.zero, &mut self.generalized);
        if self.dependent.is_empty() {
            held.equations(&self.q, &self.generalized, &mut self.all);
            for (o, &k) in out.iter_mut().zip(&self.solved) {
                *o = self.all[k];
            }
        } else {
            // Rᵀ Q: each unknown's direction completed on the manifold.
            self.directions.fill(0.0);
            let (base, nvb) = (held.basebody_unknowns(), model.tree().basebody().nv());
            for (c, &k) in self.solved.iter().enumerate() {
                let mut w = self.directions.column_mut(c);
                if k < base {
                    held.direction(&self.q, k, w.as_mut_slice());
                } else {
                    w[k - base + nvb] = 1.0;
                }
            }
            self.chart.complete_columns(model, &self.q, &mut self.directions);
            for (c, o) in out.iter_mut().enumerate() {
                *o = self
                    .directions
                    .column(c)
                    .iter()
                    .zip(&self.generalized)
                    .map(|(w, g)| w * g)
                    .sum();
            }
        }
        out.iter().fold(0.0f64, |m, x| m.max(x.abs()))
    }

    /// The Newton step: `K x = b` solved in place (`x` holds `b` on the
    /// way in; `k` is spoilt), a tree's by its elimination from the leaves
    /// ([`TreeStiffness::solve`]), or when that meets a small pivot or
    /// leaves a backward error above 1e-12 (it does not pivot), and for
    /// any other model, by the dense LU.
    fn solve(
        &mut self,
        k: &mut [f64],
        x: &mut [f64],
        lu: &mut vehsim_linalg::LuSolver,
    ) -> Result<(), vehsim_linalg::SingularMatrix> {
        if let Some(tree) = self.structure.as_ref().filter(|t| t.shallow) {
            self.saved.clear();
            self.saved.extend_from_slice(k);
            self.saved.extend_from_slice(x);
            let (saved_k, saved_x) = self.saved.split_at(k.len());
            if tree.solve(k, x) && solves(saved_k, x, saved_x) {
                return Ok(());
            }
            k.copy_from_slice(saved_k);
            x.copy_from_slice(saved_x);
        }
        lu.solve_in_place(k, x)
    }

    /// The stiffness `K = ∂R/∂u` at `u` by central differences into `k`,
    /// column-major: one column at a time, or (a tree) the basebody's so
    /// and the joints' a depth at a time ([`TreeStiffness`]).
    fn stiffness(&mut self, u: &[f64], k: &mut [f64]) {
        let m = u.len();
        let step_of = |x: f64| 1e-7 * (1.0 + x.abs());
        let (mut plus, mut minus, mut trial) = (
            std::mem::take(&mut self.plus),
            std::mem::take(&mut self.minus),
            std::mem::take(&mut self.trial),
        );
        let structure = self.structure.take();
        let one_by_one = structure.as_ref().map_or(m, |_| self.held.basebody_unknowns());
        for (c, column) in k.chunks_exact_mut(m).enumerate().take(one_by_one) {
            let h = step_of(u[c]);
            trial.copy_from_slice(u);
            trial[c] = u[c] + h;
            self.residual(&trial, &mut plus);
            trial[c] = u[c] - h;
            self.residual(&trial, &mut minus);
            for ((k, p), m) in column.iter_mut().zip(&plus).zip(&minus) {
                *k = (p - m) / (2.0 * h);
            }
        }
        if let Some(tree) = &structure {
            let model = self.model;
            k[one_by_one * m..].fill(0.0);
            for level in &tree.levels {
                trial.copy_from_slice(u);
                for &(c, _) in level {
                    trial[c] = u[c] + step_of(u[c]);
                }
                self.residual(&trial, &mut plus);
                let forces = &self.forces;
                self.pushed.clear();
                self.pushed.extend(level.iter().map(|&(_, i)| forces.onto_parent(model, i)));
                for &(c, _) in level {
                    trial[c] = u[c] - step_of(u[c]);
                }
                self.residual(&trial, &mut minus);
                for (&(c, i), (force, moment)) in level.iter().zip(&self.pushed) {
                    let h2 = 2.0 * step_of(u[c]);
                    let column = &mut k[c * m..(c + 1) * m];
                    // The joint's own row and its subtree's: of this
                    // depth's joints, only it moves them.
                    for &d in tree.subtree(i) {
                        let r = tree.column[d];
                        column[r] = (plus[r] - minus[r]) / h2;
                    }
                    // Its ancestors' and the basebody's: the change of the
                    // wrench its subtree puts on its parent, carried inward.
                    let (f, g) = self.forces.onto_parent(model, i);
                    let parent = model.tree().topology().parent(i).expect("a joint");
                    self.carried.fill(0.0);
                    let (df, dg) = ((force - f) / h2, (moment - g) / h2);
                    self.forces.carry(model, parent, &df, &dg, &mut self.carried);
                    self.held.equations(&self.q, &self.carried, &mut self.equations);
                    for r in tree.ancestors(model, i) {
                        column[r] = self.equations[r];
                    }
                }
            }
        }
        (self.plus, self.minus, self.trial, self.structure) = (plus, minus, trial, structure);
    }
}

/// Whether `x` solves `K x = b` (`k` column-major) to a backward error of
/// 1e-12: `|K x − b| ≤ 1e-12 (|K| |x| + |b|)` in the largest entries.
fn solves(k: &[f64], x: &[f64], b: &[f64]) -> bool {
    let m = x.len();
    let mut r = b.iter().map(|v| -v).collect::<Vec<f64>>();
    for (column, &xc) in k.chunks_exact(m).zip(x) {
        if xc != 0.0 {
            for (ri, kc) in r.iter_mut().zip(column) {
                *ri += kc * xc;
            }
        }
    }
    let largest = |v: &[f64]| v.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    largest(&r) <= 1e-12 * (largest(k) * largest(x) * m as f64 + largest(b))
}

/// The fewest unknowns whose Newton step [`TreeStiffness::solve`] takes.
const TREE_SOLVE_FROM: usize = 64;

/// The pattern of the stiffness `K = ∂R/∂u` of a tree whose forces each
/// act on one body: joint `a`'s equation depends on the unknowns of the
/// joints on its path and in its subtree only, so the joints of one depth
/// (disjoint subtrees) are perturbed together. Their own rows and their
/// subtrees' then change by one joint each; their ancestors' and the
/// basebody's change by the sum of what each joint's subtree pushes on its
/// parent, and that wrench, differenced joint by joint and carried inward
/// (linear, through the unperturbed ancestors), gives each column there.
/// `2 (basebody unknowns + depth)` residuals a stiffness instead of `2 m`:
/// 6 for a comb of any size, where the dense columns made a 1000-wheel
/// comb's equilibrium O(n²) in residuals alone.
struct TreeStiffness {
    /// The joints of each depth, 1 first, as (unknown, body).
    levels: Vec<Vec<(usize, usize)>>,
    /// The bodies depth first: each subtree a contiguous run.
    order: Vec<usize>,
    /// Where body `i`'s subtree starts in `order`, and its length.
    start: Vec<usize>,
    size: Vec<usize>,
    /// Each body's unknown (the basebody's unused).
    column: Vec<usize>,
    /// The basebody's unknowns, first.
    base: usize,
    /// The unknowns as a tree for the elimination: the basebody's a chain,
    /// each joint's under its parent's (the last basebody unknown for a
    /// joint on the basebody).
    factor: vehsim_linalg::BranchFactor,
    /// Whether the elimination from the leaves ([`solve`](Self::solve))
    /// takes the Newton step: for a system of more than [`TREE_SOLVE_FROM`]
    /// unknowns (below, the dense LU takes microseconds, and the shipped
    /// models keep its rounding: the elimination's moved the equilibrium
    /// of the symmetric full car by a few ε, and its Cartesian run beyond
    /// the golden runs' 1e-12) when it is cheaper than the dense LU: its
    /// `Σ (path length)²` against the blocked LU's `⅔ m³` at about four
    /// times the speed per operation.
    shallow: bool,
}

impl TreeStiffness {
    fn new(model: &Model, base: usize) -> Self {
        let tree = model.tree();
        let topology = tree.topology();
        let nvb = tree.basebody().nv();
        let len = tree.len();
        let column: Vec<usize> =
            (0..len).map(|i| if i == 0 { 0 } else { base + tree.v_index(i) - nvb }).collect();
        let mut levels: Vec<Vec<(usize, usize)>> = Vec::new();
        for (i, &c) in column.iter().enumerate().skip(1) {
            let d = topology.depth(i);
            if levels.len() < d {
                levels.resize_with(d, Vec::new);
            }
            levels[d - 1].push((c, i));
        }
        let (mut order, mut start, mut stack) = (Vec::with_capacity(len), vec![0; len], vec![0]);
        while let Some(i) = stack.pop() {
            start[i] = order.len();
            order.push(i);
            stack.extend(topology.children(i).iter().rev());
        }
        let mut size = vec![1; len];
        for i in (1..len).rev() {
            let p = topology.parent(i).expect("a joint");
            size[p] += size[i];
        }
        let m = (base + len - 1) as f64;
        let work: f64 = (1..len).map(|i| ((topology.depth(i) - 1 + base) as f64).powi(2)).sum();
        let shallow = base + len - 1 > TREE_SOLVE_FROM && 6.0 * work < m * m * m;
        let mut parents: Vec<Option<usize>> = (0..base).map(|k| k.checked_sub(1)).collect();
        parents.extend((1..len).map(|i| match topology.parent(i) {
            Some(0) | None => base.checked_sub(1),
            Some(p) => Some(column[p]),
        }));
        let factor = vehsim_linalg::BranchFactor::new(&parents);
        Self { levels, order, start, size, column, base, factor, shallow }
    }

    /// Solves `K x = b` in place (`k` column-major, `m × m`; `x` holds `b`
    /// on the way in) by elimination from the leaves inward
    /// ([`BranchFactor::factor_unsymmetric`](vehsim_linalg::BranchFactor)):
    /// joint `i`'s row and column are non-zero only on its path and in
    /// its subtree, and the basebody's unknowns are everyone's ancestors
    /// (a chain above the joints), so the elimination makes no fill:
    /// O(Σ (depth + basebody unknowns)²), O(n) on a comb. Without
    /// pivoting: `false` (and `k`, `x` spoilt) at a pivot below `1e-12` of
    /// the largest entry, for the dense LU to take.
    fn solve(&self, k: &mut [f64], x: &mut [f64]) -> bool {
        let tiny = 1e-12 * k.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        if self.factor.factor_unsymmetric(k, tiny).is_err() {
            return false;
        }
        self.factor.solve_unsymmetric(k, x);
        x.iter().all(|v| v.is_finite())
    }

    /// Body `i` and the bodies it carries.
    fn subtree(&self, i: usize) -> &[usize] {
        &self.order[self.start[i]..self.start[i] + self.size[i]]
    }

    /// The unknowns of the basebody and of the joints between it and body
    /// `i` (not `i`'s own).
    fn ancestors<'a>(&'a self, model: &'a Model, i: usize) -> impl Iterator<Item = usize> + 'a {
        let topology = model.tree().topology();
        let joints = std::iter::successors(topology.parent(i), |&p| topology.parent(p))
            .take_while(|&p| p != 0)
            .map(|p| self.column[p]);
        (0..self.base).chain(joints)
    }
}

impl Model {
    /// The static equilibrium on the road with the basebody held at
    /// distance `x_b` along it and every rate zero: `Q(q) = 0` for every
    /// coordinate but the held ones, by a damped Newton method
    /// (finite-difference stiffness, made as
    /// [`EquilibriumOptions::stiffness`] says; step halving until the
    /// residual falls). A planar model holds `x_B = x_b`; a spatial one holds
    /// `x_B, y_B = x_b (cos ψ, sin ψ)` and the yaw `ψ` (the run's heading)
    /// and finds the height, roll, pitch and joints. A basebody fixed to
    /// the ground stays at the origin.
    ///
    /// With loops, the unknowns are the independent coordinates of the
    /// model's [`chart`](Model::chart) and the equations their generalized
    /// forces on the constraint manifold, `Rᵀ Q = 0` (virtual work; the
    /// dependent joints placed on `Φ = 0` at every evaluation), so the
    /// constraints' reactions are left in [`Equilibrium::forces`].
    ///
    /// The first guess is the model file's `[initial]` state when it gives
    /// one; otherwise each joint at its spring's free length, the chassis
    /// level and low enough for every tire to touch the road.
    ///
    /// # Errors
    /// When the residual does not fall below the tolerance, with the
    /// residual and the coordinate it is on; never a guess.
    pub fn static_equilibrium(
        &self,
        x_b: f64,
        options: &EquilibriumOptions,
    ) -> Result<Equilibrium, EquilibriumError> {
        let mut problem = Problem::new(self, x_b, options)?;
        let m = problem.solved.len();
        let mut u: Vec<f64> = problem.solved.iter().map(|&k| problem.tree_unknowns[k]).collect();
        let mut value = vec![0.0; m];
        let mut norm = problem.residual(&u, &mut value);
        if !norm.is_finite() {
            return Err(EquilibriumError::NotConverged {
                iterations: 0,
                residual: norm,
                coordinate: problem.name(self.worst(&value)),
                tolerance: options.tolerance,
            });
        }
        let mut iterations = 0;
        let (mut trial, mut next) = (vec![0.0; m], vec![0.0; m]);
        let (mut stiffness, mut step) = (vec![0.0; m * m], vec![0.0; m]);
        let mut lu = vehsim_linalg::LuSolver::new(m);
        // Forces of about the total weight are summed in each residual, so
        // rounding alone leaves about ε times that: a heavy model cannot
        // reach an absolute 1e-10 N. A basebody's residual sums the
        // wrenches of all n bodies, whose rounding errors add as √n: the
        // floor grows with the model (with `Tᵀf` summed by one inward sweep,
        // a 200-wheel comb's residual rests at 21 ε W and a 1000-wheel
        // one's at 29 ε W, where 16 ε W stopped both).
        let bodies = self.bodies().len() as f64;
        let weight = self.total_mass() * self.gravity().acceleration;
        let floor = 16.0 * f64::EPSILON * weight * bodies.sqrt();
        let tolerance = options.tolerance.max(floor);
        // Once converged, a few more Newton steps polish the residual down to
        // the rounding floor; stop as soon as one does not improve it.
        let mut polish = 0;
        while (norm > tolerance || polish < 4) && iterations < options.max_iterations && m > 0 {
            if norm <= tolerance {
                polish += 1;
            }
            iterations += 1;
            problem.stiffness(&u, &mut stiffness);
            // The Newton step K Δu = -value (faer's blocked LU from
            // `vehsim_linalg::FAER_FROM` unknowns on: the factorization is
            // O(m³): a third of a 600-wheel comb's instructions with
            // nalgebra's unblocked one).
            for (s, v) in step.iter_mut().zip(&value) {
                *s = -v;
            }
            if problem.solve(&mut stiffness, &mut step, &mut lu).is_err() {
                let coordinate = problem.name(self.worst(&value));
                return Err(EquilibriumError::Singular { coordinate });
            }
            // Halve the step until the residual falls (or accept the smallest).
            let mut alpha = 1.0;
            loop {
                for ((t, u), s) in trial.iter_mut().zip(&u).zip(&step) {
                    *t = u + alpha * s;
                }
                let t = problem.residual(&trial, &mut next);
                if t < norm || (alpha < 1e-6 && norm > tolerance && t.is_finite()) {
                    u.copy_from_slice(&trial);
                    value.copy_from_slice(&next);
                    norm = t;
                    break;
                }
                if alpha < 1e-6 {
                    break;
                }
                alpha *= 0.5;
            }
            if polish > 0 && norm <= tolerance && alpha < 1e-6 {
                break; // polished as far as rounding allows
            }
        }
        if norm.is_nan() || norm > tolerance {
            return Err(EquilibriumError::NotConverged {
                iterations,
                residual: norm,
                coordinate: problem.name(self.worst(&value)),
                tolerance,
            });
        }
        // The forces at the equilibrium: those of its last evaluation.
        problem.residual(&u, &mut value);
        let unknowns = value.iter().enumerate().map(|(k, &f)| (problem.name(k), f)).collect();
        let Problem { forces, q, generalized, .. } = problem;
        Ok(Equilibrium {
            q,
            forces: generalized,
            residual: norm,
            unknowns,
            iterations,
            tire_forces: forces.applied().tires.clone(),
        })
    }

    /// The unknown of the largest `|value|`.
    fn worst(&self, value: &[f64]) -> usize {
        (0..value.len()).max_by(|&a, &b| value[a].abs().total_cmp(&value[b].abs())).unwrap_or(0)
    }

    /// Joints at their springs' free lengths, chassis level, every tire
    /// 1 cm into the road.
    fn first_guess(&self, held: Held, forces: &mut GeneralizedForces) -> Vec<f64> {
        if let Some(initial) = self.loops().initial() {
            return initial.q.clone();
        }
        let tree = self.tree();
        let mut q = vec![0.0; self.nq()];
        let level = vec![0.0; self.dof() - held.held()];
        held.positions(&level, &mut q);
        for s in self.springs() {
            q[tree.q_index(s.body)] = s.law.free_length;
        }
        let zero = vec![0.0; self.dof()];
        let mut scratch = vec![0.0; self.dof()];
        forces.evaluate(self, &q, &zero, &mut scratch);
        let state = forces.kinematics();
        let lowest = self
            .tires()
            .iter()
            .map(|t| {
                let c = self.tire_centre(t, state);
                let ([s, height], _) = self.on_road(&c, &Vector3::zeros());
                t.law.radius + self.ground().track(t.track).height(s) - height - 0.01
            })
            .fold(f64::INFINITY, f64::min);
        let vertical = match held {
            Held::Planar { .. } => 1,
            Held::Spatial { .. } => 2,
            Held::Fixed { .. } => return q,
        };
        q[vertical] = if lowest.is_finite() { lowest } else { 0.0 };
        q
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::strategies::{planar_model, spatial_vehicle};

    /// The stiffness of `model` at its first guess, made by `columns`.
    fn stiffness(model: &Model, columns: StiffnessColumns) -> Vec<f64> {
        let options = EquilibriumOptions { stiffness: columns, ..Default::default() };
        let mut problem = Problem::new(model, model.run().start_x, &options).unwrap();
        let u: Vec<f64> = problem.solved.iter().map(|&k| problem.tree_unknowns[k]).collect();
        let mut k = vec![0.0; u.len() * u.len()];
        problem.stiffness(&u, &mut k);
        k
    }

    /// The elimination from the leaves follows the tree's pattern: on the
    /// stiffness by depth with a dominant diagonal added (where elimination
    /// without pivoting is stable; the pattern is the same), it solves to
    /// the rounding. And the Newton step with it (its fallback to the dense
    /// LU included) solves the stiffness itself.
    fn tree_solve_solves(model: &Model) -> Result<(), TestCaseError> {
        let k = stiffness(model, StiffnessColumns::ByDepth);
        let options = EquilibriumOptions::default();
        let mut problem = Problem::new(model, model.run().start_x, &options).unwrap();
        let Some(tree) = problem.structure.as_mut() else { return Ok(()) };
        tree.shallow = true;
        let m = problem.solved.len();
        let b: Vec<f64> = (0..m).map(|i| (i as f64 * 0.7).sin() + 0.5).collect();
        let norm = |v: &[f64]| v.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        let shift = m as f64 * norm(&k) + 1.0;
        let mut dominant = k.clone();
        for i in 0..m {
            dominant[i * m + i] += shift;
        }
        let (mut factors, mut x) = (dominant.clone(), b.clone());
        let tree = problem.structure.as_ref().unwrap();
        prop_assert!(tree.solve(&mut factors, &mut x), "no pivot");
        prop_assert!(solves(&dominant, &x, &b), "dominant: x = {:?}", x);
        let (mut factors, mut x) = (k.clone(), b.clone());
        let mut lu = vehsim_linalg::LuSolver::new(m);
        if problem.solve(&mut factors, &mut x, &mut lu).is_ok() {
            let scale = norm(&k) * norm(&x) * m as f64 + norm(&b);
            for r in 0..m {
                let kx: f64 = (0..m).map(|c| k[c * m + r] * x[c]).sum();
                prop_assert!(
                    (kx - b[r]).abs() <= 1e-9 * scale,
                    "row {}: {} against {}",
                    r,
                    kx,
                    b[r]
                );
            }
        }
        Ok(())
    }

    /// Both stiffnesses of one tree agree to the differences' rounding
    /// (`ε |R| / h`, about 1e-9 of the largest entry).
    fn same_stiffness(model: &Model) -> Result<(), TestCaseError> {
        let reference = stiffness(model, StiffnessColumns::OneAtATime);
        let by_depth = stiffness(model, StiffnessColumns::ByDepth);
        let m = (reference.len() as f64).sqrt() as usize;
        let scale = reference.iter().fold(1.0f64, |s, x| s.max(x.abs()));
        for (k, (a, b)) in by_depth.iter().zip(&reference).enumerate() {
            prop_assert!(
                (a - b).abs() <= 1e-7 * scale,
                "K[{}, {}] of {}: {} by depth, {} one at a time (largest {})",
                k % m,
                k / m,
                m,
                a,
                b,
                scale
            );
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// The structured stiffness (the joints of one depth perturbed
        /// together, the ancestors' and the basebody's rows by the carried
        /// wrench) is the column-by-column one on planar trees and spatial
        /// vehicles on their tires of any shape, so the Newton steps are
        /// the same (not the equilibria: a random model can have several,
        /// and two steps that differ by rounding can reach two of them);
        /// and the elimination from the leaves solves it.
        #[test]
        fn the_stiffness_by_depth_is_the_one_by_columns(
            model in prop_oneof![planar_model(8), spatial_vehicle(7, true)]
        ) {
            same_stiffness(&model)?;
            tree_solve_solves(&model)?;
        }
    }
}
