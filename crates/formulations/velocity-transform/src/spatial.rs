//! Eq. (14) for any tree, in 3-D: the velocity transformation of models
//! the planar special case does not cover (spatial basebody or joint
//! axes), in the basebody's axes (six rows per body).
//!
//! With every vector in the basebody's axes the unknowns are its
//! acceleration there, `a'_B = W_Bᵀ r̈_B` (or the global `ẍ, ÿ` of a
//! planar basebody, turned), `ω̇` and the joints' `q̈`; `T`'s columns of
//! bodies that turn with the basebody are then constant but for their
//! offsets, and the chassis' orientation enters through gravity and the
//! tires only. `r̈_B = W_B a'_B` turns the answer back.

use std::ops::{AddAssign, SubAssign};

use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};
use vehsim_kinematics::{
    Basebody, BasebodyFrame, BodyAcceleration, CartesianLayout, JointKind, KinematicState,
};
use vehsim_linalg::SpdSolver;
use vehsim_model::{AppliedForces, BasebodyAxes, DynamicsError, Model};

use crate::Solver;
use crate::root_block::RootBlock;

const LAYOUT: CartesianLayout = CartesianLayout::Spatial;

/// The 3-D workspace: every buffer of Eq. (14) allocated once.
#[derive(Debug, Clone)]
pub(crate) struct SpatialVt {
    /// Positions and velocities relative to the basebody.
    scratch: Vec<f64>,
    kinematics: KinematicState,
    accelerations: Vec<BodyAcceleration>,
    pub(crate) applied: AppliedForces,
    /// `Ṫ q̇`, six rows per body.
    velocity_product: Vec<f64>,
    /// Each body's inertia tensor about its mass centre in the basebody's
    /// axes where it is constant (it turns with the basebody), and at the
    /// last evaluation.
    fixed: Vec<Option<Matrix3<f64>>>,
    inertia: Vec<Matrix3<f64>>,
    /// `g_i = f_i − M_i (Ṫ q̇)_i` (the gyroscopic moment in `f_i`): linear,
    /// angular per body.
    g: Vec<(Vector3<f64>, Vector3<f64>)>,
    solve: SpatialSolve,
    /// `Tᵀ M T` (column-major), factored in place.
    pub(crate) mass_matrix: DMatrix<f64>,
    /// The right-hand side, then `q̈` (the basebody's in its axes until
    /// [`solve`](Self::solve) turns it).
    pub(crate) rhs: DVector<f64>,
    frame: BasebodyFrame,
}

#[derive(Debug, Clone)]
enum SpatialSolve {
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
        matrix: Box<RootBlock>,
        /// Each body's joints on its path to the basebody (joint indices,
        /// body `j` for joint `j - 1`).
        path: Vec<Vec<usize>>,
        columns: Vec<(Vector3<f64>, Vector3<f64>)>,
        root_rhs: Vector6<f64>,
    },
}

impl SpatialVt {
    pub(crate) fn new(model: &Model, solver: Solver) -> Self {
        let tree = model.tree();
        let (n, nv) = (tree.len(), tree.nv());
        let rows = tree.cartesian_len(LAYOUT);
        let frames = tree.reference_frames();
        let parent = |i: usize| tree.topology().parent(i).unwrap_or(0);
        let mut turns_with_basebody = vec![true; n];
        for i in 1..n {
            turns_with_basebody[i] =
                turns_with_basebody[parent(i)] && tree.joint(i).kind == JointKind::Translational;
        }
        let fixed = (0..n)
            .map(|i| {
                let w = frames[i].rotation;
                turns_with_basebody[i].then(|| w * model.bodies()[i].inertia * w.transpose())
            })
            .collect();
        // A planar basebody carrying 3-D joints (built in Rust only) is
        // solved densely: the structured form's root block is the spatial
        // basebody's six velocities.
        let solver = if tree.basebody() == Basebody::Planar { Solver::Dense } else { solver };
        let solve = match solver {
            Solver::Dense => SpatialSolve::Dense {
                transform: DMatrix::zeros(rows, nv),
                mass_transform: DMatrix::zeros(rows, nv),
                g: DVector::zeros(rows),
                solver: SpdSolver::new(nv),
            },
            Solver::Structured => {
                // The joints' tree: joint k - 1 of body k under its parent
                // body's joint.
                let joint_parent: Vec<Option<usize>> = (1..n)
                    .map(|i| match parent(i) {
                        0 => None,
                        p => Some(p - 1),
                    })
                    .collect();
                let topology = tree.topology();
                let path: Vec<Vec<usize>> = (0..n)
                    .map(|i| topology.path_to_basebody(i).filter(|&j| j != 0).collect())
                    .collect();
                let longest = path.iter().map(Vec::len).max().unwrap_or(0);
                SpatialSolve::Structured {
                    matrix: Box::new(RootBlock::new(&joint_parent)),
                    path,
                    columns: vec![(Vector3::zeros(), Vector3::zeros()); longest],
                    root_rhs: Vector6::zeros(),
                }
            }
        };
        Self {
            scratch: vec![0.0; tree.nq() + nv],
            kinematics: tree.new_state(),
            accelerations: vec![BodyAcceleration::zero(); n],
            applied: model.new_applied_forces(),
            velocity_product: vec![0.0; rows],
            fixed,
            inertia: vec![Matrix3::zeros(); n],
            g: vec![(Vector3::zeros(), Vector3::zeros()); n],
            solve,
            mass_matrix: DMatrix::zeros(nv, nv),
            rhs: DVector::zeros(nv),
            frame: BasebodyFrame {
                rotation: Matrix3::identity(),
                origin: Vector3::zeros(),
                velocity: Vector3::zeros(),
                angular_velocity: Vector3::zeros(),
            },
        }
    }

