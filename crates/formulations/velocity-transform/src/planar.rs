//! Eq. (14) for planar models, on the planar kinematics: dense as in the
//! paper, or exploiting the structure of `T`.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use vehsim_kinematics::planar::{PlanarBody, PlanarTree};
use vehsim_linalg::{BranchFactor, SpdSolver};
use vehsim_model::{AppliedForces, DynamicsError, Model, PlanarBodies};

use crate::Solver;

/// The planar workspace.
#[derive(Debug, Clone)]
pub(crate) struct PlanarVt {
    tree: PlanarTree,
    state: Vec<PlanarBody>,
    reference: Vec<Matrix3<f64>>,
    /// Each body's moment of inertia about its mass centre, about Z.
    inertia_z: Vec<f64>,
    /// `Ṫ q̇` per body, then `g_i = f_i − M_i (Ṫ q̇)_i`.
    cartesian: Vec<Vector3<f64>>,
    pub(crate) applied: AppliedForces,
    solve: PlanarSolve,
    /// `Tᵀ M T` (column-major), factored in place.
    pub(crate) mass_matrix: DMatrix<f64>,
    /// The right-hand side, then `q̈`.
    pub(crate) rhs: DVector<f64>,
}

#[derive(Debug, Clone)]
enum PlanarSolve {
    /// The paper's: dense `T`, `M T`, `Tᵀ (M T)`, one dense Cholesky.
    Dense {
        transform: DMatrix<f64>,
        mass_transform: DMatrix<f64>,
        g: DVector<f64>,
        solver: SpdSolver,
    },
    /// Only the non-zero blocks of `T` (the path matrix's pattern),
    /// accumulated body by body into the tree-sparse `Tᵀ M T`, factored by
    /// `Lᵀ D L` without fill.
    Structured { factor: BranchFactor, path: Vec<Vec<usize>>, columns: Vec<Vector3<f64>> },
}

impl PlanarVt {
    pub(crate) fn new(model: &Model, tree: PlanarTree, solver: Solver) -> Self {
        let kt = model.tree();
        let (n, nv) = (kt.len(), kt.nv());
        let frames = kt.reference_frames();
        let solve = match solver {
            Solver::Dense => PlanarSolve::Dense {
                transform: DMatrix::zeros(3 * n, nv),
                mass_transform: DMatrix::zeros(3 * n, nv),
                g: DVector::zeros(3 * n),
                solver: SpdSolver::new(nv),
            },
            Solver::Structured => {
                // The coordinates' tree: x_B ← y_B ← θ_B ← the first joints,
                // each joint under its parent body's joint.
                let dof_parent: Vec<Option<usize>> = (0..nv)
                    .map(|d| match d {
                        0 => None,
                        1 | 2 => Some(d - 1),
                        _ => {
                            let p = tree.parent(d - 2);
                            Some(if p == 0 { 2 } else { 2 + p })
                        }
                    })
                    .collect();
                // Each body's coordinates on its path, ascending: the
                // basebody's three, then the joints from the basebody out.
                let topology = kt.topology();
                let path = (0..n)
                    .map(|i| {
                        let mut dofs: Vec<usize> = topology
                            .path_to_basebody(i)
                            .filter(|&j| j != 0)
                            .map(|j| 2 + j)
                            .collect();
                        dofs.extend([2, 1, 0]);
                        dofs.reverse();
                        dofs
                    })
                    .collect::<Vec<_>>();
                let longest = path.iter().map(Vec::len).max().unwrap_or(3);
                PlanarSolve::Structured {
                    factor: BranchFactor::new(&dof_parent),
                    path,
                    columns: vec![Vector3::zeros(); longest],
                }
            }
        };
        Self {
            state: vec![PlanarBody::default(); n],
            reference: frames.iter().map(|f| f.rotation).collect(),
            inertia_z: model
                .bodies()
                .iter()
                .zip(&frames)
                .map(|(b, f)| b.moment_about_z(&f.rotation))
                .collect(),
            cartesian: vec![Vector3::zeros(); n],
            applied: model.new_applied_forces(),
            solve,
            mass_matrix: DMatrix::zeros(nv, nv),
            rhs: DVector::zeros(nv),
            tree,
        }
    }

