//! Eq. (14), written once for planar and spatial models over an
//! [`Algebra`]: `Tᵀ M T` and `Tᵀ (f − M Ṫ q̇) + τ` assembled dense (the
//! paper's way) or body by body into the tree-sparse form of
//! [`RootBlock`], and solved.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use vehsim_linalg::SpdSolver;
use vehsim_model::{AppliedForces, DynamicsError, Model};

use crate::Solver;
use crate::root_block::RootBlock;

/// What differs between a planar model (`B = 3` rows per body, `(x, y, θ)`
/// in global axes, a basebody of `N = 3` velocities) and a spatial one
/// (`B = 6` rows per body in the basebody's axes, `N = 6`): the
/// kinematics, the bodies' mass blocks `M_i`, the columns of `T`, and how
/// the basebody's acceleration comes back to the model's coordinates.
pub(crate) trait Algebra<const B: usize, const N: usize>: Sized {
    /// What [`base_product`](Self::base_product) needs of body `i` (its
    /// mass centre from the basebody's origin).
    type Base: Copy;

    /// The kinematics at `(q, v)` and the model's applied forces into
    /// `applied`; then `g_i = f_i − M_i (Ṫ q̇)_i` of every body (the
    /// gyroscopic moment in `f_i` in 3-D) into `g`.
    fn prepare(
        &mut self,
        model: &Model,
        q: &[f64],
        v: &[f64],
        applied: &mut AppliedForces,
        g: &mut [SVector<f64, B>],
    );

    /// `M_i x`.
    fn mass(&self, model: &Model, i: usize, x: &SVector<f64, B>) -> SVector<f64, B>;

    /// The dense `T` (`B` rows per body).
    fn transform(&self, model: &Model, t: &mut DMatrix<f64>);

    /// Body `i`'s base terms at the last [`prepare`](Self::prepare).
    fn base(&self, i: usize) -> Self::Base;

    /// `T_{i,B}ᵀ y`: a force `y` on body `i` as a force on the basebody's
    /// velocities.
    fn base_product(base: &Self::Base, y: &SVector<f64, B>) -> SVector<f64, N>;

    /// Adds `T_{i,B}ᵀ M_i T_{i,B}` (body `i`'s rigid inertia about the
    /// basebody's origin) to `root`.
    fn add_base_inertia(
        &self,
        model: &Model,
        i: usize,
        base: &Self::Base,
        root: &mut SMatrix<f64, N, N>,
    );

    /// The column of `T` of joint `j` (body `j`'s) in row block `i`.
    fn joint_column(&self, model: &Model, i: usize, j: usize) -> SVector<f64, B>;

    /// The basebody's accelerations, solved in the algebra's coordinates,
    /// turned into the model's.
    fn finish(&self, model: &Model, qdd: &mut [f64]);

    /// A generalized force in the model's coordinates turned into the
    /// algebra's: the transpose of [`finish`](Self::finish)'s map.
    fn start(&self, model: &Model, f: &mut [f64]);

    /// The mass matrix in the model's coordinates from the one in the
    /// algebra's.
    fn model_mass_matrix(&self, model: &Model, m: DMatrix<f64>) -> DMatrix<f64>;
}

/// How Eq. (14) is assembled and solved, with its buffers.
#[derive(Debug, Clone)]
enum Solve<const B: usize, const N: usize> {
    /// The paper's: dense `T`, `M T`, `Tᵀ (M T)`, one dense Cholesky.
    Dense {
        transform: DMatrix<f64>,
        mass_transform: DMatrix<f64>,
        g: DVector<f64>,
        solver: SpdSolver,
    },
    /// Only the non-zero blocks of `T` (the path matrix's pattern),
    /// accumulated body by body into the tree-sparse `Tᵀ M T` with the
    /// basebody's block dense ([`RootBlock`]), factored without fill.
    Structured {
        matrix: Box<RootBlock<N>>,
        /// Each body's joints on its path to the basebody (body `j` for
        /// joint `j - 1`), itself first.
        path: Vec<Vec<usize>>,
        columns: Vec<SVector<f64, B>>,
        root_rhs: SVector<f64, N>,
    },
}

