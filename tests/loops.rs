//! Closed loops (`shared/spec/closed-loops.md`): the model files' loop
//! vocabulary, the assembly, the mobility, and the methods on the
//! benchmarks.

use std::path::Path;
use std::sync::Arc;

use vehsim::model::Model;
use vehsim::{Method, RunOptions, simulate};

/// The methods that take spatial models with loops: all four.
const SPATIAL_LOOP_METHODS: [Method; 4] = Method::ALL;

/// Bricard's energy drift over the 10 s at the file's 1 ms RK4 step, J
/// (of 24.525 J; measured 3.9e-10 J with the velocity transformation and
/// the recursive formula, 4.6e-9 J with the Cartesian method, whose
/// projection holds the loop to 1e-10 m).
const BRICARD_ENERGY: f64 = 1e-8;

fn shipped(name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name);
    vehsim::load_model(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn andrews_mechanism_closes_at_its_initial_state_with_one_degree_of_freedom() {
    let model = shipped("andrews.toml");
    let initial = model.loops().initial().expect("the file gives the initial state");
    assert_eq!(initial.iterations, 0, "the file's coordinates close the loops as given");
    assert!(initial.residual < 1e-14, "residual {:e} m", initial.residual);
    let mobility = model.mobility(&initial.q);
    assert_eq!((mobility.tree, mobility.rank, mobility.dof), (10, 9, 1));
    assert!(mobility.redundant.is_empty(), "{:?}", mobility.redundant);
}

/// The test set's reference at t = 0.03 s (`shared/spec/closed-loops.md`).
const ANDREWS_AT_0_03: [(&str, f64); 7] = [
    ("beta", 15.81077119629904),
    ("theta", -15.75637105984298),
    ("gamma", 0.04082224013073101),
    ("phi", -0.5347301163226948),
    ("delta", 0.5244099658805304),
    ("omega", 0.5347301163226948),
    ("epsilon", 1.048080741042263),
];

/// The methods that run closed loops: all four.
const LOOP_METHODS: [Method; 4] = Method::ALL;

/// The largest constraint violation a method's projection leaves, m: the
/// relative-coordinate methods' 1e-12 of the model's size (the
/// superelement method's closure solves go on to round-off), the Cartesian
/// method's projection tolerance.
fn closure_tolerance(method: Method) -> f64 {
    if method == Method::Cartesian { 1e-10 } else { 1e-12 }
}

#[test]
fn andrews_mechanism_matches_the_test_set_at_0_03_s() {
    let model = Arc::new(shipped("andrews.toml"));
    for method in LOOP_METHODS {
        let run = simulate(&model, method, &RunOptions::from_model(&model))
            .unwrap_or_else(|e| panic!("{}: {e}", method.name()));
        let last = |name: &str| *run.column(name).unwrap().last().unwrap();
        assert!((last("t") - 0.03).abs() < 1e-12);
        for (name, reference) in ANDREWS_AT_0_03 {
            let error = (last(name) - reference).abs();
            assert!(
                error < 1e-6,
                "{} {name}: {} against {reference} ({error:e})",
                method.name(),
                last(name)
            );
        }
        // The initial accelerations: beta and theta, the others zero.
        let first = |name: &str| run.column(name).unwrap()[0];
        for (name, reference) in
            [("beta_ddot", 14222.4439199541), ("theta_ddot", -10666.8329399656)]
        {
            let error = (first(name) - reference).abs() / reference.abs();
            assert!(error < 1e-6, "{} {name}: {} against {reference}", method.name(), first(name));
        }
        for name in ["gamma_ddot", "phi_ddot", "delta_ddot", "omega_ddot", "epsilon_ddot"] {
            assert!(first(name).abs() < 1e-6, "{} {name}: {}", method.name(), first(name));
        }
        // The projection holds the loops closed through the run.
        let violation = run.column("constraint_violation").unwrap();
        assert!(
            violation.iter().all(|v| *v <= closure_tolerance(method)),
            "{} max |Φ| {:e}",
            method.name(),
            violation.iter().fold(0.0f64, |m, v| m.max(*v))
        );
    }
}

/// The superelement method takes loops that close inside a subsystem
/// hanging from the basebody: a cut to the ground under a moving
/// basebody is refused with the reason.
#[test]
fn the_superelement_method_refuses_loops_it_does_not_cover_with_the_reason() {
    let pinned = Arc::new(Model::from_toml(PINNED_ROD, Path::new(".")).unwrap());
    let e = simulate(&pinned, Method::Superelement, &RunOptions::from_model(&pinned))
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(
            "does not cover constraint 'pin': it ties a body to the ground while the basebody moves"
        ),
        "{e}"
    );
    assert!(!e.contains('\n'), "{e}");
}

