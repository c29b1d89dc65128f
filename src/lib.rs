//! Shared helpers of the workspace's cross-crate and CLI tests (`tests/`)
//! and benchmarks (`benches/`). Not published.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The `vehsim` binary of this build (`target/<profile>/vehsim`).
///
/// `cargo test --workspace` builds it, because the `vehsim` package has
/// integration tests of its own.
///
/// # Panics
/// If the binary is missing, or older than a source file under `crates/`
/// (a single root-package test target was built without it): run
/// `cargo build -p vehsim` first.
pub fn vehsim_binary() -> PathBuf {
    let mut dir = std::env::current_exe().expect("test executable path");
    dir.pop();
    if dir.ends_with("deps") {
        dir.pop();
    }
    let bin = dir.join(format!("vehsim{}", std::env::consts::EXE_SUFFIX));
    let hint = "run the CLI tests with `cargo test --workspace` (or `cargo build -p vehsim` first)";
    let built = std::fs::metadata(&bin)
        .and_then(|m| m.modified())
        .unwrap_or_else(|_| panic!("{} is missing: {hint}", bin.display()));
    // A binary older than any of the sources it is built from would test
    // stale code (a single root-package test target does not rebuild it).
    let sources = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates");
    if let Some((newest, path)) = newest_file(&sources) {
        assert!(newest <= built, "{} is older than {}: {hint}", bin.display(), path.display());
    }
    bin
}

/// The most recently modified file under `dir`, recursively.
fn newest_file(dir: &Path) -> Option<(std::time::SystemTime, PathBuf)> {
    let mut newest: Option<(std::time::SystemTime, PathBuf)> = None;
    for entry in std::fs::read_dir(dir).ok()?.flatten() {
        let path = entry.path();
        let candidate = if path.is_dir() {
            newest_file(&path)
        } else {
            entry.metadata().and_then(|m| m.modified()).ok().map(|t| (t, path))
        };
        if let Some(c) = candidate
            && newest.as_ref().is_none_or(|n| c.0 > n.0)
        {
            newest = Some(c);
        }
    }
    newest
}

/// Runs `vehsim ARGS` in `dir` with `stdin` on its standard input.
pub fn run_vehsim(args: &[&str], dir: &Path, stdin: &[u8]) -> Output {
    let mut child = Command::new(vehsim_binary())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vehsim");
    child.stdin.take().expect("stdin").write_all(stdin).expect("write stdin");
    child.wait_with_output().expect("vehsim output")
}

/// Starts `vehsim ARGS` in `dir`, its output discarded (to be killed or
/// waited for).
pub fn spawn_vehsim(args: &[&str], dir: &Path) -> std::process::Child {
    Command::new(vehsim_binary())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start vehsim")
}

