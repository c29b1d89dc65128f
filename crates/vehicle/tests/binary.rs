//! The `vehsim` binary itself starts and round-trips its default model.
//! (The CLI's full tests are in the workspace's top-level `tests/`; this
//! one also makes `cargo test` build the binary they run.)

use std::process::Command;

#[test]
fn default_model_round_trips_through_the_binary() {
    let bin = env!("CARGO_BIN_EXE_vehsim");
    let printed = Command::new(bin).args(["model", "default"]).output().unwrap();
    assert!(printed.status.success());
    let text = String::from_utf8(printed.stdout).unwrap();
    let model = vehsim::model::Model::from_toml(&text, std::path::Path::new(".")).unwrap();
    assert_eq!(model, vehsim::paper_vehicle());
    let version = Command::new(bin).arg("--version").output().unwrap();
    assert_eq!(
        String::from_utf8(version.stdout).unwrap().trim(),
        format!("vehsim {}", env!("CARGO_PKG_VERSION"))
    );
}
