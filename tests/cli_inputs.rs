//! Inputs and sweeps that cannot hurt: resources bounded before anything
//! is allocated, one process per sweep folder, resumes that trust only what
//! they can check, one name per element, and messages that say what is
//! wrong. Each test failed before the change that made it pass.

use std::path::Path;
use std::process::Child;
use std::time::{Duration, Instant};

use vehsim_suite::{
    TempDir, run_vehsim, run_vehsim_on_terminal, spawn_vehsim, stderr, stdout, wait_for,
};

const PAPER: &str = vehsim::PAPER_VEHICLE_TOML;

/// Asserts a one-line error with exit code `code` that contains `expected`,
/// and that nothing was written to `out` in `dir`.
fn refused(dir: &Path, args: &[&str], code: i32, expected: &str) -> String {
    let run = run_vehsim(args, dir, b"");
    let message = stderr(&run);
    assert_eq!(run.status.code(), Some(code), "{args:?}: {message}");
    assert_eq!(message.lines().count(), 1, "{message}");
    assert!(message.contains(expected), "{args:?}\nexpected: {expected}\ngot: {message}");
    assert!(stdout(&run).is_empty(), "{}", stdout(&run));
    message
}

#[test]
fn huge_range_counts_are_refused_before_anything_is_allocated() {
    let dir = TempDir::new("inputs-count");
    for count in ["18446744073709551615", "100000000000", "1000000000", "100000001"] {
        dir.write(
            "huge.toml",
            &format!(
                "[[parameter]]\npath = \"run.speed\"\nfrom = 1.0\nto = 2.0\ncount = {count}\n"
            ),
        );
        let started = Instant::now();
        refused(
            dir.path(),
            &["sweep", "huge.toml", "--out", "out"],
            1,
            &format!(
                "parameter 1 (run.speed): count must be at most 100000000 (the most cases a \
                 sweep may have), got {count}"
            ),
        );
        // Refused from the numbers, not after building the values (27 s and
        // 7.8 GB for 1e9 before): generous for a loaded CI machine.
        assert!(started.elapsed() < Duration::from_secs(20), "count {count}");
        assert!(!dir.path().join("out").exists());
    }
    // Two axes within the limit each, beyond it together.
    dir.write(
        "product.toml",
        "[[parameter]]\npath = \"run.speed\"\nfrom = 1.0\nto = 2.0\ncount = 100000\n\
         [[parameter]]\npath = \"bodies.chassis.mass\"\nfrom = 1000.0\nto = 2000.0\ncount = 100000\n",
    );
    refused(
        dir.path(),
        &["sweep", "product.toml"],
        1,
        "the sweep has more than 100000000 cases, the most it may have (100000 x 100000)",
    );
}

/// A sweep whose cases take long to check draws a bar while it checks them
/// (on a terminal, under `script(1)` where the machine has it).
#[test]
fn checking_many_cases_shows_progress_on_a_terminal() {
    let dir = TempDir::new("inputs-checking");
    // 40 000 cases, the last one invalid: every case is checked first.
    dir.write(
        "many.toml",
        "[[parameter]]\npath = \"bodies.chassis.mass\"\nfrom = 1500.0\nto = -1.0\ncount = 40000\n",
    );
    let Some((status, screen)) =
        run_vehsim_on_terminal(&["sweep", "many.toml", "--out", "out"], dir.path())
    else {
        return;
    };
    assert_eq!(status.code(), Some(1));
    assert!(screen.contains("checking ["), "{screen}");
    assert!(screen.contains("/40000 cases"), "{screen}");
    assert!(screen.contains("mass must be a positive finite number, got -"), "{screen}");
    assert!(!dir.path().join("out").exists());
}

#[test]
fn jobs_beyond_eight_per_core_are_refused() {
    let dir = TempDir::new("inputs-jobs");
    dir.write("two.toml", "[[parameter]]\npath = \"run.end_time\"\nvalues = [0.1, 0.2]\n");
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let max = 8 * cores;
    for jobs in ["100000", "5000", &(max + 1).to_string()] {
        refused(
            dir.path(),
            &["sweep", "two.toml", "--jobs", jobs, "--out", "out"],
            2,
            &format!("--jobs must be at most {max} (8 threads per core on this machine's"),
        );
    }
    let ok = run_vehsim(
        &["sweep", "two.toml", "--jobs", &max.to_string(), "--out", "out"],
        dir.path(),
        b"",
    );
    assert!(ok.status.success(), "{}", stderr(&ok));
    // No more threads than cases.
    assert!(stdout(&ok).contains("on 2 threads"), "{}", stdout(&ok));
}

