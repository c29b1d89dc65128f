//! Mistakes a new user makes, and runs that go wrong, met through the
//! binary: each gets one line on standard error that names what is wrong,
//! exit code 2 (usage) or 1 (failure), nothing on standard output and no
//! output file, partial or otherwise.

use std::process::Output;

use vehsim_suite::{TempDir, run_vehsim, stderr, stdout};

const PAPER: &str = vehsim::PAPER_VEHICLE_TOML;
const FULL_CAR: &str = vehsim::models::FULL_CAR_TOML;

/// The paper model with `from` replaced by `to` (which must apply).
fn edited(from: &str, to: &str) -> String {
    assert!(PAPER.contains(from), "edit does not apply: {from}");
    PAPER.replacen(from, to, 1)
}

/// Asserts `out` failed with `code` and one line of error containing `want`,
/// and printed nothing else.
#[track_caller]
fn fails(out: &Output, code: i32, want: &str) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(code), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("vehsim: error: "), "{err}");
    assert!(err.contains(want), "got: {err}\nwant: {want}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.stdout.is_empty(), "nothing on standard output: {}", stdout(out));
}

/// Simulates `model` (a file in `dir`) into `out.csv`, which must not appear.
fn simulate_model(dir: &TempDir, model: &str, extra: &[&str]) -> Output {
    dir.write("model.toml", model);
    let mut args = vec!["simulate", "--model", "model.toml", "--out", "out.csv"];
    args.extend_from_slice(extra);
    let out = run_vehsim(&args, dir.path(), b"");
    assert!(!dir.path().join("out.csv").exists(), "a failed run writes no file");
    out
}

#[test]
fn model_file_mistakes_name_the_file_the_place_and_what_is_expected() {
    let dir = TempDir::new("cli-errors-model");
    let cases: &[(&str, &str, &str)] = &[
        // Malformed TOML: line and column.
        ("mass = 118.5", "mass = ", "string values must be quoted"),
        // A typo in a key is rejected, not ignored.
        (
            "mass = 118.5",
            "mas = 118.5",
            "unknown field `mas`, expected one of `name`, `basebody`, `mass`",
        ),
        ("radius = 0.6", "radius = 0.6\npressure = 2.0", "unknown field `pressure`"),
        ("start_x = 0.0", "start_x = 0.0\ndt = 0.01", "unknown field `dt`"),
        // Missing fields and wrong types.
        ("inertia = 1.333\n", "", "missing field `inertia`"),
        ("mass = 118.5", "mass = \"heavy\"", "invalid type: string \"heavy\", expected f64"),
        (
            "axis = [0.0, -1.0]",
            "axis = [0.0]",
            "joint 'front_strut': axis must be a vector of 2 or 3 numbers, got [0]",
        ),
        ("kind = \"translational\"", "kind = \"prismatic\"", "unknown variant `prismatic`"),
        // Out-of-range numbers.
        ("stiffness = 2.82e5", "stiffness = -2.82e5", "tire 'front_tire': stiffness must be"),
        (
            "radius = 0.6",
            "radius = inf",
            "tire 'front_tire': radius must be a positive finite number, got inf",
        ),
        ("rebound = 1549.8", "rebound = -1.0", "damper 'front_damper': rebound must be"),
        (
            "step = 0.001",
            "step = -0.001",
            "model.toml: run: step must be a positive finite number, got -0.001",
        ),
        (
            "end_time = 4.0",
            "end_time = -4.0",
            "run: end_time must be a positive finite number, got -4",
        ),
        (
            "end_time = 4.0",
            "end_time = 0.0005",
            "run: step must be no larger than end_time (0.0005 s), got 0.001",
        ),
        ("gravity = 9.81", "gravity = nan", "gravity"),
        // Roads.
        (
            "kind = \"bump\"\nheight = 0.1\nlength = 1.2\nstart = 3.2",
            "kind = \"table\"\npoints = [[0.0, 0.0], [2.0, 0.1], [1.0, 0.0]]",
            "road: points: distance 1 at point 3 is not greater than the one before (2)",
        ),
        (
            "kind = \"bump\"\nheight = 0.1\nlength = 1.2\nstart = 3.2",
            "kind = \"table\"\npoints = [[0.0, 0.0]]",
            "road: points: a road table needs at least two points, got 1",
        ),
        (
            "kind = \"bump\"\nheight = 0.1\nlength = 1.2\nstart = 3.2",
            "kind = \"bump\"\nheight = 0.1\nlength = 0.0\nstart = 3.2",
            "road: length must be",
        ),
    ];
    for (from, to, want) in cases {
        let out = simulate_model(&dir, &edited(from, to), &[]);
        fails(&out, 1, want);
        assert!(stderr(&out).starts_with("vehsim: error: model.toml: "), "{}", stderr(&out));
    }
}