/// A subsystem of two degrees of freedom is one kinematic superelement in
/// two independent coordinates: one four-bar whose cut is a distance from
/// the coupler's tip to crank 1's middle (one row where the revolute had
/// two) swings in two, a double pendulum whose runs part exponentially
/// (the Cartesian method's from the velocity transformation's by 1e-7 rad
/// at 0.5 s, 1e-4 at 2 s). Over its first 0.25 s the superelement
/// method's run is the velocity transformation's to 1e-9 in every
/// coordinate; over 2 s its energy drift falls at RK4's fourth order
/// (measured 7.4e-7 J at 0.3125 ms, 4.7e-8 J at half of it; the crank
/// angles it integrates, exchanged as a crank whips past its limit, give a
/// constant ten times the velocity transformation's chart's).
#[test]
fn a_subsystem_of_two_degrees_of_freedom_is_one_superelement_in_two_coordinates() {
    use vehsim::model::{ConstraintKind, ModelDescription};
    use vehsim::superelement::Superelement;
    let mut d = ModelDescription::from_toml(&vehsim::models::four_bar_chain_toml(1)).unwrap();
    let link = &mut d.constraints[0];
    link.kind = ConstraintKind::Distance;
    (link.body_a, link.point_a) = ("coupler_1".into(), vec![1.0, 1.0]);
    (link.body_b, link.point_b) = ("crank_1".into(), Some(vec![1.0, 0.5]));
    let model = Arc::new(Model::new(d, Path::new(".")).unwrap());
    assert_eq!(model.mobility(&model.loops().initial().unwrap().q).dof, 2);
    let subsystems = Superelement::new(Arc::clone(&model)).unwrap().subsystems();
    assert_eq!(subsystems.len(), 1);
    assert_eq!(subsystems[0].independent.len(), 2, "{:?}", subsystems[0]);
    let mut options = RunOptions::from_model(&model);
    options.end_time = 2.0;
    let reference = simulate(&model, Method::VelocityTransform, &options).unwrap();
    let run = simulate(&model, Method::Superelement, &options).unwrap();
    let early = run.column("t").unwrap().iter().take_while(|&&t| t <= 0.25).count();
    let mut swing = 0.0f64;
    for name in model.coordinates() {
        let (a, b) = (run.column(name).unwrap(), reference.column(name).unwrap());
        let worst = a[..early].iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0f64, f64::max);
        assert!(worst < 1e-9, "{name}: {worst:e} from the velocity transformation by 0.25 s");
        swing = swing.max(b.iter().fold(0.0f64, |m, v| m.max((v - b[0]).abs())));
    }
    assert!(swing > 1.0, "the mechanism moves by {swing} only");
    let step = options.step;
    let drift = |divisor: f64| {
        let options = RunOptions { step: step / divisor, ..options };
        largest_drift(&energies(&model, &simulate(&model, Method::Superelement, &options).unwrap()))
    };
    let (coarse, fine) = (drift(16.0), drift(32.0));
    assert!(fine < 1e-7 && coarse > 12.0 * fine, "energy drift {coarse:e} J, then {fine:e} J");
}

/// The superelement method makes Andrews' mechanism one kinematic
/// superelement: the six links in one subsystem (the fixed ground its
/// chassis), the crank's angle `beta` independent.
#[test]
fn andrews_mechanism_is_one_kinematic_superelement_in_the_crank_angle() {
    use vehsim::superelement::Superelement;
    let model = Arc::new(shipped("andrews.toml"));
    let se = Superelement::new(model.clone()).unwrap();
    let subsystems = se.subsystems();
    assert_eq!(subsystems.len(), 1);
    let names: Vec<&str> =
        subsystems[0].bodies.iter().map(|&i| model.tree().topology().body_name(i)).collect();
    assert_eq!(names.len(), model.bodies().len() - 1, "{names:?}");
    let independent = &subsystems[0].independent;
    assert_eq!(independent.len(), 1);
    assert_eq!(model.coordinates()[model.tree().q_index(independent[0])], "beta");
    assert!(se.kinds().is_empty());
}

/// The mechanical energy of every row of a run (kinetic, gravity, springs,
/// `-τ q` of the actuators).
fn energies(model: &Model, run: &vehsim::Trajectory) -> Vec<f64> {
    vehsim_suite::states(model, run).map(|(q, v)| vehsim_suite::energy(model, &q, &v)).collect()
}

fn largest_drift(e: &[f64]) -> f64 {
    e.iter().fold(0.0f64, |m, x| m.max((x - e[0]).abs()))
}

#[test]
fn andrews_mechanism_conserves_its_energy() {
    let model = Arc::new(shipped("andrews.toml"));
    for method in LOOP_METHODS {
        let run = simulate(&model, method, &RunOptions::from_model(&model)).unwrap();
        let e = energies(&model, &run);
        // The drive's work turns into about 0.5 J of motion; RK4 at 10 µs
        // keeps the sum to 1e-9 J.
        let drift = largest_drift(&e);
        assert!(drift < 1e-8, "{}: energy drifts by {drift:e} J", method.name());
    }
}