/// A sweep of the paper vehicle long enough to be caught half-way: 60
/// cases of 0.5 s, three per chunk.
const LONG: &str = r#"
chunk = 3
set = { "run.end_time" = 0.5 }
[[parameter]]
path = "bodies.chassis.mass"
from = 1200.0
to = 1600.0
count = 60
"#;

/// Starts `vehsim sweep SPEC --out OUT --jobs 1` in `dir`.
fn start_sweep(dir: &Path, spec: &str, out: &str, resume: bool) -> Child {
    let resume: &[&str] = if resume { &["--resume"] } else { &[] };
    spawn_vehsim(&[&["sweep", spec, "--out", out, "--jobs", "1"], resume].concat(), dir)
}

/// Runs the sweep in `spec` into `out` and kills it once its third chunk
/// is written.
fn killed_sweep(dir: &Path, spec: &str, out: &str) {
    let mut child = start_sweep(dir, spec, out, false);
    wait_for(&dir.join(out).join("unfinished/chunk-000002.csv"));
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(
        !dir.join(out).join("results.csv").exists(),
        "the sweep finished before it was killed: make it longer"
    );
}

fn results(dir: &Path, out: &str) -> Vec<u8> {
    std::fs::read(dir.join(out).join("results.csv")).unwrap()
}

#[test]
fn one_sweep_folder_is_used_by_one_process() {
    let dir = TempDir::new("inputs-lock");
    dir.write("long.toml", LONG);
    let whole = run_vehsim(&["sweep", "long.toml", "--out", "whole"], dir.path(), b"");
    assert!(whole.status.success(), "{}", stderr(&whole));

    let mut first = start_sweep(dir.path(), "long.toml", "out", false);
    wait_for(&dir.path().join("out/unfinished/chunk-000000.csv"));
    // A second run, resuming or starting, is refused while the first runs.
    let message = refused(
        dir.path(),
        &["sweep", "long.toml", "--out", "out", "--resume"],
        1,
        "out: is in use by another sweep (process ",
    );
    assert!(message.contains(&format!("(process {})", first.id())), "{message}");
    refused(dir.path(), &["sweep", "long.toml", "--out", "out"], 1, "is in use by another sweep");
    // The lock dies with its process: after a kill the folder resumes.
    first.kill().unwrap();
    first.wait().unwrap();
    let resumed = run_vehsim(&["sweep", "long.toml", "--out", "out", "--resume"], dir.path(), b"");
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    assert_eq!(results(dir.path(), "out"), results(dir.path(), "whole"));

    // Two resumes started together: one runs the remaining cases, the
    // other is refused (both ran every case before, and one failed on a
    // chunk the other had removed).
    killed_sweep(dir.path(), "long.toml", "twice");
    let mut a = start_sweep(dir.path(), "long.toml", "twice", true);
    let mut b = start_sweep(dir.path(), "long.toml", "twice", true);
    let (a, b) = (a.wait().unwrap(), b.wait().unwrap());
    assert!(a.success() != b.success(), "exactly one resume runs: {a:?} {b:?}");
    assert_eq!(results(dir.path(), "twice"), results(dir.path(), "whole"));
}

