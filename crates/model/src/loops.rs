//! Closed loops of a model: its cut constraints and a basebody held to the
//! ground as the rows of `Φ(q) = 0` ([`Closure`]), the initial state
//! assembled on them, and the mobility `model check` reports
//! (`shared/spec/closed-loops.md`).

use nalgebra::{DMatrix, DVector, Vector3};
use vehsim_kinematics::{Attachment, Closure, CutConstraint, CutKind, KinematicTree, Placement};
use vehsim_topology::escape;

use crate::description::{ConstraintDescription, ConstraintKind, ModelDescription};
use crate::error::ModelError;
use crate::{Coordinates, Model, Space};

/// The loops of a model: what closes them, and the state a run starts from
/// when the file gives one.
#[derive(Debug, Clone, PartialEq)]
pub struct Loops {
    closure: Closure,
    cut_names: Vec<String>,
    row_names: Vec<String>,
    initial: Option<InitialState>,
    /// The tolerance on `|Φ|` of the assembly and the projections, m:
    /// 1e-12 of the model's size.
    tolerance: f64,
}

/// A run's initial state given by the model file, its dependent
/// coordinates assembled on the loops.
#[derive(Debug, Clone, PartialEq)]
pub struct InitialState {
    /// The generalized positions, in the order of [`Model::coordinates`].
    pub q: Vec<f64>,
    /// The generalized velocities, in the order of [`Model::dof_names`].
    pub v: Vec<f64>,
    /// `max |Φ|` at `q`, m.
    pub residual: f64,
    /// Newton iterations of the assembly.
    pub iterations: usize,
}

/// How mobile a model is at a configuration: `n_tree − rank(Φ_q)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Mobility {
    /// The tree's generalized velocities.
    pub tree: usize,
    /// The rank of the constraint Jacobian.
    pub rank: usize,
    /// The degrees of freedom, `tree − rank`.
    pub dof: usize,
    /// The rows found dependent on the others (by name): each is a
    /// combination of the rows before it.
    pub redundant: Vec<String>,
}

/// Newton iterations of an assembly before it gives up.
const ASSEMBLY_ITERATIONS: usize = 50;

impl Loops {
    /// No loops: a tree with a free basebody.
    pub(crate) fn tree(tree: &KinematicTree) -> Self {
        Self {
            closure: Closure::new(tree, Vec::new(), false, tree.is_planar()),
            cut_names: Vec::new(),
            row_names: Vec::new(),
            initial: None,
            tolerance: 1e-12,
        }
    }

