//! A chart of a model's constraint manifold: which coordinates are
//! independent near a configuration, and the dependent ones solved from
//! them (the analyses of a model with loops: its static equilibrium, its
//! modes, are written in the independent coordinates).
//!
//! With tree velocities `v` split into independent `v_I` and dependent
//! `v_D` joints, the closure `Φ(q) = 0` and its rates `G v = 0`
//! (`G = Φ_q`) give
//!
//! ```text
//! v = R v_I,    R = [1; −G_D⁺ G_I]    (the velocity transformation onto the manifold)
//! ```
//!
//! so the generalized force on an independent coordinate is `Rᵀ Q` (virtual
//! work), and the dependent positions follow from the independent ones by
//! Newton's method on `Φ`. `G_D` has full column rank; redundant rows make
//! it tall, and the least-squares solutions are exact on a consistent
//! closure.

use nalgebra::DMatrix;
use vehsim_topology::escape;

use crate::Model;
use crate::error::ModelError;

/// Independent and dependent coordinates of a model near a configuration
/// ([`Model::chart`]). Velocities are indexed as in [`Model::dof_names`].
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// The coordinates the chart is written in: a free basebody's
    /// velocities, then the independent joints'.
    independent: Vec<usize>,
    /// The joints solved from the others.
    dependent: Vec<usize>,
    /// A basebody fixed to the ground: its coordinates are neither.
    held: usize,
    /// Which positions an assembly keeps (all but the dependent joints').
    given_q: Vec<bool>,
}

impl Model {
    /// The chart of the constraint manifold at positions `q`: the
    /// degrees of freedom as independent coordinates. A tree with a free
    /// basebody is its own chart (every coordinate independent). A fixed
    /// basebody's coordinates are held. Of the joints, each is independent
    /// when the joints after it and the dependent ones before it still span
    /// `G`'s joint columns ("the first joint whose coordinate the others do
    /// not determine", in body order, as for a kinematic superelement):
    /// Andrews' mechanism is charted by its crank `beta`.
    ///
    /// # Errors
    /// [`ModelError::Loop`] when a moving basebody's motion is constrained
    /// (a loop closed to the ground under it: the joints cannot absorb it).
    pub fn chart(&self, q: &[f64]) -> Result<Chart, ModelError> {
        let tree = self.tree();
        let closure = self.loops().closure();
        let (nv, nvb) = (tree.nv(), tree.basebody().nv());
        let held = if closure.held_rows() > 0 { nvb } else { 0 };
        let joints: Vec<usize> = (nvb..nv).collect();
        let (independent, dependent) = if closure.cuts().is_empty() {
            ((held..nv).collect(), Vec::new())
        } else {
            let g = self.constraint_jacobian(q);
            let joint_columns = partition_columns(&g, &joints);
            if held == 0 && numerical_rank(&g) > joint_columns.rank {
                return Err(ModelError::Loop {
                    element: format!("body '{}'", escape(tree.topology().body_name(0))),
                    problem: "the loops constrain the moving basebody itself (a loop closed to \
                              the ground): its coordinates have no chart"
                        .into(),
                });
            }
            let mut independent: Vec<usize> = (0..nvb).filter(|_| held == 0).collect();
            independent.extend(joint_columns.free);
            (independent, joint_columns.determined)
        };
        let offset = tree.nq() - nv;
        let mut given_q = vec![true; tree.nq()];
        for &d in &dependent {
            given_q[d + offset] = false;
        }
        Ok(Chart { independent, dependent, held, given_q })
    }
}

impl Chart {
    /// The velocities the chart is written in, one per degree of freedom.
    pub fn independent(&self) -> &[usize] {
        &self.independent
    }

    /// The joints' velocities solved from the others.
    pub fn dependent(&self) -> &[usize] {
        &self.dependent
    }

    /// The degrees of freedom.
    pub fn dof(&self) -> usize {
        self.independent.len()
    }

    /// The fixed basebody's velocities (zero when it moves).
    pub fn held(&self) -> usize {
        self.held
    }