/// The four-bar chain's reduced equation (the parallelogram motion, all
/// cranks at one angle `θ` from the horizontal, `m = L = 1`):
/// `((N+1)/3 + N) θ̈ = −((N+1)/2 + N) g cos θ`, `θ(0) = π/2`, `θ̇(0) = −1`,
/// by RK4 at `step / substeps`; the tip of the first crank `(cos θ, sin θ)`
/// at every `step`.
fn reduced_chain(n: usize, step: f64, rows: usize) -> Vec<(f64, f64)> {
    reduced_parallelogram(n, 1.0, step, rows)
}

/// As [`reduced_chain`] with couplers of mass `coupler` (relative to the
/// cranks'): `((N+1)/3 + N c) θ̈ = −((N+1)/2 + N c) g cos θ`.
fn reduced_parallelogram(n: usize, coupler: f64, step: f64, rows: usize) -> Vec<(f64, f64)> {
    let n = n as f64;
    let (a, b) = ((n + 1.0) / 3.0 + n * coupler, ((n + 1.0) / 2.0 + n * coupler) * 9.81);
    let f = |y: [f64; 2]| [y[1], -b / a * y[0].cos()];
    let substeps = 50;
    let h = step / substeps as f64;
    let mut y = [std::f64::consts::FRAC_PI_2, -1.0];
    let mut out = Vec::with_capacity(rows);
    for _ in 0..rows {
        out.push((y[0].cos(), y[0].sin()));
        for _ in 0..substeps {
            let k1 = f(y);
            let k2 = f([y[0] + h / 2.0 * k1[0], y[1] + h / 2.0 * k1[1]]);
            let k3 = f([y[0] + h / 2.0 * k2[0], y[1] + h / 2.0 * k2[1]]);
            let k4 = f([y[0] + h * k3[0], y[1] + h * k3[1]]);
            for k in 0..2 {
                y[k] += h / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
            }
        }
    }
    out
}

/// Runs the N four-bar chain for `end_time` and checks the physical branch
/// (every crank at the first's angle), the first crank's tip against the
/// reduced equation, and the energy, each against its bound.
fn four_bar_chain(n: usize, end_time: f64, branch: f64, tip: f64, energy: f64) {
    let text = vehsim::models::four_bar_chain_toml(n);
    let model = Arc::new(Model::from_toml(&text, Path::new(".")).unwrap());
    let mut options = RunOptions::from_model(&model);
    options.end_time = end_time;
    for method in LOOP_METHODS {
        let run = simulate(&model, method, &options).unwrap();
        let cranks: Vec<Vec<f64>> =
            (0..=n).map(|i| run.column(&format!("c{i}")).unwrap()).collect();
        let spread = cranks[1..]
            .iter()
            .flat_map(|c| c.iter().zip(&cranks[0]).map(|(a, b)| (a - b).abs()))
            .fold(0.0f64, f64::max);
        assert!(
            spread < branch,
            "N = {n} {}: a crank leaves the first's angle by {spread:e} rad",
            method.name()
        );
        let reduced = reduced_chain(n, options.step, cranks[0].len());
        let worst = cranks[0]
            .iter()
            .zip(&reduced)
            .map(|(c0, (x, y))| {
                let theta = std::f64::consts::FRAC_PI_2 + c0;
                (theta.cos() - x).abs().max((theta.sin() - y).abs())
            })
            .fold(0.0f64, f64::max);
        assert!(
            worst < tip,
            "N = {n} {}: B_0 leaves the reduced motion by {worst:e} m",
            method.name()
        );
        let drift = largest_drift(&energies(&model, &run));
        assert!(drift < energy, "N = {n} {}: energy drifts by {drift:e} J", method.name());
    }
}

/// One four-bar over the 20 s: the cranks keep one angle through every
/// flat (singular) position, B_0 follows the reduced equation to 1e-6 m
/// (2.7e-7 m measured at the file's 5 ms step), and the energy (about
/// 25 J) is held to RK4's accuracy.
#[test]
fn one_four_bar_passes_its_singular_positions_on_the_physical_branch() {
    four_bar_chain(1, 20.0, 1e-8, 1e-6, 1e-6);
}

/// The spec's chain of 40 loops over its first 3 s (three passages of the
/// flat position, at 0.72, 1.24 and 2.69 s, where the Jacobian loses 40
/// ranks): on the physical branch to 1e-8 rad, B_0 on the reduced motion
/// to the spec's 1e-6 m (1.2e-8 m measured for the relative-coordinate
/// methods, 4.3e-8 m for the Cartesian one) and the energy (620 J) to
/// 1e-4 J. Over the full 20 s (release, `docs/loops.md`) B_0 stays within
/// 2.5e-7 m (recursive), 1.1e-6 m (Cartesian) and 4.3e-6 m (velocity
/// transformation) at the file's 5 ms step: the singular passages cost
/// accuracy erratically, not in proportion to the step.
#[test]
fn the_chain_of_forty_four_bars_stays_on_the_physical_branch() {
    four_bar_chain(40, 3.0, 1e-8, 1e-6, 1e-4);
}