    /// The loops of a model file: its constraints as cut constraints on
    /// `tree` (points given at the reference configuration, whose body
    /// frames are `frames`), a `fixed` basebody held, and its `[initial]`
    /// state assembled.
    pub(crate) fn new(
        d: &ModelDescription,
        space: Space,
        tree: &KinematicTree,
        frames: &[Placement],
        names: &Coordinates,
    ) -> Result<Self, ModelError> {
        let topology = tree.topology();
        let mut seen = std::collections::HashSet::new();
        let mut cuts = Vec::with_capacity(d.constraints.len());
        let mut size = 0.0f64;
        for c in &d.constraints {
            let element = format!("constraint '{}'", escape(&c.name));
            if !seen.insert(c.name.clone()) {
                return Err(ModelError::DuplicateElement {
                    kind: "constraint",
                    name: c.name.clone(),
                });
            }
            let mut attach = |body: &str, field: &str, p: &[f64]| {
                let point = crate::model::vector(space, &element, field, p)?;
                size = size.max(point.amax());
                match topology.body_index(body) {
                    Some(i) => Ok((Some(i), frames[i].inverse().transform_point(&point), point)),
                    None if body == "ground" => Ok((None, point, point)),
                    None => Err(ModelError::UnknownBody {
                        element: element.clone(),
                        body: body.to_owned(),
                    }),
                }
            };
            let (a, local_a, global_a) = attach(&c.body_a, "point_a", &c.point_a)?;
            let (b, local_b, global_b) =
                attach(&c.body_b, "point_b", c.point_b.as_deref().unwrap_or(&c.point_a))?;
            if a == b {
                return Err(ModelError::Loop {
                    element,
                    problem: "joins a body to itself: body_a and body_b must differ".into(),
                });
            }
            let kind = cut_kind(c, space, &element, frames, (a, b), global_b - global_a)?;
            cuts.push(CutConstraint {
                kind,
                a: Attachment { body: a, point: local_a },
                b: Attachment { body: b, point: local_b },
            });
        }
        let hold = d.bodies.iter().any(|b| b.basebody && b.fixed);
        if let Some(b) = d.bodies.iter().find(|b| b.fixed && !b.basebody) {
            return Err(ModelError::Loop {
                element: format!("body '{}'", escape(&b.name)),
                problem: "only the basebody can be fixed to the ground".into(),
            });
        }
        let closure = Closure::new(tree, cuts, hold, space == Space::Planar);
        let cut_names: Vec<String> = d.constraints.iter().map(|c| c.name.clone()).collect();
        let basebody = topology.body_name(0);
        let row_names = closure.row_names(basebody, &cut_names);
        let tolerance =
            1e-12 * size.max(frames.iter().map(|f| f.origin.amax()).fold(1.0, f64::max));
        let mut loops = Self { closure, cut_names, row_names, initial: None, tolerance };
        if let Some(initial) = &d.initial {
            let (mut q, mut v) =
                (tree.basebody().origin_coordinates().to_vec(), vec![0.0; tree.nv()]);
            q.resize(tree.nq(), 0.0);
            let mut given_q = vec![false; tree.nq()];
            let mut given_v = vec![false; tree.nv()];
            // A basebody's coordinates are never solved for: held at the
            // origin, or where the file puts it.
            given_q[..tree.basebody().nq()].fill(true);
            given_v[..tree.basebody().nv()].fill(true);
            let lookup = |list: &[String], name: &str, what: &str| {
                list.iter().position(|n| n == name).ok_or_else(|| ModelError::Loop {
                    element: "initial".into(),
                    problem: format!("there is no {what} named '{}'", escape(name)),
                })
            };
            for (name, &value) in &initial.positions {
                let k = lookup(names.positions(), name, "coordinate")?;
                finite(name, value)?;
                q[k] = value;
                given_q[k] = true;
            }
            for (name, &value) in &initial.rates {
                let k = lookup(names.dofs(), name, "velocity")?;
                finite(name, value)?;
                v[k] = value;
                given_v[k] = true;
            }
            if hold
                && (q[..tree.basebody().nq()] != *tree.basebody().origin_coordinates()
                    || v[..tree.basebody().nv()].iter().any(|x| *x != 0.0))
            {
                return Err(ModelError::Loop {
                    element: "initial".into(),
                    problem: "the basebody is fixed to the ground: its coordinates stay at the origin, at rest".into(),
                });
            }
            let (iterations, residual) = loops.assemble(tree, &mut q, &given_q)?;
            loops.assemble_rates(tree, &q, &mut v, &given_v);
            loops.initial = Some(InitialState { q, v, residual, iterations });
        }
        Ok(loops)
    }

    /// The rows of `Φ`: a held basebody's, then each cut's.
    pub fn closure(&self) -> &Closure {
        &self.closure
    }

    /// Whether the model has no loop and a free basebody.
    pub fn is_empty(&self) -> bool {
        self.closure.is_empty()
    }

    /// The cut constraints' names, in order.
    pub fn cut_names(&self) -> &[String] {
        &self.cut_names
    }

    /// Each row of `Φ` named (`"E23 x"`, `"ground held: theta"`).
    pub fn row_names(&self) -> &[String] {
        &self.row_names
    }

