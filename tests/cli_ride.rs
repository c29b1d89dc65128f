//! The ride analysis through the binary, as a user runs it: `modes`
//! (table and the JSON contract), `response`, `road`, `ride` (the JSON
//! contract, its plots) and `comfort`, and their bad input: one line on
//! standard error, a non-zero exit, no output file.

use std::path::PathBuf;

use vehsim_suite::{TempDir, run_vehsim, stderr, stdout};

fn shipped(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(name)
        .to_str()
        .expect("UTF-8 path")
        .to_owned()
}

#[track_caller]
fn succeeds(args: &[&str], dir: &TempDir) -> String {
    let out = run_vehsim(args, dir.path(), b"");
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    stdout(&out)
}

#[track_caller]
fn fails(args: &[&str], dir: &TempDir, code: i32, want: &str) {
    let out = run_vehsim(args, dir.path(), b"");
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.contains(want), "{args:?}: got {err}\nwant: {want}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.stdout.is_empty(), "nothing on standard output: {}", stdout(&out));
}

#[test]
fn modes_by_all_four_formulations_agree() {
    let dir = TempDir::new("cli-ride-modes");
    let text = succeeds(&["modes", "--method", "all"], &dir);
    for method in ["cartesian", "velocity-transform", "superelement", "recursive"] {
        assert!(text.contains(method), "{method} missing:\n{text}");
    }
    assert!(text.contains("they agree; tolerance 1e-6"), "{text}");
    for name in ["forward", "pitch", "bounce", "front_wheel hop - rear_wheel hop"] {
        assert!(text.contains(name), "{name} missing:\n{text}");
    }
    // The JSON contract: `methods`, each with `name` and `modes` ordered by
    // frequency, each mode with its five fields.
    let doc: serde_json::Value =
        serde_json::from_str(&succeeds(&["modes", "--method", "all", "--json"], &dir)).unwrap();
    let methods = doc["methods"].as_array().unwrap();
    assert_eq!(methods.len(), 4);
    for m in methods {
        let modes = m["modes"].as_array().unwrap();
        assert_eq!(modes.len(), 5, "{}", m["name"]);
        let f: Vec<f64> = modes.iter().map(|x| x["frequency_hz"].as_f64().unwrap()).collect();
        assert!(f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
        assert_eq!(modes[0]["rigid"], true);
        assert_eq!(modes[0]["name"], "forward");
        for mode in modes {
            assert!(mode["damping_ratio"].is_f64() && mode["name"].is_string());
            let shape = mode["shape"].as_object().unwrap();
            let keys: Vec<&str> = shape.keys().map(String::as_str).collect();
            assert_eq!(keys, ["x_B", "y_B", "theta_B", "d_2", "d_3"]);
        }
    }
    assert_eq!(doc["largest_difference"]["agree"], true);
    // Without damping the damping ratios are 0; one method prints alone.
    let doc: serde_json::Value =
        serde_json::from_str(&succeeds(&["modes", "--damping", "none", "--json"], &dir)).unwrap();
    let modes = doc["methods"][0]["modes"].as_array().unwrap();
    assert_eq!(doc["methods"].as_array().unwrap().len(), 1);
    assert!(modes.iter().all(|m| m["damping_ratio"].as_f64().unwrap().abs() < 1e-9));
    // The full car: rigid forward, lateral and yaw; the superelement too.
    let car = shipped("full-car.toml");
    let text = succeeds(&["modes", "--model", &car, "--method", "all"], &dir);
    assert!(text.contains("they agree"), "{text}");
    assert!(text.contains("yaw") && text.contains("roll"), "{text}");
}

#[test]
fn response_table_and_plots() {
    let dir = TempDir::new("cli-ride-response");
    let text = succeeds(&["response", "--speed", "20", "--plot", "figures"], &dir);
    let rows: Vec<&str> =
        text.lines().filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit())).collect();
    // 10 per decade from 0.1 to 30 Hz, both ends.
    assert_eq!(rows.len(), 26, "{text}");
    assert!(
        rows[0].trim_start().starts_with("0.1000") && rows[25].trim_start().starts_with("30.0000")
    );
    // At 0.1 Hz the chassis follows the road: |a / h| = ω².
    let low: f64 = rows[0].split_whitespace().nth(1).unwrap().parse().unwrap();
    let omega2 = (2.0 * std::f64::consts::PI * 0.1f64).powi(2);
    assert!((low / omega2 - 1.0).abs() < 0.05, "{low} against {omega2}");
    for f in ["response-vertical", "response-pitch"] {
        for ext in ["png", "svg"] {
            let p = dir.path().join("figures").join(format!("{f}.{ext}"));
            assert!(p.metadata().is_ok_and(|m| m.len() > 1000), "{}", p.display());
        }
    }
    // A spatial model has a line per track and a roll output.
    let car = shipped("full-car.toml");
    let text = succeeds(&["response", "--model", &car, "--point", "1.0,0.5,0.3"], &dir);
    for column in ["vertical_left", "vertical_right", "pitch_left", "roll_right"] {
        assert!(text.contains(column), "{column}:\n{text}");
    }
}