#[test]
fn a_loop_that_cannot_close_is_one_line_naming_the_cut_its_bodies_and_the_miss() {
    let text = vehsim::models::ANDREWS_TOML.replace(
        "gamma = 0.455279819163070380255912382449",
        "gamma = 0.555279819163070380255912382449",
    );
    let e = Model::from_toml(&text, Path::new(".")).unwrap_err().to_string();
    assert!(
        e.starts_with("constraint 'E23': the loop through K2, K1, ground, K3 misses by "),
        "{e}"
    );
    assert!(e.ends_with(" mm after 0 Newton iterations") && !e.contains('\n'), "{e}");
    // Not given, gamma is found by Newton's method with the others kept.
    let text =
        vehsim::models::ANDREWS_TOML.replace("gamma = 0.455279819163070380255912382449\n", "");
    let model = Model::from_toml(&text, Path::new(".")).unwrap();
    let initial = model.loops().initial().unwrap();
    let gamma = model.coordinates().iter().position(|c| c == "gamma").unwrap();
    assert!(initial.iterations > 0);
    assert!((initial.q[gamma] - 0.455_279_819_163_070_4).abs() < 1e-12, "{}", initial.q[gamma]);
    // Bad names and kinds.
    for (from, to, says) in [
        ("body_b = \"K3\"", "body_b = \"K9\"", "there is no body named 'K9'"),
        ("beta = -0.06", "betta = -0.06", "initial: there is no coordinate named 'betta'"),
        (
            "kind = \"revolute\"\nbody_a",
            "kind = \"distance\"\nlength = -1.0\nbody_a",
            "length must be a positive",
        ),
        ("body_b = \"K3\"", "body_b = \"K2\"", "joins a body to itself"),
    ] {
        let text = vehsim::models::ANDREWS_TOML.replacen(from, to, 1);
        assert_ne!(text, vehsim::models::ANDREWS_TOML, "{from}");
        let e = Model::from_toml(&text, Path::new(".")).unwrap_err().to_string();
        assert!(e.contains(says), "{from} -> {e}");
    }
}

/// One four-bar as a spatial model: the plane X-Z (Z up), revolutes about
/// −Y (so the angles keep the planar model's sign), a spherical cut at
/// B_1. The cut's Y row is implied by the revolutes: 9 tree velocities, 6
/// held basebody rows and 3 cut rows of rank 8 — the redundant mechanism
/// of the spec's "planar four-bar built with spatial joints".
fn spatial_four_bar() -> Model {
    use vehsim::model::{
        ConstraintKind, InertiaDescription, InertiaTensor, ModelDescription, Space,
    };
    let mut d = ModelDescription::from_toml(&vehsim::models::four_bar_chain_toml(1)).unwrap();
    let lift = |v: &mut Vec<f64>| *v = vec![v[0], 0.0, v[1]];
    d.space = Space::Spatial;
    d.name = "four-bar-chain-1-spatial".into();
    for b in &mut d.bodies {
        let InertiaDescription::Moment(j) = b.inertia else { unreachable!() };
        b.inertia = InertiaDescription::Tensor(InertiaTensor {
            xx: j,
            yy: j,
            zz: j,
            xy: 0.0,
            xz: 0.0,
            yz: 0.0,
        });
        if let Some(c) = &mut b.mass_centre {
            lift(c);
        }
    }
    for j in &mut d.joints {
        lift(&mut j.point);
        j.axis = Some(vec![0.0, -1.0, 0.0]);
    }
    for c in &mut d.constraints {
        c.kind = ConstraintKind::Spherical;
        lift(&mut c.point_a);
    }
    Model::new(d, Path::new(".")).unwrap()
}