    /// Evaluates the kinematics, forces and both sides of Eq. (14) (the
    /// matrix's lower triangle, at least, for the structured solve).
    pub(crate) fn assemble(&mut self, model: &Model, q: &[f64], v: &[f64]) {
        let tree = model.tree();
        let base = tree.basebody();
        let (nqb, nvb) = (base.nq(), base.nv());
        self.frame = tree.update_in_basebody_axes(&mut self.kinematics, q, v, &mut self.scratch);
        let motions = BasebodyAxes { state: &self.kinematics, frame: &self.frame };
        model.applied_forces(&motions, &q[nqb..], &v[nvb..], &mut self.applied);
        tree.velocity_product_acceleration(
            &self.kinematics,
            LAYOUT,
            &mut self.accelerations,
            &mut self.velocity_product,
        );
        let w = self.frame.rotation;
        for (i, body) in model.bodies().iter().enumerate() {
            let k = self.kinematics.body(i);
            let inertia = match &self.fixed[i] {
                Some(j) => *j,
                None => k.rotation * body.inertia * k.rotation.transpose(),
            };
            let f = self.applied.bodies[i].in_axes(&w);
            let b = &self.velocity_product[6 * i..6 * i + 6];
            let omega = k.angular_velocity;
            // f − M Ṫ q̇, with the gyroscopic moment −ω × Iω in f.
            self.g[i] = (
                f.force - Vector3::new(b[0], b[1], b[2]) * body.mass,
                f.moment
                    - omega.cross(&(inertia * omega))
                    - inertia * Vector3::new(b[3], b[4], b[5]),
            );
            self.inertia[i] = inertia;
        }
        let nv = self.rhs.len();
        match &mut self.solve {
            SpatialSolve::Dense { transform, mass_transform, g, .. } => {
                tree.velocity_transform(&self.kinematics, LAYOUT, transform);
                for (i, body) in model.bodies().iter().enumerate() {
                    let r0 = 6 * i;
                    for r in 0..3 {
                        for c in 0..nv {
                            mass_transform[(r0 + r, c)] = body.mass * transform[(r0 + r, c)];
                        }
                    }
                    let t_rot = transform.fixed_rows::<3>(r0 + 3).into_owned();
                    mass_transform
                        .fixed_rows_mut::<3>(r0 + 3)
                        .copy_from(&(self.inertia[i] * t_rot));
                    let (gl, ga) = self.g[i];
                    g.fixed_rows_mut::<3>(r0).copy_from(&gl);
                    g.fixed_rows_mut::<3>(r0 + 3).copy_from(&ga);
                }
                transform.tr_mul_to(mass_transform, &mut self.mass_matrix);
                self.rhs.gemv_tr(1.0, transform, g, 0.0);
            }
            SpatialSolve::Structured { matrix, path, columns, root_rhs } => {
                // Body by body (the composite form of Tᵀ M T): its rigid
                // inertia about the basebody's origin into the root block,
                // `M` times each of its joint columns into that joint's
                // coupling, and the joint columns' products into the joint
                // block; `Tᵀ g` likewise.
                matrix.clear();
                root_rhs.fill(0.0);
                self.rhs.fill(0.0);
                for (i, body) in model.bodies().iter().enumerate() {
                    let (m, inertia) = (body.mass, &self.inertia[i]);
                    let c = self.kinematics.body(i).mass_centre();
                    let cx = c.cross_matrix();
                    let mcx = cx * m;
                    let root = &mut matrix.root;
                    for k in 0..3 {
                        root[(k, k)] += m;
                    }
                    root.fixed_view_mut::<3, 3>(0, 3).sub_assign(&mcx);
                    root.fixed_view_mut::<3, 3>(3, 0).add_assign(&mcx);
                    root.fixed_view_mut::<3, 3>(3, 3).add_assign(&(inertia - mcx * cx));
                    let (gl, ga) = self.g[i];
                    let moment = ga + c.cross(&gl);
                    *root_rhs += Vector6::new(gl.x, gl.y, gl.z, moment.x, moment.y, moment.z);
                    let joints = &path[i];
                    for (col, &j) in columns.iter_mut().zip(joints) {
                        *col = tree.joint_column(&self.kinematics, i, j);
                    }
                    for (a, &ja) in joints.iter().enumerate() {
                        let (lin, ang) = columns[a];
                        let (ml, ia) = (lin * m, inertia * ang);
                        let moment = c.cross(&ml) + ia;
                        matrix.coupling[ja - 1] +=
                            Vector6::new(ml.x, ml.y, ml.z, moment.x, moment.y, moment.z);
                        self.rhs[nvb + ja - 1] += lin.dot(&gl) + ang.dot(&ga);
                        // With itself and the joints nearer the basebody
                        // (its ancestors, in the order `RootBlock` keeps).
                        let entries = &mut matrix.entries[ja - 1];
                        for (b, &(cl, ca)) in columns[a..joints.len()].iter().enumerate() {
                            entries[b] += ml.dot(&cl) + ia.dot(&ca);
                        }
                    }
                }
            }
        }
        for (k, tau) in self.applied.joints.iter().enumerate() {
            self.rhs[nvb + k] += tau;
        }
    }

