use std::path::Path;

use approx::assert_relative_eq;
use vehsim_topology::TopologyError;

use crate::*;

/// A two-axle vehicle: a chassis, a front wheel on a strut, a rear trailing arm.
pub(crate) const BASE: &str = r#"
name = "test-car"
[[bodies]]
name = "chassis"
basebody = true
mass = 1000.0
inertia = 2000.0
[[bodies]]
name = "front"
mass = 50.0
inertia = 1.0
[[bodies]]
name = "arm"
mass = 40.0
inertia = 2.0
mass_centre = [-1.3, -0.3]
[[joints]]
name = "strut"
kind = "translational"
parent = "chassis"
child = "front"
point = [1.2, -0.2]
axis = [0.0, -1.0]
[[joints]]
name = "pivot"
kind = "revolute"
parent = "chassis"
child = "arm"
point = [-1.0, -0.3]
[[springs]]
name = "front_spring"
joint = "strut"
stiffness = 5.0e4
free_length = 0.4
[[springs]]
name = "arm_spring"
joint = "pivot"
stiffness = 2.0e4
free_length = 0.0
[[dampers]]
joint = "strut"
rebound = 1000.0
compression = 2000.0
[[tires]]
name = "front_tire"
body = "front"
radius = 0.3
stiffness = 2.0e5
damping = 100.0
[[tires]]
name = "rear_tire"
body = "arm"
point = [-1.6, -0.3]
radius = 0.3
stiffness = 2.0e5
damping = 100.0
[run]
speed = 2.0
step = 0.001
end_time = 1.0
"#;

pub(crate) fn load(text: &str) -> Result<Model, ModelError> {
    Model::from_toml(text, Path::new("."))
}

fn with(from: &str, to: &str) -> Result<Model, ModelError> {
    assert!(BASE.contains(from), "test edit does not apply: {from}");
    load(&BASE.replacen(from, to, 1))
}

fn field(e: ModelError) -> (String, String) {
    match e {
        ModelError::Field { location, field, .. } => (location, field),
        other => panic!("expected a field error, got {other:?}"),
    }
}

#[test]
fn base_model_builds_with_default_names() {
    let m = load(BASE).unwrap();
    assert_eq!(m.coordinates(), ["x_B", "y_B", "theta_B", "d_2", "phi_3"]);
    assert_eq!(m.dof(), 5);
    assert_eq!(m.topology().path_matrix().to_string(), "[[1,0,0],[1,1,0],[1,0,1]]");
    assert_relative_eq!(m.total_mass(), 1090.0);
    assert_eq!(m.tires()[1].name, "rear_tire");
    // The rear tire is 0.3 m behind the arm's mass centre at the reference.
    assert_relative_eq!(
        m.tires()[1].offset,
        nalgebra::Vector3::new(-0.3, 0.0, 0.0),
        epsilon = 1e-15
    );
    assert!(m.tree().is_planar());
}

#[test]
fn description_round_trips_through_toml() {
    let m = load(BASE).unwrap();
    let text = m.description().unwrap().to_toml().unwrap();
    let back = load(&text).unwrap();
    assert_eq!(back, m);
}

#[test]
fn equilibrium_balances_every_coordinate() {
    let m = load(BASE).unwrap();
    let eq = m.static_equilibrium(0.0, &EquilibriumOptions::default()).unwrap();
    assert!(eq.residual <= 1e-10, "residual {}", eq.residual);
    assert!(eq.forces[1..].iter().all(|f| f.abs() <= 1e-10));
    // No horizontal force: the held x_B needs none either.
    assert!(eq.forces[0].abs() <= 1e-9);
    assert_relative_eq!(
        eq.tire_forces.iter().sum::<f64>(),
        m.total_mass() * 9.81,
        max_relative = 1e-12
    );
}