#[test]
fn resumes_refuse_chunks_that_were_changed_and_say_what_to_do() {
    let dir = TempDir::new("inputs-chunks");
    dir.write("long.toml", LONG);
    let whole = run_vehsim(&["sweep", "long.toml", "--out", "whole"], dir.path(), b"");
    assert!(whole.status.success(), "{}", stderr(&whole));
    killed_sweep(dir.path(), "long.toml", "out");
    let chunk = dir.path().join("out/unfinished/chunk-000001.csv");
    let good = std::fs::read(&chunk).unwrap();
    let text = String::from_utf8(good.clone()).unwrap();
    let first_row = text.lines().nth(1).unwrap();
    let fields: Vec<&str> = first_row.split(',').collect();
    // A number, a status, a parameter value edited; bytes that are not
    // UTF-8; the checksum line cut off.
    let number = fields[3];
    let edits: Vec<Vec<u8>> = vec![
        text.replacen(number, &format!("{number}1"), 1).into_bytes(),
        text.replacen(",ok,", ",failed,", 1).into_bytes(),
        text.replacen(fields[2], "1300", 1).into_bytes(),
        [&good[..20], &[0xff, 0xfe], &good[22..]].concat(),
        text.lines().take(text.lines().count() - 1).collect::<Vec<_>>().join("\n").into_bytes(),
    ];
    for edited in edits {
        assert_ne!(edited, good);
        std::fs::write(&chunk, &edited).unwrap();
        refused(
            dir.path(),
            &["sweep", "long.toml", "--out", "out", "--resume"],
            1,
            "out/unfinished/chunk-000001.csv was changed after it was written (its checksum \
             does not match): remove it, and --resume runs its cases again",
        );
    }
    // Doing what the message says finishes the sweep as if never stopped.
    std::fs::remove_file(&chunk).unwrap();
    let resumed = run_vehsim(&["sweep", "long.toml", "--out", "out", "--resume"], dir.path(), b"");
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    assert_eq!(results(dir.path(), "out"), results(dir.path(), "whole"));
}

#[test]
fn every_state_a_killed_sweep_leaves_can_be_used() {
    let dir = TempDir::new("inputs-states");
    dir.write("long.toml", LONG);
    let whole = run_vehsim(&["sweep", "long.toml", "--out", "whole"], dir.path(), b"");
    assert!(whole.status.success(), "{}", stderr(&whole));
    let out = dir.path().join("out");

    // Killed while removing `unfinished` at the end: the results are
    // complete, the half-removed folder is out of the way (renamed first).
    killed_sweep(dir.path(), "long.toml", "out");
    std::fs::copy(dir.path().join("whole/results.csv"), out.join("results.csv")).unwrap();
    std::fs::rename(out.join("unfinished"), out.join(".unfinished.done")).unwrap();
    std::fs::remove_file(out.join(".unfinished.done/sweep.txt")).unwrap();
    refused(
        dir.path(),
        &["sweep", "long.toml", "--out", "out", "--resume"],
        1,
        "nothing to resume",
    );
    let again = run_vehsim(&["sweep", "long.toml", "--out", "out"], dir.path(), b"");
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(!out.join(".unfinished.done").exists(), "the leftover is removed");
    assert_eq!(results(dir.path(), "out"), results(dir.path(), "whole"));

    // Killed while making `unfinished` at the start: a fresh folder beside it.
    std::fs::create_dir_all(out.join(".unfinished.new")).unwrap();
    std::fs::write(out.join(".unfinished.new/sweep.txt"), "half").unwrap();
    let again = run_vehsim(&["sweep", "long.toml", "--out", "out"], dir.path(), b"");
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(!out.join(".unfinished.new").exists());

    // An `unfinished` folder without its sweep.txt (made by hand, or by an
    // older vehsim killed at the end): both ways in say the same, and what
    // to do.
    killed_sweep(dir.path(), "long.toml", "lost");
    std::fs::remove_file(dir.path().join("lost/unfinished/sweep.txt")).unwrap();
    let expected = "lost/unfinished has no sweep.txt, so its chunks cannot be told to be this \
                    sweep's: remove it to start over";
    refused(dir.path(), &["sweep", "long.toml", "--out", "lost", "--resume"], 1, expected);
    refused(dir.path(), &["sweep", "long.toml", "--out", "lost"], 1, expected);
    std::fs::remove_dir_all(dir.path().join("lost/unfinished")).unwrap();
    let again = run_vehsim(&["sweep", "long.toml", "--out", "lost"], dir.path(), b"");
    assert!(again.status.success(), "{}", stderr(&again));

    // A resume into a folder that does not exist writes nothing.
    refused(
        dir.path(),
        &["sweep", "long.toml", "--out", "nowhere", "--resume"],
        1,
        "holds no unfinished sweep",
    );
    assert!(!dir.path().join("nowhere").exists());
}