#[test]
fn road_profile_class_and_plots() {
    let dir = TempDir::new("cli-ride-road");
    let model = shipped("full-car-class-c.toml");
    let text =
        succeeds(&["road", "--model", &model, "--out", "road.csv", "--plot", "figures"], &dir);
    assert_eq!(text.matches(": class C").count(), 2, "{text}");
    let csv = std::fs::read_to_string(dir.path().join("road.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("x,h_left,h_right"));
    assert_eq!(csv.lines().count(), 1 + 80_001);
    // The profile for a seed is the synthesis's, sample for sample.
    let road = vehsim::forces::Iso8608 {
        gd_n0: vehsim::forces::RoadClass::C.geometric_mean(),
        seed: 1,
        length: 1600.0,
        band: vehsim::forces::Iso8608::BAND,
        harmonics: vehsim::forces::Iso8608::HARMONICS,
        track_width: Some(1.5),
        coherence: vehsim::forces::RoadClass::C.coherence(),
    }
    .sample(vehsim::forces::SPACING);
    for (k, line) in lines.enumerate().step_by(4999) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v, [k as f64 * 0.02, road[0][k], road[1][k]], "row {k}");
    }
    for f in ["road-profile", "road-psd"] {
        assert!(dir.path().join("figures").join(format!("{f}.png")).exists());
    }
    // The paper's bump is too short to fit a class; the summary says so.
    let text = succeeds(&["road"], &dir);
    assert!(text.contains("too short to fit"), "{text}");
}

#[test]
fn ride_report_json_contract_and_plots() {
    let dir = TempDir::new("cli-ride-ride");
    let model = shipped("paper-vehicle-class-c.toml");
    let out =
        succeeds(&["ride", "--model", &model, "--t-end", "6", "--json", "--plot", "figures"], &dir);
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    let axes = doc["axes"].as_object().unwrap();
    assert_eq!(axes.keys().map(String::as_str).collect::<Vec<_>>(), ["x", "z", "pitch"]);
    for (name, axis) in axes {
        for key in ["a_w", "mtvv", "vdv", "crest_factor"] {
            assert!(axis[key].as_f64().is_some_and(|v| v > 0.0), "{name}.{key}: {axis}");
        }
        assert!(axis["comfort"].as_array().is_some_and(|c| !c.is_empty()), "{name}");
        // MTVV is a 1 s r.m.s.: at least the whole window's in places.
        assert!(axis["mtvv"].as_f64() >= axis["a_w"].as_f64());
    }
    let tires = doc["tires"].as_object().unwrap();
    assert_eq!(tires.keys().map(String::as_str).collect::<Vec<_>>(), ["front_tire", "rear_tire"]);
    for tire in tires.values() {
        assert!(tire["dynamic_load_coefficient"].as_f64().is_some_and(|v| v > 0.0 && v < 1.0));
        assert!(tire["lift_off_fraction"].as_f64().is_some_and(|v| (0.0..=1.0).contains(&v)));
    }
    let joints = doc["joints"].as_object().unwrap();
    assert_eq!(joints.keys().map(String::as_str).collect::<Vec<_>>(), ["d_2", "d_3"]);
    for j in joints.values() {
        let (min, max, rms) = (
            j["travel_min"].as_f64().unwrap(),
            j["travel_max"].as_f64().unwrap(),
            j["travel_rms"].as_f64().unwrap(),
        );
        assert!(min < 0.0 && max > 0.0 && rms > 0.0 && rms < max - min, "{j}");
        assert!(j["time_past_knee"].as_f64().is_some_and(|t| t >= 0.0));
    }
    for f in ["ride-psd-x", "ride-psd-z", "ride-psd-pitch", "ride-history"] {
        assert!(dir.path().join("figures").join(format!("{f}.svg")).exists(), "{f}");
    }
    // A faster run on the same road is rougher.
    let fast: serde_json::Value = serde_json::from_str(&succeeds(
        &["ride", "--model", &model, "--t-end", "6", "--speed", "30", "--json"],
        &dir,
    ))
    .unwrap();
    assert!(fast["axes"]["z"]["a_w"].as_f64() > doc["axes"]["z"]["a_w"].as_f64());
    // The text report.
    let text = succeeds(&["ride", "--model", &model, "--t-end", "4"], &dir);
    for part in ["weighted accelerations", "Wk", "dynamic load coefficient", "suspension travel"] {
        assert!(text.contains(part), "{part}:\n{text}");
    }
    // A spatial ride adds y, roll, yaw and the total value.
    let car = shipped("full-car-class-c.toml");
    let doc: serde_json::Value =
        serde_json::from_str(&succeeds(&["ride", "--model", &car, "--t-end", "4", "--json"], &dir))
            .unwrap();
    let axes: Vec<&str> = doc["axes"].as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(axes, ["x", "y", "z", "roll", "pitch", "yaw"]);
    let total = doc["total"].as_f64().unwrap();
    let sum: f64 =
        ["x", "y", "z"].iter().map(|a| doc["axes"][a]["a_w"].as_f64().unwrap().powi(2)).sum();
    assert!((total - sum.sqrt()).abs() <= 1e-12 * total);
}

