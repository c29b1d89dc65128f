//! A two-mass quarter car written as a model file: its bounce and wheel
//! hop modes against the closed-form frequencies; the central-difference
//! linearization's step shown to leave an error far below 1e-8.

use std::path::Path;
use std::sync::Arc;

use vehsim_analysis::{Damping, STEP, linear_model, linearize, modes};
use vehsim_model::{EquilibriumOptions, Model};
use vehsim_recursive::Recursive;
use vehsim_velocity_transform::VelocityTransform;

const MS: f64 = 300.0;
const MU: f64 = 40.0;
const KS: f64 = 2.0e4;
const KT: f64 = 2.0e5;

fn quarter_car(tire_damping: f64) -> Model {
    let text = format!(
        r#"
        name = "quarter-car"
        [[bodies]]
        name = "body"
        basebody = true
        mass = {MS}
        inertia = 100.0
        [[bodies]]
        name = "wheel"
        mass = {MU}
        inertia = 1.0
        [[joints]]
        name = "strut"
        kind = "translational"
        parent = "body"
        child = "wheel"
        point = [0.0, 0.0]
        axis = [0.0, -1.0]
        [[springs]]
        joint = "strut"
        stiffness = {KS}
        free_length = 0.4
        [[dampers]]
        joint = "strut"
        rebound = 800.0
        compression = 1600.0
        [[tires]]
        body = "wheel"
        radius = 0.3
        stiffness = {KT}
        damping = {tire_damping}
        [run]
        speed = 0.0
        step = 0.001
        end_time = 1.0
        "#
    );
    Model::from_toml(&text, Path::new(".")).unwrap()
}

/// The undamped frequencies, Hz: `ω²` from the quadratic.
fn closed_form() -> (f64, f64) {
    let (a, b, c) = (MS * MU, -(MS * (KS + KT) + MU * KS), KS * KT);
    let root = (b * b - 4.0 * a * c).sqrt();
    let (low, high) = ((-b - root) / (2.0 * a), (-b + root) / (2.0 * a));
    let hz = |w2: f64| w2.sqrt() / (2.0 * std::f64::consts::PI);
    (hz(low), hz(high))
}

#[test]
fn bounce_and_wheel_hop_are_the_closed_form_frequencies() {
    let model = linear_model(&quarter_car(0.0), Damping::None);
    let eq = model.static_equilibrium(0.0, &EquilibriumOptions::default()).unwrap();
    let v = vec![0.0; model.dof()];
    let (bounce, hop) = closed_form();
    for method in ["recursive", "velocity-transform"] {
        let linear = match method {
            "recursive" => linearize(&mut Recursive::new(Arc::new(model.clone())), &eq.q, &v, STEP),
            _ => linearize(&mut VelocityTransform::new(Arc::new(model.clone())), &eq.q, &v, STEP),
        }
        .unwrap();
        let found = modes(&linear, &model).unwrap();
        let by_name = |name: &str| {
            found.iter().find(|m| m.name == name).unwrap_or_else(|| panic!("{name} in {found:?}"))
        };
        let (b, h) = (by_name("bounce"), by_name("wheel hop"));
        assert!(
            (b.frequency_hz / bounce - 1.0).abs() < 1e-8,
            "{method}: bounce {} against {bounce}",
            b.frequency_hz
        );
        assert!(
            (h.frequency_hz / hop - 1.0).abs() < 1e-8,
            "{method}: hop {} against {hop}",
            h.frequency_hz
        );
        assert!(b.damping_ratio.abs() < 1e-8 && h.damping_ratio.abs() < 1e-8);
        // The forward motion is the rigid mode; the shapes are the body's
        // and the wheel's.
        assert!(found.iter().any(|m| m.rigid && m.name == "forward"));
        let component =
            |m: &vehsim_analysis::Mode, c: &str| m.shape.iter().find(|(n, _)| n == c).unwrap().1;
        assert_eq!(component(b, "y_B"), 1.0);
        assert_eq!(component(h, "d_2"), 1.0);
    }
}

/// The linearization's step: A at the step, ten times it and a tenth of
/// it differ by far less than 1e-8 of its largest entry (truncation and
/// rounding both negligible), on a model with every kind of force.
#[test]
fn the_difference_step_leaves_no_error_that_matters() {
    let model = linear_model(&quarter_car(300.0), Damping::Mean);
    let eq = model.static_equilibrium(0.0, &EquilibriumOptions::default()).unwrap();
    let v = vec![0.0; model.dof()];
    let a =
        |h: f64| linearize(&mut Recursive::new(Arc::new(model.clone())), &eq.q, &v, h).unwrap().a;
    let reference = a(STEP);
    let scale = reference.amax();
    for h in [10.0 * STEP, 0.1 * STEP] {
        let err = (a(h) - &reference).amax();
        assert!(err <= 1e-9 * scale, "step {h}: {err:e} of {scale:e}");
    }
}

/// The damped modes: the mean damper rate, and the tire's damping.
#[test]
fn damping_ratios_follow_the_damper_choice() {
    let damped = |choice| {
        let model = linear_model(&quarter_car(300.0), choice);
        let eq = model.static_equilibrium(0.0, &EquilibriumOptions::default()).unwrap();
        let v = vec![0.0; model.dof()];
        let lin = linearize(&mut Recursive::new(Arc::new(model.clone())), &eq.q, &v, STEP).unwrap();
        modes(&lin, &model).unwrap().into_iter().find(|m| m.name == "bounce").unwrap().damping_ratio
    };
    let (rebound, mean, compression) =
        (damped(Damping::Rebound), damped(Damping::Mean), damped(Damping::Compression));
    assert!(rebound < mean && mean < compression, "{rebound} {mean} {compression}");
    // Roughly c / (2 √(k m)) of the body on its spring.
    let estimate = 1200.0 / (2.0 * (KS * MS).sqrt());
    assert!((mean / estimate - 1.0).abs() < 0.3, "{mean} against {estimate}");
}
