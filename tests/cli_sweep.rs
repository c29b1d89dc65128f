//! `vehsim sweep`, run as a user runs it: the table against single runs,
//! failed cases kept, a killed sweep resumed, the table independent of the
//! number of threads, bad sweep files refused before anything runs.

use std::path::Path;

use vehsim_suite::{
    TempDir, run_vehsim, run_vehsim_on_terminal, spawn_vehsim, stderr, stdout, wait_for,
};

/// A CSV as its header and its rows of fields.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_owned).collect();
    // The fields compared here hold no quoted commas.
    let rows = lines.map(|l| l.split(',').map(str::to_owned).collect()).collect();
    (header, rows)
}

fn field<'a>(header: &[String], row: &'a [String], name: &str) -> &'a str {
    let k = header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    &row[k]
}

/// The paper vehicle with its front spring rate and speed changed, as a
/// user would edit the file, and a 1.5 s run.
fn edited_model(stiffness: f64, speed: f64) -> String {
    let text = vehsim::PAPER_VEHICLE_TOML;
    let front = text.find("stiffness = 2.764e5").unwrap();
    let mut text = format!(
        "{}stiffness = {stiffness:e}{}",
        &text[..front],
        &text[front + "stiffness = 2.764e5".len()..]
    );
    text = text.replace("speed = 4.0", &format!("speed = {speed:?}"));
    text.replace("end_time = 4.0", "end_time = 1.5")
}

const GRID: &str = r#"
name = "grid"
methods = ["recursive", "cartesian"]
set = { "run.end_time" = 1.5 }

[[parameter]]
path = "springs.front_spring.stiffness"
values = [2.0e5, 3.5e5]

[[parameter]]
path = "run.speed"
from = 3.0
to = 6.0
count = 2

[[metric]]
column = "y_B"

[[metric]]
column = "d_2_dot"
stats = ["max_abs", "rms"]
"#;

