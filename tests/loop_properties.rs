//! Property tests of the four methods on random loops: a free planar
//! chassis carrying one or two four-bar corners of random geometry and
//! mass (two links on the chassis, a coupler on the first, a cut revolute
//! from the coupler to the second), at random consistent states. Every
//! method's accelerations agree, and the superelement method makes each
//! corner one kinematic superelement.

use std::path::Path;
use std::sync::Arc;

use proptest::prelude::*;
use vehsim::cartesian::{Cartesian, CartesianOptions};
use vehsim::model::{Formulation, Model};
use vehsim::recursive::Recursive;
use vehsim::superelement::Superelement;
use vehsim::velocity_transform::VelocityTransform;

/// One corner's geometry at the reference configuration (chassis frame):
/// the two pivots, the first link's tip, the coupler's far point (the
/// cut), each body's mass, and the first link's initial angle and rate.
#[derive(Debug, Clone)]
struct Corner {
    pivot_a: [f64; 2],
    pivot_b: [f64; 2],
    tip: [f64; 2],
    cut: [f64; 2],
    masses: [f64; 3],
    angle: f64,
    rate: f64,
}

fn corner(x: f64) -> impl Strategy<Value = Corner> {
    (
        (-0.2..0.2f64, -0.3..-0.1f64, 0.3..0.6f64, -0.3..-0.1f64),
        (-0.1..0.1f64, -0.5..-0.35f64, 0.15..0.35f64, -0.6..-0.45f64),
        ([1.0..20.0f64, 1.0..20.0f64, 1.0..20.0f64], -0.2..0.2f64, -3.0..3.0f64),
    )
        .prop_map(move |((ax, ay, bx, by), (tx, ty, cx, cy), (masses, angle, rate))| Corner {
            pivot_a: [x + ax, ay],
            pivot_b: [x + bx, by],
            tip: [x + tx, ty],
            cut: [x + cx, cy],
            masses,
            angle,
            rate,
        })
}

fn point(p: [f64; 2]) -> String {
    format!("[{}, {}]", p[0], p[1])
}

fn mid(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0]
}

/// The model file of a chassis carrying `corners`, with its initial state:
/// the chassis' rates and each corner's first angle and rate given, the
/// rest assembled on the loops.
fn model_text(corners: &[Corner], chassis: [f64; 3]) -> String {
    let mut t = String::from(
        "name = \"random-four-bar-corners\"\ngravity = 9.81\n\n[[bodies]]\nname = \"chassis\"\nbasebody = true\nmass = 300.0\ninertia = 120.0\n",
    );
    for (k, c) in corners.iter().enumerate() {
        let bodies = [
            ("link_a", mid(c.pivot_a, c.tip)),
            ("coupler", mid(c.tip, c.cut)),
            ("link_b", mid(c.pivot_b, c.cut)),
        ];
        for ((name, centre), m) in bodies.iter().zip(c.masses) {
            t += &format!(
                "\n[[bodies]]\nname = \"{name}_{k}\"\nmass = {m}\ninertia = {}\nmass_centre = {}\n",
                0.02 * m,
                point(*centre)
            );
        }
        for (joint, parent, child, at) in [
            ("a", "chassis".to_string(), format!("link_a_{k}"), c.pivot_a),
            ("t", format!("link_a_{k}"), format!("coupler_{k}"), c.tip),
            ("b", "chassis".to_string(), format!("link_b_{k}"), c.pivot_b),
        ] {
            t += &format!(
                "\n[[joints]]\nname = \"{joint}{k}\"\nkind = \"revolute\"\nparent = \"{parent}\"\nchild = \"{child}\"\npoint = {}\ncoordinate = \"{joint}{k}\"\n",
                point(at)
            );
        }
        t += &format!(
            "\n[[constraints]]\nname = \"cut{k}\"\nkind = \"revolute\"\nbody_a = \"coupler_{k}\"\npoint_a = {}\nbody_b = \"link_b_{k}\"\n",
            point(c.cut)
        );
    }
    t += "\n[initial.positions]\ny_B = 0.5\n";
    for (k, c) in corners.iter().enumerate() {
        t += &format!("a{k} = {}\n", c.angle);
    }
    t += &format!(
        "\n[initial.rates]\nx_B = {}\ny_B = {}\ntheta_B = {}\n",
        chassis[0], chassis[1], chassis[2]
    );
    for (k, c) in corners.iter().enumerate() {
        t += &format!("a{k} = {}\n", c.rate);
    }
    t + "\n[run]\nspeed = 0.0\nstep = 0.001\nend_time = 1.0\n"
}

/// A method's generalized accelerations at the model's initial state.
fn accelerations(mut f: impl Formulation, model: &Model) -> Vec<f64> {
    let initial = model.loops().initial().unwrap();
    let mut x = vec![0.0; f.dimension()];
    f.initial_state(&initial.q, &initial.v, &mut x).unwrap();
    let mut dx = vec![0.0; x.len()];
    f.derivative(0.0, &x, &mut dx).unwrap();
    let mut a = vec![0.0; model.dof()];
    f.generalized_acceleration(&x, &dx, &mut a);
    a
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn the_four_methods_agree_on_random_four_bar_corners(
        corners in prop::collection::vec(corner(0.0), 1..=2),
        chassis in [-2.0..2.0f64, -1.0..1.0f64, -1.0..1.0f64],
    ) {
        // The second corner behind the first.
        let corners: Vec<Corner> = corners
            .into_iter()
            .enumerate()
            .map(|(k, mut c)| {
                for p in [&mut c.pivot_a, &mut c.pivot_b, &mut c.tip, &mut c.cut] {
                    p[0] -= 1.5 * k as f64;
                }
                c
            })
            .collect();
        let text = model_text(&corners, chassis);
        // A corner whose loop the first angle cannot close, or that locks,
        // is not a case.
        let Ok(model) = Model::from_toml(&text, Path::new(".")) else {
            return Err(TestCaseError::reject("the loop does not close"));
        };
        let initial = model.loops().initial().unwrap();
        prop_assume!(model.mobility(&initial.q).dof == 3 + corners.len());
        let model = Arc::new(model);
        let reference = accelerations(Recursive::new(model.clone()), &model);
        let se = Superelement::new(model.clone()).unwrap();
        prop_assert_eq!(se.subsystems().len(), corners.len());
        let others = [
            ("velocity transformation", accelerations(VelocityTransform::new(model.clone()), &model)),
            ("superelement", accelerations(se, &model)),
            (
                "cartesian",
                accelerations(Cartesian::new(model.clone(), CartesianOptions::default()).unwrap(), &model),
            ),
        ];
        let scale = reference.iter().fold(1.0f64, |m, a| m.max(a.abs()));
        for (name, a) in others {
            for (k, (x, y)) in a.iter().zip(&reference).enumerate() {
                prop_assert!(
                    (x - y).abs() <= 1e-8 * scale,
                    "{} {}: {} against the recursive formula's {}",
                    name, model.names().accelerations()[k], x, y
                );
            }
        }
    }
}