/// The velocity transformation of a model in one dimension, with every
/// buffer of Eq. (14) allocated once.
#[derive(Debug, Clone)]
pub(crate) struct Engine<A: Algebra<B, N>, const B: usize, const N: usize> {
    algebra: A,
    pub(crate) applied: AppliedForces,
    /// `g_i = f_i − M_i (Ṫ q̇)_i` per body.
    g: Vec<SVector<f64, B>>,
    solve: Solve<B, N>,
    /// `Tᵀ M T` (column-major), factored in place by the dense solve.
    mass_matrix: DMatrix<f64>,
    /// The right-hand side, then `q̈`.
    rhs: DVector<f64>,
}

impl<A: Algebra<B, N>, const B: usize, const N: usize> Engine<A, B, N> {
    /// The engine of `model` with `solver`; the structured solve needs the
    /// basebody's velocities to be the algebra's `N` (else dense).
    pub(crate) fn new(model: &Model, algebra: A, solver: Solver) -> Self {
        let tree = model.tree();
        let (n, nv) = (tree.len(), tree.nv());
        let solver = if tree.basebody().nv() == N { solver } else { Solver::Dense };
        let solve = match solver {
            Solver::Dense => Solve::Dense {
                transform: DMatrix::zeros(B * n, nv),
                mass_transform: DMatrix::zeros(B * n, nv),
                g: DVector::zeros(B * n),
                solver: SpdSolver::new(nv),
            },
            Solver::Structured => {
                // The joints' tree: joint k - 1 of body k under its parent
                // body's joint.
                let topology = tree.topology();
                let joint_parent: Vec<Option<usize>> = (1..n)
                    .map(|i| match topology.parent(i).unwrap_or(0) {
                        0 => None,
                        p => Some(p - 1),
                    })
                    .collect();
                let path: Vec<Vec<usize>> = (0..n)
                    .map(|i| topology.path_to_basebody(i).filter(|&j| j != 0).collect())
                    .collect();
                let longest = path.iter().map(Vec::len).max().unwrap_or(0);
                Solve::Structured {
                    matrix: Box::new(RootBlock::new(&joint_parent)),
                    path,
                    columns: vec![SVector::zeros(); longest],
                    root_rhs: SVector::zeros(),
                }
            }
        };
        Self {
            algebra,
            applied: model.new_applied_forces(),
            g: vec![SVector::zeros(); n],
            solve,
            mass_matrix: DMatrix::zeros(nv, nv),
            rhs: DVector::zeros(nv),
        }
    }

    /// Evaluates the kinematics, forces and both sides of Eq. (14).
    fn assemble(&mut self, model: &Model, q: &[f64], v: &[f64]) {
        self.algebra.prepare(model, q, v, &mut self.applied, &mut self.g);
        let nv = self.rhs.len();
        match &mut self.solve {
            Solve::Dense { transform, mass_transform, g, .. } => {
                self.algebra.transform(model, transform);
                for (i, gi) in self.g.iter().enumerate() {
                    let rows = B * i;
                    for c in 0..nv {
                        let column = transform.fixed_view::<B, 1>(rows, c).into_owned();
                        mass_transform
                            .fixed_view_mut::<B, 1>(rows, c)
                            .copy_from(&self.algebra.mass(model, i, &column));
                    }
                    g.fixed_rows_mut::<B>(rows).copy_from(gi);
                }
                transform.tr_mul_to(mass_transform, &mut self.mass_matrix);
                self.rhs.gemv_tr(1.0, transform, g, 0.0);
            }
            Solve::Structured { matrix, path, columns, root_rhs } => {
                // Body by body (the composite form of Tᵀ M T): its rigid
                // inertia about the basebody's origin into the root block,
                // `M` times each of its joint columns into that joint's
                // coupling, and the joint columns' products into the joint
                // block; `Tᵀ g` likewise.
                matrix.clear();
                root_rhs.fill(0.0);
                self.rhs.fill(0.0);
                for (i, gi) in self.g.iter().enumerate() {
                    let base = self.algebra.base(i);
                    self.algebra.add_base_inertia(model, i, &base, &mut matrix.root);
                    *root_rhs += A::base_product(&base, gi);
                    let joints = &path[i];
                    for (col, &j) in columns.iter_mut().zip(joints) {
                        *col = self.algebra.joint_column(model, i, j);
                    }
                    for (a, &ja) in joints.iter().enumerate() {
                        let ca = &columns[a];
                        let mca = self.algebra.mass(model, i, ca);
                        matrix.coupling[ja - 1] += A::base_product(&base, &mca);
                        self.rhs[N + ja - 1] += ca.dot(gi);
                        // With itself and the joints nearer the basebody
                        // (its ancestors, in the order `RootBlock` keeps).
                        let entries = &mut matrix.entries[ja - 1];
                        for (b, cb) in columns[a..joints.len()].iter().enumerate() {
                            entries[b] += mca.dot(cb);
                        }
                    }
                }
            }
        }
        let nvb = model.tree().basebody().nv();
        for (k, tau) in self.applied.joints.iter().enumerate() {
            self.rhs[nvb + k] += tau;
        }
    }

