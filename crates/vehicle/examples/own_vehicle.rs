//! A vehicle of your own: a three-axle truck described as a model file,
//! checked, run with two of the paper's formulations over the bump, and a
//! mistake in the file reported as a one-line error.
//!
//! ```sh
//! cargo run --release -p vehsim --example own_vehicle
//! ```
//!
//! The same file works from the command line: save `TRUCK` as
//! `truck.toml`, then `vehsim model check truck.toml` and
//! `vehsim compare --model truck.toml`.

use std::error::Error;
use std::path::Path;
use std::sync::Arc;

use vehsim::model::Model;
use vehsim::{Method, RunOptions, simulate};

/// A chassis on three translational struts (geometry in the chassis frame,
/// origin at its mass centre; every joint variable zero in this pose).
const TRUCK: &str = r#"
name = "three-axle-truck"
description = "A chassis on three wheel assemblies, over the paper's bump"
gravity = 9.81

[[bodies]]
name = "chassis"
basebody = true
mass = 4500.0
inertia = 32000.0

[[bodies]]
name = "front_wheel"
mass = 180.0
inertia = 2.4

[[bodies]]
name = "middle_wheel"
mass = 180.0
inertia = 2.4

[[bodies]]
name = "rear_wheel"
mass = 180.0
inertia = 2.4

[[joints]]
name = "front_strut"
kind = "translational"
parent = "chassis"
child = "front_wheel"
point = [2.4, -0.3]
axis = [0.0, -1.0]

[[joints]]
name = "middle_strut"
kind = "translational"
parent = "chassis"
child = "middle_wheel"
point = [-0.8, -0.3]
axis = [0.0, -1.0]

[[joints]]
name = "rear_strut"
kind = "translational"
parent = "chassis"
child = "rear_wheel"
point = [-2.2, -0.3]
axis = [0.0, -1.0]

[[springs]]
name = "front_spring"
joint = "front_strut"
stiffness = 4.0e5
free_length = 0.5
knee = 0.15
stiffness_ratio = 3.0

[[springs]]
name = "middle_spring"
joint = "middle_strut"
stiffness = 4.0e5
free_length = 0.5

[[springs]]
name = "rear_spring"
joint = "rear_strut"
stiffness = 4.0e5
free_length = 0.5

[[dampers]]
name = "front_damper"
joint = "front_strut"
rebound = 4000.0
compression = 12000.0

[[dampers]]
name = "middle_damper"
joint = "middle_strut"
rebound = 4000.0
compression = 12000.0

[[dampers]]
name = "rear_damper"
joint = "rear_strut"
rebound = 4000.0
compression = 12000.0

[[tires]]
name = "front_tire"
body = "front_wheel"
radius = 0.55
stiffness = 8.0e5
damping = 1500.0

[[tires]]
name = "middle_tire"
body = "middle_wheel"
radius = 0.55
stiffness = 8.0e5
damping = 1500.0

[[tires]]
name = "rear_tire"
body = "rear_wheel"
radius = 0.55
stiffness = 8.0e5
damping = 1500.0

[road]
kind = "bump"
height = 0.1
length = 1.2
start = 3.2

[run]
speed = 4.0
start_x = 0.0
step = 0.001
end_time = 3.0
integrator = "rk4"
"#;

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
