//! A peer library on the same problem, for the benchmarks: the paper
//! vehicle as a `phyz-rigid` model (Featherstone's ABA in f64; it has no
//! planar joint, so the chassis rides an x-slider, a y-slider and a pin),
//! given the generalized forces vehsim's model computes. A test keeps its
//! accelerations equal to vehsim's, so the benchmark compares like with
//! like.

use phyz_math::{Mat3, SpatialInertia, SpatialTransform, Vec3};
use phyz_model::{Model as PhyzModel, ModelBuilder, State};

/// The paper vehicle in `phyz-model`, with zero gravity (vehsim's
/// generalized forces, weight included, are passed as joint forces).
pub fn paper_vehicle() -> PhyzModel {
    let massless = SpatialInertia::new(0.0, Vec3::new(0.0, 0.0, 0.0), Mat3::zero());
    let chassis = SpatialInertia::new(
        1427.25,
        Vec3::new(0.0, 0.0, 0.0),
        Mat3::from_diagonal(&Vec3::new(6917.6, 6917.6, 6917.6)),
    );
    let wheel = SpatialInertia::new(
        118.5,
        Vec3::new(0.0, 0.0, 0.0),
        Mat3::from_diagonal(&Vec3::new(1.333, 1.333, 1.333)),
    );
    ModelBuilder::new()
        .gravity(Vec3::new(0.0, 0.0, 0.0))
        .add_prismatic_body(
            "x_slider",
            -1,
            SpatialTransform::identity(),
            Vec3::new(1.0, 0.0, 0.0),
            massless,
        )
        .add_prismatic_body(
            "y_slider",
            0,
            SpatialTransform::identity(),
            Vec3::new(0.0, 1.0, 0.0),
            massless,
        )
        .add_revolute_body("chassis", 1, SpatialTransform::identity(), chassis)
        .add_prismatic_body(
            "front_wheel",
            2,
            SpatialTransform::from_translation(Vec3::new(1.2, -0.2, 0.0)),
            Vec3::new(0.0, -1.0, 0.0),
            wheel,
        )
        .add_prismatic_body(
            "rear_wheel",
            2,
            SpatialTransform::from_translation(Vec3::new(-1.6, -0.2, 0.0)),
            Vec3::new(0.0, -1.0, 0.0),
            wheel,
        )
        .build()
}

/// A `phyz` state at vehsim's `q`, `q̇` with generalized forces `force`
/// (the model has no actuators, so `ctrl` holds per-DOF forces).
pub fn state(model: &PhyzModel, q: &[f64], v: &[f64], force: &[f64]) -> State {
    let mut s = model.default_state();
    for k in 0..q.len() {
        s.q[k] = q[k];
        s.v[k] = v[k];
        s.ctrl[k] = force[k];
    }
    s
}

/// `phyz-rigid`'s forward dynamics at `state`.
pub fn forward_dynamics(model: &PhyzModel, state: &State, qdd: &mut [f64]) {
    let a = phyz_rigid::aba(model, state);
    for (k, out) in qdd.iter_mut().enumerate() {
        *out = a[k];
    }
}
