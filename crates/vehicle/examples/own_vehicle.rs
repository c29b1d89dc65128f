//! A vehicle of your own: a three-axle truck described as a model file,
//! checked, run with two of the paper's formulations over the bump, and a
//! mistake in the file reported as a one-line error.
//!
//! ```sh
//! cargo run --release -p vehsim --example own_vehicle
//! ```
//!
//! The same file works from the command line:
//! `vehsim model check models/three-axle-truck.toml` and
//! `vehsim compare --model models/three-axle-truck.toml`.

use std::error::Error;
use std::path::Path;
use std::sync::Arc;

use vehsim::model::Model;
use vehsim::{Method, RunOptions, simulate};

/// The model file, as a user would write it: `models/three-axle-truck.toml`
/// (shipped, so the example needs no path).
const TRUCK: &str = vehsim::models::THREE_AXLE_TRUCK_TOML;

fn main() -> Result<(), Box<dyn Error>> {
    // Parse and validate: topology, parameters, force elements, road.
    let model = Arc::new(Model::from_toml(TRUCK, Path::new("."))?);
    println!(
        "{}: {} bodies, {} degrees of freedom ({})",
        model.name(),
        model.bodies().len(),
        model.dof(),
        model.coordinates().join(", ")
    );

    // The run starts from the static equilibrium.
    let options = RunOptions::from_model(&model);
    let recursive = simulate(&model, Method::Recursive, &options)?;
    let tires: Vec<String> =
        recursive.equilibrium.tire_forces.iter().map(|f| format!("{f:.0} N")).collect();
    println!("static tire loads: {}", tires.join(", "));

    // The chassis' vertical response, and the same run by the Cartesian
    // formulation (a DAE with Lagrange multipliers) for comparison.
    let y_ddot = recursive.column("y_B_ddot").ok_or("no y_B_ddot column")?;
    let (k, peak) = y_ddot
        .iter()
        .enumerate()
        .fold((0, 0.0_f64), |best, (k, a)| if a.abs() > best.1.abs() { (k, *a) } else { best });
    println!(
        "recursive: {} rows, peak chassis acceleration {peak:.3} m/s² at t = {:.3} s, run {:.2} ms",
        recursive.len(),
        recursive.row(k)[0],
        recursive.wall_time.as_secs_f64() * 1e3
    );
    let cartesian = simulate(&model, Method::Cartesian, &options)?;
    let y = |t: &vehsim::Trajectory| t.column("y_B").ok_or("no y_B column");
    let deviation =
        y(&recursive)?.iter().zip(&y(&cartesian)?).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    println!(
        "cartesian: largest |y_B - y_B(recursive)| {deviation:.2e} m, run {:.2} ms",
        cartesian.wall_time.as_secs_f64() * 1e3
    );
    if deviation > 1e-8 {
        return Err(format!("the formulations disagree by {deviation:e} m").into());
    }

    // A mistake in the file is a typed error that names what is wrong.
    let typo = TRUCK.replace("child = \"rear_wheel\"", "child = \"rear_wheeel\"");
    match Model::from_toml(&typo, Path::new(".")) {
        Ok(_) => return Err("the typo was not caught".into()),
        Err(e) => println!("a typo in the file: {e}"),
    }
    Ok(())
}