#[test]
fn equilibrium_without_support_is_an_error_not_a_guess() {
    // Without the rear tire nothing holds the chassis' pitch.
    let start = BASE.find("[[tires]]\nname = \"rear_tire\"").unwrap();
    let end = BASE.find("[run]").unwrap();
    let m = load(&format!("{}{}", &BASE[..start], &BASE[end..])).unwrap();
    let e = m.static_equilibrium(0.0, &EquilibriumOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with("static equilibrium not found"), "{e}");
}

#[test]
fn zero_or_negative_mass_and_inertia() {
    assert_eq!(
        field(with("mass = 50.0", "mass = 0.0").unwrap_err()),
        ("body 'front'".into(), "mass".into())
    );
    let e = with("mass = 50.0", "mass = -5.0").unwrap_err();
    assert_eq!(e.to_string(), "body 'front': mass must be a positive finite number, got -5");
    assert_eq!(
        field(with("inertia = 2.0", "inertia = 0.0").unwrap_err()),
        ("body 'arm'".into(), "inertia".into())
    );
}

#[test]
fn non_finite_numbers() {
    assert_eq!(
        field(with("mass = 50.0", "mass = nan").unwrap_err()),
        ("body 'front'".into(), "mass".into())
    );
    let e = with("point = [1.2, -0.2]", "point = [inf, -0.2]").unwrap_err();
    assert_eq!(
        e.to_string(),
        "joint 'strut': point must be a vector of finite numbers, got [inf, -0.2]"
    );
    assert_eq!(
        field(with("stiffness = 5.0e4", "stiffness = inf").unwrap_err()),
        ("spring 'front_spring'".into(), "stiffness".into())
    );
}

#[test]
fn zero_length_and_non_planar_axes() {
    let e = with("axis = [0.0, -1.0]", "axis = [0.0, 0.0]").unwrap_err();
    assert_eq!(e.to_string(), "joint 'strut': the axis [0, 0, 0] has zero length");
    let e = with("axis = [0.0, -1.0]", "axis = [0.0, -1.0, 0.5]").unwrap_err();
    assert!(matches!(&e, ModelError::Joint { joint, .. } if joint == "strut"), "{e}");
    assert!(e.to_string().contains("not planar"));
    let e = with("axis = [0.0, -1.0]\n", "").unwrap_err();
    assert_eq!(e.to_string(), "joint 'strut': a translational joint needs an axis");
    let e = with("point = [1.2, -0.2]", "point = [1.2]").unwrap_err();
    assert_eq!(e.to_string(), "joint 'strut': point must be a vector of 2 or 3 numbers, got [1.2]");
}

#[test]
fn force_elements_must_name_existing_joints_and_bodies() {
    let e = with("joint = \"strut\"\nstiffness", "joint = \"strutt\"\nstiffness").unwrap_err();
    assert_eq!(
        e,
        ModelError::UnknownJoint {
            element: "spring 'front_spring'".into(),
            joint: "strutt".into()
        }
    );
    let e = with("joint = \"strut\"\nrebound", "joint = \"nope\"\nrebound").unwrap_err();
    assert_eq!(e.to_string(), "dampers[0]: there is no joint named 'nope'");
    let e = with("body = \"front\"", "body = \"frnt\"").unwrap_err();
    assert_eq!(
        e,
        ModelError::UnknownBody { element: "tire 'front_tire'".into(), body: "frnt".into() }
    );
}

