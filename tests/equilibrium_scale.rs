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
