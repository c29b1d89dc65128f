//! Kinematics and compliance (`vehsim kinematics`, `vehsim-suspension`):
//! the HMMWV's double wishbones, the MacPherson strut and the full car's
//! translational struts through wheel travel with the chassis held, checked
//! against the spec's definitions, the mirror, and the dynamics' own forces.

use std::path::Path;

use vehsim::forces::{Interpolation, RoadProfile, RoadTable};
use vehsim::model::Model;
use vehsim::recursive::Recursive;
use vehsim::suspension::{Kinematics, TravelCurve};
use vehsim_suite::{TempDir, run_vehsim, stderr, stdout};

fn shipped(name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name);
    vehsim::load_model(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn travels(from: f64, to: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| from + (to - from) * k as f64 / (n - 1) as f64).collect()
}

/// Every quantity of two curves, side by side (the motion ratios' too).
fn quantities(curve: &TravelCurve) -> Vec<Vec<f64>> {
    curve
        .points
        .iter()
        .map(|p| {
            let mut v = vec![
                p.camber,
                p.toe,
                p.caster.unwrap(),
                p.kingpin_inclination.unwrap(),
                p.track_change,
                p.wheelbase_change,
                p.roll_centre_height.unwrap(),
            ];
            v.extend(&p.motion_ratios);
            v
        })
        .collect()
}

#[test]
fn left_and_right_curves_of_the_hmmwv_are_mirror_images_and_start_at_zero() {
    let model = shipped("hmmwv.toml");
    let kc = Kinematics::new(&model).unwrap();
    let t = travels(-0.1, 0.1, 41);
    for (left, right) in [("fl", "fr"), ("rl", "rr")] {
        let l = kc.travel(kc.corner(left).unwrap(), &t).unwrap();
        let r = kc.travel(kc.corner(right).unwrap(), &t).unwrap();
        for (a, b) in quantities(&l).iter().zip(quantities(&r).iter()) {
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() < 1e-9, "{left}/{right}: {x} against {y}");
            }
        }
        // At the design pose the wheel axis is the lateral axis: no camber,
        // no toe, no displacement.
        let zero = &l.points[20];
        assert_eq!(zero.travel, 0.0);
        assert!(zero.camber.abs() < 1e-12 && zero.toe.abs() < 1e-12, "{zero:?}");
        assert!(zero.track_change.abs() < 1e-12 && zero.wheelbase_change.abs() < 1e-12);
        // The curves are not flat: camber gain and bump steer.
        let (first, last) = (&l.points[0], &l.points[40]);
        assert!(first.camber - last.camber > 0.05, "{left}: {} to {}", first.camber, last.camber);
        assert!((first.toe - last.toe).abs() > 0.005);
    }
}

/// The spec's kingpin and roll-centre constructions at the design pose,
/// from its hardpoints by hand: the front-left kingpin UCA_U − LCA_U and
/// the front-view instant centre of the two arms' planes.
#[test]
fn the_front_left_kingpin_and_roll_centre_at_the_design_pose_follow_the_spec() {
    let model = shipped("hmmwv.toml");
    let kc = Kinematics::new(&model).unwrap();
    let p = &kc.travel(kc.corner("fl").unwrap(), &[0.0]).unwrap().points[0];
    let (lca_u, uca_u) = ([1.596965, 0.787, -0.331], [1.579965, 0.716, 0.002]);
    let k: Vec<f64> = (0..3).map(|i| uca_u[i] - lca_u[i]).collect();
    assert!((p.caster.unwrap() - (-k[0]).atan2(k[2])).abs() < 1e-12);
    assert!((p.kingpin_inclination.unwrap() - (-k[1]).atan2(k[2])).abs() < 1e-12);
    // The roll centre by the construction worked through by hand (see
    // docs/kinematics.md): 0.350762 m above the contact point.
    assert!((p.roll_centre_height.unwrap() - 0.3507619).abs() < 1e-6, "{p:?}");
}

