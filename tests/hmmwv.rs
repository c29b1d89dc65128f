//! The HMMWV of `shared/spec/hmmwv.md` (`models/hmmwv.toml`,
//! `models/hmmwv-symmetric.toml`): a free chassis on four double
//! wishbones with tie rods, closed loops at every corner, run by every
//! method on the spec's roads.

use std::path::Path;
use std::sync::{Arc, OnceLock};

use vehsim::model::Model;
use vehsim::{Method, RunOptions, Trajectory, simulate};

fn shipped(name: &str) -> Arc<Model> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name);
    Arc::new(vehsim::load_model(&path).unwrap_or_else(|e| panic!("{name}: {e}")))
}

/// Every method's run of a shipped model over the spec's 4 s, once per
/// test binary.
fn runs(name: &'static str) -> &'static [(Method, Trajectory)] {
    static LEFT: OnceLock<Vec<(Method, Trajectory)>> = OnceLock::new();
    static SYMMETRIC: OnceLock<Vec<(Method, Trajectory)>> = OnceLock::new();
    let cell = if name == "hmmwv.toml" { &LEFT } else { &SYMMETRIC };
    cell.get_or_init(|| {
        let model = shipped(name);
        Method::ALL
            .iter()
            .map(|&m| {
                let run = simulate(&model, m, &RunOptions::from_model(&model))
                    .unwrap_or_else(|e| panic!("{}: {e}", m.name()));
                (m, run)
            })
            .collect()
    })
}

fn largest(run: &Trajectory, column: &str) -> f64 {
    run.column(column)
        .unwrap_or_else(|| panic!("no column {column}"))
        .iter()
        .fold(0.0, |m, x| m.max(x.abs()))
}

/// The largest difference of column `ca` of `a` and column `cb` of `b`.
fn difference(a: &Trajectory, ca: &str, b: &Trajectory, cb: &str) -> f64 {
    let (x, y) = (a.column(ca).unwrap(), b.column(cb).unwrap());
    x.iter().zip(&y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max)
}

const CORNERS: [&str; 4] = ["fl", "fr", "rl", "rr"];

#[test]
fn the_hmmwv_has_ten_degrees_of_freedom_and_eight_cut_constraints() {
    for name in ["hmmwv.toml", "hmmwv-symmetric.toml"] {
        let model = shipped(name);
        assert_eq!(model.loops().cut_names().len(), 8, "{name}");
        let mut q = model.tree().basebody().origin_coordinates().to_vec();
        q.resize(model.nq(), 0.0);
        let mobility = model.mobility(&q);
        assert_eq!((mobility.tree, mobility.rank, mobility.dof), (26, 16, 10), "{name}");
        // The lower arms' coordinates follow the chassis' (the contract).
        assert_eq!(&model.coordinates()[7..11], ["lca_fl", "lca_fr", "lca_rl", "lca_rr"]);
        // The spec's total mass.
        let mass: f64 = model.bodies().iter().map(|b| b.mass).sum();
        assert!((mass - 2567.852).abs() < 1e-9, "{name}: {mass} kg");
    }
}

/// The left bump: the four methods agree in the chassis' columns and the
/// lower arms' angles to 1e-6 over the run, and keep the loops closed.
#[test]
fn the_four_methods_agree_on_the_left_bump_with_the_loops_closed() {
    let runs = runs("hmmwv.toml");
    let reference = &runs.iter().find(|(m, _)| *m == Method::Recursive).unwrap().1;
    let mut columns: Vec<String> =
        ["x_B", "y_B", "z_B", "roll_B", "pitch_B", "yaw_B"].map(String::from).to_vec();
    columns.extend(CORNERS.map(|c| format!("lca_{c}")));
    for (method, run) in runs {
        for c in &columns {
            let d = difference(run, c, reference, c);
            assert!(d < 1e-6, "{}: {c} {d:e} from the recursive formula", method.name());
        }
        let (phi, phi_dot) =
            (largest(run, "constraint_violation"), largest(run, "constraint_velocity_violation"));
        assert!(
            phi <= 1e-10 && phi_dot <= 1e-10,
            "{}: |Φ| {phi:e}, |Φ̇| {phi_dot:e}",
            method.name()
        );
    }
    // The run is not trivial: the left arms swing through more than 0.1 rad,
    // positive (bump) first as the front-left wheel meets the bump, and the
    // chassis rolls.
    let lca_fl = reference.column("lca_fl").unwrap();
    let first = lca_fl.iter().position(|a| (a - lca_fl[0]).abs() > 1e-3).unwrap();
    assert!(lca_fl[first] > lca_fl[0], "lca_fl is positive in bump");
    let swing = lca_fl.iter().fold(f64::MIN, |m, a| m.max(*a))
        - lca_fl.iter().fold(f64::MAX, |m, a| m.min(*a));
    assert!(swing > 0.1, "lca_fl swings {swing} rad");
    assert!(largest(reference, "roll_B") > 0.01);
}

/// The MacPherson rig (`shared/spec/macpherson.md`) over its bump by all
/// four methods, the superelement method's one kinematic superelement in
/// two coordinates (the sprung mass's `z_s` and the lower arm's `lca`):
/// every joint coordinate within 1e-8 of the recursive formula's, the
/// loops closed, and the run not trivial (the arm swings, the sprung mass
/// moves).
#[test]
fn the_four_methods_agree_on_the_macpherson_rig() {
    use vehsim::superelement::Superelement;
    let model = shipped("macpherson-corner.toml");
    let subsystems = Superelement::new(Arc::clone(&model)).unwrap().subsystems();
    assert_eq!(subsystems.len(), 1);
    let independent: Vec<&str> = subsystems[0]
        .independent
        .iter()
        .map(|&i| model.coordinates()[model.tree().q_index(i)].as_str())
        .collect();
    assert_eq!(independent, ["z_s", "lca"]);
    let options = RunOptions::from_model(&model);
    let run =
        |m: Method| simulate(&model, m, &options).unwrap_or_else(|e| panic!("{}: {e}", m.name()));
    let reference = run(Method::Recursive);
    for method in [Method::Cartesian, Method::VelocityTransform, Method::Superelement] {
        let run = run(method);
        for c in model.coordinates() {
            let d = difference(&run, c, &reference, c);
            assert!(d < 1e-8, "{}: {c} {d:e} from the recursive formula", method.name());
        }
        let phi = largest(&run, "constraint_violation");
        assert!(phi <= 1e-10, "{}: |Φ| {phi:e}", method.name());
    }
    let swing = |c: &str| {
        let x = reference.column(c).unwrap();
        x.iter().fold(f64::MIN, |m, a| m.max(*a)) - x.iter().fold(f64::MAX, |m, a| m.min(*a))
    };
    assert!(swing("lca") > 0.05 && swing("z_s") > 0.01, "{} rad, {} m", swing("lca"), swing("z_s"));
}

/// The spec's symmetric check: on the symmetric road the lateral motion,
/// roll and yaw stay at round-off and left and right arms move alike, in
/// every method.
#[test]
fn on_the_symmetric_road_every_method_keeps_the_hmmwv_symmetric() {
    for (method, run) in runs("hmmwv-symmetric.toml") {
        for c in ["y_B", "roll_B", "yaw_B", "wx_B", "wz_B", "y_B_dot"] {
            let d = largest(run, c);
            assert!(d < 1e-12, "{}: {c} reaches {d:e}", method.name());
        }
        for axle in ["f", "r"] {
            for suffix in ["", "_dot", "_ddot"] {
                let (l, r) = (format!("lca_{axle}l{suffix}"), format!("lca_{axle}r{suffix}"));
                let d = difference(run, &l, run, &r);
                let scale = largest(run, &l).max(1.0);
                assert!(d < 1e-11 * scale, "{}: {l} and {r} differ by {d:e}", method.name());
            }
        }
        // It moves: the arms swing, the chassis pitches.
        assert!(largest(run, "pitch_B") > 0.01, "{}", method.name());
    }
}

/// Modes in the chart's coordinates: the four formulations agree, the
/// body modes are named bounce, roll and pitch, and the others are the
/// wheels' hops (each lower arm carries one wheel).
#[test]
fn the_hmmwvs_modes_agree_across_the_methods_and_are_named() {
    use vehsim::analysis::{Damping, modes_by_methods};
    let model = shipped("hmmwv.toml");
    let sets =
        modes_by_methods(&model, &Method::ALL, &RunOptions::from_model(&model), Damping::Mean)
            .unwrap();
    assert_eq!(sets.sets.len(), 4, "skipped: {:?}", sets.skipped);
    let difference = sets.difference.unwrap();
    assert!(difference.within_tolerance(), "{difference:?}");
    let (_, modes) = &sets.sets[3];
    let moving: Vec<&str> = modes.iter().filter(|m| !m.rigid).map(|m| m.name.as_str()).collect();
    assert_eq!(moving.len(), 9, "{moving:?}");
    let mut body: Vec<&str> = moving[..3].to_vec();
    body.sort_unstable();
    assert_eq!(body, ["bounce", "pitch", "roll"], "{moving:?}");
    assert!(moving[3..].iter().all(|n| n.contains("hop")), "{moving:?}");
    let bounce = modes.iter().find(|m| m.name == "bounce").unwrap();
    assert!((bounce.frequency_hz - 1.8757).abs() < 1e-3, "{bounce:?}");
}

/// The frequency response in the chart's coordinates: the symmetric
/// vehicle answers both tracks alike, and two formulations agree.
#[test]
fn the_hmmwvs_transmissibility_is_symmetric_and_alike_by_two_methods() {
    use vehsim::analysis::{Damping, log_frequencies, response_by};
    let model = shipped("hmmwv.toml");
    let options = RunOptions::from_model(&model);
    let f = log_frequencies(0.5, 20.0, 12);
    let point = nalgebra::Vector3::zeros();
    let by = |m: Method| response_by(&model, m, &options, Damping::Mean, point, 4.0, &f).unwrap();
    let (r, s) = (by(Method::Recursive), by(Method::Superelement));
    let output = |resp: &vehsim::analysis::Response, name: &str| {
        resp.outputs.iter().find(|(n, _)| n == name).unwrap().1.clone()
    };
    for name in ["vertical", "pitch", "roll"] {
        let (left, right) =
            (output(&r, &format!("{name}_left")), output(&r, &format!("{name}_right")));
        for (a, b) in left.iter().zip(&right) {
            assert!((a - b).abs() <= 1e-6 * a.abs().max(1e-3), "{name}: {a} left, {b} right");
        }
        for (a, b) in left.iter().zip(&output(&s, &format!("{name}_left"))) {
            assert!((a - b).abs() <= 1e-5 * a.abs().max(1e-3), "{name}: {a} and {b}");
        }
        assert!(left.iter().any(|x| *x > 0.1), "{name}: {left:?}");
    }
}

/// The output contracts of `shared/spec/hmmwv.md` and
/// `shared/spec/macpherson.md`: the files begin with the contract's
/// columns (the chassis' and the lower arms' positions, rates and
/// accelerations; the rig's `z_s` and `lca`), every other coordinate after.
#[test]
fn simulate_writes_the_specs_output_contracts_first() {
    use vehsim_suite::{TempDir, run_vehsim, stderr};
    let dir = TempDir::new("cli-hmmwv-contract");
    let chassis = "x_B,y_B,z_B,e0_B,e1_B,e2_B,e3_B,roll_B,pitch_B,yaw_B";
    let arms = |suffix: &str| {
        CORNERS.iter().map(|c| format!("lca_{c}{suffix}")).collect::<Vec<_>>().join(",")
    };
    let hmmwv = format!(
        "t,{chassis},{},x_B_dot,y_B_dot,z_B_dot,wx_B,wy_B,wz_B,{},\
         x_B_ddot,y_B_ddot,z_B_ddot,wx_B_dot,wy_B_dot,wz_B_dot,{},",
        arms(""),
        arms("_dot"),
        arms("_ddot")
    );
    let strut = "t,z_s,lca,z_s_dot,lca_dot,z_s_ddot,lca_ddot,".to_owned();
    for (name, contract) in [("hmmwv.toml", hmmwv), ("macpherson-corner.toml", strut)] {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name);
        for method in ["recursive", "cartesian"] {
            let args = [
                "simulate",
                "--model",
                file.to_str().unwrap(),
                "--method",
                method,
                "--t-end",
                "0.01",
                "--out",
                "run.csv",
            ];
            let out = run_vehsim(&args, dir.path(), b"");
            assert!(out.status.success(), "{}", stderr(&out));
            let text = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
            let header = text.lines().next().unwrap();
            assert!(header.starts_with(&contract), "{name} {method}: {header}");
            assert!(header.ends_with("constraint_violation,constraint_velocity_violation"));
        }
    }
}