#[test]
fn a_grid_sweeps_rows_are_single_runs_of_its_cases() {
    let dir = TempDir::new("cli-sweep-grid");
    dir.write("grid.toml", GRID);
    let out = run_vehsim(&["sweep", "grid.toml", "--out", "out"], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = stdout(&out);
    assert!(
        summary.starts_with("sweep 'grid': 4 cases x 2 methods = 8 runs; ran 8 in "),
        "{summary}"
    );
    assert!(summary.contains("all runs ok"), "{summary}");
    assert!(dir.path().join("out/results.parquet").is_file());
    assert!(!dir.path().join("out/unfinished").exists());
    let (header, rows) = read_csv(&dir.path().join("out/results.csv"));
    assert_eq!(
        header.join(","),
        "case,method,springs.front_spring.stiffness,run.speed,y_B.max,y_B.min,y_B.max_abs,y_B.rms,\
         y_B.t_max,d_2_dot.max_abs,d_2_dot.rms,lift_off.t,constraint_violation.max,status,error"
    );
    assert_eq!(rows.len(), 8);
    // The grid: the first parameter slowest, each case's methods in the
    // file's order.
    let cases: Vec<(&str, &str, &str, &str)> =
        rows.iter().map(|r| (r[0].as_str(), r[1].as_str(), r[2].as_str(), r[3].as_str())).collect();
    assert_eq!(cases[0], ("0", "recursive", "200000", "3"));
    assert_eq!(cases[1], ("0", "cartesian", "200000", "3"));
    assert_eq!(cases[2], ("1", "recursive", "200000", "6"));
    assert_eq!(cases[7], ("3", "cartesian", "350000", "6"));

    for row in &rows {
        let (stiffness, speed): (f64, f64) = (row[2].parse().unwrap(), row[3].parse().unwrap());
        let method = row[1].as_str();
        dir.write("case.toml", &edited_model(stiffness, speed));
        let single = run_vehsim(
            &["simulate", "--model", "case.toml", "--method", method, "--out", "case.csv"],
            dir.path(),
            b"",
        );
        assert!(single.status.success(), "{}", stderr(&single));
        let (run_header, run_rows) = read_csv(&dir.path().join("case.csv"));
        let column = |name: &str| -> Vec<(f64, f64)> {
            let k = run_header.iter().position(|h| h == name).unwrap();
            run_rows.iter().map(|r| (r[0].parse().unwrap(), r[k].parse().unwrap())).collect()
        };
        let y = column("y_B");
        let max = y.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let min = y.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let t_max = y.iter().find(|p| p.1 == max).unwrap().0;
        let rms =
            |c: &[(f64, f64)]| (c.iter().map(|p| p.1 * p.1).sum::<f64>() / c.len() as f64).sqrt();
        let max_abs = |c: &[(f64, f64)]| c.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
        let rate = column("d_2_dot");
        let expected = [
            ("y_B.max", max),
            ("y_B.min", min),
            ("y_B.max_abs", max_abs(&y)),
            ("y_B.rms", rms(&y)),
            ("y_B.t_max", t_max),
            ("d_2_dot.max_abs", max_abs(&rate)),
            ("d_2_dot.rms", rms(&rate)),
        ];
        for (name, value) in expected {
            let swept: f64 = field(&header, row, name).parse().unwrap();
            assert_eq!(swept, value, "case {} {method} {name}", row[0]);
        }
        let violation = field(&header, row, "constraint_violation.max");
        if method == "cartesian" {
            let expected = max_abs(&column("constraint_violation"));
            assert_eq!(violation.parse::<f64>().unwrap(), expected);
        } else {
            assert_eq!(violation, "", "no constraints in a {method} run");
        }
        assert_eq!(field(&header, row, "status"), "ok");
    }
}

#[test]
fn a_failing_case_is_recorded_and_the_others_run() {
    let dir = TempDir::new("cli-sweep-failing");
    dir.write(
        "steps.toml",
        r#"
set = { "run.end_time" = 1.0 }
[[parameter]]
path = "run.step"
values = [0.001, 0.05, 0.002]
"#,
    );
    let out = run_vehsim(&["sweep", "steps.toml"], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = stdout(&out);
    assert!(
        summary.contains("1 run failed (recorded in the table), the first: case 1 recursive: the step 0.05 s is beyond RK4's stability limit"),
        "{summary}"
    );
    assert!(summary.contains("wrote steps-results/results.csv"), "{summary}");
    let (header, rows) = read_csv(&dir.path().join("steps-results/results.csv"));
    let status: Vec<&str> = rows.iter().map(|r| field(&header, r, "status")).collect();
    assert_eq!(status, ["ok", "failed", "ok"]);
    assert_eq!(field(&header, &rows[1], "y_B.max"), "");
    let text = std::fs::read_to_string(dir.path().join("steps-results/results.csv")).unwrap();
    let failed = text.lines().nth(2).unwrap();
    assert!(failed.starts_with("1,recursive,0.05,,"), "{failed}");
    assert!(
        failed.contains(",failed,") && failed.contains("the step 0.05 s is beyond"),
        "{failed}"
    );
    assert!(field(&header, &rows[2], "y_B.max").parse::<f64>().is_ok());
}

const LONG: &str = r#"
name = "long"
chunk = 3
set = { "run.end_time" = 0.5 }
[[parameter]]
path = "bodies.chassis.mass"
from = 1200.0
to = 1600.0
count = 40
[[parameter]]
path = "run.speed"
values = [3.0, 5.0]
"#;

#[test]
fn a_killed_sweep_resumed_gives_the_uninterrupted_table_whatever_the_threads() {
    let dir = TempDir::new("cli-sweep-resume");
    dir.write("long.toml", LONG);
    let whole =
        run_vehsim(&["sweep", "long.toml", "--out", "whole", "--jobs", "2"], dir.path(), b"");
    assert!(whole.status.success(), "{}", stderr(&whole));
    let one = run_vehsim(&["sweep", "long.toml", "--out", "one", "--jobs", "1"], dir.path(), b"");
    assert!(one.status.success(), "{}", stderr(&one));
    let table = |name: &str| std::fs::read(dir.path().join(name).join("results.csv")).unwrap();
    assert_eq!(table("whole"), table("one"), "--jobs 1 and --jobs 2 give the same table");
    let parquet =
        |name: &str| std::fs::read(dir.path().join(name).join("results.parquet")).unwrap();
    assert_eq!(parquet("whole"), parquet("one"));

    // Kill a sweep once a few chunks are written.
    let mut child =
        spawn_vehsim(&["sweep", "long.toml", "--out", "killed", "--jobs", "1"], dir.path());
    wait_for(&dir.path().join("killed/unfinished/chunk-000002.csv"));
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let unfinished = dir.path().join("killed/unfinished");
    let chunks = std::fs::read_dir(&unfinished).unwrap().count();
    assert!(
        !dir.path().join("killed/results.csv").exists(),
        "the sweep was killed before it finished ({chunks} files written): make it longer"
    );
    // Starting over without --resume is refused, naming the way out.
    let again = run_vehsim(&["sweep", "long.toml", "--out", "killed"], dir.path(), b"");
    assert_eq!(again.status.code(), Some(1));
    assert!(
        stderr(&again).contains("holds an unfinished sweep: finish it with --resume"),
        "{}",
        stderr(&again)
    );
    // So is resuming with another sweep file.
    dir.write("other.toml", &LONG.replace("count = 40", "count = 41"));
    let other =
        run_vehsim(&["sweep", "other.toml", "--out", "killed", "--resume"], dir.path(), b"");
    assert_eq!(other.status.code(), Some(1));
    assert!(stderr(&other).contains("begun from another sweep file"), "{}", stderr(&other));

    let resumed = run_vehsim(
        &["sweep", "long.toml", "--out", "killed", "--resume", "--jobs", "2"],
        dir.path(),
        b"",
    );
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    assert!(stdout(&resumed).contains("cases resumed from an earlier run"), "{}", stdout(&resumed));
    assert_eq!(table("killed"), table("whole"), "no case lost or repeated");
    assert_eq!(parquet("killed"), parquet("whole"));
    assert!(!unfinished.exists());
    // A finished sweep has nothing to resume.
    let done = run_vehsim(&["sweep", "long.toml", "--out", "killed", "--resume"], dir.path(), b"");
    assert_eq!(done.status.code(), Some(1));
    assert!(stderr(&done).contains("nothing to resume"), "{}", stderr(&done));
}

#[test]
fn bad_sweep_files_are_one_line_errors_before_anything_runs() {
    let dir = TempDir::new("cli-sweep-errors");
    let cases = [
        ("frobnicate = 1", "sweep file: line 1: unknown field `frobnicate`"),
        (
            "[[parameter]]\npath = \"springs.front_sprin.stiffness\"\nvalues = [1.0]",
            "sweep file: parameter 1 (springs.front_sprin.stiffness): parameter path 'springs.front_sprin.stiffness': no element named 'front_sprin' (names: front_spring, rear_spring) in 'springs'",
        ),
        (
            "[[parameter]]\npath = \"road.kind\"\nvalues = [1.0]",
            "parameter path 'road.kind' names a string, not a number",
        ),
        (
            "[[parameter]]\npath = \"run.speed\"\nfrom = 1.0\nto = 2.0",
            "parameter 1 (run.speed): count is missing",
        ),
        (
            "[[parameter]]\npath = \"run.speed\"\nfrom = -1.0\nto = 2.0\ncount = 3\nscale = \"log\"",
            "a log range needs positive ends, got -1 to 2",
        ),
        (
            "[[parameter]]\npath = \"bodies.chassis.mass\"\ndistribution = \"normal\"\nmean = 1.0\nstd = 1.0",
            "a parameter has a distribution: give [monte_carlo] with draws and seed",
        ),
        ("methods = [\"recursiv\"]", "methods: unknown method 'recursiv'"),
        (
            "[[metric]]\ncolumn = \"y_Q\"",
            "metric: the model has no column 'y_Q' (columns: x_B, y_B",
        ),
        (
            "[[parameter]]\npath = \"bodies.chassis.mass\"\nvalues = [1000.0, -5.0]",
            "case 1 (bodies.chassis.mass = -5): body 'chassis': mass must be",
        ),
        ("model = \"nowhere.toml\"", "cannot read nowhere.toml"),
    ];
    for (k, (text, expected)) in cases.iter().enumerate() {
        let name = format!("bad{k}.toml");
        dir.write(&name, text);
        let out = run_vehsim(&["sweep", &name, "--out", "out"], dir.path(), b"");
        assert_eq!(out.status.code(), Some(1), "{text}");
        let message = stderr(&out);
        assert_eq!(message.lines().count(), 1, "{message}");
        assert!(message.contains(expected), "{text}\n{message}");
        assert!(!dir.path().join("out").exists(), "nothing written for {text}");
    }
    let zero = run_vehsim(&["sweep", "bad0.toml", "--jobs", "0"], dir.path(), b"");
    assert_eq!(zero.status.code(), Some(2));
    assert!(stderr(&zero).contains("--jobs must be at least 1"));
}

#[test]
fn the_shipped_sweeps_run() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = TempDir::new("cli-sweep-examples");
    // The examples' parameters and metrics, on shorter runs.
    for name in ["spring-speed", "mass-monte-carlo"] {
        let text =
            std::fs::read_to_string(root.join(format!("examples/sweeps/{name}.toml"))).unwrap();
        let text = text.replace("draws = 200", "draws = 6");
        let text = format!("set = {{ \"run.end_time\" = 0.5 }}\n{text}");
        dir.write(&format!("{name}.toml"), &text);
        let out = run_vehsim(&["sweep", &format!("{name}.toml")], dir.path(), b"");
        assert!(out.status.success(), "{name}: {}", stderr(&out));
        assert!(stdout(&out).contains("all runs ok"), "{}", stdout(&out));
    }
    let (header, rows) = read_csv(&dir.path().join("mass-monte-carlo-results/results.csv"));
    assert_eq!(rows.len(), 6);
    let masses: Vec<f64> =
        rows.iter().map(|r| field(&header, r, "bodies.chassis.mass").parse().unwrap()).collect();
    assert!(masses.windows(2).all(|w| w[0] != w[1]), "{masses:?}");
    assert!(masses.iter().all(|m| (1427.25 - 300.0..1427.25 + 300.0).contains(m)), "{masses:?}");
}

/// The HMMWV's sweep (`examples/sweeps/hmmwv-damping.toml`): a loop
/// vehicle's point damper swept by its path, the recursive formula and the
/// kinematic superelements agreeing case by case, the loops closed.
#[test]
fn the_hmmwv_damping_sweep_runs_with_its_loops_closed() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = TempDir::new("cli-sweep-hmmwv");
    let text = std::fs::read_to_string(root.join("examples/sweeps/hmmwv-damping.toml")).unwrap();
    let model = root.join("models/hmmwv.toml");
    let text =
        text.replace("\"../../models/hmmwv.toml\"", &format!("{:?}", model.display().to_string()));
    // The front wheels meet the bump at 0.38 s at 4 m/s: 1.2 s covers it
    // at every speed but the slowest's rear axle.
    let text = format!("set = {{ \"run.end_time\" = 1.2 }}\n{text}");
    dir.write("hmmwv.toml", &text);
    let out = run_vehsim(&["sweep", "hmmwv.toml"], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("all runs ok"), "{}", stdout(&out));
    let (header, rows) = read_csv(&dir.path().join("hmmwv-results/results.csv"));
    assert_eq!(rows.len(), 18);
    let value = |r: &[String], c: &str| -> f64 { field(&header, r, c).parse().unwrap() };
    for pair in rows.chunks(2) {
        assert_eq!(field(&header, &pair[0], "method"), "recursive");
        assert_eq!(field(&header, &pair[1], "method"), "superelement");
        for c in ["lca_fl.max", "lca_fl.min", "z_B.max", "roll_B.max_abs"] {
            let (a, b) = (value(&pair[0], c), value(&pair[1], c));
            assert!((a - b).abs() < 1e-8, "{c}: {a} against {b}");
        }
        assert!(value(&pair[0], "constraint_violation.max") < 1e-10);
        assert!(value(&pair[0], "lca_fl.max") > 0.02, "the front left arm swings");
    }
}