/// Virtual work: with the chassis held and the tires off the road, the
/// vertical load that holds a wheel at a travel is, by the K&C curve, the
/// springs' forces times their motion ratios plus the corner's weights
/// times their heights' rates; by the dynamics it is the tangent's share
/// of the generalized forces that hold the tree there (the recursive
/// formula's inverse dynamics at rest). The two agree at every travel.
#[test]
fn the_static_wheel_load_by_the_curves_is_the_dynamics_load() {
    let model = shipped("hmmwv.toml");
    // Every tire lifted off a road 10 m below.
    let mut lifted = model.clone();
    for k in 0..model.tires().len() {
        let low = RoadTable::new(&[[-1e7, -10.0], [1e7, -10.0]], Interpolation::Linear).unwrap();
        lifted = lifted.with_tire_road(k, RoadProfile::Table(low));
    }
    let kc = Kinematics::new(&model).unwrap();
    let mut recursive = Recursive::new(lifted);
    let tree = model.tree();
    let mut state = tree.new_state();
    let g = 9.81;
    for corner in ["fl", "rr"] {
        let c = kc.corner(corner).unwrap();
        let curve = kc.travel(c, &[-0.08, -0.03, 0.0, 0.04, 0.09]).unwrap();
        let spring = model.point_springs().iter().find(|s| s.name == format!("spring_{corner}"));
        let spring = spring.unwrap();
        let mut loads = Vec::new();
        for p in &curve.points {
            // The curves' side.
            tree.update(&mut state, &p.q, &p.tangent);
            let weights: f64 = (1..model.bodies().len())
                .map(|b| model.bodies()[b].mass * g * state.body(b).mass_centre_velocity().z)
                .sum();
            let by_curves = spring.law.force_at(p.lengths[0]) * p.motion_ratios[0] + weights;
            // The dynamics' side: τ holding the tree at rest, along dq/dz.
            let mut tau = vec![0.0; model.dof()];
            let zeros = vec![0.0; model.dof()];
            recursive.inverse_dynamics(&p.q, &zeros, &zeros, &mut tau);
            let by_dynamics: f64 = tau.iter().zip(&p.tangent).map(|(t, d)| t * d).sum();
            assert!(
                (by_curves - by_dynamics).abs() < 1e-6 * by_dynamics.abs().max(1.0),
                "{corner} at {} m: {by_curves} N by the curves, {by_dynamics} N by the dynamics",
                p.travel
            );
            loads.push(by_dynamics);
        }
        // A wheel in bump needs more load than in rebound: a positive rate
        // (in full rebound the spring is beyond its free length and pulls).
        assert!(loads.windows(2).all(|w| w[1] > w[0] + 100.0), "{corner}: {loads:?}");
        assert!(loads[2] > 3000.0, "{corner} at the design pose: {loads:?}");
    }
}

#[test]
fn the_macpherson_strut_has_its_kingpin_through_the_top_mount() {
    let model = shipped("macpherson-corner.toml");
    let kc = Kinematics::new(&model).unwrap();
    assert_eq!(kc.corners().len(), 1);
    let c = kc.corner("fl").unwrap();
    assert!(c.has_linkage());
    // The rig's sprung mass is held, not the fixed ground.
    assert_eq!(model.topology().body_name(c.chassis()), "sprung");
    let curve = kc.travel(c, &travels(-0.08, 0.08, 17)).unwrap();
    let zero = &curve.points[8];
    assert!(zero.camber.abs() < 1e-12 && zero.toe.abs() < 1e-12);
    // k = SPRING_C − LCA_U.
    let k: [f64; 3] = [-0.08382 - 0.02794, 0.54102 - 0.66294, 0.46863 + 0.10414];
    assert!((zero.caster.unwrap() - (-k[0]).atan2(k[2])).abs() < 1e-12);
    assert!((zero.kingpin_inclination.unwrap() - (-k[1]).atan2(k[2])).abs() < 1e-12);
    // The spring along the strut shortens in bump, nearly one to one.
    for p in &curve.points {
        assert!(p.motion_ratios[0] < -0.9 && p.motion_ratios[0] > -1.2, "{p:?}");
        assert_eq!(p.motion_ratios[0], p.motion_ratios[1], "spring and damper share points");
    }
    // One corner: nothing to roll against.
    let e = kc.roll(c, &[0.01]).unwrap_err().to_string();
    assert!(e.contains("has no opposite corner"), "{e}");
}