/// The 1-based line of the first `needle` in the paper model.
fn line_of(needle: &str) -> usize {
    PAPER[..PAPER.find(needle).unwrap()].lines().count() + 1
}

#[test]
fn syntax_errors_point_at_the_line_and_column() {
    let dir = TempDir::new("cli-errors-syntax");
    let mass = line_of("mass = 118.5");
    let front_wheel = line_of("[[bodies]]\nname = \"front_wheel\"");
    let cases: &[(&str, &str, String)] = &[
        ("mass = 118.5", "mass = ", format!("line {mass}, column 8: string values must be quoted")),
        ("mass = 118.5", "mas = 118.5", format!("line {mass}, column 1: unknown field `mas`")),
        (
            "mass = 118.5",
            "mass = \"heavy\"",
            format!("line {mass}, column 8: invalid type: string \"heavy\", expected f64"),
        ),
        ("mass = 118.5", "mass = 118.5 kg", format!("line {mass}, column 8: ")),
        ("inertia = 1.333\n", "", format!("line {front_wheel}, column 1: missing field `inertia`")),
    ];
    for (from, to, want) in cases {
        fails(&simulate_model(&dir, &edited(from, to), &[]), 1, &format!("model.toml: {want}"));
    }
}

#[test]
fn road_tables_from_files_are_checked() {
    let dir = TempDir::new("cli-errors-road");
    let model = edited(
        "kind = \"bump\"\nheight = 0.1\nlength = 1.2\nstart = 3.2",
        "kind = \"table\"\nfile = \"road.csv\"",
    );
    let cases: &[(Option<&str>, &str)] = &[
        (None, "road: cannot read table 'road.csv': No such file or directory"),
        (
            Some("x,h\n0,0\n5,0.1\n3,0\n"),
            "road: table 'road.csv': distance 3 at point 3 is not greater than the one before (5)",
        ),
        (
            Some("x,h\n0,0\n"),
            "road: table 'road.csv': a road table needs at least two points, got 1",
        ),
        (Some("x,h\n0,0\n5,abc\n"), "road: table 'road.csv': line 3: '5,abc' is not two numbers"),
    ];
    for (table, want) in cases {
        let _ = std::fs::remove_file(dir.path().join("road.csv"));
        if let Some(table) = table {
            dir.write("road.csv", table);
        }
        fails(&simulate_model(&dir, &model, &[]), 1, want);
    }
    // The same table, increasing, runs.
    dir.write("road.csv", "x,h\n0,0\n5,0.05\n100,0\n");
    let out =
        run_vehsim(&["simulate", "--model", "model.toml", "--t-end", "0.01"], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn files_that_are_not_there_or_not_text() {
    let dir = TempDir::new("cli-errors-files");
    let out = run_vehsim(&["simulate", "--model", "nowhere.toml"], dir.path(), b"");
    fails(&out, 1, "cannot read nowhere.toml: No such file or directory");
    std::fs::write(dir.path().join("binary.toml"), b"name = \"\xff\xfe\"\n").unwrap();
    let out = run_vehsim(&["compare", "--model", "binary.toml"], dir.path(), b"");
    fails(&out, 1, "cannot read binary.toml: stream did not contain valid UTF-8");
    let out = run_vehsim(&["equilibrium", "--model", "."], dir.path(), b"");
    fails(&out, 1, "cannot read .");
}

#[test]
fn usage_errors_exit_with_2() {
    let dir = TempDir::new("cli-errors-usage");
    let cases: &[(&[&str], &str)] = &[
        (&["simulate", "--method", "lagrange"], "invalid value 'lagrange' for '--method <METHOD>'"),
        (
            &["simulate", "--dt", "-0.001"],
            "--dt must be a positive finite number of seconds, got -0.001",
        ),
        (&["simulate", "--dt", "abc"], "invalid value 'abc' for '--dt <S>'"),
        (
            &["simulate", "--t-end", "nan"],
            "--t-end must be a positive finite number of seconds, got NaN",
        ),
        (
            &["simulate", "--dt", "0.5", "--t-end", "0.1"],
            "the step (0.5 s) is longer than the run (0.1 s)",
        ),
        (
            &["simulate", "--dt", "1e-9"],
            "4000000000 steps of 1e-9 s over 4 s is more than the 50000000",
        ),
        (
            &["simulate", "--t-end", "1e300"],
            "1.00e303 steps of 0.001 s over 1e300 s is more than the 50000000",
        ),
        (&["simulate", "--format", "xml"], "invalid value 'xml' for '--format <FORMAT>'"),
        (&["simulate", "--frobnicate"], "unexpected argument '--frobnicate'"),
        (
            &["simulate", "--baumgarte-beta", "3"],
            "--baumgarte-alpha and --baumgarte-beta need --stabilization baumgarte",
        ),
        (
            &["simulate", "--stabilization", "baumgarte", "--baumgarte-alpha", "-1"],
            "--baumgarte-alpha must be a finite number >= 0, got -1",
        ),
        (
            &["simulate", "--constraint-tolerance", "-1"],
            "--constraint-tolerance must be a finite number >= 0, got -1",
        ),
        (&["compare", "--repeat", "0"], "invalid value '0' for '--repeat <N>'"),
        (&["compare", "--dt", "0"], "--dt must be a positive finite number of seconds, got 0"),
        (
            &["equilibrium", "--json", "--json"],
            "the argument '--json' cannot be used multiple times",
        ),
        (&["simulate", "--out"], "a value is required for '--out <FILE>'"),
        (&["lagrange"], "unrecognized subcommand 'lagrange'"),
    ];
    for (args, want) in cases {
        let out = run_vehsim(args, dir.path(), b"");
        fails(&out, 2, want);
        assert!(stderr(&out).trim_end().ends_with("see 'vehsim --help'"), "{}", stderr(&out));
    }
}

#[test]
fn help_lists_every_command_method_and_option() {
    let dir = TempDir::new("cli-errors-help");
    let top = stdout(&run_vehsim(&["--help"], dir.path(), b""));
    for item in ["compare", "simulate", "equilibrium", "model", "Exit status"].into_iter().chain([
        "cartesian",
        "velocity-transform",
        "superelement",
        "recursive",
    ]) {
        assert!(top.contains(item), "{item} missing from --help:\n{top}");
    }
    for command in ["simulate", "compare"] {
        let out = run_vehsim(&[command, "--help"], dir.path(), b"");
        assert!(out.status.success());
        let help = stdout(&out);
        for option in [
            "--model",
            "--dt",
            "--t-end",
            "--force",
            "--solver",
            "--stabilization",
            "--baumgarte-alpha",
            "--baumgarte-beta",
            "--constraint-tolerance",
        ] {
            assert!(help.contains(option), "{option} missing from {command} --help:\n{help}");
        }
    }
    let help = stdout(&run_vehsim(&["simulate", "--help"], dir.path(), b""));
    for item in [
        "--method",
        "--out",
        "--format",
        "cartesian",
        "velocity-transform",
        "superelement",
        "recursive",
    ] {
        assert!(help.contains(item), "{item} missing from simulate --help:\n{help}");
    }
}

#[test]
fn output_that_cannot_be_written_fails_without_a_trace() {
    let dir = TempDir::new("cli-errors-output");
    let short = ["--t-end", "0.01"];
    // A folder that does not exist, and a folder in the file's place.
    for target in ["missing/run.csv", "."] {
        let mut args = vec!["simulate", "--out", target];
        args.extend_from_slice(&short);
        fails(&run_vehsim(&args, dir.path(), b""), 1, &format!("cannot write {target}"));
    }
    assert!(!dir.path().join("missing").exists());
    // A good result is not clobbered by a run that fails.
    let good = ["simulate", "--out", "run.csv", "--t-end", "0.01"];
    assert!(run_vehsim(&good, dir.path(), b"").status.success());
    let before = std::fs::read(dir.path().join("run.csv")).unwrap();
    let out =
        run_vehsim(&["simulate", "--out", "run.csv", "--dt", "0.1", "--force"], dir.path(), b"");
    fails(&out, 1, "diverged");
    assert_eq!(std::fs::read(dir.path().join("run.csv")).unwrap(), before);
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["run.csv"], "no temporary files left behind");
}

#[test]
fn an_interrupted_run_leaves_the_earlier_result_and_no_partial_file() {
    let dir = TempDir::new("cli-errors-interrupted");
    let good = ["simulate", "--out", "run.csv", "--t-end", "0.01"];
    assert!(run_vehsim(&good, dir.path(), b"").status.success());
    let before = std::fs::read(dir.path().join("run.csv")).unwrap();
    // A million steps: seconds of work even in release; killed well before.
    let mut child = std::process::Command::new(vehsim_suite::vehsim_binary())
        .args(["simulate", "--out", "run.csv", "--t-end", "1000"])
        .current_dir(dir.path())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(300));
    assert!(child.try_wait().unwrap().is_none(), "the run should still be going");
    child.kill().unwrap();
    assert!(!child.wait().unwrap().success());
    assert_eq!(std::fs::read(dir.path().join("run.csv")).unwrap(), before);
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["run.csv"], "no partial or temporary file");
}

