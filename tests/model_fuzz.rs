//! Randomly damaged model files and sweep files — lines deleted,
//! duplicated or swapped, values exchanged or replaced by hostile ones
//! (1e300, 1e-300, counts near 2^64, NaN, a right-to-left override, a
//! taken name), garbage bytes inserted, the file cut short — fed to the
//! readers a user's file goes through: each answers with a one-line error
//! or a valid model or sweep, never a panic; a valid model survives its
//! static equilibrium and a short run of every method, and a small valid
//! sweep runs.
//!
//! CI runs 512 cases of each. The long run, 10 000 of each:
//!
//! ```sh
//! cargo test --release --test model_fuzz -- --ignored
//! ```

use std::path::Path;
use std::sync::Arc;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use vehsim::sweep::{Settings, Sweep};
use vehsim::{Method, RunOptions, load_model, resolve_sweep, simulate};
use vehsim_suite::TempDir;

const MODELS: [&str; 3] =
    [vehsim::PAPER_VEHICLE_TOML, vehsim::TRAILING_ARM_TOML, vehsim::models::FULL_CAR_CLASS_C_TOML];

const SWEEPS: [&str; 3] = [
    include_str!("../examples/sweeps/spring-speed.toml"),
    include_str!("../examples/sweeps/mass-monte-carlo.toml"),
    r#"
name = "fuzz"
methods = ["recursive", "superelement"]
set = { "run.end_time" = 0.2 }
chunk = 2
[[parameter]]
path = "springs.front_spring.stiffness"
from = 2.0e5
to = 3.0e5
count = 2
[[parameter]]
path = "bodies.chassis.mass"
distribution = "uniform"
low = 1300.0
high = 1500.0
[monte_carlo]
draws = 2
seed = 7
[[metric]]
column = "y_B"
stats = ["max", "rms"]
"#,
];

/// Values that have broken vehsim, or could: out of every range, at the
/// edges of the integer types, not numbers, names that are taken or that
/// hide what follows them.
const HOSTILE: [&str; 16] = [
    "1e300",
    "-1e300",
    "1e-300",
    "0",
    "-0.0",
    "-1",
    "18446744073709551615",
    "100000000000",
    "100000000",
    "nan",
    "inf",
    "\"tire_fl\"",
    "\"front_wheel\"",
    "\"a\\u202eb\"",
    "[]",
    "[1e300, 0.0]",
];

/// One way of damaging a file.
#[derive(Debug, Clone)]
enum Damage {
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    /// Give line `a`'s value to line `b` (both `key = value`).
    SwapValues(usize, usize),
    InsertBytes(usize, Vec<u8>),
    Truncate(usize),
    /// Give line `a` (`key = value`) the hostile value `k`.
    Hostile(usize, usize),
}

fn damage() -> impl Strategy<Value = Damage> {
    // Line and byte positions, taken modulo the file's length.
    prop_oneof![
        (0..1usize << 16).prop_map(Damage::DeleteLine),
        (0..1usize << 16).prop_map(Damage::DuplicateLine),
        (0..1usize << 16, 0..1usize << 16).prop_map(|(a, b)| Damage::SwapLines(a, b)),
        (0..1usize << 16, 0..1usize << 16).prop_map(|(a, b)| Damage::SwapValues(a, b)),
        (
            0..1usize << 16,
            prop_oneof![
                prop::collection::vec(any::<u8>(), 1..8),
                // Characters that mean something to TOML.
                prop::collection::vec(
                    prop::sample::select(b"[]{}=\",.#'\n-+e0123456789nainf".to_vec()),
                    1..6
                ),
            ]
        )
            .prop_map(|(at, bytes)| Damage::InsertBytes(at, bytes)),
        (0..1usize << 16).prop_map(Damage::Truncate),
        (0..1usize << 16, 0..HOSTILE.len()).prop_map(|(a, k)| Damage::Hostile(a, k)),
    ]
}

fn apply(text: &[u8], damage: &Damage) -> Vec<u8> {
    let mut lines: Vec<Vec<u8>> = text.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
    let n = lines.len();
    match damage {
        Damage::DeleteLine(i) => {
            lines.remove(i % n);
        }
        Damage::DuplicateLine(i) => {
            let line = lines[i % n].clone();
            lines.insert(i % n, line);
        }
        Damage::SwapLines(a, b) => lines.swap(a % n, b % n),
        Damage::SwapValues(a, b) => {
            let value =
                |line: &[u8]| line.iter().position(|&c| c == b'=').map(|k| line[k..].to_vec());
            let (a, b) = (a % n, b % n);
            if let (Some(va), Some(k)) =
                (value(&lines[a]), lines[b].iter().position(|&c| c == b'='))
            {
                lines[b].truncate(k);
                lines[b].extend_from_slice(&va);
            }
        }
        Damage::InsertBytes(at, bytes) => {
            let mut out = text.to_vec();
            let at = at % (text.len() + 1);
            out.splice(at..at, bytes.iter().copied());
            return out;
        }
        Damage::Truncate(at) => return text[..at % (text.len() + 1)].to_vec(),
        Damage::Hostile(a, k) => {
            let line = &mut lines[a % n];
            if let Some(at) = line.iter().position(|&c| c == b'=') {
                line.truncate(at);
                line.extend_from_slice(b"= ");
                line.extend_from_slice(HOSTILE[*k].as_bytes());
            }
        }
    }
    lines.join(&b'\n')
}

