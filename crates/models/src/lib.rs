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

/// The IFToMM N four-bar mechanism with N = 40 (`shared/spec/closed-loops.md`,
/// benchmark 2): [`four_bar_chain_toml`]`(40)`.
pub const FOUR_BAR_CHAIN_TOML: &str = include_str!("../models/four-bar-chain.toml");

/// Bricard's overconstrained mechanism (`shared/spec/closed-loops.md`,
/// "Redundant constraints"): five bars on six revolutes, one of the cut's
/// five rows redundant.
pub const BRICARD_TOML: &str = include_str!("../models/bricard.toml");

/// Project Chrono's HMMWV on four double wishbones with tie rods
/// (`shared/spec/hmmwv.md`), left bump road: 10 degrees of freedom, 8 cut
/// constraints.
pub const HMMWV_TOML: &str = include_str!("../models/hmmwv.toml");

/// The HMMWV on the symmetric road (the spec's symmetric check).
pub const HMMWV_SYMMETRIC_TOML: &str = include_str!("../models/hmmwv-symmetric.toml");

/// The HMMWV on ISO 8608 class C roads at 20 m/s for 30 s (the ride
/// example on double wishbones).
pub const HMMWV_CLASS_C_TOML: &str = include_str!("../models/hmmwv-class-c.toml");

/// The BMW E90 front MacPherson strut on a quarter-car rig
/// (`shared/spec/macpherson.md`): 2 degrees of freedom, 2 cut constraints,
/// the road moving under the held rig at 4 m/s.
pub const MACPHERSON_CORNER_TOML: &str = include_str!("../models/macpherson-corner.toml");