#[test]
fn a_planar_four_bar_on_spatial_joints_finds_its_redundant_row_and_moves_as_the_planar_one() {
    let spatial = Arc::new(spatial_four_bar());
    let initial = spatial.loops().initial().unwrap();
    let mobility = spatial.mobility(&initial.q);
    assert_eq!((mobility.tree, mobility.rank, mobility.dof), (9, 8, 1));
    assert_eq!(mobility.redundant, ["B1 y"]);
    let planar = Arc::new(
        Model::from_toml(&vehsim::models::four_bar_chain_toml(1), Path::new(".")).unwrap(),
    );
    let mut options = RunOptions::from_model(&planar);
    options.end_time = 5.0;
    for method in SPATIAL_LOOP_METHODS {
        let reference = simulate(&planar, method, &options).unwrap();
        // The same motion by the same method; rounding differs (another
        // model, other coordinates) and the four flat positions of the 5 s
        // amplify it. The Cartesian method integrates other coordinates in
        // 3-D (Euler parameters, not angles), whose RK4 error differs: its
        // planar run is itself 6.3e-8 from the recursive one, its spatial
        // run 2.0e-7 from its planar one (measured). For the relative
        // methods the difference is round-off amplified some 1e7 times:
        // one crank's inertia changed by 1e-15 to 2e-14 (relative) in the
        // spatial model moves the recursive run's worst `k1_dot` anywhere
        // from 6e-13 to 4.1e-8 and the velocity transformation's from
        // 4.3e-9 to 5.2e-8 (measured at 12c1519), and the basebody's block
        // solve (ead8151), another rounding, put the recursive one at
        // 1.4e-7. One bound for all, well above that spread; a wrong
        // motion is off by far more.
        let bound = 5e-7;
        let run = simulate(&spatial, method, &options).unwrap();
        for name in ["c0", "c1", "k1", "c0_dot", "k1_dot"] {
            let (a, b) = (run.column(name).unwrap(), reference.column(name).unwrap());
            let worst = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0f64, f64::max);
            assert!(
                worst < bound,
                "{} {name}: spatial and planar differ by {worst:e}",
                method.name()
            );
        }
        let violation = run.column("constraint_violation").unwrap();
        let worst = violation.iter().fold(0.0f64, |m, v| m.max(*v));
        assert!(
            worst <= closure_tolerance(method),
            "{}: the loop opens by {worst:e}",
            method.name()
        );
    }
}

/// Bricard's mechanism (`models/bricard.toml`): Grübler's count says
/// rigid, the axes leave one degree of freedom. `model check`'s mobility
/// finds the cut's redundant row; released from rest, the bars swing
/// through large angles (bar 1 half a turn) with the loop closed and the
/// energy kept.
#[test]
fn bricard_finds_its_redundant_row_keeps_its_loop_closed_and_its_energy() {
    let model = Arc::new(shipped("bricard.toml"));
    let initial = model.loops().initial().unwrap();
    let mobility = model.mobility(&initial.q);
    assert_eq!((mobility.tree, mobility.rank, mobility.dof), (11, 10, 1));
    assert_eq!(mobility.redundant, ["J6 axis 2"]);
    for method in SPATIAL_LOOP_METHODS {
        let run = simulate(&model, method, &RunOptions::from_model(&model)).unwrap();
        let name = method.name();
        let violation = run.column("constraint_violation").unwrap();
        let worst = violation.iter().fold(0.0f64, |m, v| m.max(*v));
        assert!(worst < 1e-10, "{name}: the loop opens by {worst:e} m");
        let swing = run.column("theta_1").unwrap().iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(swing > 3.0, "{name}: bar 1 turns only {swing} rad");
        let drift = largest_drift(&energies(&model, &run));
        assert!(drift < BRICARD_ENERGY, "{name}: energy drifts by {drift:e} J");
    }
}

/// A distance cut is a massless link with ball ends: the four-bar with its
/// coupler replaced by one (`|B_1 − B_0| = 1 m`) moves as the
/// parallelogram of two cranks, `(2/3) θ̈ = −g cos θ`, through its flat
/// positions (where the row's Jacobian vanishes) on the physical branch,
/// in every method.
#[test]
fn a_distance_cut_moves_as_a_massless_coupler_in_every_method() {
    use vehsim::model::{ConstraintKind, ModelDescription};
    let mut d = ModelDescription::from_toml(&vehsim::models::four_bar_chain_toml(1)).unwrap();
    d.name = "two-cranks-and-a-link".into();
    d.bodies.retain(|b| b.name != "coupler_1");
    d.joints.retain(|j| j.name != "tip_0");
    let link = &mut d.constraints[0];
    link.kind = ConstraintKind::Distance;
    (link.body_a, link.point_a) = ("crank_0".into(), vec![0.0, 1.0]);
    (link.body_b, link.point_b) = ("crank_1".into(), Some(vec![1.0, 1.0]));
    let model = Arc::new(Model::new(d, Path::new(".")).unwrap());
    let mut options = RunOptions::from_model(&model);
    options.end_time = 5.0;
    for method in LOOP_METHODS {
        let run = simulate(&model, method, &options).unwrap();
        let (c0, c1) = (run.column("c0").unwrap(), run.column("c1").unwrap());
        let reduced = reduced_parallelogram(1, 0.0, options.step, c0.len());
        let (mut branch, mut tip) = (0.0f64, 0.0f64);
        for ((a, b), (x, y)) in c0.iter().zip(&c1).zip(&reduced) {
            let theta = std::f64::consts::FRAC_PI_2 + a;
            branch = branch.max((a - b).abs());
            tip = tip.max((theta.cos() - x).abs().max((theta.sin() - y).abs()));
        }
        assert!(branch < 1e-8, "{}: crank 1 leaves crank 0 by {branch:e} rad", method.name());
        assert!(tip < 1e-6, "{}: B_0 leaves the reduced motion by {tip:e} m", method.name());
    }
}

