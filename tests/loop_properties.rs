//! Property tests of the four methods on random loops, in the plane and in
//! space, at random consistent states: every method's accelerations agree,
//! the superelement method makes each corner one kinematic superelement,
//! and a run of every method keeps `Φ = 0` and `Φ_q q̇ = 0` after its
//! projections and, with nothing dissipating, conserves the mechanical
//! energy to RK4 accuracy.
//!
//! In the plane, a free chassis carries one or two four-bar corners of
//! random geometry and mass (two links on the chassis, a coupler on the
//! first, a cut revolute from the coupler to the second, or a distance cut
//! from the coupler to the second's middle: a corner of two degrees of
//! freedom, one kinematic superelement in two coordinates); the spatial
//! corners are in [`spatial`].

use std::path::Path;
use std::sync::Arc;

use nalgebra::DVector;
use proptest::prelude::*;
use vehsim::cartesian::{Cartesian, CartesianOptions};
use vehsim::model::{Formulation, Model};
use vehsim::recursive::Recursive;
use vehsim::superelement::Superelement;
use vehsim::velocity_transform::VelocityTransform;
use vehsim::{Method, RunOptions, simulate};

/// One corner's geometry at the reference configuration (chassis frame):
/// the two pivots, the first link's tip, the coupler's far point (the
/// cut), each body's mass, the first link's initial angle and rate, and
/// whether the cut is a distance (two degrees of freedom) rather than a
/// revolute.
#[derive(Debug, Clone)]
struct Corner {
    distance: bool,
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
        prop::bool::weighted(0.3),
    )
        .prop_map(
            move |((ax, ay, bx, by), (tx, ty, cx, cy), (masses, angle, rate), distance)| Corner {
                distance,
                pivot_a: [x + ax, ay],
                pivot_b: [x + bx, by],
                tip: [x + tx, ty],
                cut: [x + cx, cy],
                masses,
                angle,
                rate,
            },
        )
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
            "\n[[constraints]]\nname = \"cut{k}\"\nkind = \"{}\"\nbody_a = \"coupler_{k}\"\npoint_a = {}\nbody_b = \"link_b_{k}\"\n",
            if c.distance { "distance" } else { "revolute" },
            point(c.cut)
        );
        if c.distance {
            t += &format!("point_b = {}\n", point(mid(c.pivot_b, c.cut)));
        }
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
        let corners = one_behind_another(corners);
        let text = model_text(&corners, chassis);
        // A corner whose loop the first angle cannot close, or that locks,
        // is not a case.
        let Ok(model) = Model::from_toml(&text, Path::new(".")) else {
            return Err(TestCaseError::reject("the loop does not close"));
        };
        let initial = model.loops().initial().unwrap();
        prop_assume!(model.mobility(&initial.q).dof == 3 + dof(&corners));
        let coordinates: Vec<usize> = corners.iter().map(|c| 1 + usize::from(c.distance)).collect();
        the_four_methods_agree(&Arc::new(model), &coordinates)?;
    }
}

/// The corners' degrees of freedom: one each, two with a distance cut.
fn dof(corners: &[Corner]) -> usize {
    corners.iter().map(|c| 1 + usize::from(c.distance)).sum()
}

/// The four methods' accelerations at `model`'s initial state agree to
/// 1e-8 of the largest, and the superelement method makes each of its
/// corners one kinematic superelement in its `coordinates`.
fn the_four_methods_agree(model: &Arc<Model>, coordinates: &[usize]) -> Result<(), TestCaseError> {
    let reference = accelerations(Recursive::new(model.clone()), model);
    let se = Superelement::new(model.clone()).unwrap();
    let independent: Vec<usize> = se.subsystems().iter().map(|s| s.independent.len()).collect();
    prop_assert_eq!(independent, coordinates);
    let cartesian = Cartesian::new(model.clone(), CartesianOptions::default()).unwrap();
    let others = [
        ("velocity transformation", accelerations(VelocityTransform::new(model.clone()), model)),
        ("superelement", accelerations(se, model)),
        ("cartesian", accelerations(cartesian, model)),
    ];
    let scale = reference.iter().fold(1.0f64, |m, a| m.max(a.abs()));
    for (name, a) in others {
        for (k, (x, y)) in a.iter().zip(&reference).enumerate() {
            prop_assert!(
                (x - y).abs() <= 1e-8 * scale,
                "{} {}: {} against the recursive formula's {}",
                name,
                model.names().accelerations()[k],
                x,
                y
            );
        }
    }
    Ok(())
}

