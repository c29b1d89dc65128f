//! Point-to-point springs and dampers of every law
//! (`shared/spec/closed-loops.md`: springs linear, bilinear or a table of
//! force against deflection; dampers linear, asymmetric or a table of
//! force against rate), on a mass hanging from the ground.

use std::path::Path;
use std::sync::Arc;

use vehsim::model::{EquilibriumOptions, Model};
use vehsim::{Method, RunOptions, Trajectory, simulate};

/// A 10 kg mass on a vertical slide under a fixed ground, hung from the
/// ground point (0, 0) by `elements` attached at its point (0, −1); its
/// slide's coordinate `d` grows downwards (the length is `1 + d`).
fn hanging(elements: &str, initial: &str) -> Arc<Model> {
    let text = format!(
        r#"
name = "hanging-mass"
gravity = 9.81
[[bodies]]
name = "ground"
basebody = true
fixed = true
mass = 1.0
inertia = 1.0
[[bodies]]
name = "mass"
mass = 10.0
inertia = 0.1
mass_centre = [0.0, -1.0]
[[joints]]
name = "slide"
kind = "translational"
parent = "ground"
child = "mass"
point = [0.0, -1.0]
axis = [0.0, -1.0]
coordinate = "d"
{elements}
{initial}
[run]
speed = 0.0
step = 0.001
end_time = 2.0
"#
    );
    Arc::new(Model::from_toml(&text, Path::new(".")).unwrap_or_else(|e| panic!("{e}")))
}

const TABLE_SPRING: &str = r#"
[[point_springs]]
name = "hanger"
body_a = "ground"
point_a = [0.0, 0.0]
body_b = "mass"
point_b = [0.0, -1.0]
free_length = 0.9
table = [[-0.1, -2000.0], [0.0, 0.0], [0.05, 1000.0], [0.2, 9000.0]]
"#;

fn run(model: &Arc<Model>, method: Method) -> Trajectory {
    simulate(model, method, &RunOptions::from_model(model))
        .unwrap_or_else(|e| panic!("{}: {e}", method.name()))
}

#[test]
fn a_table_spring_carries_the_weight_where_its_table_says() {
    // 98.1 N on the segment from (0, 0) to (0.05, 1000): a deflection of
    // 0.004905 m, the slide at 0.004905 - 0.1.
    let model = hanging(TABLE_SPRING, "");
    let eq = model.static_equilibrium(0.0, &EquilibriumOptions::default()).unwrap();
    let d = eq.q[3];
    assert!((d - (0.004905 - 0.1)).abs() < 1e-12, "d = {d}");
}

/// The largest change of the energy over `method`'s run of `model` in
/// steps of `step`, J, and the energy.
fn drift(model: &Arc<Model>, method: Method, step: f64) -> (f64, f64) {
    let mut options = RunOptions::from_model(model);
    options.step = step;
    let r = simulate(model, method, &options).unwrap();
    let energies: Vec<f64> =
        vehsim_suite::states(model, &r).map(|(q, v)| vehsim_suite::energy(model, &q, &v)).collect();
    (energies.iter().map(|e| (e - energies[0]).abs()).fold(0.0, f64::max), energies[0])
}

#[test]
fn a_table_spring_stores_the_energy_its_force_does_work_against() {
    // Released 0.1 m past the table's last point (its last segment
    // extended) and swinging through three segments: with nothing
    // dissipating, the energy (the table's integral) holds to the
    // integrator's accuracy, which the table's kinks lower: the drift
    // falls with the step (measured 0.75 J of 1824 J at 1 ms and 0.12 J at
    // 0.5 ms, alike in every method), where a wrong integral would stay.
    let model = hanging(TABLE_SPRING, "[initial.positions]\nd = 0.2\n");
    for method in Method::ALL {
        let r = run(&model, method);
        let d = r.column("d").unwrap();
        let (low, high) = d.iter().fold((f64::MAX, f64::MIN), |(l, h), x| (l.min(*x), h.max(*x)));
        assert!(low < -0.1 && high > 0.1, "{}: d from {low} to {high}", method.name());
        let (coarse, energy) = drift(&model, method, 1e-3);
        let (fine, _) = drift(&model, method, 5e-4);
        assert!(
            coarse < 1e-3 * energy && fine < coarse / 4.0,
            "{}: {coarse:e} J, {fine:e} J at half the step",
            method.name()
        );
    }
}

