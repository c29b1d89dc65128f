//! Static equilibrium of vehicles with many wheels
//! (`vehsim::models::multi_axle_vehicle`, the scaling benchmark's combs):
//! it converges at every size, its generalized forces summed by one
//! inward sweep and its rounding floor growing with the number of bodies
//! (a floor fixed at 16 ε of the weight stopped the 200-, 300- and
//! 400-wheel combs just above it, at 21-29 ε).

use vehsim::model::{EquilibriumOptions, GeneralizedForces};

#[test]
fn the_equilibrium_of_combs_of_hundreds_of_wheels_converges() {
    for wheels in [200, 300, 400] {
        let model = vehsim::models::multi_axle_vehicle(wheels);
        let eq = model
            .static_equilibrium(model.run().start_x, &EquilibriumOptions::default())
            .unwrap_or_else(|e| panic!("{wheels} wheels: {e}"));
        // At rest every generalized force but the held x_B is zero, to
        // about the floor: a few ε of the weight times √n.
        let weight = model.total_mass() * model.gravity().acceleration;
        let floor = 16.0 * f64::EPSILON * weight * ((wheels + 1) as f64).sqrt();
        let mut forces = GeneralizedForces::new(&model);
        let mut q_dot = vec![0.0; model.dof()];
        forces.evaluate(&model, &eq.q, &vec![0.0; model.dof()], &mut q_dot);
        let worst = q_dot[1..].iter().fold(0.0f64, |m, f| m.max(f.abs()));
        assert!(worst <= floor, "{wheels} wheels: residual {worst:e} N above {floor:e} N");
        // The tires hold the weight.
        let tires: f64 = forces.applied().tires.iter().sum();
        assert!(
            (tires - weight).abs() <= 1e-9 * weight,
            "{wheels} wheels: {tires} N against {weight} N"
        );
    }
}

/// A column of `n` bodies of 1 kg, each on a vertical translational joint
/// to the one above (the first to a fixed basebody) with a linear spring
/// of `k` N/m: body `i` carries the `n − i + 1` below it, so at rest its
/// joint is stretched by `q_i = (n − i + 1) g / k` exactly.
fn spring_column(n: usize, k: f64) -> String {
    use std::fmt::Write;
    let mut t = format!(
        "name = \"column-{n}\"\ngravity = 9.81\n\n[[bodies]]\nname = \"base\"\nbasebody = true\n\
         fixed = true\nmass = 1.0\ninertia = 1.0\n"
    );
    for i in 1..=n {
        let parent = if i == 1 { "base".to_owned() } else { format!("b{}", i - 1) };
        let y = -(i as f64);
        let _ = write!(
            t,
            "\n[[bodies]]\nname = \"b{i}\"\nmass = 1.0\ninertia = 0.1\nmass_centre = [0.0, {y}]\n\
             \n[[joints]]\nname = \"j{i}\"\nkind = \"translational\"\nparent = \"{parent}\"\n\
             child = \"b{i}\"\npoint = [0.0, {y}]\naxis = [0.0, -1.0]\n\
             \n[[springs]]\njoint = \"j{i}\"\nstiffness = {k:?}\nfree_length = 0.0\n"
        );
    }
    t + "\n[run]\nspeed = 0.0\nstep = 0.001\nend_time = 0.01\n"
}

#[test]
fn the_equilibrium_of_translational_chains_of_hundreds_of_links_converges_to_the_exact_one() {
    // 200 and 300 links stopped just above a floor that did not grow with
    // the model (issue 26); 600 converged.
    let k = 1e5;
    for n in [200, 300, 600] {
        let model =
            vehsim::model::Model::from_toml(&spring_column(n, k), std::path::Path::new("."))
                .unwrap_or_else(|e| panic!("{n} links: {e}"));
        // The fixed basebody's three coordinates come first, held.
        let base = model.dof() - n;
        assert_eq!(base, 3, "{n} links");
        let eq = model
            .static_equilibrium(0.0, &EquilibriumOptions::default())
            .unwrap_or_else(|e| panic!("{n} links: {e}"));
        let g = model.gravity().acceleration;
        for (i, q) in eq.q[base..].iter().enumerate() {
            let exact = (n - i) as f64 * g / k;
            assert!(
                (q - exact).abs() <= 1e-12 * (n as f64 * g / k),
                "{n} links: q_{} = {q} m against {exact} m",
                i + 1
            );
        }
    }
}