/// Waits until `path` exists.
///
/// # Panics
/// When it does not within two minutes.
pub fn wait_for(path: &Path) {
    let started = std::time::Instant::now();
    while !path.exists() {
        assert!(
            started.elapsed() < std::time::Duration::from_secs(120),
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
}

/// Runs `vehsim ARGS` in `dir` on a pseudo-terminal (under `script(1)`),
/// two minutes at most, and gives its exit status and everything it drew
/// on the terminal; `None` where the machine has no `script`.
///
/// # Panics
/// When the command does not finish in two minutes.
pub fn run_vehsim_on_terminal(
    args: &[&str],
    dir: &Path,
) -> Option<(std::process::ExitStatus, String)> {
    let available = Command::new("script").arg("--version").output();
    if !available.is_ok_and(|o| o.status.success()) {
        return None;
    }
    let command = std::iter::once(vehsim_binary().display().to_string())
        .chain(args.iter().map(|a| (*a).to_owned()))
        .collect::<Vec<_>>()
        .join(" ");
    let mut child = Command::new("script")
        .args(["-qec", &command, "typescript"])
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start script");
    let started = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for script") {
            break status;
        }
        if started.elapsed() > std::time::Duration::from_secs(120) {
            child.kill().expect("kill script");
            panic!("vehsim {command} on a terminal did not finish in two minutes");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let screen = std::fs::read(dir.join("typescript")).expect("script's typescript");
    Some((status, String::from_utf8_lossy(&screen).into_owned()))
}

/// A fresh directory under the system's temporary folder, removed on drop.
pub struct TempDir(PathBuf);

impl TempDir {
    /// Creates `<tmp>/vehsim-<label>-<pid>-<n>`.
    pub fn new(label: &str) -> Self {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let n = COUNT.fetch_add(1, Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!("vehsim-{label}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).expect("create temporary directory");
        Self(path)
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.0
    }

    /// Writes `text` to `name` inside the directory and returns its path.
    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, text).expect("write test file");
        p
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The process's standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The process's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Each row of `run` (of `model`) as its generalized positions and
/// velocities `(q, v)`, read from the row's coordinate columns: what the
/// tests check a run's physics on (energy, constraints, momenta).
///
/// # Panics
/// If the run lacks one of the model's coordinate columns.
pub fn states<'a>(
    model: &vehsim::model::Model,
    run: &'a vehsim::Trajectory,
) -> impl Iterator<Item = (Vec<f64>, Vec<f64>)> + 'a {
    let names = model.names();
    let nq = model.nq();
    let columns: Vec<usize> = names
        .positions()
        .iter()
        .chain(names.velocities())
        .map(|n| run.columns().iter().position(|c| c == n).expect("a coordinate column"))
        .collect();
    run.rows().map(move |row| {
        let x: Vec<f64> = columns.iter().map(|&c| row[c]).collect();
        (x[..nq].to_vec(), x[nq..].to_vec())
    })
}

/// The total mechanical energy of `model` at `(q, v)`.
pub fn energy(model: &vehsim::model::Model, q: &[f64], v: &[f64]) -> f64 {
    let tree = model.tree();
    let mut state = tree.new_state();
    tree.update(&mut state, q, v);
    model.energy(&state, &q[tree.basebody().nq()..]).total()
}

/// Generated models for the scaling benchmarks.
pub mod scaling {
    use std::path::Path;

    use vehsim::model::{
        BodyDescription, DamperDescription, JointDescription, JointKindDescription, Model,
        ModelDescription, RoadDescription, RunDescription, SpringDescription,
    };

    /// The two tree shapes of the scaling benchmark.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Shape {
        /// Body `k` hangs from body `k - 1`: one chain of depth `n`.
        Chain,
        /// Body `k` hangs from body `(k - 1) / 2`: a binary tree of depth `log₂ n`.
        Tree,
    }

    impl Shape {
        /// `chain` or `tree`.
        pub fn name(self) -> &'static str {
            match self {
                Shape::Chain => "chain",
                Shape::Tree => "tree",
            }
        }
    }

    /// A basebody carrying `n` links of `shape`, alternating revolute and
    /// translational joints, each with a spring and a damper, under gravity.
    pub fn model(shape: Shape, n: usize) -> Model {
        let body = |k: usize| format!("b{k}");
        let mut d = ModelDescription {
            name: format!("{}-{n}", shape.name()),
            description: String::new(),
            space: Default::default(),
            gravity: 9.81,
            bodies: vec![BodyDescription {
                name: body(0),
                basebody: true,
                fixed: false,
                mass: 500.0,
                inertia: 400.0.into(),
                mass_centre: None,
            }],
            joints: Vec::new(),
            springs: Vec::new(),
            dampers: Vec::new(),
            tires: Vec::new(),
            constraints: Vec::new(),
            point_springs: Vec::new(),
            point_dampers: Vec::new(),
            actuators: Vec::new(),
            initial: None,
            reference: None,
            road: RoadDescription::Flat {},
            run: RunDescription {
                speed: 0.0,
                start_x: 0.0,
                heading: None,
                step: 1e-3,
                end_time: 1.0,
                integrator: Default::default(),
                max_rate: None,
                max_acceleration: None,
            },
        };
        let mut points = vec![[0.0f64, 0.0f64]];
        for k in 1..=n {
            let parent = match shape {
                Shape::Chain => k - 1,
                Shape::Tree => (k - 1) / 2,
            };
            let side = if k % 2 == 0 { 1.0 } else { -1.0 };
            let point = [points[parent][0] + 0.3 * side, points[parent][1] - 0.25];
            points.push(point);
            let revolute = k % 2 == 1;
            d.bodies.push(BodyDescription {
                name: body(k),
                basebody: false,
                fixed: false,
                mass: 10.0 + k as f64 % 7.0,
                inertia: 0.5.into(),
                mass_centre: Some(vec![point[0] + 0.1, point[1] - 0.05]),
            });
            let joint = format!("j{k}");
            d.joints.push(JointDescription {
                name: joint.clone(),
                kind: if revolute {
                    JointKindDescription::Revolute
                } else {
                    JointKindDescription::Translational
                },
                parent: body(parent),
                child: body(k),
                point: point.to_vec(),
                axis: (!revolute).then(|| vec![0.6, -0.8]),
                axis_b: None,
                coordinate: None,
            });
            d.springs.push(SpringDescription {
                name: None,
                joint: joint.clone(),
                stiffness: 1e4,
                free_length: 0.0,
                knee: Some(0.2),
                stiffness_ratio: Some(3.0),
            });
            d.dampers.push(DamperDescription {
                name: None,
                joint,
                rebound: 50.0,
                compression: 80.0,
            });
        }
        Model::new(d, Path::new(".")).expect("generated scaling models are valid")
    }

    /// A state away from rest: every coordinate and rate non-zero.
    pub fn state(model: &Model) -> Vec<f64> {
        let n = model.dof();
        (0..2 * n)
            .map(|k| 0.1 * ((k as f64) * 0.7).sin() + if k == n { 4.0 } else { 0.0 })
            .collect()
    }
}

pub mod hand_coded;