/// `max |Φ|` and `max |Φ_q v|` at `(q, v)`, computed from the model.
fn violations(model: &Model, q: &[f64], v: &[f64]) -> (f64, f64) {
    let phi = model.constraint_residual(q);
    let rate = model.constraint_jacobian(q) * DVector::from_column_slice(v);
    (phi.iter().fold(0.0, |m: f64, x| m.max(x.abs())), rate.amax())
}

/// Runs `model` by every method for 0.2 s in steps of `step` and checks,
/// at every row, the loops closed in position and velocity (computed from
/// the row's coordinates, not the run's own diagnostic); returns each
/// method's largest energy change from the start, J, and the start's
/// energy.
fn runs_keep_the_loops(model: &Arc<Model>, step: f64) -> Result<(Vec<f64>, f64), TestCaseError> {
    let mut drifts = Vec::new();
    let mut start = 0.0;
    for method in Method::ALL {
        let mut options = RunOptions::from_model(model);
        (options.step, options.end_time) = (step, 0.2);
        let run = simulate(model, method, &options)
            .map_err(|e| TestCaseError::fail(format!("{}: {e}", method.name())))?;
        let mut first = None;
        let mut drift = 0.0f64;
        // The Cartesian method projects its own coordinates to 1e-10 m
        // (the tree's read from them close to a few 1e-10 m).
        let bound = if method == Method::Cartesian { 1e-9 } else { 1e-11 };
        for (q, v) in vehsim_suite::states(model, &run) {
            let (phi, rate) = violations(model, &q, &v);
            prop_assert!(phi <= bound, "{}: |Φ| = {phi:e}", method.name());
            prop_assert!(rate <= 10.0 * bound, "{}: |Φ_q q̇| = {rate:e}", method.name());
            let e = vehsim_suite::energy(model, &q, &v);
            start = *first.get_or_insert(e);
            drift = drift.max((e - start).abs());
        }
        drifts.push(drift);
    }
    Ok((drifts, start))
}

/// With nothing dissipating (no damper, no tire), every method keeps the
/// loops closed and conserves the energy to RK4 accuracy: its drift over
/// 0.2 s falls as the step's fourth power, 16 times at half the step once
/// the step is small enough (measured 14.7 to 16 times from 1 ms to
/// 0.5 ms on most cases; a fast corner's 46 times and a superelement
/// run's 8 times show 1 ms is not yet in the asymptotic range everywhere,
/// the superelement run converging at fourth order below it). From 0.5 ms
/// to 0.25 ms it must fall at least 6 times, down to round-off (1e-12 of
/// the energy; for the Cartesian method, what its projection moves), or,
/// where a method is not yet in its asymptotic range at 0.5 ms, from 0.25
/// to 0.125 ms (a superelement run on a fast corner fell 4.3, then 17.4
/// and 16.7 times at each halving: kept as a regression seed): a force a
/// method got wrong, or a projection that takes energy, drifts at a rate
/// the step does not change, at every step.
fn runs_keep_the_loops_and_the_energy(model: &Arc<Model>) -> Result<(), TestCaseError> {
    let (coarse, energy) = runs_keep_the_loops(model, 5e-4)?;
    let (fine, _) = runs_keep_the_loops(model, 2.5e-4)?;
    // The Cartesian method's projection to 1e-10 m moves the energy by
    // up to the weight times that, whatever the step.
    let weight = model.total_mass() * model.gravity().acceleration;
    let floor = |method: Method| {
        if method == Method::Cartesian { 1e-10 * weight } else { 1e-12 * energy }
    };
    let falls = |c: f64, f: f64, method: Method| f <= c / 6.0 + floor(method);
    let mut finer = None;
    for (k, method) in Method::ALL.into_iter().enumerate() {
        if falls(coarse[k], fine[k], method) {
            continue;
        }
        // Not at 0.5 ms: one more halving, for every method at once.
        if finer.is_none() {
            finer = Some(runs_keep_the_loops(model, 1.25e-4)?.0);
        }
        let finer = finer.as_ref().expect("run above");
        prop_assert!(
            falls(fine[k], finer[k], method),
            "{}: energy drift {:e} J at 0.5 ms, {:e} J at 0.25 ms, {:e} J at 0.125 ms (of \
             {energy} J; every method's: {coarse:?}, {fine:?} and {finer:?})",
            method.name(),
            coarse[k],
            fine[k],
            finer[k]
        );
    }
    Ok(())
}

/// The second corner behind the first.
fn one_behind_another(corners: Vec<Corner>) -> Vec<Corner> {
    corners
        .into_iter()
        .enumerate()
        .map(|(k, mut c)| {
            for p in [&mut c.pivot_a, &mut c.pivot_b, &mut c.tip, &mut c.cut] {
                p[0] -= 1.5 * k as f64;
            }
            c
        })
        .collect()
}