/// `vehsim kinematics` on the full car's translational struts: constant
/// zero camber and toe, the spring's motion ratio −1, and said so.
#[test]
fn the_full_cars_struts_have_trivial_curves_and_say_so() {
    let dir = TempDir::new("cli-kinematics-full-car");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/full-car.toml");
    let out =
        run_vehsim(&["kinematics", "--model", file.to_str().unwrap(), "--json"], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let corners = json["corners"].as_array().unwrap();
    assert_eq!(corners.len(), 4);
    for c in corners {
        assert_eq!(c["linkage"], false);
        let points = c["points"].as_array().unwrap();
        assert_eq!(points.len(), 21);
        for p in points {
            assert_eq!(p["camber"].as_f64().unwrap().abs(), 0.0, "{p}");
            assert_eq!(p["toe"].as_f64().unwrap().abs(), 0.0, "{p}");
            assert_eq!(p["motion_ratios"][0].as_f64().unwrap(), -1.0, "{p}");
            assert!(p["roll_centre_height"].is_null() && p["caster"].is_null());
        }
    }
    let table = run_vehsim(&["kinematics", "--model", file.to_str().unwrap()], dir.path(), b"");
    let text = stdout(&table);
    assert!(
        text.contains("no control arms or strut: no kingpin axis or roll centre; the wheel keeps its camber and toe as it travels"),
        "{text}"
    );
}

#[test]
fn kinematics_writes_its_table_and_figures() {
    let dir = TempDir::new("cli-kinematics-plot");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/hmmwv.toml");
    let out = run_vehsim(
        &[
            "kinematics",
            "--model",
            file.to_str().unwrap(),
            "--corner",
            "fl",
            "--plot",
            "kc",
            "--roll",
            "3",
        ],
        dir.path(),
        b"",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.starts_with("corner fl (left), the chassis held, 21 travel points"), "{text}");
    assert!(text.contains("MR spring_fl"), "{text}");
    assert!(text.contains("axle of fl and fr rolled"), "{text}");
    for f in [
        "camber",
        "toe",
        "caster",
        "kingpin-inclination",
        "track-change",
        "roll-centre-height",
        "motion-ratios",
        "roll-fl",
    ] {
        for ext in ["png", "svg"] {
            let path = dir.path().join("kc").join(format!("{f}.{ext}"));
            assert!(path.metadata().is_ok_and(|m| m.len() > 1000), "{}", path.display());
        }
    }
}

/// Bad input: one line naming what is wrong, a failing exit, no figures.
#[test]
fn bad_kinematics_requests_are_one_line_errors() {
    let dir = TempDir::new("cli-kinematics-bad");
    let model = |name: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name).display().to_string()
    };
    let (hmmwv, strut, paper) =
        (model("hmmwv.toml"), model("macpherson-corner.toml"), model("paper-vehicle.toml"));
    let cases: Vec<(Vec<&str>, i32, &str)> = vec![
        (
            vec!["--model", &hmmwv, "--corner", "front"],
            1,
            "no corner 'front' in model 'hmmwv' (its corners: fl, fr, rl, rr)",
        ),
        (
            vec!["--model", &hmmwv, "--corner", "fl", "--travel", "0:0.6:0.05"],
            1,
            "corner 'fl' locks at a wheel travel of 0.58",
        ),
        (
            vec!["--model", &strut, "--roll", "2"],
            1,
            "corner 'fl' has no opposite corner on its axle",
        ),
        (vec!["--model", &paper], 1, "is planar: kinematics and compliance need a spatial model"),
        (vec!["--model", &hmmwv, "--travel", "0.1:-0.1:0.01"], 2, "must have FROM at most TO"),
        (vec!["--model", &hmmwv, "--travel", "0:0.1"], 2, "must be FROM:TO:STEP"),
        (vec!["--model", &hmmwv, "--roll", "-3"], 2, "must be a roll angle above 0"),
    ];
    for (args, code, expected) in cases {
        let mut all = vec!["kinematics"];
        all.extend(&args);
        all.extend(["--plot", "figures"]);
        let out = run_vehsim(&all, dir.path(), b"");
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
        assert!(err.contains(expected), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!dir.path().join("figures").exists(), "{args:?} wrote figures");
    }
}