    /// The initial state the model file gives, assembled.
    pub fn initial(&self) -> Option<&InitialState> {
        self.initial.as_ref()
    }

    /// The tolerance on `|Φ|` of the assembly and the projections, m.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Newton's method on `Φ(q) = 0` over the coordinates not `given`
    /// (least squares, minimum-norm steps: redundant rows are harmless);
    /// returns the iterations and `max |Φ|`.
    pub(crate) fn assemble(
        &self,
        tree: &KinematicTree,
        q: &mut [f64],
        given: &[bool],
    ) -> Result<(usize, f64), ModelError> {
        let m = self.closure.rows();
        if m == 0 {
            return Ok((0, 0.0));
        }
        // Joint coordinates map one to one onto velocities.
        let free: Vec<usize> =
            (1..tree.len()).filter(|&i| !given[tree.q_index(i)]).map(|i| tree.v_index(i)).collect();
        let offset = tree.nq() - tree.nv();
        let mut state = tree.new_state();
        let mut phi = DVector::zeros(m);
        let mut g = DMatrix::zeros(m, tree.nv());
        let mut last = f64::INFINITY;
        for iteration in 0..=ASSEMBLY_ITERATIONS {
            tree.update_positions(&mut state, q);
            self.closure.residual(tree, &state, phi.as_mut_slice());
            let worst = phi.amax();
            if worst <= self.tolerance {
                return Ok((iteration, worst));
            }
            // Stalled (no solution: the least-squares step stops
            // improving) or out of iterations.
            if free.is_empty()
                || iteration == ASSEMBLY_ITERATIONS
                || worst > 0.999 * last && iteration > 5
            {
                return Err(self.misses(tree, &phi, iteration));
            }
            last = worst;
            self.closure.jacobian(tree, &state, &mut g);
            let gf = g.select_columns(&free);
            let step = gf.svd(true, true).solve(&(-&phi), 1e-12).map_err(|e| ModelError::Loop {
                element: "initial".into(),
                problem: format!("the assembly's least-squares step failed: {e}"),
            })?;
            for (&c, dx) in free.iter().zip(step.iter()) {
                q[c + offset] += dx;
            }
        }
        unreachable!("the loop returns by its last iteration")
    }

    /// The rates not `given` that make `Φ_q v = 0` (least squares,
    /// minimum norm), the given ones kept.
    fn assemble_rates(&self, tree: &KinematicTree, q: &[f64], v: &mut [f64], given: &[bool]) {
        let m = self.closure.rows();
        let free: Vec<usize> = (0..tree.nv()).filter(|&c| !given[c]).collect();
        if m == 0 || free.is_empty() {
            return;
        }
        let mut state = tree.new_state();
        tree.update_positions(&mut state, q);
        let mut g = DMatrix::zeros(m, tree.nv());
        self.closure.jacobian(tree, &state, &mut g);
        let rest = -(&g * DVector::from_column_slice(v));
        if let Ok(dv) = g.select_columns(&free).svd(true, true).solve(&rest, 1e-12) {
            for (&c, x) in free.iter().zip(dv.iter()) {
                v[c] += x;
            }
        }
    }

    /// The one-line error of an assembly that does not close: the cut
    /// that misses most, the bodies on its loop, and by how much.
    fn misses(&self, tree: &KinematicTree, phi: &DVector<f64>, iterations: usize) -> ModelError {
        let worst = phi.iamax();
        let mut row = self.closure.held_rows();
        let topology = tree.topology();
        for (k, cut) in self.closure.cuts().iter().enumerate() {
            let n = self.closure.cut_rows(k);
            if worst < row + n {
                let points = self.closure.point_rows();
                let miss = match cut.kind {
                    CutKind::Distance { .. } => length(phi[row].abs()),
                    // The points meet; the axes do not.
                    _ if phi.rows(row, points).norm() <= self.tolerance => format!(
                        "{:.3} mrad in its axes",
                        phi.rows(row + points, n - points).amax() * 1e3
                    ),
                    _ => length(phi.rows(row, points).norm()),
                };
                let bodies = loop_bodies(tree, cut.a.body, cut.b.body);
                let names: Vec<&str> = bodies.iter().map(|&i| topology.body_name(i)).collect();
                return ModelError::Loop {
                    element: format!("constraint '{}'", escape(&self.cut_names[k])),
                    problem: format!(
                        "the loop through {} misses by {} after {iterations} Newton iterations",
                        names.join(", "),
                        miss
                    ),
                };
            }
            row += n;
        }
        ModelError::Loop {
            element: "initial".into(),
            problem: format!("the basebody's coordinates miss the origin by {:.3e}", phi.amax()),
        }
    }
}