    /// Solves the dependent positions of `q` from the others (Newton's
    /// method on `Φ`, started from `q`'s own values); returns `max |Φ|`.
    ///
    /// # Errors
    /// [`ModelError::Loop`] naming the loop that does not close, and by
    /// how much.
    pub fn place(&self, model: &Model, q: &mut [f64]) -> Result<f64, ModelError> {
        if self.dependent.is_empty() {
            return Ok(0.0);
        }
        model.loops().assemble(model.tree(), q, &self.given_q).map(|(_, residual)| residual)
    }

    /// The dependent velocities of `v` from the others at positions `q`:
    /// `v_D = −G_D⁺ G_I v_I`.
    pub fn complete(&self, model: &Model, q: &[f64], v: &mut [f64]) {
        let mut column = DMatrix::from_column_slice(v.len(), 1, v);
        self.complete_columns(model, q, &mut column);
        v.copy_from_slice(column.as_slice());
    }

    /// [`complete`](Self::complete) for each column of `w` (`n_v × k`), one
    /// factorization of `G_D` for all.
    pub fn complete_columns(&self, model: &Model, q: &[f64], w: &mut DMatrix<f64>) {
        if self.dependent.is_empty() {
            return;
        }
        let g = model.constraint_jacobian(q);
        for &d in &self.dependent {
            w.row_mut(d).fill(0.0);
        }
        let rest = -(&g * &*w);
        let svd = g.select_columns(&self.dependent).svd(true, true);
        // G_D has full column rank on the chart: the solve cannot fail.
        if let Ok(x) = svd.solve(&rest, 1e-12) {
            for (k, &d) in self.dependent.iter().enumerate() {
                w.row_mut(d).copy_from(&x.row(k));
            }
        }
    }

    /// `R` at positions `q` (`n_v × dof`): column `k` the tree velocities of
    /// a unit rate of independent coordinate `k`.
    pub fn tangent(&self, model: &Model, q: &[f64]) -> DMatrix<f64> {
        let mut r = DMatrix::zeros(model.tree().nv(), self.dof());
        for (k, &c) in self.independent.iter().enumerate() {
            r[(c, k)] = 1.0;
        }
        self.complete_columns(model, q, &mut r);
        r
    }
}

/// Columns of a constraint Jacobian split into those free to move (the
/// independent coordinates) and those the others determine
/// ([`partition_columns`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColumnPartition {
    /// The free columns, in the order given.
    pub free: Vec<usize>,
    /// The determined columns, in the order given: linearly independent,
    /// as many as the rank.
    pub determined: Vec<usize>,
    /// The numerical rank of the columns.
    pub rank: usize,
}

/// `columns` of `g` split in order: a column is free when the columns
/// after it and the determined ones before it still span the rank ("the
/// first joint whose coordinate the others do not determine", again and
/// again), determined otherwise. Each determined column adds rank, so they
/// are independent and as many as the rank; the free ones are the
/// degrees of freedom. Ranks by [`numerical_rank`].
pub fn partition_columns(g: &DMatrix<f64>, columns: &[usize]) -> ColumnPartition {
    let rank_of = |c: &[usize]| numerical_rank(&g.select_columns(c));
    let r = rank_of(columns);
    let (mut free, mut determined) = (Vec::new(), Vec::new());
    for (k, &j) in columns.iter().enumerate() {
        let mut others = determined.clone();
        others.extend_from_slice(&columns[k + 1..]);
        if rank_of(&others) == r {
            free.push(j);
        } else {
            determined.push(j);
        }
    }
    ColumnPartition { free, determined, rank: r }
}

/// The numerical rank of `m`: singular values above `1e-9` of the largest
/// (or of 1, for a matrix of small entries).
pub fn numerical_rank(m: &DMatrix<f64>) -> usize {
    if m.ncols() == 0 || m.nrows() == 0 {
        return 0;
    }
    let sv = m.singular_values();
    let largest = sv.iter().fold(1.0f64, |a, x| a.max(*x));
    sv.iter().filter(|&&x| x > 1e-9 * largest).count()
}
