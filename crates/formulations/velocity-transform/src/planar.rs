//! Eq. (14)'s planar algebra, on the planar kinematics: `(x, y, θ)` rows
//! per body in global axes, the basebody's `(x_B, y_B, θ_B)`.

use nalgebra::{DMatrix, Matrix3, Vector2, Vector3};
use vehsim_kinematics::planar::{PlanarBody, PlanarTree};
use vehsim_model::{AppliedForces, Model, PlanarBodies};

use crate::engine::Algebra;

/// The planar kinematics and the bodies' constants.
#[derive(Debug, Clone)]
pub(crate) struct PlanarAlgebra {
    tree: PlanarTree,
    state: Vec<PlanarBody>,
    reference: Vec<Matrix3<f64>>,
    /// Each body's moment of inertia about its mass centre, about Z.
    inertia_z: Vec<f64>,
}

impl PlanarAlgebra {
    pub(crate) fn new(model: &Model, tree: PlanarTree) -> Self {
        let frames = model.tree().reference_frames();
        Self {
            state: vec![PlanarBody::default(); tree.len()],
            reference: frames.iter().map(|f| f.rotation).collect(),
            inertia_z: model
                .bodies()
                .iter()
                .zip(&frames)
                .map(|(b, f)| b.moment_about_z(&f.rotation))
                .collect(),
            tree,
        }
    }
}

impl Algebra<3, 3> for PlanarAlgebra {
    /// The basebody's column of `θ_B` in the body's rows, `e_z × (c_i − r_B)`.
    type Base = Vector2<f64>;

    #[inline]
    fn prepare(
        &mut self,
        model: &Model,
        q: &[f64],
        v: &[f64],
        applied: &mut AppliedForces,
        g: &mut [Vector3<f64>],
    ) {
        self.tree.update(&mut self.state, q, v);
        let motions = PlanarBodies { state: &self.state, reference: &self.reference };
        model.applied_forces(&motions, &q[3..], &v[3..], applied);
        self.tree.velocity_product_accelerations(&self.state, g);
        for (i, (g, body)) in g.iter_mut().zip(model.bodies()).enumerate() {
            let w = &applied.bodies[i];
            *g = Vector3::new(
                w.force.x - body.mass * g.x,
                w.force.y - body.mass * g.y,
                w.moment.z - self.inertia_z[i] * g.z,
            );
        }
    }

    /// `diag(m_i, m_i, J_i) x`.
    #[inline]
    fn mass(&self, model: &Model, i: usize, x: &Vector3<f64>) -> Vector3<f64> {
        let m = model.bodies()[i].mass;
        Vector3::new(m * x.x, m * x.y, self.inertia_z[i] * x.z)
    }

    fn transform(&self, _model: &Model, t: &mut DMatrix<f64>) {
        self.tree.velocity_transform(&self.state, t);
    }

    #[inline]
    fn base(&self, i: usize) -> Vector2<f64> {
        let c = self.tree.base_column(&self.state, i, 2);
        Vector2::new(c.x, c.y)
    }

    /// `(y_x, y_y, (e_z × (c_i − r_B), 1) · y)`.
    #[inline]
    fn base_product(arm: &Vector2<f64>, y: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(y.x, y.y, Vector3::new(arm.x, arm.y, 1.0).dot(y))
    }

    #[inline]
    fn add_base_inertia(
        &self,
        model: &Model,
        i: usize,
        arm: &Vector2<f64>,
        root: &mut Matrix3<f64>,
    ) {
        let m = model.bodies()[i].mass;
        let column = Vector3::new(arm.x, arm.y, 1.0);
        let (mx, my) = (m * arm.x, m * arm.y);
        root[(0, 0)] += m;
        root[(1, 1)] += m;
        root[(0, 2)] += mx;
        root[(2, 0)] += mx;
        root[(1, 2)] += my;
        root[(2, 1)] += my;
        root[(2, 2)] += self.mass(model, i, &column).dot(&column);
    }

    #[inline]
    fn joint_column(&self, _model: &Model, i: usize, j: usize) -> Vector3<f64> {
        self.tree.joint_column(&self.state, i, j)
    }

    /// The plane's coordinates are the model's.
    #[inline]
    fn finish(&self, _model: &Model, _qdd: &mut [f64]) {}

    fn start(&self, _model: &Model, _f: &mut [f64]) {}

    fn model_mass_matrix(&self, _model: &Model, m: DMatrix<f64>) -> DMatrix<f64> {
        m
    }
}
