//! The models that ship with vehsim.
//!
//! The files in `models/` (the repository's `models/` is this crate's
//! folder of them) as text embedded in the library, the paper's vehicle
//! first: the default model of every `vehsim` command, the base model of a
//! sweep that names none, the model of the examples and the tests. Every
//! layer can take them from here without reaching into another crate's
//! files. And the vehicles made from them by rule: the many-axle vehicles
//! of the scaling benchmark.
//!
//! ```
//! let model = vehsim_models::paper_vehicle();
//! assert_eq!(model.coordinates(), ["x_B", "y_B", "theta_B", "d_2", "d_3"]);
//! assert_eq!(vehsim_models::multi_axle_vehicle(6).dof(), 3 + 6);
//! ```

use std::path::Path;

use vehsim_model::Model;

/// The paper's vehicle, exactly as `shared/spec/paper-vehicle.md` fixes it:
/// the text of `models/paper-vehicle.toml`, embedded in the binary.
pub const PAPER_VEHICLE_TOML: &str = include_str!("../models/paper-vehicle.toml");

/// The paper's chassis on two trailing-arm suspensions: the text of
/// `models/trailing-arm.toml`.
pub const TRAILING_ARM_TOML: &str = include_str!("../models/trailing-arm.toml");

/// The paper's vehicle on an ISO 8608 class C road at 20 m/s for 30 s:
/// `models/paper-vehicle-class-c.toml` (the ride example).
pub const PAPER_VEHICLE_CLASS_C_TOML: &str = include_str!("../models/paper-vehicle-class-c.toml");

/// The full car of `shared/spec/full-vehicle.md` in 3-D over the bump
/// under its left wheels: `models/full-car.toml`.
pub const FULL_CAR_TOML: &str = include_str!("../models/full-car.toml");

/// The full car over the bump under both tracks: `models/full-car-symmetric.toml`.
pub const FULL_CAR_SYMMETRIC_TOML: &str = include_str!("../models/full-car-symmetric.toml");

/// The full car on two coherent ISO 8608 class C tracks:
/// `models/full-car-class-c.toml`.
pub const FULL_CAR_CLASS_C_TOML: &str = include_str!("../models/full-car-class-c.toml");

/// A three-axle truck written as a user's model file:
/// `models/three-axle-truck.toml`.
pub const THREE_AXLE_TRUCK_TOML: &str = include_str!("../models/three-axle-truck.toml");

/// Andrews' squeezing mechanism (`shared/spec/closed-loops.md`, benchmark
/// 1): seven bodies, three cut revolutes, a fixed ground, no gravity.
pub const ANDREWS_TOML: &str = include_str!("../models/andrews.toml");

/// Every shipped model file, by its name in `models/` (without `.toml`).
pub const SHIPPED: [(&str, &str); 8] = [
    ("andrews", ANDREWS_TOML),
    ("full-car", FULL_CAR_TOML),
    ("full-car-class-c", FULL_CAR_CLASS_C_TOML),
    ("full-car-symmetric", FULL_CAR_SYMMETRIC_TOML),
    ("paper-vehicle", PAPER_VEHICLE_TOML),
    ("paper-vehicle-class-c", PAPER_VEHICLE_CLASS_C_TOML),
    ("three-axle-truck", THREE_AXLE_TRUCK_TOML),
    ("trailing-arm", TRAILING_ARM_TOML),
];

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
    if let vehsim_model::RoadDescription::Bump { start, .. } = &mut d.road {
        *start = front + 2.0;
    }
    Model::new(d, Path::new(".")).expect("multi-axle vehicles are valid models")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_model_is_valid_and_every_file_is_shipped() {
        for (name, text) in SHIPPED {
            Model::from_toml(text, Path::new("models")).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
        let mut files: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.unwrap().file_name().into_string().ok())
            .filter_map(|f| f.strip_suffix(".toml").map(str::to_owned))
            .collect();
        files.sort();
        let names: Vec<&str> = SHIPPED.iter().map(|(n, _)| *n).collect();
        assert_eq!(files, names);
        assert_eq!(trailing_arm_vehicle().dof(), 5);
    }
}