    /// Kinematics, forces and `g_i = f_i − M_i (Ṫ q̇)_i` per body.
    fn prepare(&mut self, model: &Model, q: &[f64], v: &[f64]) {
        self.tree.update(&mut self.state, q, v);
        let motions = PlanarBodies { state: &self.state, reference: &self.reference };
        model.applied_forces(&motions, &q[3..], &v[3..], &mut self.applied);
        self.tree.velocity_product_accelerations(&self.state, &mut self.cartesian);
        for (i, (g, body)) in self.cartesian.iter_mut().zip(model.bodies()).enumerate() {
            let w = &self.applied.bodies[i];
            *g = Vector3::new(
                w.force.x - body.mass * g.x,
                w.force.y - body.mass * g.y,
                w.moment.z - self.inertia_z[i] * g.z,
            );
        }
    }

    /// Assembles both sides of Eq. (14) (the matrix's lower triangle, at
    /// least, for the structured solve).
    pub(crate) fn assemble(&mut self, model: &Model, q: &[f64], v: &[f64]) {
        self.prepare(model, q, v);
        let nv = self.rhs.len();
        match &mut self.solve {
            PlanarSolve::Dense { transform, mass_transform, g, .. } => {
                self.tree.velocity_transform(&self.state, transform);
                for (i, body) in model.bodies().iter().enumerate() {
                    let m = [body.mass, body.mass, self.inertia_z[i]];
                    for (r, mr) in m.iter().enumerate() {
                        let row = 3 * i + r;
                        for c in 0..nv {
                            mass_transform[(row, c)] = mr * transform[(row, c)];
                        }
                        g[row] = self.cartesian[i][r];
                    }
                }
                transform.tr_mul_to(mass_transform, &mut self.mass_matrix);
                self.rhs.gemv_tr(1.0, transform, g, 0.0);
            }
            PlanarSolve::Structured { path, columns, .. } => {
                let h = self.mass_matrix.as_mut_slice();
                h.fill(0.0);
                self.rhs.fill(0.0);
                for (i, body) in model.bodies().iter().enumerate() {
                    let dofs = &path[i];
                    // The non-zero columns of T in row block i.
                    for (col, &d) in columns.iter_mut().zip(dofs) {
                        *col = if d < 3 {
                            self.tree.base_column(&self.state, i, d)
                        } else {
                            self.tree.joint_column(&self.state, i, d - 2)
                        };
                    }
                    let (m, j) = (body.mass, self.inertia_z[i]);
                    let g = self.cartesian[i];
                    for (a, &da) in dofs.iter().enumerate() {
                        let ca = columns[a];
                        self.rhs[da] += ca.dot(&g);
                        let mca = Vector3::new(m * ca.x, m * ca.y, j * ca.z);
                        // Row da, columns db <= da (both on the path: ancestors).
                        for (cb, &db) in columns[..=a].iter().zip(dofs) {
                            h[db * nv + da] += mca.dot(cb);
                        }
                    }
                }
            }
        }
        for (k, tau) in self.applied.joints.iter().enumerate() {
            self.rhs[3 + k] += tau;
        }
    }

    /// Solves Eq. (14) in place.
    pub(crate) fn solve(&mut self) -> Result<(), DynamicsError> {
        let singular = DynamicsError::Singular { matrix: "generalized mass matrix TᵀMT" };
        match &mut self.solve {
            PlanarSolve::Dense { solver, .. } => solver
                .solve_in_place(self.mass_matrix.as_mut_slice(), self.rhs.as_mut_slice())
                .map_err(|_| singular),
            PlanarSolve::Structured { factor, .. } => {
                factor.factor(self.mass_matrix.as_mut_slice()).map_err(|_| singular)?;
                factor.solve(self.mass_matrix.as_slice(), self.rhs.as_mut_slice());
                Ok(())
            }
        }
    }

    /// The full symmetric `Tᵀ M T` after [`assemble`](Self::assemble)
    /// (mirrors the structured lower triangle).
    pub(crate) fn symmetric_mass_matrix(&self) -> DMatrix<f64> {
        let mut m = self.mass_matrix.clone();
        if matches!(self.solve, PlanarSolve::Structured { .. }) {
            for c in 0..m.ncols() {
                for r in 0..c {
                    m[(r, c)] = m[(c, r)];
                }
            }
        }
        m
    }
}