    /// Solves `(Tᵀ M T) q̈ = rhs` in place and turns the basebody's
    /// acceleration into the model's coordinates.
    pub(crate) fn solve(&mut self, base: Basebody) -> Result<(), DynamicsError> {
        let singular = DynamicsError::Singular { matrix: "generalized mass matrix TᵀMT" };
        match &mut self.solve {
            SpatialSolve::Dense { solver, .. } => solver
                .solve_in_place(self.mass_matrix.as_mut_slice(), self.rhs.as_mut_slice())
                .map_err(|_| singular)?,
            SpatialSolve::Structured { matrix, root_rhs, .. } => {
                if !matrix.factor() {
                    return Err(singular);
                }
                let (_, joints) = self.rhs.as_mut_slice().split_at_mut(6);
                matrix.solve(root_rhs, joints);
                self.rhs.as_mut_slice()[..6].copy_from_slice(root_rhs.as_slice());
            }
        }
        let w = self.frame.rotation;
        let x = &mut self.rhs;
        let linear = match base {
            Basebody::Spatial => Vector3::new(x[0], x[1], x[2]),
            Basebody::Planar => Vector3::new(x[0], x[1], 0.0),
        };
        let global = w * linear;
        x[0] = global.x;
        x[1] = global.y;
        if base == Basebody::Spatial {
            x[2] = global.z;
        }
        Ok(())
    }

    /// The full symmetric `Tᵀ M T` in the model's coordinates after
    /// [`assemble`](Self::assemble) (before the solve): the basebody's
    /// linear rows and columns turned from its axes to global ones.
    pub(crate) fn model_mass_matrix(&self, base: Basebody) -> DMatrix<f64> {
        let mut m = self.mass_matrix.clone();
        if let SpatialSolve::Structured { matrix, path, .. } = &self.solve {
            m.fill(0.0);
            m.view_mut((0, 0), (6, 6)).copy_from(&matrix.root);
            for (k, (c, e)) in matrix.coupling.iter().zip(&matrix.entries).enumerate() {
                for r in 0..6 {
                    (m[(6 + k, r)], m[(r, 6 + k)]) = (c[r], c[r]);
                }
                let body = k + 1;
                for (b, &j) in path[body].iter().enumerate() {
                    (m[(6 + k, 5 + j)], m[(5 + j, 6 + k)]) = (e[b], e[b]);
                }
            }
        }
        // Model velocities to the basebody's axes: P = diag(Wᵀ, 1).
        let n = m.ncols();
        let lin = match base {
            Basebody::Spatial => 3,
            Basebody::Planar => 2,
        };
        let mut p = DMatrix::identity(n, n);
        let w = self.frame.rotation;
        for r in 0..lin {
            for c in 0..lin {
                p[(r, c)] = w[(c, r)];
            }
        }
        p.transpose() * m * p
    }
}