/// What constraint `c` holds, as a cut on bodies `(a, b)` whose frames at
/// the reference configuration are `frames`; `gap` is `p_B − p_A` there.
fn cut_kind(
    c: &ConstraintDescription,
    space: Space,
    element: &str,
    frames: &[Placement],
    (a, b): (Option<usize>, Option<usize>),
    gap: Vector3<f64>,
) -> Result<CutKind, ModelError> {
    let problem = |problem: &str| ModelError::Loop {
        element: element.to_owned(),
        problem: problem.to_owned(),
    };
    if c.length.is_some() && c.kind != ConstraintKind::Distance {
        return Err(problem("length is for a distance constraint only"));
    }
    let axes_wanted = space == Space::Spatial
        && matches!(c.kind, ConstraintKind::Revolute | ConstraintKind::Universal);
    if !axes_wanted && (c.axis.is_some() || c.axis_b.is_some()) {
        return Err(problem(
            "axis and axis_b are for a revolute or universal constraint in a spatial model",
        ));
    }
    // An axis given at the reference configuration, in its body's frame.
    let axis = |field: &str, v: &Option<Vec<f64>>, body: Option<usize>| match v {
        None => {
            let kind = if c.kind == ConstraintKind::Universal { "universal" } else { "revolute" };
            Err(problem(&format!("a {kind} constraint in a spatial model needs {field}")))
        }
        Some(v) => {
            let global = crate::model::vector(space, element, field, v)?;
            if global.norm() == 0.0 || !global.norm().is_finite() {
                return Err(ModelError::field(
                    element,
                    field,
                    "a finite non-zero direction",
                    crate::model::format_vector(v),
                ));
            }
            let global = global.normalize();
            Ok(body.map_or(global, |i| frames[i].rotation.transpose() * global))
        }
    };
    Ok(match (c.kind, space) {
        (ConstraintKind::Spherical, _) | (ConstraintKind::Revolute, Space::Planar) => {
            CutKind::Coincident
        }
        (ConstraintKind::Universal, Space::Planar) => {
            return Err(problem(
                "a universal constraint needs a spatial model (in the plane a revolute joins two points)",
            ));
        }
        (ConstraintKind::Distance, _) => {
            let length = c.length.unwrap_or_else(|| gap.norm());
            if !(length.is_finite() && length > 0.0) {
                return Err(ModelError::field(
                    element,
                    "length",
                    "a positive finite number (the points' distance at the reference configuration when not given)",
                    length,
                ));
            }
            CutKind::Distance { length }
        }
        (ConstraintKind::Revolute, Space::Spatial) => {
            let axis_b = c.axis_b.as_ref().or(c.axis.as_ref()).cloned();
            CutKind::revolute(&axis("axis", &c.axis, a)?, &axis("axis", &axis_b, b)?)
        }
        (ConstraintKind::Universal, Space::Spatial) => CutKind::Universal {
            axis_a: axis("axis", &c.axis, a)?,
            axis_b: axis("axis_b", &c.axis_b, b)?,
        },
    })
}

