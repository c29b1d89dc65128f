//! Tree joints of several degrees of freedom and welds
//! (`shared/spec/closed-loops.md`: spherical, universal, cylindrical,
//! fixed), each a chain of one-coordinate joints through massless bodies
//! or one welded body: checked against what they must do, by every method.

use std::path::Path;
use std::sync::Arc;

use nalgebra::Vector3;
use vehsim::model::Model;
use vehsim::{Method, RunOptions, Trajectory, simulate};

/// The methods that run a tree with joints of several coordinates: the
/// superelement method's catalogue has none (it refuses them), but it
/// takes them inside a loop (a kinematic superelement).
const TREE_METHODS: [Method; 3] = [Method::Cartesian, Method::VelocityTransform, Method::Recursive];

/// A fixed ground carrying `body` on `joint` (TOML), gravity along −Z.
fn rig(body: &str, joint: &str, initial: &str) -> Model {
    let text = format!(
        r#"
name = "rig"
space = "spatial"
gravity = 9.81

[[bodies]]
name = "ground"
basebody = true
fixed = true
mass = 1.0
inertia = {{ xx = 1.0, yy = 1.0, zz = 1.0 }}
{body}
{joint}
{initial}
[run]
speed = 0.0
step = 0.001
end_time = 1.0
"#
    );
    Model::from_toml(&text, Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
}

const ROD: &str = r#"
[[bodies]]
name = "rod"
mass = 2.0
inertia = { xx = 0.17, yy = 0.17, zz = 0.01 }
mass_centre = [0.0, 0.0, -0.5]
"#;

fn run(model: &Arc<Model>, method: Method) -> Trajectory {
    simulate(model, method, &RunOptions::from_model(model))
        .unwrap_or_else(|e| panic!("{}: {e}", method.name()))
}

fn largest_difference(a: &Trajectory, b: &Trajectory, columns: &[&str]) -> f64 {
    columns
        .iter()
        .flat_map(|c| {
            let (x, y) = (a.column(c).unwrap(), b.column(c).unwrap());
            x.into_iter().zip(y).map(|(p, q)| (p - q).abs()).collect::<Vec<_>>()
        })
        .fold(0.0, f64::max)
}

/// Each row's (energy, angular momentum about the vertical through the
/// origin) from the row's coordinates.
fn invariants(model: &Model, run: &Trajectory) -> Vec<(f64, f64)> {
    let tree = model.tree();
    let mut state = tree.new_state();
    vehsim_suite::states(model, run)
        .map(|(q, v)| {
            tree.update(&mut state, &q, &v);
            let mut lz = 0.0;
            for (i, body) in model.bodies().iter().enumerate().skip(1) {
                let b = state.body(i);
                let (c, v) = (b.mass_centre(), b.mass_centre_velocity());
                // The body's inertia is in its own frame.
                let w = b.rotation.transpose() * b.angular_velocity;
                let spin = b.rotation * (body.inertia * w);
                lz += body.mass * c.cross(&v).z + spin.z;
            }
            (vehsim_suite::energy(model, &q, &v), lz)
        })
        .collect()
}

#[test]
fn a_spherical_pendulum_keeps_its_energy_and_its_angular_momentum_about_the_vertical() {
    let joint = r#"
[[joints]]
name = "ball"
kind = "spherical"
parent = "ground"
child = "rod"
point = [0.0, 0.0, 0.0]
"#;
    let initial =
        "[initial.positions]\nball_x = 0.5\n[initial.rates]\nball_y = 1.5\nball_z = 0.7\n";
    let model = Arc::new(rig(ROD, joint, initial));
    assert_eq!(model.coordinates()[7..], ["ball_x", "ball_y", "ball_z"]);
    assert_eq!(model.mobility(&model.loops().initial().unwrap().q).dof, 3);
    let reference = run(&model, Method::Recursive);
    for method in TREE_METHODS {
        let r = run(&model, method);
        let inv = invariants(&model, &r);
        let (e0, l0) = inv[0];
        assert!(l0.abs() > 0.1, "the test needs a swirl: L_z = {l0}");
        for (e, l) in &inv {
            assert!((e - e0).abs() < 1e-7, "{}: energy {e} from {e0}", method.name());
            assert!((l - l0).abs() < 1e-7, "{}: L_z {l} from {l0}", method.name());
        }
        let d = largest_difference(&r, &reference, &["ball_x", "ball_y", "ball_z"]);
        assert!(d < 1e-9, "{}: {d:e} rad from the recursive formula", method.name());
    }
    // The pendulum swings far: not a small-angle check.
    let y = reference.column("ball_y").unwrap();
    let (low, high) = y.iter().fold((0.0f64, 0.0f64), |(l, h), a| (l.min(*a), h.max(*a)));
    assert!(high - low > 0.5, "ball_y from {low} to {high}");
}

#[test]
fn a_body_on_a_cylindrical_joint_falls_along_it_and_spins_at_its_rate() {
    let joint = r#"
[[joints]]
name = "slide"
kind = "cylindrical"
parent = "ground"
child = "rod"
point = [0.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
"#;
    let initial = "[initial.rates]\nslide_d = 0.4\nslide_phi = 3.0\n";
    let model = Arc::new(rig(ROD, joint, initial));
    for method in TREE_METHODS {
        let r = run(&model, method);
        let (t, d, phi) =
            (r.column("t").unwrap(), r.column("slide_d").unwrap(), r.column("slide_phi").unwrap());
        for k in 0..t.len() {
            let fall = 0.4 * t[k] - 0.5 * 9.81 * t[k] * t[k];
            assert!((d[k] - fall).abs() < 1e-9, "{}: d {} against {fall}", method.name(), d[k]);
            assert!((phi[k] - 3.0 * t[k]).abs() < 1e-9, "{}: phi {}", method.name(), phi[k]);
        }
    }
}

#[test]
fn a_rod_on_a_universal_joint_never_turns_about_the_normal_of_its_cross() {
    let joint = r#"
[[joints]]
name = "cross"
kind = "universal"
parent = "ground"
child = "rod"
point = [0.0, 0.0, 0.0]
axis = [1.0, 0.0, 0.0]
axis_b = [0.0, 1.0, 0.0]
"#;
    let initial = "[initial.positions]\ncross_1 = 0.4\n[initial.rates]\ncross_2 = 2.0\n";
    let model = Arc::new(rig(ROD, joint, initial));
    assert_eq!(model.mobility(&model.loops().initial().unwrap().q).dof, 2);
    let tree = model.tree();
    let rod = tree.topology().body_index("rod").unwrap();
    let reference_frame = tree.reference_frames()[rod].rotation;
    let reference = run(&model, Method::Recursive);
    for method in TREE_METHODS {
        let r = run(&model, method);
        let inv = invariants(&model, &r);
        for (e, _) in &inv {
            assert!((e - inv[0].0).abs() < 1e-7, "{}: energy {e}", method.name());
        }
        let d = largest_difference(&r, &reference, &["cross_1", "cross_2"]);
        assert!(d < 1e-9, "{}: {d:e} rad from the recursive formula", method.name());
        // The cross's arms are the ground's X and the rod's own y axis
        // (`R_x(a) R_y(b) e_y = R_x(a) e_y`): the rod turns about those
        // two only, never about their normal.
        let mut state = tree.new_state();
        let mut largest = 0.0f64;
        for (q, v) in vehsim_suite::states(&model, &r) {
            tree.update(&mut state, &q, &v);
            let b = state.body(rod);
            // The body frame is the joint's DH frame: the reference axes
            // turned as the rod turned.
            let turn = b.rotation * reference_frame.transpose();
            let normal = Vector3::x().cross(&(turn * Vector3::y()));
            largest = largest.max(b.angular_velocity.dot(&normal).abs());
        }
        assert!(largest < 1e-9, "{}: turns about the normal at {largest:e} rad/s", method.name());
    }
}

#[test]
fn a_weld_is_the_one_rigid_body_of_the_two() {
    // A quarter car whose wheel carries a brake disc welded off its
    // centre, against the same car with the two bodies summed by hand.
    let car = |wheel: &str, extra: &str| {
        format!(
            r#"
name = "quarter-car"
[[bodies]]
name = "body"
basebody = true
mass = 300.0
inertia = 100.0
{wheel}
[[joints]]
name = "strut"
kind = "translational"
parent = "body"
child = "wheel"
point = [0.2, 0.0]
axis = [0.0, -1.0]
{extra}
[[springs]]
joint = "strut"
stiffness = 2.0e4
free_length = 0.4
[[tires]]
body = "wheel"
radius = 0.3
stiffness = 2.0e5
damping = 100.0
[run]
speed = 5.0
step = 0.001
end_time = 1.0
[road]
kind = "bump"
height = 0.05
length = 1.2
start = 1.0
"#
        )
    };
    let welded = car(
        "[[bodies]]\nname = \"wheel\"\nmass = 40.0\ninertia = 1.0\n[[bodies]]\nname = \"disc\"\nmass = 8.0\ninertia = 0.1\nmass_centre = [0.3, -0.05]\n",
        "[[joints]]\nname = \"hub\"\nkind = \"fixed\"\nparent = \"wheel\"\nchild = \"disc\"\npoint = [0.2, 0.0]\n",
    );
    // Summed: mass 48 kg at (40 (0.2, 0) + 8 (0.3, -0.05)) / 48; the
    // moments about it by parallel axes.
    let c = Vector3::new((40.0 * 0.2 + 8.0 * 0.3) / 48.0, -8.0 * 0.05 / 48.0, 0.0);
    let arm = |p: Vector3<f64>| (p - c).norm_squared();
    let j = 1.0
        + 40.0 * arm(Vector3::new(0.2, 0.0, 0.0))
        + 0.1
        + 8.0 * arm(Vector3::new(0.3, -0.05, 0.0));
    let summed = car(
        &format!(
            "[[bodies]]\nname = \"wheel\"\nmass = 48.0\ninertia = {j}\nmass_centre = [{}, {}]\n",
            c.x, c.y
        ),
        "",
    )
    // The tire stays at the wheel's own centre, which the weld does not move.
    .replace("body = \"wheel\"\nradius", "body = \"wheel\"\npoint = [0.2, 0.0]\nradius");
    assert!(summed.contains("point = [0.2, 0.0]\nradius"));
    let (a, b) = (
        Arc::new(Model::from_toml(&welded, Path::new(".")).unwrap()),
        Arc::new(Model::from_toml(&summed, Path::new(".")).unwrap()),
    );
    assert_eq!(a.coordinates(), b.coordinates());
    for method in Method::ALL {
        let (x, y) = (run(&a, method), run(&b, method));
        let d = largest_difference(&x, &y, &["y_B", "theta_B", "d_2", "y_B_ddot"]);
        assert!(d < 1e-9, "{}: {d:e} apart", method.name());
    }
}

/// One HMMWV front-left double wishbone on a fixed chassis
/// (`shared/spec/hmmwv.md`'s hardpoints; the file says what is chosen):
/// the upright on a spherical joint, the wheel welded to it, a spherical
/// cut and the tie rod's distance cut.
const DOUBLE_WISHBONE: &str = include_str!("data/double-wishbone-corner.toml");

#[test]
fn a_double_wishbone_corner_has_one_degree_of_freedom_and_moves_alike_in_every_method() {
    let model = Arc::new(Model::from_toml(DOUBLE_WISHBONE, Path::new(".")).unwrap());
    let initial = model.loops().initial().unwrap();
    let mobility = model.mobility(&initial.q);
    assert_eq!((mobility.tree, mobility.rank, mobility.dof), (11, 10, 1));
    let se = vehsim::superelement::Superelement::new(model.clone()).unwrap();
    assert_eq!(se.subsystems().len(), 1, "the corner is one kinematic superelement");
    let reference = run(&model, Method::Recursive);
    let columns = ["lca_fl", "uca_fl", "lca_ball_x", "lca_ball_y", "lca_ball_z"];
    for method in Method::ALL {
        let r = run(&model, method);
        let d = largest_difference(&r, &reference, &columns);
        let allowed = if method == Method::Recursive { 0.0 } else { 1e-9 };
        assert!(d <= allowed, "{}: {d:e} rad from the recursive formula", method.name());
    }
    // The corner moves: the arm drops by a fifth of a radian and more.
    let lca = reference.column("lca_fl").unwrap();
    assert!(lca.iter().fold(0.0f64, |m, a| m.min(*a)) < -0.2);
    // Its equilibrium and its one mode, on the constraint manifold, alike.
    let sets = vehsim::analysis::modes_by_methods(
        &model,
        &Method::ALL,
        &RunOptions::from_model(&model),
        vehsim::analysis::Damping::Mean,
    )
    .unwrap();
    assert_eq!(sets.sets.len(), 4);
    for (method, modes) in &sets.sets {
        assert_eq!(modes.len(), 1, "{}", method.name());
        assert!((modes[0].frequency_hz - 2.2175078).abs() < 1e-6, "{}: {modes:?}", method.name());
    }
    assert!(sets.difference.unwrap().within_tolerance());
}

/// The Cartesian method's tree factorization pivots each massless link
/// with its parent joint; its runs equal those by the dense LU of Eq. (2)
/// on the corner and on the whole HMMWV (four corners of three links).
#[test]
fn the_cartesian_tree_solver_equals_the_dense_lu_through_massless_links() {
    use vehsim::cartesian::{Cartesian, CartesianOptions, KktSolver};
    // The HMMWV's front wheels start on the bump's first centimetres (the
    // dense LU of its 240 rows is slow unoptimized: few steps).
    let hmmwv = include_str!("../models/hmmwv.toml").replace("start_x = 0.0", "start_x = 1.56");
    for (text, steps) in [(DOUBLE_WISHBONE, 300), (hmmwv.as_str(), 20)] {
        let model = Arc::new(Model::from_toml(text, Path::new(".")).unwrap());
        let mut options = RunOptions::from_model(&model);
        options.end_time = steps as f64 * options.step;
        let runs: Vec<Trajectory> = [KktSolver::Tree, KktSolver::Dense]
            .into_iter()
            .map(|solver| {
                let cartesian = CartesianOptions { solver, ..CartesianOptions::default() };
                let mut c = Cartesian::new(model.clone(), cartesian).unwrap();
                vehsim::run(&mut c, &options).unwrap()
            })
            .collect();
        let columns: Vec<&str> = runs[0].columns()[1..].iter().map(String::as_str).collect();
        let d = largest_difference(&runs[0], &runs[1], &columns);
        assert!(d < 1e-9, "{}: the solvers differ by {d:e}", model.name());
        // The corner's arm moves, so the comparison is not of rest states.
        let lca = runs[0].column("lca_fl").unwrap();
        assert!(
            (lca[steps] - lca[0]).abs() > 1e-4,
            "{}: {} to {}",
            model.name(),
            lca[0],
            lca[steps]
        );
    }
}

#[test]
fn joints_of_several_coordinates_given_wrong_are_one_line_errors() {
    let spatial = |joint: &str| {
        Model::from_toml(
            &format!(
                "name = \"x\"\nspace = \"spatial\"\n[[bodies]]\nname = \"ground\"\nbasebody = true\nfixed = true\nmass = 1.0\ninertia = {{ xx = 1.0, yy = 1.0, zz = 1.0 }}\n{ROD}\n[[bodies]]\nname = \"tip\"\nmass = 1.0\ninertia = {{ xx = 0.1, yy = 0.1, zz = 0.1 }}\nmass_centre = [0.0, 0.0, -1.0]\n[[joints]]\nname = \"pin\"\nkind = \"revolute\"\nparent = \"ground\"\nchild = \"rod\"\npoint = [0.0, 0.0, 0.0]\naxis = [1.0, 0.0, 0.0]\n{joint}\n[run]\nspeed = 0.0\nstep = 0.001\nend_time = 1.0\n"
            ),
            Path::new("."),
        )
        .unwrap_err()
        .to_string()
    };
    let joint = |kind: &str, rest: &str| {
        format!(
            "[[joints]]\nname = \"j\"\nkind = \"{kind}\"\nparent = \"rod\"\nchild = \"tip\"\npoint = [0.0, 0.0, -1.0]\n{rest}"
        )
    };
    for (text, expected) in [
        (
            joint("universal", "axis = [1.0, 0.0, 0.0]\naxis_b = [1.0, 1.0, 0.0]\n"),
            "joint 'j': a universal joint's axes must be perpendicular, and axis and axis_b are 45.000 degrees apart",
        ),
        (
            joint("universal", "axis = [1.0, 0.0, 0.0]\n"),
            "joint 'j': a universal joint needs axis_b",
        ),
        (
            joint("spherical", "axis = [1.0, 0.0, 0.0]\n"),
            "joint 'j': a spherical joint has no axis",
        ),
        (joint("cylindrical", ""), "joint 'j': a cylindrical joint needs axis"),
        (
            joint("revolute", "axis = [1.0, 0.0, 0.0]\naxis_b = [0.0, 1.0, 0.0]\n"),
            "joint 'j': axis_b is for a universal joint only",
        ),
        (
            joint("spherical", "")
                + "[[springs]]\njoint = \"j\"\nstiffness = 1.0\nfree_length = 0.0\n",
            "joint 'j': springs[0] acts along one joint variable, and a spherical joint has 3",
        ),
    ] {
        let e = spatial(&text);
        assert!(e.starts_with(expected), "{e}\n  expected: {expected}");
        assert!(!e.contains('\n'), "{e}");
    }
    // The tree's own errors still reach the user through the chains.
    let twice = "[[joints]]\nname = \"j\"\nkind = \"spherical\"\nparent = \"ground\"\nchild = \"rod\"\npoint = [0.0, 0.0, 0.0]\n";
    assert!(spatial(twice).starts_with("body 'rod' has two parents (joints 'pin' and 'j')"));
    let ghost = "[[joints]]\nname = \"j\"\nkind = \"universal\"\nparent = \"rod\"\nchild = \"ghost\"\npoint = [0.0, 0.0, 0.0]\naxis = [1.0, 0.0, 0.0]\naxis_b = [0.0, 1.0, 0.0]\n";
    assert_eq!(spatial(ghost), "joint 'j' refers to unknown body 'ghost'");
    // A spherical joint in the plane; a weld to the basebody.
    let planar = Model::from_toml(
        "name = \"x\"\n[[bodies]]\nname = \"b\"\nbasebody = true\nmass = 1.0\ninertia = 1.0\n[[bodies]]\nname = \"c\"\nmass = 1.0\ninertia = 1.0\n[[joints]]\nname = \"j\"\nkind = \"spherical\"\nparent = \"b\"\nchild = \"c\"\npoint = [0.0, 0.0]\n[run]\nspeed = 0.0\nstep = 0.001\nend_time = 1.0\n",
        Path::new("."),
    )
    .unwrap_err()
    .to_string();
    assert_eq!(planar, "joint 'j': a spherical joint needs a spatial model (space = \"spatial\")");
    let weld = Model::from_toml(
        "name = \"x\"\n[[bodies]]\nname = \"b\"\nbasebody = true\nmass = 1.0\ninertia = 1.0\n[[bodies]]\nname = \"c\"\nmass = 1.0\ninertia = 1.0\n[[joints]]\nname = \"j\"\nkind = \"fixed\"\nparent = \"b\"\nchild = \"c\"\npoint = [0.0, 0.0]\n[run]\nspeed = 0.0\nstep = 0.001\nend_time = 1.0\n",
        Path::new("."),
    )
    .unwrap_err()
    .to_string();
    assert!(weld.starts_with("joint 'j': a fixed joint to the basebody"), "{weld}");
}
