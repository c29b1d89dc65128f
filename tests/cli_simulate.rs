//! `vehsim simulate` and `vehsim equilibrium`, run as a user runs them.

use vehsim_suite::{TempDir, run_vehsim, run_vehsim_on_terminal, stderr, stdout};

#[test]
fn simulate_writes_the_full_run_with_the_header_contract() {
    let dir = TempDir::new("cli-simulate");
    let out = run_vehsim(
        &["simulate", "--method", "velocity-transform", "--out", "run.csv"],
        dir.path(),
        b"",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(out.stdout.is_empty(), "nothing on stdout when --out is given");
    let summary = stderr(&out);
    assert_eq!(summary.lines().count(), 1, "{summary}");
    assert!(
        summary.starts_with(
            "velocity-transform: paper-vehicle, 4000 steps of 0.001 s (16001 evaluations) in "
        ),
        "{summary}"
    );
    let text = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,x_B,y_B,theta_B,d_2,d_3,x_B_dot,y_B_dot,theta_B_dot,d_2_dot,d_3_dot,x_B_ddot,y_B_ddot,theta_B_ddot,d_2_ddot,d_3_ddot"
    );
    let rows: Vec<Vec<f64>> =
        lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 4001);
    assert!(rows.iter().all(|r| r.len() == 16));
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows[0][6], 4.0); // x_B_dot starts at 4 m/s
    // No temporary file is left behind.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["run.csv"]);
}

#[test]
fn simulate_to_stdout_json_and_overrides() {
    let dir = TempDir::new("cli-simulate-json");
    let out = run_vehsim(
        &["simulate", "--t-end", "0.5", "--dt", "0.002", "--format", "json"],
        dir.path(),
        b"",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["method"], "recursive", "the default method");
    assert_eq!(doc["model"], "paper-vehicle");
    assert_eq!(doc["columns"][0], "t");
    assert_eq!(doc["columns"][15], "d_3_ddot");
    assert_eq!(doc["rows"].as_array().unwrap().len(), 251);
    assert_eq!(doc["rows"][250][0].as_f64().unwrap(), 0.5);
    // Stdout CSV is the same run as the file.
    let csv = run_vehsim(&["simulate", "--t-end", "0.5", "--dt", "0.002"], dir.path(), b"");
    let first_data_line = stdout(&csv).lines().nth(1).unwrap().to_owned();
    let values: Vec<f64> = first_data_line.split(',').map(|v| v.parse().unwrap()).collect();
    let json_row: Vec<f64> =
        doc["rows"][0].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert_eq!(values, json_row);
}

#[test]
fn every_method_can_be_chosen_and_unknown_ones_are_usage_errors() {
    let dir = TempDir::new("cli-methods");
    for method in ["cartesian", "velocity-transform", "superelement", "recursive"] {
        let out = run_vehsim(&["simulate", "--method", method, "--t-end", "0.01"], dir.path(), b"");
        assert!(out.status.success(), "{method}: {}", stderr(&out));
        assert!(
            stderr(&out).starts_with(&format!("{method}: paper-vehicle, 10 steps")),
            "{}",
            stderr(&out)
        );
    }
    let out = run_vehsim(&["simulate", "--method", "lagrange"], dir.path(), b"");
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        stderr(&out).trim(),
        "vehsim: error: invalid value 'lagrange' for '--method <METHOD>' \
         [possible values: cartesian, velocity-transform, superelement, recursive]; see 'vehsim --help'"
    );
    // --help lists every method.
    let help = run_vehsim(&["simulate", "--help"], dir.path(), b"");
    let text = stdout(&help);
    for method in ["cartesian", "velocity-transform", "superelement", "recursive"] {
        assert!(text.contains(&format!("- {method}:")), "{method} missing from --help:\n{text}");
    }
}

