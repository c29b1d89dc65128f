//! The models that ship with vehsim, and loading a user's model file.

use std::path::Path;

use vehsim_model::Model;

use crate::Error;

/// The paper's vehicle, exactly as `shared/spec/paper-vehicle.md` fixes it:
/// the text of `models/paper-vehicle.toml`, embedded in the binary.
pub const PAPER_VEHICLE_TOML: &str = include_str!("../models/paper-vehicle.toml");

/// The paper's chassis on two trailing-arm suspensions: the text of
/// `models/trailing-arm.toml`.
pub const TRAILING_ARM_TOML: &str = include_str!("../models/trailing-arm.toml");

/// The paper's vehicle: the default model of every command.
pub fn paper_vehicle() -> Model {
    Model::from_toml(PAPER_VEHICLE_TOML, Path::new("."))
        .expect("the embedded paper vehicle is a valid model (checked by the test suite)")
}

/// The paper's chassis on two trailing arms (`models/trailing-arm.toml`).
pub fn trailing_arm_vehicle() -> Model {
    Model::from_toml(TRAILING_ARM_TOML, Path::new("."))
        .expect("the embedded trailing-arm vehicle is a valid model (checked by the test suite)")
}

/// A vehicle with `suspensions` of the paper's wheel assemblies (strut,
/// bilinear spring, asymmetric damper, tire) spaced 1.4 m apart under one
/// chassis, over the paper's bump: the many-axle vehicles of the scaling
/// benchmark. The chassis' mass grows with its length (the paper's per two
/// wheels) and its moment of inertia as that of a uniform beam.
///
/// # Panics
/// For fewer than two suspensions.
pub fn multi_axle_vehicle(suspensions: usize) -> Model {
    assert!(suspensions >= 2, "a vehicle needs at least two suspensions");
    let paper = paper_vehicle();
    let base = paper.description().expect("the paper vehicle has a description").clone();
    let mut d = base.clone();
    d.name = format!("{suspensions}-axle");
    d.description =
        format!("{suspensions} of the paper's wheel assemblies under one chassis, 1.4 m apart");
    let spacing = 1.4;
    let length = spacing * (suspensions - 1) as f64 + 1.0;
    let mass = base.bodies[0].mass * suspensions as f64 / 2.0;
    d.bodies.truncate(1);
    d.bodies[0].mass = mass;
    d.bodies[0].inertia = (mass * length * length / 12.0).into();
    d.joints.clear();
    d.springs.clear();
    d.dampers.clear();
    d.tires.clear();
    for k in 0..suspensions {
        let x = spacing * ((suspensions - 1) as f64 / 2.0 - k as f64);
        let n = k + 2;
        let mut wheel = base.bodies[1].clone();
        wheel.name = format!("wheel_{n}");
        d.bodies.push(wheel);
        let mut joint = base.joints[0].clone();
        joint.name = format!("strut_{n}");
        joint.child = format!("wheel_{n}");
        joint.point = vec![x, -0.2];
        joint.coordinate = Some(format!("d_{n}"));
        d.joints.push(joint);
        let mut spring = base.springs[0].clone();
        spring.name = Some(format!("spring_{n}"));
        spring.joint = format!("strut_{n}");
        d.springs.push(spring);
        let mut damper = base.dampers[0].clone();
        damper.name = Some(format!("damper_{n}"));
        damper.joint = format!("strut_{n}");
        d.dampers.push(damper);
        let mut tire = base.tires[0].clone();
        tire.name = Some(format!("tire_{n}"));
        tire.body = format!("wheel_{n}");
        d.tires.push(tire);
    }
    // The front wheel meets the bump after the same 2 m of road as in the paper.
    let front = spacing * (suspensions - 1) as f64 / 2.0;
    if let crate::model::RoadDescription::Bump { start, .. } = &mut d.road {
        *start = front + 2.0;
    }
    Model::new(d, Path::new(".")).expect("multi-axle vehicles are valid models")
}

/// Reads and validates a model file (`-` reads standard input). Road
/// tables named in it are read relative to the file's folder.
///
/// # Errors
/// [`Error::Read`] when the file cannot be read, [`Error::Model`] naming
/// the file and the first mistake in it.
pub fn load_model(path: &Path) -> Result<Model, Error> {
    let (text, dir) = if path == Path::new("-") {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut text)
            .map_err(|source| Error::Read { path: path.to_owned(), source })?;
        (text, std::env::current_dir().unwrap_or_default())
    } else {
        let text = std::fs::read_to_string(path)
            .map_err(|source| Error::Read { path: path.to_owned(), source })?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        (text, dir)
    };
    Model::from_toml(&text, &dir).map_err(|source| Error::Model { path: path.to_owned(), source })
}

/// The model at `path`, or the paper's vehicle when there is none.
///
/// # Errors
/// As [`load_model`].
pub fn model_or_default(path: Option<&Path>) -> Result<Model, Error> {
    path.map_or_else(|| Ok(paper_vehicle()), load_model)
}