/// The spatial cuts' fields, wrong: each a one-line error naming the
/// constraint and what is wrong.
#[test]
fn spatial_cut_axes_given_wrong_are_named() {
    let bricard = vehsim::models::BRICARD_TOML;
    let axis = "body_b = \"bar_5\"\naxis = [1.0, 0.0, 0.0]";
    assert!(bricard.contains(axis));
    for (to, says) in [
        (
            "body_b = \"bar_5\"",
            "constraint 'J6': a revolute constraint in a spatial model needs axis",
        ),
        ("body_b = \"bar_5\"\naxis = [0.0, 0.0, 0.0]", "a finite non-zero direction"),
        ("body_b = \"bar_5\"\naxis = [1.0, 0.0]", "a vector of 3 numbers"),
        (
            "body_b = \"bar_5\"\naxis = [1.0, 0.0, 0.0]\nlength = 1.0",
            "length is for a distance constraint only",
        ),
    ] {
        let e = Model::from_toml(&bricard.replace(axis, to), Path::new(".")).unwrap_err();
        let e = e.to_string();
        assert!(e.contains(says) && !e.contains('\n'), "{to} -> {e}");
    }
    let universal = bricard.replace(
        "kind = \"revolute\"\nbody_a = \"ground\"",
        "kind = \"universal\"\nbody_a = \"ground\"",
    );
    let e = Model::from_toml(&universal, Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("a universal constraint in a spatial model needs axis_b"), "{e}");
    let spherical = bricard.replace(
        "kind = \"revolute\"\nbody_a = \"ground\"",
        "kind = \"spherical\"\nbody_a = \"ground\"",
    );
    let e = Model::from_toml(&spherical, Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("axis and axis_b are for a revolute or universal constraint"), "{e}");
    let planar = vehsim::models::ANDREWS_TOML.replacen(
        "kind = \"revolute\"\nbody_a",
        "kind = \"universal\"\nbody_a",
        1,
    );
    let e = Model::from_toml(&planar, Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("a universal constraint needs a spatial model"), "{e}");
}

/// A cart hanging from the ground by a rod (hinged to the cart, its tip
/// pinned to the world).
const PINNED_ROD: &str = r#"
        name = "cart-on-a-pinned-rod"
        gravity = 9.81
        [[bodies]]
        name = "cart"
        basebody = true
        mass = 10.0
        inertia = 1.0
        [[bodies]]
        name = "rod"
        mass = 2.0
        inertia = 0.2
        mass_centre = [0.5, 0.0]
        [[joints]]
        name = "hinge"
        kind = "revolute"
        parent = "cart"
        child = "rod"
        point = [0.0, 0.0]
        coordinate = "phi"
        [[constraints]]
        name = "pin"
        kind = "revolute"
        body_a = "ground"
        point_a = [1.0, 0.0]
        body_b = "rod"
        [initial.positions]
        phi = 0.0
        [run]
        speed = 0.0
        step = 0.001
        end_time = 2.0
    "#;

/// A cut to the ground under a free basebody ([`PINNED_ROD`]), swinging
/// under gravity. Every method that takes it gives one motion (the
/// superelement method refuses it:
/// `the_superelement_method_refuses_loops_it_does_not_cover_with_the_reason`).
#[test]
fn a_free_basebody_pinned_to_the_ground_moves_alike_in_every_method() {
    let model = Arc::new(Model::from_toml(PINNED_ROD, Path::new(".")).unwrap());
    assert_eq!(model.mobility(&model.loops().initial().unwrap().q).dof, 2);
    let options = RunOptions::from_model(&model);
    let reference = simulate(&model, Method::Recursive, &options).unwrap();
    // The rod swings about the pin (the cart, hinged at its mass centre,
    // does not turn).
    let swing = reference.column("phi").unwrap().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(swing > 0.5, "the rod swings by {swing} rad only");
    for method in [Method::VelocityTransform, Method::Cartesian] {
        let run = simulate(&model, method, &options).unwrap();
        for name in ["x_B", "y_B", "theta_B", "phi"] {
            let (a, b) = (run.column(name).unwrap(), reference.column(name).unwrap());
            let worst = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0f64, f64::max);
            assert!(worst < 1e-8, "{} {name}: {worst:e} from the recursive formula", method.name());
        }
    }
}