#[test]
fn topology_errors_name_the_body_or_joint() {
    let e = with("child = \"front\"", "child = \"ghost\"").unwrap_err();
    assert_eq!(
        e,
        ModelError::Topology(TopologyError::UnknownBody {
            joint: "strut".into(),
            body: "ghost".into()
        })
    );
    let e = with("child = \"arm\"", "child = \"front\"").unwrap_err();
    assert!(matches!(e, ModelError::Topology(TopologyError::TwoParents { .. })), "{e}");
    let e = with("parent = \"chassis\"\nchild = \"arm\"", "parent = \"arm\"\nchild = \"chassis\"")
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "basebody 'chassis' is the child of joint 'pivot': the basebody has no parent (a loop is closed by a [[constraints]] cut; a basebody held to the ground is `fixed = true`)"
    );
    let detached = BASE.replace(
        "[[joints]]\nname = \"pivot\"\nkind = \"revolute\"\nparent = \"chassis\"\nchild = \"arm\"\npoint = [-1.0, -0.3]\n",
        "",
    );
    let e = load(&detached.replace("joint = \"pivot\"", "joint = \"strut\"")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "body 'arm' is not connected to the basebody 'chassis' (no joint names it as child)"
    );
    let e = with("basebody = true\n", "").unwrap_err();
    assert_eq!(e, ModelError::Topology(TopologyError::NoBasebody));
    let e = with("name = \"front\"\n", "name = \"front\"\nbasebody = true\n").unwrap_err();
    assert!(matches!(e, ModelError::Topology(TopologyError::SeveralBasebodies(_))), "{e}");
    let e = with("name = \"arm\"\nmass", "name = \"front\"\nmass").unwrap_err();
    assert_eq!(e, ModelError::Topology(TopologyError::DuplicateBody("front".into())));
    let e = with("name = \"pivot\"", "name = \"strut\"").unwrap_err();
    assert_eq!(e, ModelError::Topology(TopologyError::DuplicateJoint("strut".into())));
}

#[test]
fn coordinate_names_are_checked() {
    let e = with("axis = [0.0, -1.0]", "axis = [0.0, -1.0]\ncoordinate = \"y_B\"").unwrap_err();
    assert_eq!(e.to_string(), "coordinate 'y_B': two coordinates have this name");
    let e = with("axis = [0.0, -1.0]", "axis = [0.0, -1.0]\ncoordinate = \"d 2\"").unwrap_err();
    assert!(matches!(e, ModelError::Coordinate { .. }), "{e}");
}

#[test]
fn basebody_mass_centre_is_its_origin() {
    let e = with("inertia = 2000.0", "inertia = 2000.0\nmass_centre = [0.1, 0.0]").unwrap_err();
    assert_eq!(field(e), ("body 'chassis'".into(), "mass_centre".into()));
}

#[test]
fn run_settings_are_checked() {
    assert_eq!(
        field(with("step = 0.001", "step = -0.001").unwrap_err()),
        ("run".into(), "step".into())
    );
    assert_eq!(
        field(with("end_time = 1.0", "end_time = 0.0").unwrap_err()),
        ("run".into(), "end_time".into())
    );
    let e = with("step = 0.001", "step = 2.0").unwrap_err();
    assert_eq!(e.to_string(), "run: step must be no larger than end_time (1 s), got 2");
    let e = with("step = 0.001", "step = 1e-9").unwrap_err();
    assert!(e.to_string().contains("at most"), "{e}");
    assert_eq!(
        field(with("speed = 2.0", "speed = nan").unwrap_err()),
        ("run".into(), "speed".into())
    );
}

#[test]
fn syntax_errors_give_line_and_column() {
    let e = load("name = \"x\"\n[[bodies]\n").unwrap_err();
    assert!(matches!(e, ModelError::Syntax { line: 2, .. }), "{e:?}");
    let e = with("stiffness = 5.0e4", "stiffnes = 5.0e4").unwrap_err();
    let ModelError::Syntax { message, .. } = &e else { panic!("{e:?}") };
    assert!(message.contains("unknown field `stiffnes`"), "{message}");
    let e = with("mass = 50.0", "mass = \"heavy\"").unwrap_err();
    assert!(matches!(e, ModelError::Syntax { line: 10, column: 8, .. }), "{e:?}");
    assert!(!e.to_string().contains('\n'));
    let e = load("name = \"x\"\n").unwrap_err();
    assert!(e.to_string().contains("missing field"), "{e}");
}