    /// Forward dynamics by Eq. (14): `q̈` at `(q, q̇)` into `qdd`.
    ///
    /// # Errors
    /// When `Tᵀ M T` is singular.
    pub(crate) fn forward_dynamics(
        &mut self,
        model: &Model,
        q: &[f64],
        v: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        self.assemble(model, q, v);
        let singular = DynamicsError::Singular { matrix: "generalized mass matrix TᵀMT" };
        match &mut self.solve {
            Solve::Dense { solver, .. } => solver
                .solve_in_place(self.mass_matrix.as_mut_slice(), self.rhs.as_mut_slice())
                .map_err(|_| singular)?,
            Solve::Structured { matrix, root_rhs, .. } => {
                if !matrix.factor() {
                    std::hint::cold_path();
                    return Err(singular);
                }
                let (root, joints) = self.rhs.as_mut_slice().split_at_mut(N);
                matrix.solve(root_rhs, joints);
                root.copy_from_slice(root_rhs.as_slice());
            }
        }
        qdd.copy_from_slice(self.rhs.as_slice());
        self.algebra.finish(model, qdd);
        Ok(())
    }

    /// `x ← M⁻¹ x` in the model's coordinates with the `Tᵀ M T` that the
    /// last [`forward_dynamics`](Self::forward_dynamics) factored (the loop
    /// closures' extra solves).
    ///
    /// # Errors
    /// When the solution is not finite.
    pub(crate) fn solve_factored(
        &mut self,
        model: &Model,
        x: &mut [f64],
    ) -> Result<(), DynamicsError> {
        self.algebra.start(model, x);
        match &mut self.solve {
            Solve::Dense { solver, .. } => {
                solver.solve_factored(self.mass_matrix.as_slice(), x).map_err(|_| {
                    DynamicsError::Singular { matrix: "generalized mass matrix TᵀMT" }
                })?
            }
            Solve::Structured { matrix, .. } => {
                let (root, joints) = x.split_at_mut(N);
                let mut base = SVector::<f64, N>::from_column_slice(root);
                matrix.solve(&mut base, joints);
                root.copy_from_slice(base.as_slice());
            }
        }
        self.algebra.finish(model, x);
        Ok(())
    }

    /// The full symmetric `Tᵀ M T` at `q` in the model's coordinates.
    pub(crate) fn mass_matrix(&mut self, model: &Model, q: &[f64]) -> DMatrix<f64> {
        let zero = vec![0.0; model.dof()];
        self.assemble(model, q, &zero);
        let m = match &self.solve {
            Solve::Dense { .. } => self.mass_matrix.clone(),
            Solve::Structured { matrix, .. } => matrix.to_dense(),
        };
        self.algebra.model_mass_matrix(model, m)
    }
}