/// The bodies of the loop a cut between bodies `a` and `b` closes (the
/// tree's path between them; the ground is not named).
fn loop_bodies(tree: &KinematicTree, a: Option<usize>, b: Option<usize>) -> Vec<usize> {
    let topology = tree.topology();
    let path = |x: Option<usize>| -> Vec<usize> {
        x.map(|i| topology.path_to_basebody(i).collect()).unwrap_or_default()
    };
    let (pa, pb) = (path(a), path(b));
    let mut bodies: Vec<usize> = pa.iter().copied().filter(|i| !pb.contains(i)).collect();
    // The common ancestor, then b's side down.
    if let Some(&common) = pa.iter().find(|i| pb.contains(i)) {
        bodies.push(common);
    }
    bodies.extend(pb.iter().rev().copied().filter(|i| !pa.contains(i)));
    bodies
}

/// A length for a message: mm below a metre.
fn length(x: f64) -> String {
    if x < 1.0 { format!("{:.3} mm", x * 1e3) } else { format!("{x:.4} m") }
}

fn finite(name: &str, value: f64) -> Result<(), ModelError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ModelError::Loop {
            element: "initial".into(),
            problem: format!("'{}' must be a finite number, got {value}", escape(name)),
        })
    }
}

impl Model {
    /// `Φ(q)`: every row of the loops' closure (a held basebody's, then
    /// each cut's, as [`Loops::row_names`]) at positions `q`.
    pub fn constraint_residual(&self, q: &[f64]) -> Vec<f64> {
        let tree = self.tree();
        let closure = self.loops().closure();
        let mut state = tree.new_state();
        tree.update_positions(&mut state, q);
        let mut phi = vec![0.0; closure.rows()];
        closure.residual(tree, &state, &mut phi);
        phi
    }

    /// `G = Φ_q` at positions `q` (rows as [`Loops::row_names`], columns
    /// the tree's velocities).
    pub fn constraint_jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        let tree = self.tree();
        let closure = self.loops().closure();
        let mut state = tree.new_state();
        tree.update_positions(&mut state, q);
        let mut g = DMatrix::zeros(closure.rows(), tree.nv());
        closure.jacobian(tree, &state, &mut g);
        g
    }

    /// The mobility at positions `q`: the tree's velocities minus the rank
    /// of `Φ_q`, and the rows that depend on others, by name.
    pub fn mobility(&self, q: &[f64]) -> Mobility {
        let m = self.loops().closure().rows();
        let nv = self.tree().nv();
        if m == 0 {
            return Mobility { tree: nv, rank: 0, dof: nv, redundant: Vec::new() };
        }
        let g = self.constraint_jacobian(q);
        let (rank, independent) = independent_rows(&g);
        let redundant = (0..m)
            .filter(|r| !independent.contains(r))
            .map(|r| self.loops().row_names[r].clone())
            .collect();
        Mobility { tree: nv, rank, dof: nv - rank, redundant }
    }
}

/// The rank of `g` and which of its rows span it, first come first
/// chosen: a Gram-Schmidt sweep of the rows in order (each row's part
/// orthogonal to the chosen ones, kept when it is above `1e-9` of the
/// largest row's norm). Rows left out are combinations of earlier ones.
fn independent_rows(g: &DMatrix<f64>) -> (usize, Vec<usize>) {
    let scale = (0..g.nrows()).map(|r| g.row(r).norm()).fold(0.0, f64::max);
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut chosen = Vec::new();
    for r in 0..g.nrows() {
        let mut x: DVector<f64> = g.row(r).transpose();
        // Twice, for orthogonality to round-off.
        for _ in 0..2 {
            for b in &basis {
                let c = b.dot(&x);
                x.axpy(-c, b, 1.0);
            }
        }
        let norm = x.norm();
        if norm > 1e-9 * scale.max(f64::MIN_POSITIVE) {
            basis.push(x / norm);
            chosen.push(r);
        }
    }
    (chosen.len(), chosen)
}