#[test]
fn point_dampers_of_each_law_are_the_joint_damper_they_align_with() {
    let spring = r#"
[[springs]]
joint = "slide"
stiffness = 4000.0
free_length = 0.0
"#;
    let damper = |law: &str| {
        format!(
            "{spring}\n[[point_dampers]]\nname = \"shock\"\nbody_a = \"ground\"\npoint_a = [0.0, 0.0]\nbody_b = \"mass\"\npoint_b = [0.0, -1.0]\n{law}\n"
        )
    };
    let initial = "[initial.positions]\nd = 0.1\n";
    let on_joint =
        |law: &str| hanging(&format!("{spring}\n[[dampers]]\njoint = \"slide\"\n{law}\n"), initial);
    let cases = [
        (
            damper("rebound = 150.0\ncompression = 400.0"),
            on_joint("rebound = 150.0\ncompression = 400.0"),
        ),
        (damper("damping = 250.0"), on_joint("rebound = 250.0\ncompression = 250.0")),
        // A straight table is the linear damper.
        (
            damper("table = [[-1.0, -250.0], [1.0, 250.0]]"),
            on_joint("rebound = 250.0\ncompression = 250.0"),
        ),
    ];
    for (point, joint) in cases {
        let (point, joint) = (hanging(&point, initial), joint);
        for method in Method::ALL {
            let (a, b) = (run(&point, method), run(&joint, method));
            let (x, y) = (a.column("d").unwrap(), b.column("d").unwrap());
            let worst = x.iter().zip(&y).fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
            assert!(worst < 1e-12, "{}: {worst:e} m apart", method.name());
            // And it damps: the swing decays.
            assert!(x.last().unwrap().abs() < 0.5 * x[0].abs(), "{}", method.name());
        }
    }
}

#[test]
fn point_elements_given_wrong_are_one_line_errors() {
    let wrong = |elements: &str| {
        Model::from_toml(
            &format!(
                "name = \"x\"\n[[bodies]]\nname = \"ground\"\nbasebody = true\nfixed = true\nmass = 1.0\ninertia = 1.0\n[[bodies]]\nname = \"mass\"\nmass = 1.0\ninertia = 0.1\n[[joints]]\nname = \"slide\"\nkind = \"translational\"\nparent = \"ground\"\nchild = \"mass\"\npoint = [0.0, -1.0]\naxis = [0.0, -1.0]\n{elements}\n[run]\nspeed = 0.0\nstep = 0.001\nend_time = 1.0\n"
            ),
            Path::new("."),
        )
        .unwrap_err()
        .to_string()
    };
    let spring = |law: &str| {
        format!(
            "[[point_springs]]\nname = \"s\"\nbody_a = \"ground\"\npoint_a = [0.0, 0.0]\nbody_b = \"mass\"\npoint_b = [0.0, -1.0]\nfree_length = 1.0\n{law}\n"
        )
    };
    let damper = |law: &str| {
        format!(
            "[[point_dampers]]\nname = \"c\"\nbody_a = \"ground\"\npoint_a = [0.0, 0.0]\nbody_b = \"mass\"\npoint_b = [0.0, -1.0]\n{law}\n"
        )
    };
    for (text, expected) in [
        (
            spring(""),
            "point spring 's': stiffness must be given, or a table of force against deflection",
        ),
        (
            spring("stiffness = 1.0\ntable = [[0.0, 0.0], [1.0, 1.0]]"),
            "point spring 's': stiffness must be absent when a table is given",
        ),
        (
            spring("table = [[0.0, 0.0]]"),
            "point spring 's': table must be at least two [x, value] points",
        ),
        (
            spring("table = [[0.0, 0.0], [0.0, 1.0]]"),
            "point spring 's': table must be points in strictly increasing x",
        ),
        (
            spring("knee = 0.1\ntable = [[0.0, 0.0], [1.0, 1.0]]"),
            "point spring 's': knee must be absent for a table spring",
        ),
        (damper(""), "point damper 'c': damping must be one law"),
        (
            damper("damping = 1.0\nrebound = 1.0\ncompression = 1.0"),
            "point damper 'c': damping must be one law",
        ),
        (damper("rebound = 1.0"), "point damper 'c': compression must be given with the other"),
        (damper("damping = -1.0"), "point damper 'c': damping must be a finite number >= 0"),
        (damper("nonsense = 1.0"), "unknown field `nonsense`"),
    ] {
        let e = wrong(&text);
        assert!(e.contains(expected), "{e}\n  expected: {expected}");
        assert!(!e.contains('\n'), "{e}");
    }
}
