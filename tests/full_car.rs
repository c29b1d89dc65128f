//! The full car of `shared/spec/full-vehicle.md`, with every method:
//!
//! - the spec's symmetric check: on the symmetric road the car moves as
//!   the planar paper vehicle does, column by column as the spec maps them,
//!   to 1e-9, and its lateral, roll and yaw columns stay at round-off;
//! - on the left bump the four methods agree to 1e-9 m and 1e-9 rad in
//!   every coordinate over the run, the Cartesian constraint violations
//!   below the tolerance;
//! - frame indifference: started at another heading on a road turned with
//!   it, the car's trajectory is the same one turned; on the mirrored road
//!   (left and right tracks swapped) its response is mirrored.

use std::path::Path;
use std::sync::Arc;

use vehsim::model::{Model, ModelDescription, RoadDescription};
use vehsim::{FormulationOptions, Method, RunOptions, Trajectory, simulate};

fn shipped(name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name);
    vehsim::load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn run(model: &Model, method: Method) -> Trajectory {
    let model = Arc::new(model.clone());
    let options = RunOptions::from_model(&model);
    simulate(&model, method, &options).unwrap_or_else(|e| panic!("{method}: {e}"))
}

fn column(t: &Trajectory, name: &str) -> Vec<f64> {
    t.column(name).unwrap_or_else(|| panic!("{}: no column {name}", t.method))
}

/// The largest `|a - sign b|` between two columns.
fn deviation(a: &[f64], b: &[f64], sign: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - sign * y).abs()).fold(0.0, f64::max)
}