/// A file damaged one to three times.
fn damaged(files: &'static [&'static str]) -> impl Strategy<Value = Vec<u8>> {
    (0..files.len(), prop::collection::vec(damage(), 1..4)).prop_map(|(which, damages)| {
        damages.iter().fold(files[which].as_bytes().to_vec(), |text, d| apply(&text, d))
    })
}

/// A one-line message.
fn one_line(message: &str) -> Result<(), TestCaseError> {
    prop_assert!(!message.is_empty() && !message.contains('\n'), "{message:?}");
    prop_assert!(!message.contains('\u{202e}'), "{message:?}");
    Ok(())
}

/// `cases` damaged model files: an error or a model, never a panic; a
/// valid model runs a few steps of every method.
fn fuzz_models(cases: u32) {
    let dir = TempDir::new("model-fuzz");
    let path = dir.path().join("damaged.toml");
    let mut runner =
        TestRunner::new(Config { cases, failure_persistence: None, ..Config::default() });
    let result = runner.run(&damaged(&MODELS), |text| {
        std::fs::write(&path, &text).unwrap();
        match load_model(&path) {
            Err(e) => one_line(&e.to_string())?,
            Ok(model) => {
                prop_assert_eq!(model.coordinates().len(), model.nq());
                prop_assert!(model.run().step > 0.0 && model.run().step <= model.run().end_time);
                // A valid model is usable: a few steps of every method end
                // in a result or an error, not a panic.
                let model = Arc::new(model);
                let mut options = RunOptions::from_model(&model);
                options.end_time = 20.0 * options.step;
                for method in Method::ALL {
                    if let Err(e) = simulate(&model, method, &options) {
                        one_line(&e.to_string())?;
                    }
                }
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// `cases` damaged sweep files over the paper vehicle: an error or a
/// sweep, never a panic; a valid sweep of a few runs runs (in memory),
/// every failed run's message one line.
fn fuzz_sweeps(cases: u32) {
    let mut runner =
        TestRunner::new(Config { cases, failure_persistence: None, ..Config::default() });
    let result = runner.run(&damaged(&SWEEPS), |bytes| {
        let Ok(text) = String::from_utf8(bytes) else { return Ok(()) };
        // The base model: the paper vehicle (a `model` line is damaged
        // into a file that is not there, which is an error like any other).
        let sweep = resolve_sweep(&text, Path::new("models")).and_then(|(file, base)| {
            Sweep::trusted(file, base)
                .map_err(|e| vehsim::Error::Sweep { path: "fuzz.toml".into(), source: Box::new(e) })
        });
        match sweep {
            Err(e) => one_line(&e.to_string())?,
            // Checking a hundred million cases takes an hour: a few.
            Ok(sweep) if sweep.cases() <= 1000 => match sweep.check(None) {
                Err(e) => one_line(&e.to_string())?,
                Ok(()) if sweep.cases() * sweep.methods().len() <= 4 => {
                    let outcome = sweep
                        .run(&Settings { jobs: Some(1), ..Settings::default() })
                        .map_err(|e| TestCaseError::fail(e.to_string()))?;
                    for row in &outcome.table.rows {
                        if let Some(e) = &row.error {
                            one_line(e)?;
                        }
                    }
                }
                Ok(()) => {}
            },
            Ok(_) => {}
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

#[test]
fn damaged_model_files_give_an_error_or_a_model_never_a_panic() {
    fuzz_models(512);
}

#[test]
fn damaged_sweep_files_give_an_error_or_a_sweep_never_a_panic() {
    fuzz_sweeps(512);
}

/// The long run: `cargo test --release --test model_fuzz -- --ignored`.
#[test]
#[ignore = "the long fuzz run (10 000 model files and 10 000 sweep files, minutes)"]
fn ten_thousand_damaged_model_and_sweep_files() {
    fuzz_models(10_000);
    fuzz_sweeps(10_000);
}

#[test]
fn the_damage_is_what_it_says() {
    let text = b"a = 1\nb = 2\n[c]";
    assert_eq!(apply(text, &Damage::DeleteLine(1)), b"a = 1\n[c]");
    assert_eq!(apply(text, &Damage::DuplicateLine(0)), b"a = 1\na = 1\nb = 2\n[c]");
    assert_eq!(apply(text, &Damage::SwapLines(0, 2)), b"[c]\nb = 2\na = 1");
    assert_eq!(apply(text, &Damage::SwapValues(0, 1)), b"a = 1\nb = 1\n[c]");
    assert_eq!(apply(text, &Damage::SwapValues(2, 1)), text.to_vec(), "no value on line 2");
    assert_eq!(apply(text, &Damage::InsertBytes(1, vec![0xff])), b"a\xff = 1\nb = 2\n[c]");
    assert_eq!(apply(text, &Damage::Truncate(3)), b"a =");
    assert_eq!(apply(text, &Damage::Hostile(1, 0)), b"a = 1\nb = 1e300\n[c]");
}
