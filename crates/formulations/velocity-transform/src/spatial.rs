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

use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3, Vector6};
use vehsim_kinematics::{
    Basebody, BasebodyFrame, BodyAcceleration, CartesianLayout, JointKind, KinematicState,
};
use vehsim_model::{AppliedForces, BasebodyAxes, Model};

use crate::engine::Algebra;

const LAYOUT: CartesianLayout = CartesianLayout::Spatial;

/// The 3-D kinematics in the basebody's axes and the bodies' constants.
#[derive(Debug, Clone)]
pub(crate) struct SpatialAlgebra {
    /// Positions and velocities relative to the basebody.
    scratch: Vec<f64>,
    kinematics: KinematicState,
    accelerations: Vec<BodyAcceleration>,
    /// `Ṫ q̇`, six rows per body.
    velocity_product: Vec<f64>,
    /// Each body's inertia tensor about its mass centre in the basebody's
    /// axes where it is constant (it turns with the basebody), and at the
    /// last evaluation.
    fixed: Vec<Option<Matrix3<f64>>>,
    inertia: Vec<Matrix3<f64>>,
    frame: BasebodyFrame,
}

impl SpatialAlgebra {
    /// The basebody's linear entries of `x` turned by `W_B` (global from
    /// its axes), or by `W_Bᵀ` when `inverse`.
    #[inline]
    fn turn_basebody(&self, model: &Model, x: &mut [f64], inverse: bool) {
        let base = model.tree().basebody();
        let linear = match base {
            Basebody::Spatial => Vector3::new(x[0], x[1], x[2]),
            Basebody::Planar => Vector3::new(x[0], x[1], 0.0),
        };
        let turned = if inverse {
            self.frame.rotation.tr_mul(&linear)
        } else {
            self.frame.rotation * linear
        };
        x[0] = turned.x;
        x[1] = turned.y;
        if base == Basebody::Spatial {
            x[2] = turned.z;
        }
    }

    pub(crate) fn new(model: &Model) -> Self {
        let tree = model.tree();
        let n = tree.len();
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
        Self {
            scratch: vec![0.0; tree.nq() + tree.nv()],
            kinematics: tree.new_state(),
            accelerations: vec![BodyAcceleration::zero(); n],
            velocity_product: vec![0.0; tree.cartesian_len(LAYOUT)],
            fixed,
            inertia: vec![Matrix3::zeros(); n],
            frame: BasebodyFrame {
                rotation: Matrix3::identity(),
                origin: Vector3::zeros(),
                velocity: Vector3::zeros(),
                angular_velocity: Vector3::zeros(),
            },
        }
    }
}

impl Algebra<6, 6> for SpatialAlgebra {
    /// The body's mass centre from the basebody's origin, basebody axes.
    type Base = Vector3<f64>;

    #[inline]
    fn prepare(
        &mut self,
        model: &Model,
        q: &[f64],
        v: &[f64],
        applied: &mut AppliedForces,
        g: &mut [Vector6<f64>],
    ) {
        let tree = model.tree();
        let base = tree.basebody();
        let (nqb, nvb) = (base.nq(), base.nv());
        self.frame = tree.update_in_basebody_axes(&mut self.kinematics, q, v, &mut self.scratch);
        let motions = BasebodyAxes { state: &self.kinematics, frame: &self.frame };
        model.applied_forces(&motions, &q[nqb..], &v[nvb..], applied);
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
            let f = applied.bodies[i].in_axes(&w);
            let b = &self.velocity_product[6 * i..6 * i + 6];
            let omega = k.angular_velocity;
            // f − M Ṫ q̇, with the gyroscopic moment −ω × Iω in f.
            let linear = f.force - Vector3::new(b[0], b[1], b[2]) * body.mass;
            let angular = f.moment
                - omega.cross(&(inertia * omega))
                - inertia * Vector3::new(b[3], b[4], b[5]);
            g[i] = Vector6::new(linear.x, linear.y, linear.z, angular.x, angular.y, angular.z);
            self.inertia[i] = inertia;
        }
    }

    /// `(m_i x_r, I_i x_ω)`.
    #[inline]
    fn mass(&self, model: &Model, i: usize, x: &Vector6<f64>) -> Vector6<f64> {
        let m = model.bodies()[i].mass;
        let a = self.inertia[i] * Vector3::new(x[3], x[4], x[5]);
        Vector6::new(x[0] * m, x[1] * m, x[2] * m, a.x, a.y, a.z)
    }

    fn transform(&self, model: &Model, t: &mut DMatrix<f64>) {
        model.tree().velocity_transform(&self.kinematics, LAYOUT, t);
    }

    #[inline]
    fn base(&self, i: usize) -> Vector3<f64> {
        self.kinematics.body(i).mass_centre()
    }

    /// `(y_r, c × y_r + y_ω)`.
    #[inline]
    fn base_product(c: &Vector3<f64>, y: &Vector6<f64>) -> Vector6<f64> {
        let linear = Vector3::new(y[0], y[1], y[2]);
        let moment = c.cross(&linear) + Vector3::new(y[3], y[4], y[5]);
        Vector6::new(y[0], y[1], y[2], moment.x, moment.y, moment.z)
    }

    /// `[m 1, -m c̃; m c̃, I - m c̃ c̃]`.
    #[inline]
    fn add_base_inertia(&self, model: &Model, i: usize, c: &Vector3<f64>, root: &mut Matrix6<f64>) {
        let m = model.bodies()[i].mass;
        let cx = c.cross_matrix();
        let mcx = cx * m;
        for k in 0..3 {
            root[(k, k)] += m;
        }
        root.fixed_view_mut::<3, 3>(0, 3).sub_assign(&mcx);
        root.fixed_view_mut::<3, 3>(3, 0).add_assign(&mcx);
        root.fixed_view_mut::<3, 3>(3, 3).add_assign(&(self.inertia[i] - mcx * cx));
    }

    #[inline]
    fn joint_column(&self, model: &Model, i: usize, j: usize) -> Vector6<f64> {
        let (l, a) = model.tree().joint_column(&self.kinematics, i, j);
        Vector6::new(l.x, l.y, l.z, a.x, a.y, a.z)
    }

    /// The basebody's acceleration in its axes (`a'_B`, or a planar
    /// basebody's `ẍ, ÿ` turned) to global: `r̈_B = W_B a'_B`.
    #[inline]
    fn finish(&self, model: &Model, x: &mut [f64]) {
        self.turn_basebody(model, x, false);
    }

    /// A global force on the basebody's origin in its axes: `W_Bᵀ f`.
    #[inline]
    fn start(&self, model: &Model, x: &mut [f64]) {
        self.turn_basebody(model, x, true);
    }

    /// The basebody's linear rows and columns turned from its axes to
    /// global ones: `Pᵀ M P`, `P = diag(Wᵀ, 1)`.
    fn model_mass_matrix(&self, model: &Model, m: DMatrix<f64>) -> DMatrix<f64> {
        let n = m.ncols();
        let lin = match model.tree().basebody() {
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
