//! The ride analysis across the crates:
//!
//! - the four formulations' modes at the static equilibrium agree to 1e-6
//!   (relative frequency, damping ratio, shape) on the paper vehicle, the
//!   trailing-arm vehicle and the full car;
//! - the linear model's decay is the nonlinear vehicle's: started in one
//!   mode at small amplitude, the full model (asymmetric dampers,
//!   bilinear springs, tires) decays with the logarithmic decrement of the
//!   damped linear model to 1 % (with linear dampers every mode; with the
//!   paper's asymmetric ones the body modes).
//!
//! The CLI's side (`modes`, `response`, `road`, `ride`, `comfort`) is in
//! `cli_ride.rs`; a ride's bounded memory in `no_allocation.rs`.

use std::path::Path;
use std::sync::Arc;

use vehsim::analysis::{Damping, STEP, linear_model, linearize};
use vehsim::integrate::{OdeSystem, Rk4};
use vehsim::linear::{ModeDifference, mode_difference, modes};
use vehsim::model::{EquilibriumOptions, Formulation, Model};
use vehsim::recursive::Recursive;
use vehsim::{Method, RunOptions};

fn shipped(name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name);
    vehsim::load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn check_modes_agree(model: &Model) {
    let options = RunOptions::from_model(model);
    for damping in [Damping::Mean, Damping::None, Damping::Rebound] {
        let sets: Vec<Vec<vehsim::analysis::Mode>> = Method::ALL
            .iter()
            .map(|m| modes(model, *m, &options, damping).unwrap_or_else(|e| panic!("{m}: {e}")))
            .collect();
        let reference = sets.last().expect("four methods"); // the recursive formula
        let others: Vec<&[vehsim::analysis::Mode]> = sets[..3].iter().map(Vec::as_slice).collect();
        let d = mode_difference(reference, &others).unwrap();
        assert!(
            d.within_tolerance(),
            "{} {damping:?}: modes differ by {d:?} (tolerance {})",
            model.name(),
            ModeDifference::TOLERANCE
        );
        // Each method names the modes alike.
        for set in &sets {
            let names: Vec<&str> = set.iter().map(|m| m.name.as_str()).collect();
            let expected: Vec<&str> = reference.iter().map(|m| m.name.as_str()).collect();
            assert_eq!(names, expected, "{}", model.name());
        }
    }
}

#[test]
fn the_four_formulations_modes_agree_on_the_paper_vehicle() {
    let model = vehsim::paper_vehicle();
    check_modes_agree(&model);
    let m =
        modes(&model, Method::Recursive, &RunOptions::from_model(&model), Damping::Mean).unwrap();
    let names: Vec<&str> = m.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names[..3], ["forward", "pitch", "bounce"]);
    assert!(m[0].rigid && m.iter().skip(1).all(|m| !m.rigid));
    assert!(m.windows(2).skip(1).all(|w| w[0].frequency_hz <= w[1].frequency_hz));
    // The body modes are the slow ones, the wheel hops near 11 Hz.
    assert!((1.0..3.0).contains(&m[1].frequency_hz) && (1.0..3.0).contains(&m[2].frequency_hz));
    assert!(m[3..].iter().all(|m| (8.0..15.0).contains(&m.frequency_hz) && m.name.contains("hop")));
}

#[test]
fn the_four_formulations_modes_agree_on_the_trailing_arm_vehicle_and_the_full_car() {
    check_modes_agree(&vehsim::trailing_arm_vehicle());
    let car = shipped("full-car.toml");
    check_modes_agree(&car);
    let m = modes(&car, Method::Recursive, &RunOptions::from_model(&car), Damping::Mean).unwrap();
    let rigid: Vec<&str> = m.iter().filter(|m| m.rigid).map(|m| m.name.as_str()).collect();
    assert_eq!(rigid, ["forward", "lateral", "yaw"]);
    let names: Vec<&str> = m.iter().filter(|m| !m.rigid).map(|m| m.name.as_str()).collect();
    for body in ["bounce", "pitch", "roll"] {
        assert!(names.iter().any(|n| n.starts_with(body)), "no {body} mode in {names:?}");
    }
    assert_eq!(names.iter().filter(|n| n.contains("hop")).count(), 4, "{names:?}");
}

/// A complex number as `(re, im)`.
type Complex = (f64, f64);

/// `(λ, right eigenvector u, left eigenvector w)` of `a` for the
/// eigenvalue nearest `target` (`A u = λ u`, `wᵀ A = λ wᵀ`).
fn eigenpair(a: &nalgebra::DMatrix<f64>, target: Complex) -> (Complex, Vec<Complex>, Vec<Complex>) {
    let n = a.nrows();
    let nearest = |m: &faer::Mat<f64>| {
        let e = m.eigen().expect("eigen");
        let s = e.S().column_vector();
        let k = (0..n)
            .min_by(|&i, &j| {
                let d = |k: usize| (s[k].re - target.0).hypot(s[k].im - target.1);
                d(i).total_cmp(&d(j))
            })
            .expect("n > 0");
        let u = e.U();
        ((s[k].re, s[k].im), (0..n).map(|r| (u[(r, k)].re, u[(r, k)].im)).collect::<Vec<_>>())
    };
    let (lambda, u) = nearest(&faer::Mat::from_fn(n, n, |i, j| a[(i, j)]));
    let (_, w) = nearest(&faer::Mat::from_fn(n, n, |i, j| a[(j, i)]));
    (lambda, u, w)
}

