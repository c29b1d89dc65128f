//! The spatial models through the binary, as a user runs them: `model
//! check`, `equilibrium`, `simulate` (the CSV and JSON contract of
//! `shared/spec/full-vehicle.md`) and `compare` with its figures.

use std::path::PathBuf;

use vehsim_suite::{TempDir, run_vehsim, stderr, stdout};

fn full_car() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/full-car.toml")
}

#[test]
fn model_check_and_equilibrium_of_the_full_car() {
    let dir = TempDir::new("cli-spatial-model");
    let car = full_car();
    let out = run_vehsim(&["model", "check", car.to_str().unwrap()], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        stdout(&out).trim(),
        "full-car: 5 bodies, 4 joints, 10 degrees of freedom, 11 coordinates (x_B, y_B, z_B, \
         e0_B, e1_B, e2_B, e3_B, d_fl, d_fr, d_rl, d_rr)"
    );
    let out =
        run_vehsim(&["model", "check", "--path-matrix", car.to_str().unwrap()], dir.path(), b"");
    assert!(stdout(&out).ends_with("1 0 0 0 0\n1 1 0 0 0\n1 0 1 0 0\n1 0 0 1 0\n1 0 0 0 1\n"));
    let out =
        run_vehsim(&["equilibrium", "--model", car.to_str().unwrap(), "--json"], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Each corner carries half the paper's axle: the planar equilibrium.
    let planar = run_vehsim(&["equilibrium", "--json"], dir.path(), b"");
    let flat: serde_json::Value = serde_json::from_slice(&planar.stdout).unwrap();
    let (z, y) =
        (doc["coordinates"]["z_B"].as_f64().unwrap(), flat["coordinates"]["y_B"].as_f64().unwrap());
    assert!((z - y).abs() < 1e-12, "{z} against {y}");
    let pitch = doc["attitude"]["pitch_B"].as_f64().unwrap();
    let theta = flat["coordinates"]["theta_B"].as_f64().unwrap();
    assert!((pitch + theta).abs() < 1e-12, "{pitch} against {theta}");
    assert_eq!(doc["attitude"]["yaw_B"].as_f64().unwrap(), 0.0);
    assert!(doc["residual"].as_f64().unwrap() <= 1e-10);
    let tire = |name: &str| doc["tire_forces"][name].as_f64().unwrap();
    let front = flat["tire_forces"]["front_tire"].as_f64().unwrap();
    assert!((tire("tire_fl") + tire("tire_fr") - front).abs() < 1e-6);
    assert_eq!(doc["generalized_forces"].as_object().unwrap().len(), 10);
}

#[test]
fn simulate_writes_the_spatial_contract() {
    let dir = TempDir::new("cli-spatial-simulate");
    let car = full_car();
    for method in ["recursive", "cartesian"] {
        let out = run_vehsim(
            &["simulate", "--model", car.to_str().unwrap(), "--method", method, "--t-end", "0.5"],
            dir.path(),
            b"",
        );
        assert!(out.status.success(), "{}", stderr(&out));
        let text = stdout(&out);
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let contract = "t,x_B,y_B,z_B,e0_B,e1_B,e2_B,e3_B,roll_B,pitch_B,yaw_B,d_fl,d_fr,d_rl,d_rr,\
                        x_B_dot,y_B_dot,z_B_dot,wx_B,wy_B,wz_B,d_fl_dot,d_fr_dot,d_rl_dot,d_rr_dot,\
                        x_B_ddot,y_B_ddot,z_B_ddot,wx_B_dot,wy_B_dot,wz_B_dot,d_fl_ddot,d_fr_ddot,\
                        d_rl_ddot,d_rr_ddot";
        assert_eq!(header[..35].join(","), contract, "{method}");
        match method {
            "cartesian" => {
                assert_eq!(header[35..], ["constraint_violation", "constraint_velocity_violation"])
            }
            _ => assert_eq!(header.len(), 35),
        }
        let rows: Vec<Vec<f64>> =
            lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
        assert_eq!(rows.len(), 501);
        // Every row's Euler parameters are a unit quaternion (normalized
        // after each step), and the chassis starts moving at 4 m/s along X.
        for r in &rows {
            let norm: f64 = r[4..8].iter().map(|e| e * e).sum();
            assert!((norm - 1.0).abs() < 1e-14, "{method}: |e|² = {norm}");
        }
        assert_eq!((rows[0][15], rows[0][16]), (4.0, 0.0));
    }
    let out = run_vehsim(
        &["simulate", "--model", car.to_str().unwrap(), "--t-end", "0.1", "--format", "json"],
        dir.path(),
        b"",
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["model"], "full-car");
    assert_eq!(doc["columns"][8], "roll_B");
    assert_eq!(doc["columns"][18], "wx_B");
    assert_eq!(doc["rows"].as_array().unwrap().len(), 101);
}

#[test]
fn compare_runs_the_four_methods_on_the_full_car_with_its_figures() {
    let dir = TempDir::new("cli-spatial-compare");
    let car = full_car();
    let out = run_vehsim(
        &[
            "compare",
            "--model",
            car.to_str().unwrap(),
            "--repeat",
            "1",
            "--t-end",
            "0.6",
            "--json",
            "--plot",
            "figures",
        ],
        dir.path(),
        b"",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["agree"], true);
    let methods = doc["methods"].as_array().unwrap();
    assert_eq!(methods.len(), 4, "every method runs the full car");
    for m in methods {
        for key in ["max_dev_z_B", "max_dev_roll_B", "max_dev_pitch_B"] {
            let dev = m[key].as_f64().unwrap();
            assert!(dev <= m["tolerance_z_B"].as_f64().unwrap(), "{}: {key} {dev}", m["name"]);
        }
    }
    for figure in [
        "road-profiles",
        "chassis-height",
        "chassis-roll",
        "chassis-pitch",
        "chassis-vertical-acceleration",
    ] {
        for ext in ["png", "svg"] {
            let path = dir.path().join("figures").join(format!("{figure}.{ext}"));
            assert!(
                std::fs::metadata(&path).map(|m| m.len() > 1000).unwrap_or(false),
                "{}",
                path.display()
            );
        }
    }
    let table = run_vehsim(
        &["compare", "--model", car.to_str().unwrap(), "--repeat", "1", "--t-end", "0.5"],
        dir.path(),
        b"",
    );
    let text = stdout(&table);
    assert!(text.contains("z_B (m)    roll_B (rad)     pitch_B (rad)  allowed z_B"), "{text}");
}