#[test]
fn a_road_table_edited_between_a_kill_and_a_resume_is_refused() {
    let dir = TempDir::new("inputs-road");
    let points: Vec<String> = (0..=40)
        .map(|k| format!("{},{}", k, if (10..13).contains(&k) { 0.05 } else { 0.0 }))
        .collect();
    dir.write("road.csv", &(points.join("\n") + "\n"));
    let model = PAPER.replace(
        &PAPER[PAPER.find("[road]").unwrap()..PAPER.find("[run]").unwrap()],
        "[road]\nkind = \"table\"\nfile = \"road.csv\"\n\n",
    );
    dir.write("model.toml", &model);
    dir.write("long.toml", &format!("model = \"model.toml\"\n{LONG}"));
    killed_sweep(dir.path(), "long.toml", "out");
    dir.write("road.csv", &(points.join("\n").replace("0.05", "0.08") + "\n"));
    refused(
        dir.path(),
        &["sweep", "long.toml", "--out", "out", "--resume"],
        1,
        "its unfinished sweep was begun from another sweep file, model or road table",
    );
}

#[test]
fn two_elements_of_one_kind_cannot_share_a_name() {
    let dir = TempDir::new("inputs-names");
    let car = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models/full-car-class-c.toml"),
    )
    .unwrap();
    for (from, to, expected) in [
        ("name = \"tire_fr\"", "name = \"tire_fl\"", "duplicate tire name 'tire_fl'"),
        ("name = \"spring_fr\"", "name = \"spring_fl\"", "duplicate spring name 'spring_fl'"),
        ("name = \"damper_fr\"", "name = \"damper_fl\"", "duplicate damper name 'damper_fl'"),
    ] {
        assert!(car.contains(from), "{from}");
        let file = dir.write("dup.toml", &car.replacen(from, to, 1));
        refused(dir.path(), &["model", "check", file.to_str().unwrap()], 1, expected);
    }
}

#[test]
fn numbers_and_names_in_messages_read_as_a_person_reads_them() {
    let dir = TempDir::new("inputs-messages");
    let cases = [
        (
            "mass = 1427.25",
            "mass = 1e300",
            "body 'chassis': mass must be at most 1000000000 kg in size, got 1e300",
        ),
        (
            "gravity = 9.81",
            "gravity = 1e300",
            "model: gravity must be at most 1000 m/s² in size, got 1e300",
        ),
        (
            "point = [1.2, -0.2]",
            "point = [1e300, -0.2]",
            "joint 'front_strut': point must be a vector within ±1000000 m of the origin, got [1e300, -0.2]",
        ),
        (
            "step = 0.001",
            "step = 1e-300",
            "run: step must be large enough for at most 50000000 steps over end_time, got 1e-300",
        ),
        (
            "mass = 118.5",
            "mass = -1e-300",
            "body 'front_wheel': mass must be a positive finite number, got -1e-300",
        ),
    ];
    for (from, to, expected) in cases {
        assert!(PAPER.contains(from), "{from}");
        let file = dir.write("bad.toml", &PAPER.replacen(from, to, 1));
        let message = refused(dir.path(), &["model", "check", file.to_str().unwrap()], 1, expected);
        assert!(message.len() < 200, "{message}");
        refused(
            dir.path(),
            &["simulate", "--model", file.to_str().unwrap(), "--out", "run.csv"],
            1,
            expected,
        );
        assert!(!dir.path().join("run.csv").exists());
    }
    refused(dir.path(), &["simulate", "--dt", "1e-300"], 2, "steps of 1e-300 s over 4 s");

    // A right-to-left override (and the other invisible controls) in a
    // name is escaped, as control characters are.
    let file = dir.write(
        "rtl.toml",
        &PAPER.replace("front_wheel", "front\u{202e}wheel").replacen(
            "mass = 118.5",
            "mass = -1",
            1,
        ),
    );
    let message = refused(
        dir.path(),
        &["model", "check", file.to_str().unwrap()],
        1,
        "body 'front\\u{202e}wheel': mass must be a positive finite number, got -1",
    );
    assert!(!message.contains('\u{202e}'));
}