#[test]
fn comfort_of_a_recorded_column_is_the_rides() {
    let dir = TempDir::new("cli-ride-comfort");
    let model = shipped("paper-vehicle-class-c.toml");
    succeeds(&["simulate", "--model", &model, "--t-end", "5", "--out", "run.csv"], &dir);
    let recorded: serde_json::Value = serde_json::from_str(&succeeds(
        &["comfort", "run.csv", "--column", "theta_B_ddot", "--weighting", "we", "--json"],
        &dir,
    ))
    .unwrap();
    let ride: serde_json::Value = serde_json::from_str(&succeeds(
        &["ride", "--model", &model, "--t-end", "5", "--json"],
        &dir,
    ))
    .unwrap();
    // Planar pitch acceleration is θ̈ itself: one filter, one window.
    for key in ["a_w", "mtvv", "vdv", "crest_factor"] {
        let (a, b) = (
            recorded["axes"]["theta_B_ddot"][key].as_f64().unwrap(),
            ride["axes"]["pitch"][key].as_f64().unwrap(),
        );
        assert!((a - b).abs() <= 1e-12 * b, "{key}: {a} against {b}");
    }
    // Standard input and a two-column file need no --column.
    dir.write("sine.csv", &{
        let mut s = String::from("t,a\n");
        for k in 0..=20_000 {
            let t = k as f64 * 1e-3;
            s.push_str(&format!("{t},{}\n", (2.0 * std::f64::consts::PI * 4.0 * t).sin()));
        }
        s
    });
    let doc: serde_json::Value =
        serde_json::from_str(&succeeds(&["comfort", "sine.csv", "--settle", "10", "--json"], &dir))
            .unwrap();
    // A unit sine's weighted r.m.s. is |Wk(4 Hz)| / √2.
    let expected = vehsim::signal::Weighting::Wk.magnitude(4.0) / 2f64.sqrt();
    let a_w = doc["axes"]["a"]["a_w"].as_f64().unwrap();
    assert!((a_w / expected - 1.0).abs() < 1e-4, "{a_w} against {expected}");
    assert_eq!(doc["weighting"], "Wk");
    let piped = run_vehsim(
        &["comfort", "-", "--settle", "10", "--json"],
        dir.path(),
        &std::fs::read(dir.path().join("sine.csv")).unwrap(),
    );
    assert_eq!(
        stdout(&piped).replace("\"-\"", "\"sine.csv\""),
        serde_json::to_string_pretty(&doc).unwrap() + "\n"
    );
}