fn largest(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The spec's map from a full-car column to a planar one, with its sign.
const SYMMETRIC: [(&str, &str, f64); 21] = [
    ("x_B", "x_B", 1.0),
    ("z_B", "y_B", 1.0),
    ("pitch_B", "theta_B", -1.0),
    ("d_fl", "d_2", 1.0),
    ("d_fr", "d_2", 1.0),
    ("d_rl", "d_3", 1.0),
    ("d_rr", "d_3", 1.0),
    ("x_B_dot", "x_B_dot", 1.0),
    ("z_B_dot", "y_B_dot", 1.0),
    ("wy_B", "theta_B_dot", -1.0),
    ("d_fl_dot", "d_2_dot", 1.0),
    ("d_fr_dot", "d_2_dot", 1.0),
    ("d_rl_dot", "d_3_dot", 1.0),
    ("d_rr_dot", "d_3_dot", 1.0),
    ("x_B_ddot", "x_B_ddot", 1.0),
    ("z_B_ddot", "y_B_ddot", 1.0),
    ("wy_B_dot", "theta_B_ddot", -1.0),
    ("d_fl_ddot", "d_2_ddot", 1.0),
    ("d_fr_ddot", "d_2_ddot", 1.0),
    ("d_rl_ddot", "d_3_ddot", 1.0),
    ("d_rr_ddot", "d_3_ddot", 1.0),
];

/// What must stay at round-off on the symmetric road.
const LATERAL: [&str; 11] = [
    "y_B", "roll_B", "yaw_B", "e1_B", "e3_B", "y_B_dot", "wx_B", "wz_B", "y_B_ddot", "wx_B_dot",
    "wz_B_dot",
];

#[test]
fn the_symmetric_check_for_every_method() {
    let (car, planar) = (shipped("full-car-symmetric.toml"), vehsim::paper_vehicle());
    for method in Method::ALL {
        let (spatial, flat) = (run(&car, method), run(&planar, method));
        assert_eq!(spatial.len(), 4001);
        for (a, b, sign) in SYMMETRIC {
            let dev = deviation(&column(&spatial, a), &column(&flat, b), sign);
            assert!(dev <= 1e-9, "{method}: {a} against {sign} {b}: {dev:e}");
        }
        for name in LATERAL {
            let size = largest(&column(&spatial, name));
            assert!(size <= 1e-12, "{method}: |{name}| reaches {size:e}");
        }
    }
}

#[test]
fn the_four_methods_agree_on_the_left_bump() {
    let car = shipped("full-car.toml");
    let reference = run(&car, Method::Recursive);
    // The car rolls: the check is not trivially met by a planar motion.
    assert!(largest(&column(&reference, "roll_B")) > 0.05);
    let tolerance = FormulationOptions::CONSTRAINT_TOLERANCE;
    for method in [Method::Cartesian, Method::VelocityTransform, Method::Superelement] {
        let t = run(&car, method);
        for name in car.names().position_columns() {
            let dev = deviation(&column(&t, name), &column(&reference, name), 1.0);
            assert!(dev <= 1e-9, "{method}: {name} off by {dev:e}");
        }
        if method == Method::Cartesian {
            for (name, max) in t.diagnostic_maxima() {
                assert!(max < tolerance, "{name} reaches {max:e}");
            }
        }
    }
}

/// The full car with `edit` applied to its description.
fn edited(name: &str, edit: impl FnOnce(&mut ModelDescription)) -> Model {
    let mut d = shipped(name).description().unwrap().clone();
    edit(&mut d);
    Model::new(d, Path::new(".")).unwrap()
}

#[test]
fn another_heading_turns_the_trajectory() {
    let psi: f64 = 0.7;
    let (s, c) = psi.sin_cos();
    let turned = edited("full-car.toml", |d| d.run.heading = Some(psi));
    for method in [Method::Recursive, Method::Cartesian] {
        let (a, b) = (run(&shipped("full-car.toml"), method), run(&turned, method));
        let (x, y) = (column(&a, "x_B"), column(&a, "y_B"));
        let x_turned: Vec<f64> = x.iter().zip(&y).map(|(x, y)| c * x - s * y).collect();
        let y_turned: Vec<f64> = x.iter().zip(&y).map(|(x, y)| s * x + c * y).collect();
        assert!(deviation(&column(&b, "x_B"), &x_turned, 1.0) <= 1e-9, "{method}");
        assert!(deviation(&column(&b, "y_B"), &y_turned, 1.0) <= 1e-9, "{method}");
        let yaw: Vec<f64> = column(&a, "yaw_B").iter().map(|y| y + psi).collect();
        assert!(deviation(&column(&b, "yaw_B"), &yaw, 1.0) <= 1e-9, "{method}");
        // What the chassis and the struts feel does not depend on the heading.
        for name in ["z_B", "roll_B", "pitch_B", "wx_B", "wy_B", "wz_B", "d_fl", "d_rr", "d_fr_dot"]
        {
            let dev = deviation(&column(&b, name), &column(&a, name), 1.0);
            assert!(dev <= 1e-9, "{method}: {name} off by {dev:e} at heading {psi}");
        }
    }
}

#[test]
fn a_mirrored_road_mirrors_the_response() {
    let mirrored = edited("full-car.toml", |d| {
        if let RoadDescription::Tracks { left, right } = &mut d.road {
            std::mem::swap(left, right);
        }
    });
    for method in [Method::Recursive, Method::Superelement] {
        let (a, b) = (run(&shipped("full-car.toml"), method), run(&mirrored, method));
        let pairs = [
            ("x_B", "x_B", 1.0),
            ("y_B", "y_B", -1.0),
            ("z_B", "z_B", 1.0),
            ("roll_B", "roll_B", -1.0),
            ("pitch_B", "pitch_B", 1.0),
            ("yaw_B", "yaw_B", -1.0),
            ("d_fl", "d_fr", 1.0),
            ("d_rl", "d_rr", 1.0),
            ("wx_B", "wx_B", -1.0),
            ("wz_B", "wz_B", -1.0),
            ("d_fr_ddot", "d_fl_ddot", 1.0),
        ];
        for (p, q, sign) in pairs {
            let dev = deviation(&column(&b, p), &column(&a, q), sign);
            assert!(dev <= 1e-9, "{method}: mirrored {p} against {sign} {q}: {dev:e}");
        }
    }
}
