//! `vehsim model default` and `vehsim model check`, run as a user runs them.

use vehsim_suite::{TempDir, run_vehsim, stderr, stdout};

const PAPER: &str = vehsim::PAPER_VEHICLE_TOML;

#[test]
fn default_model_checks_with_five_dof_and_the_path_matrix_when_asked() {
    let dir = TempDir::new("cli-model");
    let printed = run_vehsim(&["model", "default"], dir.path(), b"");
    assert!(printed.status.success(), "{}", stderr(&printed));
    let checked = run_vehsim(&["model", "check", "-"], dir.path(), &printed.stdout);
    assert!(checked.status.success(), "{}", stderr(&checked));
    assert_eq!(
        stdout(&checked).trim(),
        "paper-vehicle: 3 bodies, 2 joints, 5 degrees of freedom (x_B, y_B, theta_B, d_2, d_3)"
    );
    // The path matrix only when asked, a row per line.
    let with_matrix =
        run_vehsim(&["model", "check", "--path-matrix", "-"], dir.path(), &printed.stdout);
    assert!(with_matrix.status.success(), "{}", stderr(&with_matrix));
    assert_eq!(
        stdout(&with_matrix),
        "paper-vehicle: 3 bodies, 2 joints, 5 degrees of freedom (x_B, y_B, theta_B, d_2, d_3)\n\
         path matrix (Eq. 8), rows and columns in body order: chassis, front_wheel, rear_wheel\n\
         1 0 0\n1 1 0\n1 0 1\n"
    );
    // The shipped file itself checks the same.
    let file = dir.write("paper.toml", PAPER);
    let checked = run_vehsim(&["model", "check", file.to_str().unwrap()], dir.path(), b"");
    assert!(stdout(&checked).contains("5 degrees of freedom"));
}

/// Every listed bad model: a one-line error naming the culprit, exit code 1.
#[test]
fn bad_models_give_one_line_errors_and_a_failing_exit() {
    let dir = TempDir::new("cli-bad-model");
    let cases: &[(&str, &str, &str)] = &[
        (
            "mass = 118.5",
            "mass = -118.5",
            "body 'front_wheel': mass must be a positive finite number, got -118.5",
        ),
        (
            "mass = 118.5",
            "mass = 0.0",
            "body 'front_wheel': mass must be a positive finite number, got 0",
        ),
        (
            "inertia = 1.333",
            "inertia = 0.0",
            "body 'front_wheel': inertia must be a positive finite number, got 0",
        ),
        (
            "axis = [0.0, -1.0]",
            "axis = [0.0, 0.0]",
            "joint 'front_strut': the axis [0, 0, 0] has zero length",
        ),
        (
            "mass = 1427.25",
            "mass = nan",
            "body 'chassis': mass must be a positive finite number, got NaN",
        ),
        (
            "joint = \"front_strut\"\nstiffness",
            "joint = \"front_strutt\"\nstiffness",
            "spring 'front_spring': there is no joint named 'front_strutt'",
        ),
        (
            "body = \"rear_wheel\"",
            "body = \"rear_wheell\"",
            "tire 'rear_tire': there is no body named 'rear_wheell'",
        ),
        (
            "child = \"rear_wheel\"",
            "child = \"spare_wheel\"",
            "joint 'rear_strut' refers to unknown body 'spare_wheel'",
        ),
        (
            "child = \"rear_wheel\"",
            "child = \"front_wheel\"",
            "body 'front_wheel' has two parents (joints 'front_strut' and 'rear_strut')",
        ),
        (
            "parent = \"chassis\"\nchild = \"rear_wheel\"",
            "parent = \"rear_wheel\"\nchild = \"rear_wheel\"",
            "joint 'rear_strut' connects body 'rear_wheel' to itself",
        ),
        ("basebody = true\n", "", "no basebody: exactly one body must be marked as the basebody"),
        (
            "name = \"rear_wheel\"\n",
            "name = \"rear_wheel\"\nbasebody = true\n",
            "several basebodies (chassis, rear_wheel)",
        ),
        (
            "name = \"rear_wheel\"\nmass",
            "name = \"front_wheel\"\nmass",
            "duplicate body name 'front_wheel'",
        ),
        ("name = \"rear_strut\"", "name = \"front_strut\"", "duplicate joint name 'front_strut'"),
    ];
    for (from, to, expected) in cases {
        assert!(PAPER.contains(from), "edit does not apply: {from}");
        let file = dir.write("bad.toml", &PAPER.replacen(from, to, 1));
        let out = run_vehsim(&["model", "check", "bad.toml"], dir.path(), b"");
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{from} -> {to}: {err}");
        assert!(out.stdout.is_empty());
        assert_eq!(err.lines().count(), 1, "one line: {err}");
        assert!(err.starts_with("vehsim: error: bad.toml: "), "{err}");
        assert!(err.contains(expected), "{from} -> {to}\n  got: {err}\n  want: {expected}");
        let _ = file;
    }
    // A body that no joint reaches.
    let detached = PAPER.replacen(
        "[[joints]]",
        "[[bodies]]\nname = \"spare_wheel\"\nmass = 20.0\ninertia = 1.0\n\n[[joints]]",
        1,
    );
    dir.write("detached.toml", &detached);
    let out = run_vehsim(&["model", "check", "detached.toml"], dir.path(), b"");
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        stderr(&out).trim(),
        "vehsim: error: detached.toml: body 'spare_wheel' is not connected to the basebody 'chassis' (no joint names it as child)"
    );
}

