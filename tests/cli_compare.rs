//! `vehsim compare`, the README's first command: the table, the JSON
//! contract, the figures, and its failures.

use vehsim_suite::{TempDir, run_vehsim, stderr, stdout};

const METHODS: [&str; 4] = ["cartesian", "velocity-transform", "superelement", "recursive"];

#[test]
fn compare_json_has_the_contract_fields_and_writes_the_figures() {
    let dir = TempDir::new("cli-compare");
    let out =
        run_vehsim(&["compare", "--repeat", "1", "--json", "--plot", "figures"], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["model"], "paper-vehicle");
    assert_eq!(doc["agree"], true);
    let methods = doc["methods"].as_array().unwrap();
    let names: Vec<&str> = methods.iter().map(|m| m["name"].as_str().unwrap()).collect();
    assert_eq!(names, METHODS);
    for m in methods {
        for key in
            ["median_ms", "min_ms", "max_ms", "max_dev_y_B", "paper_pc_at_s", "paper_cyber_s"]
        {
            assert!(m[key].is_number(), "{key} missing in {m}");
        }
        assert_eq!(m["repeats"], 1);
        assert!(m["min_ms"].as_f64() <= m["median_ms"].as_f64());
        assert!(m["median_ms"].as_f64() <= m["max_ms"].as_f64());
        assert!(m["max_dev_y_B"].as_f64().unwrap() <= 1e-8);
    }
    assert_eq!(methods[0]["paper_pc_at_s"], 1944.90);
    assert_eq!(methods[3]["paper_cyber_s"], 28.658);
    assert_eq!(methods[3]["max_dev_y_B"], 0.0);
    // Four figures, PNG and SVG each, and nothing else (no temporary files).
    let mut files: Vec<String> = std::fs::read_dir(dir.path().join("figures"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            "fig09-road-profile.png",
            "fig09-road-profile.svg",
            "fig10-vertical-acceleration.png",
            "fig10-vertical-acceleration.svg",
            "fig11-vertical-velocity.png",
            "fig11-vertical-velocity.svg",
            "fig12-vertical-position.png",
            "fig12-vertical-position.svg",
        ]
    );
    for f in &files {
        let bytes = std::fs::read(dir.path().join("figures").join(f)).unwrap();
        if f.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{f} is not a PNG");
        } else {
            let text = String::from_utf8(bytes).unwrap();
            let expected = if f.starts_with("fig09") { "Road profile" } else { "recursive" };
            assert!(
                text.contains("<svg") && text.contains(expected),
                "{f} is not the figure's SVG"
            );
        }
    }
    assert_eq!(doc["figures"].as_array().unwrap().len(), 8);
}

#[test]
fn compare_prints_the_table_beside_the_papers() {
    let dir = TempDir::new("cli-compare-text");
    let out = run_vehsim(&["compare", "--repeat", "1"], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(
        text.starts_with("paper-vehicle: 4000 RK4 steps of 0.001 s (16001 evaluations per run)"),
        "{text}"
    );
    for needle in [
        "Simulation time",
        "PC/AT",
        "Cyber",
        "1944.90",
        "563.662",
        "163.12",
        "28.658",
        "Agreement with the recursive formula",
    ] {
        assert!(text.contains(needle), "{needle} missing:\n{text}");
    }
    for m in METHODS {
        assert!(text.lines().filter(|l| l.starts_with(m)).count() == 2, "{m} rows:\n{text}");
    }
    assert!(!text.contains("EXCEEDED"));
    // Not a terminal: no progress output.
    assert!(out.stderr.is_empty(), "{}", stderr(&out));
}

#[test]
fn compare_runs_user_models_and_skips_what_the_superelement_cannot_cover() {
    let dir = TempDir::new("cli-compare-model");
    let chain = vehsim::TRAILING_ARM_TOML
        .replacen(
            "parent = \"chassis\"\nchild = \"rear_arm\"",
            "parent = \"front_arm\"\nchild = \"rear_arm\"",
            1,
        )
        .replace("end_time = 4.0", "end_time = 0.3");
    dir.write("chain.toml", &chain);
    let out = run_vehsim(
        &["compare", "--repeat", "1", "--json", "--model", "chain.toml"],
        dir.path(),
        b"",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["methods"].as_array().unwrap().len(), 3);
    assert_eq!(doc["skipped"][0]["name"], "superelement");
    assert!(
        doc["skipped"][0]["reason"].as_str().unwrap().contains("does not cover body 'front_arm'")
    );
}

#[test]
fn compare_usage_and_output_errors() {
    let dir = TempDir::new("cli-compare-errors");
    let out = run_vehsim(&["compare", "--repeat", "0"], dir.path(), b"");
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(stderr(&out).lines().count(), 1);
    std::fs::write(dir.path().join("taken"), "a file, not a folder").unwrap();
    let out = run_vehsim(&["compare", "--repeat", "1", "--plot", "taken/figures"], dir.path(), b"");
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).starts_with("vehsim: error: cannot write taken/figures"),
        "{}",
        stderr(&out)
    );
    assert!(out.stdout.is_empty(), "nothing printed when the command fails");
}

/// `compare` on a mechanism with loops: the four methods compared over
/// every joint coordinate (the superelement method with its kinematic
/// superelement), and each method's constraint violation.
#[test]
fn compare_on_a_loop_model_reports_the_joints_agreement_and_the_constraint_violation() {
    let dir = TempDir::new("cli-compare-loops");
    let model = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/andrews.toml");
    let out = run_vehsim(
        &["compare", "--model", model.to_str().unwrap(), "--repeat", "1"],
        dir.path(),
        b"",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(!text.contains("not run"), "{text}");
    assert!(text.contains("q (m|rad)"), "{text}");
    let (violations, reference) = text
        .split("Constraint violation (largest over the run)")
        .nth(1)
        .expect("the table")
        .split_once("Agreement with the published reference at t = 0.03 s (Bari IVP Test Set, problem andrews)")
        .expect("the reference's table");
    for method in ["cartesian", "velocity-transform", "superelement", "recursive"] {
        let line = violations.lines().find(|l| l.starts_with(method)).expect(method);
        let values: Vec<f64> =
            line.split_whitespace().skip(1).map(|x| x.parse().unwrap()).collect();
        assert!(values[0] <= 1e-10 && values[1] <= 1e-9, "{line}");
        // Each method's positions at 0.03 s against the published ones.
        let line = reference.lines().find(|l| l.starts_with(method)).expect(method);
        let largest: f64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
        assert!(largest < 1e-8 && line.ends_with("ok"), "{line}");
    }
    // A reference the runs do not reach is a failure named as such.
    let text =
        std::fs::read_to_string(&model).unwrap().replace("tolerance = 1e-6", "tolerance = 1e-12");
    std::fs::write(dir.path().join("strict.toml"), text).unwrap();
    let out = run_vehsim(&["compare", "--model", "strict.toml", "--repeat", "1"], dir.path(), b"");
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(
        e.contains("from the published reference in theta at t = 0.03 s (allowed 1e-12; Bari IVP Test Set, problem andrews)"),
        "{e}"
    );
}