#[test]
fn equilibrium_text_and_json() {
    let dir = TempDir::new("cli-equilibrium");
    let out = run_vehsim(&["equilibrium"], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.starts_with("static equilibrium of paper-vehicle at x_B = 0"), "{text}");
    assert!(text.contains("y_B     = 1.24467"), "{text}");
    let out = run_vehsim(&["equilibrium", "--json"], dir.path(), b"");
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(doc["residual"].as_f64().unwrap() <= 1e-10);
    let y = doc["coordinates"]["y_B"].as_f64().unwrap();
    assert!((y - 1.2447).abs() < 1e-4, "{y}");
    let front = doc["tire_forces"]["front_tire"].as_f64().unwrap();
    assert!((front - 9180.8).abs() < 0.1, "{front}");
    let keys: Vec<&String> = doc["coordinates"].as_object().unwrap().keys().collect();
    assert_eq!(keys, ["x_B", "y_B", "theta_B", "d_2", "d_3"]);
}

#[test]
fn cartesian_options_and_their_conflicts() {
    let dir = TempDir::new("cli-cartesian");
    let out = run_vehsim(
        &[
            "simulate",
            "--method",
            "cartesian",
            "--stabilization",
            "baumgarte",
            "--baumgarte-alpha",
            "5",
            "--t-end",
            "0.05",
        ],
        dir.path(),
        b"",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = stderr(&out);
    assert!(summary.contains("max constraint_violation"), "{summary}");
    let header = stdout(&out).lines().next().unwrap().to_owned();
    assert!(
        header.ends_with(",d_3_ddot,constraint_violation,constraint_velocity_violation"),
        "{header}"
    );
    let out = run_vehsim(
        &["simulate", "--method", "cartesian", "--baumgarte-alpha", "5"],
        dir.path(),
        b"",
    );
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        stderr(&out).trim(),
        "vehsim: error: --baumgarte-alpha and --baumgarte-beta need --stabilization baumgarte; see 'vehsim --help'"
    );
    for method in ["superelement", "cartesian"] {
        let out = run_vehsim(
            &["simulate", "--method", method, "--solver", "dense", "--t-end", "0.01"],
            dir.path(),
            b"",
        );
        assert!(out.status.success(), "{method}: {}", stderr(&out));
    }
}

/// `simulate --out` streams its rows into the file as they are made (its
/// memory does not grow with the run); the file holds the same bytes as
/// the recorded run written to standard output, in both formats, for a
/// tree and for a model with loops (whose files put the chart's
/// independent coordinates first).
#[test]
fn a_streamed_file_holds_what_standard_output_does() {
    let dir = TempDir::new("cli-simulate-streamed");
    let hmmwv = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/hmmwv.toml");
    let hmmwv = hmmwv.to_str().unwrap();
    for model in [None, Some(hmmwv)] {
        for format in ["csv", "json"] {
            let mut args = vec!["simulate", "--t-end", "0.05", "--format", format];
            if let Some(m) = model {
                args.extend(["--model", m]);
            }
            let printed = run_vehsim(&args, dir.path(), b"");
            assert!(printed.status.success(), "{}", stderr(&printed));
            args.extend(["--out", "run.out"]);
            let streamed = run_vehsim(&args, dir.path(), b"");
            assert!(streamed.status.success(), "{}", stderr(&streamed));
            let file = std::fs::read(dir.path().join("run.out")).unwrap();
            assert_eq!(file, printed.stdout, "{model:?} {format}");
            assert!(
                stderr(&streamed).contains("wrote run.out (51 rows x "),
                "{}",
                stderr(&streamed)
            );
        }
    }
}

/// On a terminal, a run shows its progress on standard error (rows made
/// of rows in all) and clears it when done; the file is whole.
#[test]
fn a_run_shows_its_progress_on_a_terminal() {
    let dir = TempDir::new("cli-simulate-progress");
    let Some((status, screen)) =
        run_vehsim_on_terminal(&["simulate", "--t-end", "200", "--out", "run.csv"], dir.path())
    else {
        return;
    };
    assert!(status.success(), "{screen}");
    assert!(screen.contains("simulating ["), "{screen}");
    assert!(screen.contains("/200001 rows"), "{screen}");
    assert!(screen.contains("200000 steps of 0.001 s"), "{screen}");
    let text = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
    assert_eq!(text.lines().count(), 200_002, "the header and every row");
}