#[test]
fn roads() {
    let bump = "[run]".to_owned();
    let m = with(&bump, "[road]\nkind = \"bump\"\nheight = 0.1\nlength = 1.2\nstart = 3.2\n[run]")
        .unwrap();
    assert!(matches!(m.ground().track(0), vehsim_forces::RoadProfile::Bump(_)));
    let e = with(&bump, "[road]\nkind = \"bump\"\nheight = 0.1\nlength = -1.2\nstart = 3.2\n[run]")
        .unwrap_err();
    assert_eq!(field(e), ("road".into(), "length".into()));
    let m = with(&bump, "[road]\nkind = \"table\"\npoints = [[0.0, 0.0], [5.0, 0.1]]\ninterpolation = \"cubic\"\n[run]")
        .unwrap();
    assert!(matches!(m.ground().track(0), vehsim_forces::RoadProfile::Table(_)));
    let e = with(&bump, "[road]\nkind = \"table\"\npoints = [[0.0, 0.0]]\n[run]").unwrap_err();
    assert_eq!(e.to_string(), "road: points: a road table needs at least two points, got 1");
    let e = with(&bump, "[road]\nkind = \"table\"\npoints = [[1.0, 0.0], [0.5, 0.1]]\n[run]")
        .unwrap_err();
    assert!(e.to_string().contains("not greater"), "{e}");
    let e =
        with(&bump, "[road]\nkind = \"table\"\nfile = \"no/such/road.csv\"\n[run]").unwrap_err();
    assert!(e.to_string().starts_with("road: cannot read table '"), "{e}");
    assert!(e.to_string().contains("no/such/road.csv"), "{e}");
    let e = with(&bump, "[road]\nkind = \"table\"\n[run]").unwrap_err();
    assert!(e.to_string().contains("exactly one of"), "{e}");
    let e = with(&bump, "[road]\nkind = \"flat\"\nheight = 1.0\n[run]").unwrap_err();
    assert!(e.to_string().contains("unknown field `height`"), "{e}");
    let e = with(&bump, "[road]\nkind = \"bumpy\"\n[run]").unwrap_err();
    assert!(e.to_string().contains("unknown variant `bumpy`"), "{e}");
}

#[test]
fn road_tables_from_files_are_read_relative_to_the_model() {
    let dir = std::env::temp_dir().join(format!("vehsim-model-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("road.csv"), "x,h\n0,0\n10,0.2\n").unwrap();
    let text = BASE.replace("[run]", "[road]\nkind = \"table\"\nfile = \"road.csv\"\n[run]");
    let m = Model::from_toml(&text, &dir).unwrap();
    use vehsim_forces::Road;
    assert_relative_eq!(m.ground().track(0).height(5.0), 0.1);
    std::fs::write(dir.join("road.csv"), "x,h\n0,0\n10,zz\n").unwrap();
    let e = Model::from_toml(&text, &dir).unwrap_err();
    assert!(e.to_string().contains("line 3"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Applied forces: weight at every mass centre, the tire's moment about an
/// off-centre wheel, springs and dampers on the joint variables.
#[test]
fn applied_forces_at_a_state() {
    let m = load(BASE).unwrap();
    let tree = m.tree();
    let mut state = tree.new_state();
    let q = [0.0, 0.8, 0.0, 0.45, 0.1];
    let v = [2.0, 0.0, 0.0, -0.1, 0.0];
    tree.update(&mut state, &q, &v);
    let mut f = m.new_applied_forces();
    m.applied_forces(&state, &q[3..], &v[3..], &mut f);
    assert_relative_eq!(f.joints[0], -5.0e4 * 0.05 + 2000.0 * 0.1);
    assert_relative_eq!(f.joints[1], -2.0e4 * 0.1);
    assert_relative_eq!(f.bodies[0].force.y, -1000.0 * 9.81);
    // Rear wheel centre 0.3 m behind the arm's mass centre (rotated by 0.1 rad).
    let arm = nalgebra::Vector3::new(-0.3 * 0.1f64.cos(), -0.3 * 0.1f64.sin(), 0.0);
    assert_relative_eq!(f.bodies[2].moment.z, arm.x * f.tires[1], epsilon = 1e-9);
}
