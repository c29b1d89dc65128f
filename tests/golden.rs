//! Golden outputs: every method's run of every shipped model, as `vehsim
//! simulate` writes it, pinned by values recorded before the redesigns of
//! the engines (`tests/golden/MODEL/METHOD.csv`, made by this test with
//! `VEHSIM_GOLDEN=write`). A change that alters any column of any run by
//! more than 1e-12 relative (see [`TOLERANCE`] for values near zero) fails
//! here, naming the model, method, column and time.
//!
//! Each file holds 21 rows spread over the run (the first, the last, and
//! evenly between) at full precision: every row depends on all the steps
//! before it, so the sample pins the whole run while the files stay small.
//! The 30 s class C models run their first 4 s here (the length of the
//! other runs: the test suite builds without optimization).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use vehsim::{Method, RunOptions, SimulationError, load_model, simulate};

/// Rows kept per run.
const ROWS: usize = 21;

/// The largest relative difference allowed: of the larger value, or for
/// values near zero of the run's scale for that derivative order (the
/// largest magnitude among the run's positions, rates or accelerations).
///
/// The floor is the run's scale, not the column's own: a column that is
/// zero in exact arithmetic (the symmetric car's lateral motion, about
/// 1e-17 m; a constraint violation the projection holds at round-off) has
/// no relative accuracy to pin, and its round-off changes by O(1) of
/// itself whenever any sum upstream is taken in another order. Against the
/// run's scale it must still stay within 1e-12 of it.
const TOLERANCE: f64 = 1e-12;

/// Which derivative a column holds, by its name's suffix (`_dot`,
/// `_ddot`); the constraint diagnostics count with what they measure.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Order {
    Position,
    Rate,
    Acceleration,
}

impl Order {
    fn of(name: &str) -> Order {
        if name.ends_with("_ddot") {
            Order::Acceleration
        } else if name.ends_with("_dot") || name == "constraint_velocity_violation" {
            Order::Rate
        } else {
            Order::Position
        }
    }
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every shipped model file, by name.
fn models() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

/// The run's header and its sampled rows, as `vehsim simulate` writes its
/// CSV (shortest round-trip decimals).
fn sampled(model: &Arc<vehsim::model::Model>, method: Method) -> Option<String> {
    let mut options = RunOptions::from_model(model);
    options.end_time = options.end_time.min(4.0);
    let run = match simulate(model, method, &options) {
        Ok(run) => run,
        Err(SimulationError::Unsupported { .. }) => return None,
        Err(e) => panic!("{} {}: {e}", model.name(), method.name()),
    };
    let rows: Vec<&[f64]> = run.rows().collect();
    let n = rows.len();
    let mut text = run.columns().join(",") + "\n";
    for k in 0..ROWS {
        let row = rows[k * (n - 1) / (ROWS - 1)];
        let fields: Vec<String> = row.iter().map(|x| x.to_string()).collect();
        text.push_str(&fields.join(","));
        text.push('\n');
    }
    Some(text)
}

fn parse(text: &str) -> (Vec<&str>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').collect();
    let rows = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    (header, rows)
}

#[test]
fn every_method_on_every_shipped_model_gives_its_golden_output() {
    let write = std::env::var("VEHSIM_GOLDEN").is_ok_and(|v| v == "write");
    let mut checked = 0;
    for file in models() {
        let model = Arc::new(load_model(&file).unwrap());
        let stem = file.file_stem().unwrap().to_string_lossy().into_owned();
        let dir = root().join("tests/golden").join(&stem);
        for method in Method::ALL {
            let golden = dir.join(format!("{}.csv", method.name()));
            let Some(now) = sampled(&model, method) else {
                assert!(!golden.exists(), "{stem} {}: ran before, refused now", method.name());
                continue;
            };
            if write {
                std::fs::create_dir_all(&dir).unwrap();
                std::fs::write(&golden, &now).unwrap();
                continue;
            }
            let before = std::fs::read_to_string(&golden).unwrap_or_else(|e| {
                panic!("{}: {e} (VEHSIM_GOLDEN=write makes it)", golden.display())
            });
            let (header, expected) = parse(&before);
            let (header_now, got) = parse(&now);
            assert_eq!(header_now, header, "{stem} {}: the columns", method.name());
            let order_scale = |order: Order| {
                let columns = header.iter().enumerate().filter(|(_, n)| Order::of(n) == order);
                columns
                    .flat_map(|(c, _)| expected.iter().map(move |r| r[c].abs()))
                    .fold(0.0, f64::max)
            };
            for (c, name) in header.iter().enumerate() {
                let own = expected.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
                let scale = own.max(order_scale(Order::of(name)));
                for (e, g) in expected.iter().zip(&got) {
                    let allowed = TOLERANCE * e[c].abs().max(g[c].abs()).max(scale).max(1e-300);
                    assert!(
                        (e[c] - g[c]).abs() <= allowed,
                        "{stem} {} {name} at t = {}: {} before, {} now",
                        method.name(),
                        e[0],
                        e[c],
                        g[c]
                    );
                }
            }
            checked += 1;
        }
    }
    if !write {
        // 7 models: the four methods on each but the superelement on the
        // ones it covers.
        assert!(checked >= 7 * 3, "only {checked} runs compared");
    }
}