/// The limit the binary quotes for the paper vehicle, read from its message.
fn quoted_limit(message: &str) -> f64 {
    let after = message.split("stability limit ").nth(1).expect("a limit in the message");
    after.split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn a_step_beyond_the_stability_limit_is_refused_unless_forced() {
    let dir = TempDir::new("cli-errors-step");
    let out = run_vehsim(&["simulate", "--dt", "0.05", "--out", "run.csv"], dir.path(), b"");
    fails(
        &out,
        1,
        "the step 0.05 s is beyond RK4's stability limit 0.0298 s for the model's fastest mode \
         (the joint of body 'front_wheel'); use a step below it, or pass --force to run anyway",
    );
    assert!(!dir.path().join("run.csv").exists());
    // Just inside the limit it runs, and the wheel hop stays bounded.
    let limit = quoted_limit(&stderr(&out));
    let inside = format!("{}", limit * 0.99);
    let out = run_vehsim(&["simulate", "--dt", &inside, "--t-end", "2"], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
    // --force lifts the refusal; the same is refused in compare, and a model
    // file's own step is checked too.
    let out =
        run_vehsim(&["simulate", "--dt", "0.05", "--force", "--t-end", "0.2"], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
    let out = run_vehsim(&["compare", "--repeat", "1", "--dt", "0.05"], dir.path(), b"");
    fails(&out, 1, "pass --force to run anyway");
    let coarse = edited("step = 0.001", "step = 0.05");
    fails(&simulate_model(&dir, &coarse, &[]), 1, "beyond RK4's stability limit 0.0298 s");
}

#[test]
fn numerical_failures_stop_the_run_and_name_the_time_method_and_cause() {
    let dir = TempDir::new("cli-errors-numerical");
    // Forced beyond the limit, every method diverges and says where.
    for method in ["velocity-transform", "superelement", "recursive"] {
        let out = simulate_model(&dir, PAPER, &["--method", method, "--dt", "0.1", "--force"]);
        fails(&out, 1, &format!("{method} diverged at t = "));
        assert!(stderr(&out).contains("the step is too large for the model"), "{}", stderr(&out));
    }
    // The Cartesian run leaves its constraints first: the projection fails,
    // or without it the violation passes the default tolerance.
    let out = simulate_model(&dir, PAPER, &["--method", "cartesian", "--dt", "0.1", "--force"]);
    fails(&out, 1, "cartesian stopped at t = ");
    fails(&out, 1, "the projection onto the constraints did not converge");
    let out = simulate_model(
        &dir,
        PAPER,
        &["--method", "cartesian", "--stabilization", "baumgarte", "--dt", "0.1", "--force"],
    );
    fails(&out, 1, "exceeds the tolerance 1.0e-6");
    // An unstabilized Cartesian run drifts past a tight tolerance.
    let out = simulate_model(
        &dir,
        PAPER,
        &[
            "--method",
            "cartesian",
            "--stabilization",
            "baumgarte",
            "--baumgarte-alpha",
            "0",
            "--baumgarte-beta",
            "0",
            "--constraint-tolerance",
            "1e-10",
        ],
    );
    fails(&out, 1, "cartesian stopped at t = ");
    fails(&out, 1, "s: constraint violation ");
    // A mass so small its accelerations overflow: every method refuses the
    // state at t = 0 rather than writing NaN (forced past the step check).
    let feather = edited("mass = 118.5", "mass = 1e-300");
    for method in ["cartesian", "velocity-transform", "superelement", "recursive"] {
        let out = simulate_model(&dir, &feather, &["--method", method, "--force"]);
        fails(&out, 1, &format!("{method} stopped at t = 0 s: "));
    }
    let out = simulate_model(&dir, &feather, &[]);
    fails(&out, 1, "stability limit 0.00e0 s");
    // A start beyond the physical range is named as such, not as a step
    // too large.
    let fast = edited("speed = 4.0", "speed = 1e200");
    fails(
        &simulate_model(&dir, &fast, &[]),
        1,
        "recursive diverged at t = 0 s: x_B_dot = 1.000e200 is beyond ±1e3; the run starts out of \
         range: check the model's initial speed and its forces",
    );
}

#[test]
fn an_equilibrium_that_is_not_found_is_reported() {
    let dir = TempDir::new("cli-errors-equilibrium");
    // No tires: nothing holds the vehicle up.
    let start = PAPER.find("[[tires]]").unwrap();
    let end = PAPER.find("[road]").unwrap();
    let floating = format!("{}{}", &PAPER[..start], &PAPER[end..]);
    dir.write("floating.toml", &floating);
    for command in ["equilibrium", "simulate", "compare"] {
        let out = run_vehsim(&[command, "--model", "floating.toml"], dir.path(), b"");
        fails(&out, 1, "static equilibrium not found: ");
    }
    // A chassis too heavy for its tires to lift (within the largest mass
    // a model may have, 1e9 kg).
    let heavy = edited("mass = 1427.25", "mass = 1e8");
    dir.write("heavy.toml", &heavy);
    let out = run_vehsim(&["equilibrium", "--model", "heavy.toml"], dir.path(), b"");
    fails(&out, 1, "static equilibrium not found: ");
}

#[test]
fn the_superelement_method_names_the_body_it_cannot_cover() {
    let dir = TempDir::new("cli-errors-superelement");
    let chain = vehsim::TRAILING_ARM_TOML.replacen(
        "parent = \"chassis\"\nchild = \"rear_arm\"",
        "parent = \"front_arm\"\nchild = \"rear_arm\"",
        1,
    );
    let out = simulate_model(&dir, &chain, &["--method", "superelement"]);
    fails(
        &out,
        1,
        "superelement cannot run this model: the superelement method does not cover body 'front_arm'",
    );
}

/// The full car with `from` replaced by `to` (which must apply).
fn car_edited(from: &str, to: &str) -> String {
    assert!(FULL_CAR.contains(from), "edit does not apply: {from}");
    FULL_CAR.replacen(from, to, 1)
}

#[test]
fn spatial_model_file_mistakes_name_the_field() {
    let dir = TempDir::new("cli-errors-spatial");
    let chassis = "inertia = { xx = 1200.0, yy = 6917.6, zz = 7500.0 }";
    let cases: &[(&str, &str, &str)] = &[
        // Joint axes.
        (
            "axis = [0.0, 0.0, -1.0]",
            "axis = [0.0, 0.0, 0.0]",
            "joint 'strut_fl': the axis [0, 0, 0] has zero length",
        ),
        (
            "axis = [0.0, 0.0, -1.0]",
            "axis = [0.0, nan, -1.0]",
            "joint 'strut_fl': axis must be a vector of finite numbers, got [0, NaN, -1]",
        ),
        // Inertia tensors that no body has.
        (
            chassis,
            "inertia = [[1200.0, 5.0, 0.0], [0.0, 6917.6, 0.0], [0.0, 0.0, 7500.0]]",
            "body 'chassis': inertia must be symmetric",
        ),
        (
            chassis,
            "inertia = { xx = 1200.0, yy = 6917.6, zz = 7500.0, xy = 5000.0 }",
            "body 'chassis': inertia must be positive definite",
        ),
        (chassis, "inertia = { xx = 1200.0, yy = 6917.6, zx = 1.0 }", "unknown field `zx`"),
        // Tracks.
        (
            "track = \"left\"\n",
            "",
            "tire 'tire_fl': track must be \"left\" or \"right\": the road has a profile per track, got none",
        ),
        (
            "track = \"left\"",
            "track = \"middle\"",
            "unknown variant `middle`, expected `left` or `right`",
        ),
        // Planar-only keys in a spatial file.
        (
            chassis,
            "inertia = 6917.6",
            "body 'chassis': inertia must be an inertia tensor in a spatial model",
        ),
        (
            "point = [1.2, 0.75, -0.2]",
            "point = [1.2, -0.2]",
            "joint 'strut_fl': point must be a vector of 3 numbers [x, y, z] in a spatial model",
        ),
        (
            "axis = [0.0, 0.0, -1.0]\ncoordinate = \"d_fl\"",
            "coordinate = \"d_fl\"",
            "joint 'strut_fl': a translational joint needs an axis",
        ),
        // A name with a newline stays on the one line, escaped.
        (
            "coordinate = \"d_fl\"",
            "coordinate = \"d\\n3\"",
            "coordinate 'd\\n3': use letters, digits and '_' only",
        ),
        (
            "body = \"wheel_fl\"",
            "body = \"wheel\\tfl\"",
            "tire 'tire_fl': there is no body named 'wheel\\tfl'",
        ),
    ];
    for (from, to, want) in cases {
        let out = simulate_model(&dir, &car_edited(from, to), &[]);
        fails(&out, 1, want);
    }
    // Spatial-only keys in a planar file.
    let planar: &[(&str, &str, &str)] = &[
        (
            "inertia = 6917.6",
            "inertia = { xx = 1200.0, yy = 6917.6, zz = 7500.0 }",
            "body 'chassis': inertia must be the moment of inertia about Z in a planar model",
        ),
        (
            "radius = 0.6",
            "track = \"left\"\nradius = 0.6",
            "tire 'front_tire': track must be absent: a planar model has one road under every tire",
        ),
        (
            "end_time = 4.0",
            "end_time = 4.0\nheading = 0.3",
            "run: heading must be absent: a planar model runs along X",
        ),
        (
            "[road]\nkind = \"bump\"\nheight = 0.1\nlength = 1.2\nstart = 3.2",
            "[road]\nkind = \"tracks\"\n[road.left]\nkind = \"flat\"\n[road.right]\nkind = \"flat\"",
            "road: kind 'tracks' (a profile per track) needs a spatial model",
        ),
        (
            "axis = [0.0, -1.0]",
            "axis = [0.0, -1.0, 0.5]",
            "joint 'front_strut': axis [0, -1, 0.5] is not planar",
        ),
    ];
    for (from, to, want) in planar {
        let out = simulate_model(&dir, &edited(from, to), &[]);
        fails(&out, 1, want);
    }
}