#[test]
fn bad_ride_input_is_one_line() {
    let dir = TempDir::new("cli-ride-errors");
    let model = shipped("paper-vehicle-class-c.toml");
    let car = shipped("full-car-class-c.toml");
    let usage: &[(&[&str], &str)] = &[
        (&["ride", "--point", "0,0,500"], "--point must be X,Y (forward, up) for a planar model"),
        (&["ride", "--point", "100,0"], "--point 100,0 is 100.0 m from the chassis' mass centre"),
        (&["response", "--model", &car, "--point", "1,2"], "--point must be X,Y,Z"),
        (&["response", "--point", "a,b"], "finite numbers in metres, got 'a,b'"),
        (&["ride", "--settle", "-1"], "--settle must be a finite number of seconds >= 0, got -1"),
        (&["ride", "--speed", "0"], "--speed must be a positive finite number of m/s, got 0"),
        (&["response", "--speed", "-3"], "--speed must be a positive finite number"),
        (&["modes", "--damping", "viscous"], "invalid value 'viscous' for '--damping"),
        (&["comfort", "x.csv", "--weighting", "wz"], "invalid value 'wz' for '--weighting"),
        (&["modes", "--method", "lagrange"], "invalid value 'lagrange' for '--method"),
    ];
    for (args, want) in usage {
        fails(args, &dir, 2, want);
    }
    // A window longer than the run, a run longer than the road.
    fails(
        &["ride", "--model", &model, "--t-end", "2.5"],
        &dir,
        1,
        "the evaluation window [2 s, 2.5 s] is shorter than the 1 s running r.m.s. window",
    );
    fails(
        &["ride", "--model", &model, "--t-end", "60", "--speed", "30"],
        &dir,
        1,
        "but its road is tabulated only from 0 m to 1600 m",
    );
    // Recorded signals: a missing t, an uneven t, too few samples.
    dir.write("no-t.csv", "time,a\n0,1\n0.1,2\n");
    fails(&["comfort", "no-t.csv"], &dir, 1, "the header has no 't' column");
    dir.write("uneven.csv", "t,a\n0,1\n0.1,2\n0.2,1\n0.35,0\n");
    fails(&["comfort", "uneven.csv"], &dir, 1, "the time column is not uniform");
    dir.write("text.csv", "t,a\n0,1\n0.1,heavy\n");
    fails(&["comfort", "text.csv"], &dir, 1, "line 3: column 'a' is 'heavy', not a finite number");
    dir.write("short.csv", "t,a\n0,1\n0.3,2\n0.6,3\n0.9,4\n");
    fails(
        &["comfort", "short.csv", "--settle", "0"],
        &dir,
        1,
        "shorter than the 1 s running r.m.s. window",
    );
    fails(&["comfort", "missing.csv"], &dir, 1, "cannot read missing.csv");
}

#[test]
fn bad_random_roads_in_model_files() {
    let dir = TempDir::new("cli-ride-roads");
    let text = std::fs::read_to_string(shipped("paper-vehicle-class-c.toml")).unwrap();
    let cases: &[(&str, &str, &str)] = &[
        ("class = \"C\"", "class = \"Z\"", "unknown ISO 8608 road class 'Z' (expected one of A, B"),
        ("seed = 1", "seed = -3", "road: seed must be a non-negative integer, got -3"),
        ("seed = 1", "seed = 1.5", "seed must be an integer, got 1.5"),
        ("seed = 1", "seed = 1\nband = [-0.1, 2.0]", "road: band must be [n_min, n_max] cycles/m"),
        ("seed = 1", "seed = 1\nharmonics = 0", "harmonics must be an integer from 1 to 100000"),
        ("class = \"C\"", "", "an iso8608 road needs a class"),
        (
            "class = \"C\"",
            "class = \"C\"\ngd_n0 = 1e-4",
            "class must be absent when gd_n0 is given",
        ),
        ("seed = 1", "seed = 1\ntrack_width = 1.5", "track_width must be absent: a planar model"),
        ("length = 1600.0", "length = -5.0", "road: length must be a positive finite number"),
    ];
    for (from, to, want) in cases {
        assert!(text.contains(from), "{from}");
        dir.write("model.toml", &text.replacen(from, to, 1));
        fails(&["ride", "--model", "model.toml"], &dir, 1, want);
        fails(&["road", "--model", "model.toml", "--out", "road.csv"], &dir, 1, want);
        assert!(!dir.path().join("road.csv").exists(), "no file from a bad model");
    }
}
