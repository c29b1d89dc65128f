//! Only the layers you need: a free-floating planar body carrying a
//! two-link arm (no vehicle, no road contact, no command-line tool), its
//! forward dynamics by the O(n) recursive formula, integrated by your own
//! RK4 loop, with two checks a user of the crate can rely on.
//!
//! ```sh
//! cargo run --release -p vehsim-recursive --example floating_arm
//! ```
//!
//! - Inverse dynamics (the paper's Eqs. 33-35) of the accelerations that
//!   the forward dynamics computed gives back what the springs apply on
//!   the joints, and nothing on the free basebody.
//! - With no dampers, RK4 keeps the mechanical energy (kinetic, gravity,
//!   springs) to its truncation error.

use std::error::Error;
use std::path::Path;

use vehsim_integrate::{OdeSystem, Rk4};
use vehsim_model::Model;
use vehsim_recursive::Recursive;

/// The model file: a 20 kg base with a shoulder and an elbow, torsion
/// springs on both.
const ARM: &str = include_str!("floating-arm.toml");

fn main() -> Result<(), Box<dyn Error>> {
    let model = Model::from_toml(ARM, Path::new("."))?;
    let mut arm = Recursive::new(model.clone());
    let n = model.dof(); // x_B, y_B, θ_B, then one angle per joint

    // Tossed: moving up and right, spinning, the arm bent and swinging.
    let q0 = [0.0, 0.0, 0.0, 0.6, -0.9];
    let v0 = [1.0, 3.0, 0.5, -1.0, 1.5];

    // Forward dynamics, then the inverse dynamics of its result.
    let mut qdd = vec![0.0; n];
    arm.forward_dynamics(&q0, &v0, &mut qdd)?;
    let mut tau = vec![0.0; n];
    arm.inverse_dynamics(&q0, &v0, &qdd, &mut tau);
    let springs: Vec<f64> =
        model.springs().iter().map(|s| -s.law.force_at(q0[2 + s.body])).collect();
    let joints_error =
        tau[3..].iter().zip(&springs).map(|(t, s)| (t - s).abs()).fold(0.0, f64::max);
    let base_error = tau[..3].iter().map(|t| t.abs()).fold(0.0, f64::max);
    println!("q̈ at the start: {qdd:.4?}");
    println!(
        "inverse dynamics: joints {:.6?} N·m, largest basebody entry {base_error:.1e}",
        &tau[3..]
    );
    println!("spring moments:   joints {springs:.6?} N·m");
    if joints_error > 1e-9 || base_error > 1e-9 {
        return Err(format!("inverse dynamics off by {joints_error:e} / {base_error:e}").into());
    }

    // Your own loop over the `OdeSystem` the formulation implements; the
    // state is [q, q̇].
    let mut x = [q0.as_slice(), v0.as_slice()].concat();
    let tree = model.tree();
    let mut bodies = tree.new_state();
    let mut energy = |x: &[f64]| {
        tree.update(&mut bodies, &x[..n], &x[n..]);
        model.energy(&bodies, &x[3..n]).total()
    };
    let e0 = energy(&x);
    let (h, steps) = (5e-4, 4000);
    let mut rk4 = Rk4::new(arm.dimension());
    let mut drift = 0.0_f64;
    for k in 0..steps {
        rk4.step(&mut arm, k as f64 * h, &mut x, h)?;
        drift = drift.max((energy(&x) - e0).abs());
    }
    println!(
        "after {:.1} s: base at ({:.3}, {:.3}) m, joints ({:.3}, {:.3}) rad; energy {e0:.4} J, largest drift {drift:.2e} J",
        steps as f64 * h,
        x[0],
        x[1],
        x[3],
        x[4]
    );
    if drift > 1e-6 * e0.abs().max(1.0) {
        return Err(format!("energy drifted by {drift:e} J").into());
    }
    Ok(())
}