/// The decay rate of `|η(t)|` fitted by least squares on `ln |η|`.
fn decay_rate(t: &[f64], eta: &[Complex]) -> f64 {
    let y: Vec<f64> = eta.iter().map(|(re, im)| re.hypot(*im).ln()).collect();
    let n = t.len() as f64;
    let (mt, my) = (t.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = t.iter().zip(&y).map(|(t, y)| (t - mt) * (y - my)).sum();
    let sxx: f64 = t.iter().map(|t| (t - mt) * (t - mt)).sum();
    -sxy / sxx
}

/// The logarithmic decrement of each mode of `model` named by `which`:
/// `(name, linear, measured)`, the run started on the mode at 1 mm (or
/// 1 mrad) and integrated six of its cycles; the decay measured on the
/// modal coordinate `η = wᵀ x` (`w` the left eigenvector), which other
/// modes do not reach in the linear model.
fn decrements(model: &Model, which: impl Fn(&str) -> bool) -> Vec<(String, f64, f64)> {
    let model = Arc::new(model.on_flat_road());
    let linear = Arc::new(linear_model(&model, Damping::Mean));
    let eq = model.static_equilibrium(0.0, &EquilibriumOptions::default()).unwrap();
    let n = model.dof();
    let a =
        linearize(&mut Recursive::new(Arc::clone(&linear)), &eq.q, &vec![0.0; n], STEP).unwrap().a;
    let options = RunOptions::from_model(&model);
    let found = modes(&model, Method::Recursive, &options, Damping::Mean).unwrap();
    let mut out = Vec::new();
    for mode in found.iter().filter(|m| !m.rigid && which(&m.name)) {
        let omega = 2.0 * std::f64::consts::PI * mode.frequency_hz;
        let zeta = mode.damping_ratio;
        let (lambda, u, w) = eigenpair(&a, (-zeta * omega, omega * (1.0 - zeta * zeta).sqrt()));
        // Start on the mode: x0 = Re(ε u), the largest position component
        // 1 mm (or 1 mrad), so the springs stay inside their knees and the
        // tires on the ground.
        let largest = u[..n].iter().map(|c| c.0.hypot(c.1)).fold(0.0, f64::max);
        let scale = 1e-3 / largest;
        let mut f = Recursive::new(Arc::clone(&model));
        let q: Vec<f64> = (0..n).map(|k| eq.q[k] + scale * u[k].0).collect();
        let v: Vec<f64> = (0..n).map(|k| scale * u[n + k].0).collect();
        let mut x = vec![0.0; f.dimension()];
        f.initial_state(&q, &v, &mut x).unwrap();
        let h = 2e-4;
        let steps = (6.0 * 2.0 * std::f64::consts::PI / lambda.1 / h) as usize;
        let mut rk4 = Rk4::new(x.len());
        let (mut qk, mut vk) = (vec![0.0; n], vec![0.0; n]);
        let (mut times, mut eta) = (Vec::new(), Vec::new());
        for step in 0..=steps {
            f.generalized(&x, &mut qk, &mut vk);
            let state = (0..n).map(|k| qk[k] - eq.q[k]).chain(vk.iter().copied());
            let e = state.zip(&w).fold((0.0, 0.0), |s, (x, w)| (s.0 + x * w.0, s.1 + x * w.1));
            times.push(step as f64 * h);
            eta.push(e);
            rk4.step(&mut f, step as f64 * h, &mut x, h).unwrap();
        }
        // Logarithmic decrements: the linear model's 2π ζ/√(1-ζ²) and the
        // run's σ T_d.
        let linear_decrement = 2.0 * std::f64::consts::PI * -lambda.0 / lambda.1;
        let measured = 2.0 * std::f64::consts::PI * decay_rate(&times, &eta) / lambda.1;
        out.push((mode.name.clone(), linear_decrement, measured));
    }
    out
}

fn check_decrements(label: &str, found: &[(String, f64, f64)], expected: usize) {
    assert_eq!(found.len(), expected, "{label}: modes {found:?}");
    for (name, linear, measured) in found {
        let error = (measured / linear - 1.0).abs();
        eprintln!(
            "{label}, {name}: decrement linear {linear:.6}, run {measured:.6} ({:.3} %)",
            100.0 * error
        );
        assert!(error < 0.01, "{label}, {name}: decrement {measured} against {linear}");
    }
}

#[test]
fn the_linear_decay_is_the_small_amplitude_decay_of_the_full_model() {
    // With linear dampers the full model (bilinear springs inside their
    // knees, tires on the ground, the geometry) is the linear one at small
    // amplitude: every mode decays as the linear model says.
    let paper = vehsim::paper_vehicle();
    let symmetric = paper.with_linear_dampers(|d| 0.5 * (d.rebound + d.compression));
    check_decrements("linear dampers", &decrements(&symmetric, |_| true), 4);
    // An asymmetric damper's force is of degree one in the rate, so it
    // does not become linear at small amplitude: over a cycle it dissipates
    // as the mean coefficient does, which holds the body modes (well apart)
    // to their linear decay. The two wheel hops (11.0 and 11.1 Hz) are so
    // close that the asymmetry couples them: not a mode-by-mode decay.
    check_decrements(
        "asymmetric dampers",
        &decrements(&paper, |name| name == "pitch" || name == "bounce"),
        2,
    );
}