/// Every shipped model file, by its name in `models/` (without `.toml`).
pub const SHIPPED: [(&str, &str); 14] = [
    ("andrews", ANDREWS_TOML),
    ("bricard", BRICARD_TOML),
    ("four-bar-chain", FOUR_BAR_CHAIN_TOML),
    ("full-car", FULL_CAR_TOML),
    ("full-car-class-c", FULL_CAR_CLASS_C_TOML),
    ("full-car-symmetric", FULL_CAR_SYMMETRIC_TOML),
    ("hmmwv", HMMWV_TOML),
    ("hmmwv-class-c", HMMWV_CLASS_C_TOML),
    ("hmmwv-symmetric", HMMWV_SYMMETRIC_TOML),
    ("macpherson-corner", MACPHERSON_CORNER_TOML),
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

/// The text of the IFToMM N four-bar mechanism (benchmark A02;
/// `shared/spec/closed-loops.md`, benchmark 2) with `n` loops: `n + 1`
/// vertical cranks pivoted on the ground at `(i, 0)` and `n` horizontal
/// couplers joining their tips, uniform 1 m, 1 kg bars, gravity 9.81 m/s².
/// Coupler `k{i}` hangs from crank `c{i-1}`'s tip and closes its loop with
/// a cut revolute at crank `c{i}`'s tip. The first crank turns at −1 rad/s
/// (its tip moves at +1 m/s), the other rates follow from the loops; 20 s
/// in steps of 5 ms. `models/four-bar-chain.toml` is `four_bar_chain_toml(40)`.
///
/// # Panics
/// For `n = 0`.
pub fn four_bar_chain_toml(n: usize) -> String {
    use std::fmt::Write;
    assert!(n > 0, "the chain needs at least one loop");
    let mut t = String::new();
    let w = &mut t;
    let _ = write!(
        w,
        "# The IFToMM N four-bar mechanism (benchmark A02 of the IFToMM technical committee\n\
         # for multibody dynamics: Gonzalez, Dopico, Lugris, Cuadrado, Multibody Syst. Dyn. 16\n\
         # (2006) 179-190), shared/spec/closed-loops.md benchmark 2, with N = {n}: {} vertical\n\
         # cranks pivoted on the ground at (i, 0), {n} horizontal couplers joining their tips\n\
         # B_i = (i, 1); uniform bars of 1 m and 1 kg (inertia 1/12 kg m2 about the centre),\n\
         # gravity 9.81 m/s2. Coupler k_i hangs from crank c_(i-1)'s tip, and a cut revolute\n\
         # joins its other end to crank c_i's tip: {n} loops, one degree of freedom. Each time\n\
         # the cranks pass the horizontal all bars lie on one line and the constraint Jacobian\n\
         # loses rank. Written by vehsim_models::four_bar_chain_toml({n}).\n\n\
         name = \"four-bar-chain-{n}\"\n\
         description = \"The IFToMM N four-bar mechanism, N = {n} (shared/spec/closed-loops.md, benchmark 2)\"\n\
         gravity = 9.81\n\n\
         [[bodies]]\nname = \"ground\"\nbasebody = true\nfixed = true\nmass = 1.0\ninertia = 1.0\n",
        n + 1
    );
    let inertia = 1.0 / 12.0;
    for i in 0..=n {
        let _ = write!(
            w,
            "\n[[bodies]]\nname = \"crank_{i}\"\nmass = 1.0\ninertia = {inertia}\nmass_centre = [{i}.0, 0.5]\n"
        );
    }
    for i in 1..=n {
        let _ = write!(
            w,
            "\n[[bodies]]\nname = \"coupler_{i}\"\nmass = 1.0\ninertia = {inertia}\nmass_centre = [{}.5, 1.0]\n",
            i - 1
        );
    }
    for i in 0..=n {
        let _ = write!(
            w,
            "\n[[joints]]\nname = \"pivot_{i}\"\nkind = \"revolute\"\nparent = \"ground\"\nchild = \"crank_{i}\"\npoint = [{i}.0, 0.0]\ncoordinate = \"c{i}\"\n"
        );
    }
    for i in 1..=n {
        let _ = write!(
            w,
            "\n[[joints]]\nname = \"tip_{}\"\nkind = \"revolute\"\nparent = \"crank_{}\"\nchild = \"coupler_{i}\"\npoint = [{}.0, 1.0]\ncoordinate = \"k{i}\"\n",
            i - 1,
            i - 1,
            i - 1
        );
    }
    for i in 1..=n {
        let _ = write!(
            w,
            "\n[[constraints]]\nname = \"B{i}\"\nkind = \"revolute\"\nbody_a = \"coupler_{i}\"\npoint_a = [{i}.0, 1.0]\nbody_b = \"crank_{i}\"\n"
        );
    }
    let _ = write!(
        w,
        "\n[initial.rates]\nc0 = -1.0\n\n[run]\nspeed = 0.0\nstep = 0.005\nend_time = 20.0\n"
    );
    t
}

/// The text of a chain of `n` links hanging from a fixed basebody, the
/// set-up benchmark of large models (`docs/performance.md`, "Set-up
/// against model size"): link `k` (1 kg, 0.1 kg m², its mass centre at
/// `(k − ½, 0)`) on a revolute joint at `(k − 1, 0)` to link `k − 1`, under
/// gravity, released from the horizontal (the file's initial state, so no
/// equilibrium is solved); 10 ms in steps of 1 ms.
///
/// # Panics
/// For `n = 0`.
pub fn hanging_chain_toml(n: usize) -> String {
    use std::fmt::Write;
    assert!(n > 0, "the chain needs at least one link");
    let mut t = format!(
        "# A chain of {n} links hanging from a fixed basebody, released from the horizontal.\n\
         # Written by vehsim_models::hanging_chain_toml({n}).\n\n\
         name = \"chain-{n}\"\ngravity = 9.81\n\n\
         [[bodies]]\nname = \"base\"\nbasebody = true\nfixed = true\nmass = 1.0\ninertia = 1.0\n"
    );
    for k in 1..=n {
        let _ = write!(
            t,
            "\n[[bodies]]\nname = \"b{k}\"\nmass = 1.0\ninertia = 0.1\nmass_centre = [{}, 0.0]\n",
            k as f64 - 0.5
        );
    }
    for k in 1..=n {
        let parent = if k == 1 { "base".to_owned() } else { format!("b{}", k - 1) };
        let _ = write!(
            t,
            "\n[[joints]]\nname = \"j{k}\"\nkind = \"revolute\"\nparent = \"{parent}\"\n\
             child = \"b{k}\"\npoint = [{}, 0.0]\n",
            (k - 1) as f64
        );
    }
    t + "\n[initial.positions]\nphi_2 = 0.0\n\n[run]\nspeed = 0.0\nstep = 0.001\nend_time = 0.01\n"
}

/// The most suspensions of [`multi_axle_vehicle`]: a longer chassis (its
/// mass and length both grow with them) has a moment of inertia beyond
/// the model file's range of 1e12 kg m².
pub const MAX_SUSPENSIONS: usize = 2047;

/// A vehicle with `suspensions` of the paper's wheel assemblies (strut,
/// bilinear spring, asymmetric damper, tire) spaced 1.4 m apart under one
/// chassis, over the paper's bump: the many-axle vehicles of the scaling
/// benchmark. The chassis' mass grows with its length (the paper's per two
/// wheels) and its moment of inertia as that of a uniform beam.
///
/// # Panics
/// For fewer than two suspensions or more than [`MAX_SUSPENSIONS`].
pub fn multi_axle_vehicle(suspensions: usize) -> Model {
    assert!(
        (2..=MAX_SUSPENSIONS).contains(&suspensions),
        "a multi-axle vehicle has 2 to {MAX_SUSPENSIONS} suspensions, not {suspensions}"
    );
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
        assert_eq!(FOUR_BAR_CHAIN_TOML, four_bar_chain_toml(40), "models/four-bar-chain.toml");
    }

    #[test]
    fn a_hanging_chain_of_n_links_has_n_degrees_of_freedom_and_its_initial_state() {
        for n in [1, 7] {
            let model = Model::from_toml(&hanging_chain_toml(n), Path::new(".")).unwrap();
            assert_eq!(model.bodies().len(), n + 1);
            let initial = model.loops().initial().expect("the file's initial state");
            assert_eq!(model.mobility(&initial.q).dof, n, "the basebody held");
        }
    }

    #[test]
    fn the_longest_multi_axle_vehicle_is_a_valid_model_and_one_more_is_refused() {
        let model = multi_axle_vehicle(MAX_SUSPENSIONS);
        assert_eq!(model.bodies().len(), MAX_SUSPENSIONS + 1);
        let refused = std::panic::catch_unwind(|| multi_axle_vehicle(MAX_SUSPENSIONS + 1));
        let message = refused.expect_err("beyond the range");
        let text = message.downcast_ref::<String>().expect("a formatted message");
        assert!(text.contains("2 to 2047 suspensions, not 2048"), "{text}");
    }
}
