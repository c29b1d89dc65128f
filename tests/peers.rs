//! The peer library of the benchmarks, set up on the paper vehicle, gives
//! vehsim's accelerations: the benchmark compares like with like.

use vehsim::model::GeneralizedForces;

#[path = "../benches/support/peers.rs"]
mod peers;

#[test]
fn phyz_rigid_gives_the_recursive_formulas_accelerations() {
    let model = vehsim::paper_vehicle();
    let (eq, mut v) = vehsim::initial_state(&model).unwrap();
    let peer = peers::paper_vehicle();
    let mut rec = vehsim::recursive::Recursive::new(model.clone());
    let mut forces = GeneralizedForces::new(&model);
    for (k, (dy, dtheta, rates)) in [
        (0.01, 0.0, [0.0; 4]),
        (-0.02, 0.03, [0.1, -0.2, 0.3, -0.4]),
        (0.0, -0.02, [0.5, 0.4, -0.6, 0.2]),
    ]
    .iter()
    .enumerate()
    {
        let mut q = eq.q.clone();
        q[0] += 0.9 * k as f64;
        q[1] += dy;
        q[2] += dtheta;
        v[1..].copy_from_slice(rates);
        let mut f = vec![0.0; 5];
        forces.evaluate(&model, &q, &v, &mut f);
        let mut ours = [0.0; 5];
        rec.forward_dynamics(&q, &v, &mut ours).unwrap();
        let mut theirs = [0.0; 5];
        peers::forward_dynamics(&peer, &peers::state(&peer, &q, &v, &f), &mut theirs);
        for i in 0..5 {
            assert!(
                (ours[i] - theirs[i]).abs() <= 1e-8 * (1.0 + ours[i].abs()),
                "q̈ vehsim {ours:?}\n     phyz {theirs:?}"
            );
        }
    }
}