proptest! {
    // Four methods' runs of 400 and 800 steps a case.
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// Every method's run keeps the loops closed and the energy
    /// ([`runs_keep_the_loops_and_the_energy`]).
    #[test]
    fn every_method_keeps_random_four_bar_corners_closed_and_their_energy(
        corners in prop::collection::vec(corner(0.0), 1..=2),
        chassis in [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
    ) {
        let corners = one_behind_another(corners);
        let Ok(model) = Model::from_toml(&model_text(&corners, chassis), Path::new(".")) else {
            return Err(TestCaseError::reject("the loop does not close"));
        };
        let initial = model.loops().initial().unwrap();
        prop_assume!(model.mobility(&initial.q).dof == 3 + dof(&corners));
        runs_keep_the_loops_and_the_energy(&Arc::new(model))?;
    }
}

/// Spatial loops: a free spatial chassis carrying one or two corners of
/// random geometry, axes and masses, each a loop of one degree of freedom
/// closed by a random cut:
///
/// - a *distance* corner: two links on revolutes of random axes, their
///   tips held at their reference distance (a massless coupler with ball
///   ends: the RSSR linkage);
/// - a *spherical* corner: a chain of three links on revolutes of random
///   axes and a fourth link on the chassis, the chain's end and the fourth
///   link's joined by a spherical cut (four revolutes, three rows).
mod spatial {
    use super::*;

    type V3 = [f64; 3];

    /// One corner at the reference configuration (chassis frame): revolute
    /// pivots and axes of its links, the cut's points, masses, and the first
    /// link's initial angle and rate.
    #[derive(Debug, Clone)]
    struct Corner {
        spherical: bool,
        /// `(pivot, axis)` of the links: a distance corner's `a, b`, a
        /// spherical corner's `a, c, d` (a chain) and `b`.
        joints: Vec<(V3, V3)>,
        /// A distance corner: the tips of `a` and `b`; a spherical corner: the
        /// cut's point, twice.
        tips: [V3; 2],
        masses: [f64; 4],
        angle: f64,
        rate: f64,
    }

    fn axis(main: usize) -> impl Strategy<Value = V3> {
        [-0.5..0.5f64, -0.5..0.5f64, -0.5..0.5f64].prop_map(move |mut a| {
            a[main] = 1.0;
            let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            [a[0] / n, a[1] / n, a[2] / n]
        })
    }

    fn offset(x: V3, r: f64) -> impl Strategy<Value = V3> {
        [x[0] - r..x[0] + r, x[1] - r..x[1] + r, x[2] - r..x[2] + r]
    }

    /// A corner about `(x, y)` on the chassis.
    fn corner(x: f64, y: f64) -> impl Strategy<Value = Corner> {
        (
            any::<bool>(),
            (offset([x, y, -0.2], 0.05), axis(0), offset([x + 0.4, y, -0.25], 0.05), axis(0)),
            (offset([x + 0.1, y, -0.45], 0.05), axis(1), offset([x + 0.3, y, -0.5], 0.05), axis(2)),
            (offset([x + 0.35, y, -0.55], 0.05), offset([x + 0.45, y, -0.55], 0.05)),
            ([1.0..20.0f64, 1.0..20.0f64, 1.0..20.0f64, 1.0..20.0f64], -0.2..0.2f64, -3.0..3.0f64),
        )
            .prop_map(
                |(
                    spherical,
                    (pa, ua, pb, ub),
                    (pc, uc, pd, ud),
                    (ta, tb),
                    (masses, angle, rate),
                )| {
                    let (joints, tips) = if spherical {
                        (vec![(pa, ua), (pc, uc), (pd, ud), (pb, ub)], [ta, ta])
                    } else {
                        (vec![(pa, ua), (pb, ub)], [ta, tb])
                    };
                    Corner { spherical, joints, tips, masses, angle, rate }
                },
            )
    }

    fn point(p: V3) -> String {
        format!("[{}, {}, {}]", p[0], p[1], p[2])
    }

    fn mid(a: V3, b: V3) -> V3 {
        [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, (a[2] + b[2]) / 2.0]
    }

    fn body(name: &str, mass: f64, centre: V3) -> String {
        let i = 0.02 * mass;
        format!(
            "\n[[bodies]]\nname = \"{name}\"\nmass = {mass}\ninertia = {{ xx = {i}, yy = {i}, zz = {i} }}\nmass_centre = {}\n",
            point(centre)
        )
    }

    fn joint(name: &str, parent: &str, child: &str, (at, axis): (V3, V3)) -> String {
        format!(
            "\n[[joints]]\nname = \"{name}\"\nkind = \"revolute\"\nparent = \"{parent}\"\nchild = \"{child}\"\npoint = {}\naxis = {}\ncoordinate = \"{name}\"\n",
            point(at),
            point(axis)
        )
    }

    /// The model file of a spatial chassis carrying `corners`, its initial
    /// state: the chassis' rates and each corner's first angle and rate
    /// given, the rest assembled on the loops.
    fn model_text(corners: &[Corner], chassis: [f64; 6]) -> String {
        let mut t = String::from(
            "name = \"random-spatial-corners\"\nspace = \"spatial\"\ngravity = 9.81\n",
        );
        t += "\n[[bodies]]\nname = \"chassis\"\nbasebody = true\nmass = 300.0\n\
              inertia = { xx = 60.0, yy = 120.0, zz = 150.0 }\n";
        for (k, c) in corners.iter().enumerate() {
            let j = &c.joints;
            if c.spherical {
                // a -> c -> d, and b, each link from its pivot to the next
                // (the last to the cut).
                let ends = [j[1].0, j[2].0, c.tips[0], c.tips[0]];
                for (n, (name, parent)) in
                    [("a", "chassis"), ("c", "a"), ("d", "c"), ("b", "chassis")].iter().enumerate()
                {
                    t += &body(&format!("{name}_{k}"), c.masses[n], mid(j[n].0, ends[n]));
                    let parent = if *parent == "chassis" {
                        "chassis".into()
                    } else {
                        format!("{parent}_{k}")
                    };
                    t += &joint(&format!("{name}{k}"), &parent, &format!("{name}_{k}"), j[n]);
                }
                t += &format!(
                    "\n[[constraints]]\nname = \"cut{k}\"\nkind = \"spherical\"\nbody_a = \"d_{k}\"\npoint_a = {}\nbody_b = \"b_{k}\"\n",
                    point(c.tips[0])
                );
            } else {
                for (n, name) in ["a", "b"].iter().enumerate() {
                    t += &body(&format!("{name}_{k}"), c.masses[n], mid(j[n].0, c.tips[n]));
                    t += &joint(&format!("{name}{k}"), "chassis", &format!("{name}_{k}"), j[n]);
                }
                t += &format!(
                    "\n[[constraints]]\nname = \"cut{k}\"\nkind = \"distance\"\nbody_a = \"a_{k}\"\npoint_a = {}\nbody_b = \"b_{k}\"\npoint_b = {}\n",
                    point(c.tips[0]),
                    point(c.tips[1])
                );
            }
        }
        t += "\n[initial.positions]\nz_B = 0.5\n";
        for (k, c) in corners.iter().enumerate() {
            t += &format!("a{k} = {}\n", c.angle);
        }
        t += "\n[initial.rates]\n";
        for (name, w) in ["x_B", "y_B", "z_B", "wx_B", "wy_B", "wz_B"].iter().zip(chassis) {
            t += &format!("{name} = {w}\n");
        }
        for (k, c) in corners.iter().enumerate() {
            t += &format!("a{k} = {}\n", c.rate);
        }
        t + "\n[run]\nspeed = 0.0\nstep = 0.001\nend_time = 0.2\n"
    }

    /// The model of `corners` when its loops close with one degree of
    /// freedom each (else the case is rejected).
    fn build(
        corners: &[Corner],
        chassis: [f64; 6],
        basebody: usize,
    ) -> Result<Arc<Model>, TestCaseError> {
        let text = model_text(corners, chassis);
        let Ok(model) = Model::from_toml(&text, Path::new(".")) else {
            return Err(TestCaseError::reject("the loop does not close"));
        };
        let initial = model.loops().initial().unwrap();
        prop_assume!(model.mobility(&initial.q).dof == basebody + corners.len());
        Ok(Arc::new(model))
    }

    /// Corners side by side: the first on the left, the second on the right.
    fn corners() -> impl Strategy<Value = Vec<Corner>> {
        prop_oneof![
            corner(0.0, 0.7).prop_map(|c| vec![c]),
            (corner(0.0, 0.7), corner(-1.5, -0.7)).prop_map(|(a, b)| vec![a, b]),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        #[test]
        fn the_four_methods_agree_on_random_spatial_loops(
            corners in corners(),
            chassis in [-2.0..2.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
        ) {
            let model = build(&corners, chassis, 6)?;
            the_four_methods_agree(&model, &vec![1; corners.len()])?;
        }
    }

    proptest! {
        // Four methods' runs of 400 and 800 steps a case.
        #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

        /// Every method's run keeps the loops closed and the energy
        /// ([`runs_keep_the_loops_and_the_energy`]).
        #[test]
        fn every_method_keeps_random_spatial_loops_closed_and_their_energy(
            corners in corners(),
            chassis in [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
        ) {
            let model = build(&corners, chassis, 6)?;
            runs_keep_the_loops_and_the_energy(&model)?;
        }
    }
}