/// The Cartesian method's joint reactions carry the cuts' share: in one
/// four-bar the coupler hangs from crank 0's tip by a tree joint and from
/// crank 1's by the cut; the two cranks move alike, so their pivots carry
/// the same reaction, `13.715 N` up at the start (without the cut's share
/// crank 1's pivot would carry its own weight only).
#[test]
fn cartesian_reactions_carry_the_cuts_share() {
    use vehsim::cartesian::{Cartesian, CartesianOptions};
    use vehsim::model::Formulation;
    let model = Arc::new(
        Model::from_toml(&vehsim::models::four_bar_chain_toml(1), Path::new(".")).unwrap(),
    );
    let initial = model.loops().initial().unwrap();
    let mut cartesian = Cartesian::new(model.clone(), CartesianOptions::default()).unwrap();
    // The plane's state: (x, y, θ) of every body, then their rates.
    let nb = 3 * model.bodies().len();
    let mut state = vec![0.0; 2 * nb];
    cartesian.initial_state(&initial.q, &initial.v, &mut state).unwrap();
    let mut qdd = vec![0.0; nb];
    cartesian.accelerations(&state[..nb], &state[nb..], &mut qdd).unwrap();
    let reactions = cartesian.reactions();
    // Bodies: ground, crank_0, crank_1, coupler_1.
    let (pivot_0, pivot_1) = (reactions[0].force, reactions[1].force);
    // Upright, turning at 1 rad/s: the crank's weight less its mass
    // centre's centripetal 0.5 m/s², and half the coupler's, less its 1
    // m/s²: 9.81 − 0.5 + (9.81 − 1) / 2 = 13.715 N up.
    assert!((pivot_0.y - 13.715).abs() < 1e-9, "crank 0's pivot carries {pivot_0:?}");
    assert!((pivot_0 - pivot_1).norm() < 1e-9 * pivot_0.norm(), "{pivot_0:?} against {pivot_1:?}");
}

/// A four-bar corner on a free chassis whose first link (the kinematic
/// superelement's first independent coordinate) is a rocker: at
/// t = 0.088 s it reaches its limit and turns back while the coupler goes
/// on, where `G_d` of the first partition is singular (found by
/// `tests/loop_properties.rs`: the superelement method stopped there).
const ROCKER_CORNER: &str = r#"
name = "random-four-bar-corners"
gravity = 9.81

[[bodies]]
name = "chassis"
basebody = true
mass = 300.0
inertia = 120.0

[[bodies]]
name = "link_a_0"
mass = 1.0
inertia = 0.02
mass_centre = [0.04904446084388839, -0.2854657581816752]

[[bodies]]
name = "coupler_0"
mass = 1.0
inertia = 0.02
mass_centre = [0.12404446084388839, -0.4744707399825344]

[[bodies]]
name = "link_b_0"
mass = 1.0
inertia = 0.02
mass_centre = [0.22499999999999998, -0.37043112883430995]

[[joints]]
name = "a0"
kind = "revolute"
parent = "chassis"
child = "link_a_0"
point = [0.0, -0.1]
coordinate = "a0"

[[joints]]
name = "t0"
kind = "revolute"
parent = "link_a_0"
child = "coupler_0"
point = [0.09808892168777678, -0.4709315163633504]
coordinate = "t0"

[[joints]]
name = "b0"
kind = "revolute"
parent = "chassis"
child = "link_b_0"
point = [0.3, -0.2628522940669015]
coordinate = "b0"

[[constraints]]
name = "cut0"
kind = "revolute"
body_a = "coupler_0"
point_a = [0.15, -0.4780099636017184]
body_b = "link_b_0"

[initial.positions]
y_B = 0.5
a0 = 0.0

[initial.rates]
x_B = 0.0
y_B = 0.0
theta_B = 0.0
a0 = -1.5267502272703637

[run]
speed = 0.0
step = 0.001
end_time = 0.2
"#;

#[test]
fn a_kinematic_superelement_changes_its_independent_coordinate_through_a_rockers_limit() {
    let model = Arc::new(Model::from_toml(ROCKER_CORNER, Path::new(".")).unwrap());
    let options = RunOptions::from_model(&model);
    let reference = simulate(&model, Method::Recursive, &options).unwrap();
    let run = simulate(&model, Method::Superelement, &options).unwrap();
    // The rocker turns back within the run.
    let rate = reference.column("a0_dot").unwrap();
    assert!(rate[0] < 0.0 && *rate.last().unwrap() > 0.0);
    for name in ["a0", "t0", "b0", "y_B", "theta_B"] {
        let (a, b) = (reference.column(name).unwrap(), run.column(name).unwrap());
        let worst = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(worst < 1e-9, "{name}: {worst:e} from the recursive formula");
    }
}