#[test]
fn missing_files_and_usage_errors() {
    let dir = TempDir::new("cli-usage");
    let out = run_vehsim(&["model", "check", "nowhere.toml"], dir.path(), b"");
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        stderr(&out).trim(),
        "vehsim: error: cannot read nowhere.toml: No such file or directory (os error 2)"
    );
    let out = run_vehsim(&["model", "chek"], dir.path(), b"");
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr(&out).lines().count(), 1);
    assert!(stderr(&out).contains("unrecognized subcommand 'chek'"));
    let out = run_vehsim(&["model", "check"], dir.path(), b"");
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("<FILE>"));
}

/// Bricard's mechanism: the tree's velocities and coordinates counted
/// apart (a spatial basebody), the cut, and the redundant row named.
#[test]
fn model_check_of_bricard_counts_its_mobility_and_names_the_redundant_row() {
    let dir = TempDir::new("cli-model-bricard");
    let file = dir.write("bricard.toml", vehsim::models::BRICARD_TOML);
    let checked = run_vehsim(&["model", "check", file.to_str().unwrap()], dir.path(), b"");
    assert!(checked.status.success(), "{}", stderr(&checked));
    assert_eq!(
        stdout(&checked),
        "bricard: 6 bodies, 5 joints, 11 tree velocities, 12 coordinates (x_B, y_B, z_B, e0_B, \
         e1_B, e2_B, e3_B, theta_1, theta_2, theta_3, theta_4, theta_5)\n\
         loops: 1 cut constraint, the basebody fixed to the ground: J6 (ground-bar_5)\n\
         mobility at the initial state: 11 tree velocities - rank 10 of 11 constraint rows = 1 \
         degree of freedom\n\
         redundant rows: J6 axis 2\n"
    );
}

/// The HMMWV (shared/spec/hmmwv.md): its loops and mobility listed, and
/// each arm whose inertia tensor breaks the triangle inequality noted (the
/// spec's numbers, accepted as given).
#[test]
fn the_hmmwv_checks_with_ten_degrees_of_freedom_its_loops_and_its_inertia_notes() {
    let dir = TempDir::new("cli-model-hmmwv");
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/hmmwv.toml");
    let checked = run_vehsim(&["model", "check", file.to_str().unwrap()], dir.path(), b"");
    assert!(checked.status.success(), "{}", stderr(&checked));
    let text = stdout(&checked);
    assert!(text.starts_with("hmmwv: 21 bodies (8 of them massless links"), "{text}");
    assert!(text.contains("loops: 8 cut constraints: uca_ball_fl (uca_fl-upright_fl), tierod_fl (chassis-upright_fl)"), "{text}");
    assert!(
        text.contains("26 tree velocities - rank 16 of 16 constraint rows = 10 degrees of freedom"),
        "{text}"
    );
    assert!(
        text.contains("note: body 'lca_fl' has principal moments 0.4, 0.4, 0.8938 kg m^2"),
        "{text}"
    );
    assert_eq!(text.matches("note: body 'lca_").count(), 4, "{text}");
}