#[test]
fn a_ride_sweep_of_a_spatial_car_has_the_ride_columns() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = TempDir::new("cli-sweep-ride");
    let model = root.join("models/full-car-class-c.toml");
    dir.write(
        "ride.toml",
        &format!(
            "model = {:?}\nmethods = [\"recursive\", \"superelement\"]\n\
             set = {{ \"run.end_time\" = 3.2 }}\n\
             [[parameter]]\npath = \"run.speed\"\nvalues = [10.0, 20.0]\n",
            model.display().to_string()
        ),
    );
    let out = run_vehsim(&["sweep", "ride.toml"], dir.path(), b"");
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("all runs ok"), "{}", stdout(&out));
    let (header, rows) = read_csv(&dir.path().join("ride-results/results.csv"));
    for name in [
        "z_B.max",
        "ride.z.a_w",
        "ride.yaw.vdv",
        "ride.total",
        "ride.tire_fl.dlc",
        "ride.tire_rr.lift_off_fraction",
    ] {
        assert!(header.iter().any(|h| h == name), "{name} in {header:?}");
    }
    let travel: Vec<&String> = header.iter().filter(|h| h.ends_with(".travel_rms")).collect();
    assert_eq!(travel.len(), 4, "{travel:?}");
    assert_eq!(rows.len(), 4);
    // The two formulations agree on the ride.
    let a_w: Vec<f64> =
        rows.iter().map(|r| field(&header, r, "ride.z.a_w").parse().unwrap()).collect();
    assert!(a_w.iter().all(|a| *a > 0.0), "{a_w:?}");
    assert!(
        (a_w[0] - a_w[1]).abs() < 1e-9 * a_w[0] && (a_w[2] - a_w[3]).abs() < 1e-9 * a_w[2],
        "{a_w:?}"
    );
    assert!(a_w[2] > a_w[0], "faster is rougher: {a_w:?}");
}

/// On a terminal the progress bar is drawn from the worker threads; the
/// sweep must still finish (a lock on standard error held by the main
/// thread once blocked them). Run under `script` for a pseudo-terminal,
/// where the machine has it.
#[test]
fn a_sweep_on_a_terminal_draws_its_bar_and_finishes() {
    let dir = TempDir::new("cli-sweep-tty");
    dir.write("tty.toml", &LONG.replace("count = 40", "count = 6"));
    let Some((status, screen)) =
        run_vehsim_on_terminal(&["sweep", "tty.toml", "--out", "out"], dir.path())
    else {
        return;
    };
    assert!(status.success());
    assert!(screen.contains("/12 cases, "), "{screen}");
    assert!(screen.contains("wrote out/results.csv"), "{screen}");
}