#[test]
fn the_comparison_of_a_four_bar_through_its_flat_positions_allows_each_methods_own_error() {
    // One four-bar over its 20 s: the Cartesian method ends 6.9e-7 rad
    // from the recursive formula, beyond the fixed 1e-8 of the largest
    // angle, within its own and the recursive formula's discretization
    // errors (each run against itself at half the step).
    let model = Arc::new(
        Model::from_toml(&vehsim::models::four_bar_chain_toml(1), Path::new(".")).unwrap(),
    );
    let c =
        vehsim::compare::compare(&model, &RunOptions::from_model(&model), 1, |_, _, _| {}).unwrap();
    c.check().unwrap();
    let run = |m: Method| c.runs.iter().find(|r| r.method == m).unwrap();
    let (cartesian, reference) = (run(Method::Cartesian), run(Method::Recursive));
    let fixed = vehsim::compare::tolerance(
        Method::Cartesian,
        RunOptions::from_model(&model).formulation.stabilization,
        vehsim::compare::Compared::of(&model),
        &reference.trajectory,
        &model,
    );
    assert!(!cartesian.deviation.within(&fixed), "{} within {}", cartesian.deviation, fixed);
    let (own, theirs) = (cartesian.discretization.unwrap(), reference.discretization.unwrap());
    let allowed = own.plus(&theirs).scaled(vehsim::compare::DISCRETIZATION_FACTOR);
    assert!(cartesian.deviation.within(&allowed));
    // The estimates are errors of a few 1e-7 rad, not a blanket allowance.
    assert!(own.values[0] < 1e-6 && theirs.values[0] < 1e-6, "{own} {theirs}");
    // A method within the fixed allowance is not measured again.
    assert!(run(Method::Superelement).discretization.is_none());
}

#[test]
fn baumgarte_holds_the_loops_of_the_relative_coordinate_methods_without_projection() {
    // Andrews' mechanism with Φ̈ + 2α Φ̇ + β² Φ = 0 (α = β = 10 /s) and no
    // projection: the loops drift, but stay within 1e-10 m, and the
    // positions at 0.03 s keep the reference to 1e-7 rad (1.1e-9 rad with
    // projection, 7.4e-9 rad measured with Baumgarte).
    let model = Arc::new(shipped("andrews.toml"));
    for method in [Method::VelocityTransform, Method::Recursive] {
        let mut options = RunOptions::from_model(&model);
        options.formulation.stabilization = vehsim::cartesian::Stabilization::BAUMGARTE;
        let run = simulate(&model, method, &options).unwrap();
        let violation =
            run.column("constraint_violation").unwrap().iter().fold(0.0f64, |m, x| m.max(*x));
        assert!(violation > 5e-12 && violation < 1e-10, "{}: |Φ| {violation:e}", method.name());
        let last = |name: &str| *run.column(name).unwrap().last().unwrap();
        for (name, reference) in ANDREWS_AT_0_03 {
            let error = (last(name) - reference).abs();
            assert!(error < 1e-7, "{} {name}: {error:e}", method.name());
        }
    }
}

#[test]
fn a_mechanism_its_constraints_lock_is_refused_by_every_method_and_analysis() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/locked-triangle.toml");
    let model = Arc::new(vehsim::load_model(&path).unwrap());
    let q = &model.loops().initial().map_or_else(
        || {
            let mut q = model.tree().basebody().origin_coordinates().to_vec();
            q.resize(model.nq(), 0.0);
            q
        },
        |i| i.q.clone(),
    );
    assert_eq!(model.mobility(q).dof, 0);
    for method in Method::ALL {
        let e = simulate(&model, method, &RunOptions::from_model(&model)).unwrap_err().to_string();
        let expected = if method == Method::Superelement {
            "its subsystem (a, b) is locked by its loops"
        } else {
            "the model is locked by its constraints: rank 5 of its constraint rows fixes all 5 tree velocities (0 degrees of freedom)"
        };
        assert!(e.contains(expected), "{}: {e}", method.name());
    }
    let e = vehsim::analysis::modes_by(
        &model,
        Method::Recursive,
        &RunOptions::from_model(&model),
        vehsim::analysis::Damping::Mean,
    )
    .unwrap_err()
    .to_string();
    assert_eq!(e, "the model is locked by its constraints (0 degrees of freedom): it has no modes");
}

#[test]
fn a_reference_given_wrong_is_a_one_line_error() {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("models/andrews.toml"))
            .unwrap();
    for (from, to, expected) in [
        (
            "time = 0.03\n",
            "time = 0.5\n",
            "reference: time must be a time the run reaches, from 0 to its end_time 0.03 s, got 0.5",
        ),
        (
            "tolerance = 1e-6",
            "tolerance = 0.0",
            "reference: tolerance must be a positive finite number, got 0",
        ),
        (
            "values = { beta =",
            "values = { betta = 1.0, beta =",
            "reference: values must be the run's coordinate, rate and acceleration columns, got 'betta'",
        ),
    ] {
        let e =
            Model::from_toml(&text.replacen(from, to, 1), Path::new(".")).unwrap_err().to_string();
        assert_eq!(e, expected);
    }
}
