//! Static equilibrium and modes of models with closed loops: on the
//! constraint manifold, in the independent coordinates of the model's
//! chart, by every method (`vehsim equilibrium`, `vehsim modes`).

use std::path::Path;
use std::sync::Arc;

use vehsim::analysis::{Damping, accelerations, modes_by_methods};
use vehsim::driver::{Build, BuildJob, with_builder};
use vehsim::model::{EquilibriumOptions, Model};
use vehsim::{Method, RunOptions};

fn shipped(name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name);
    vehsim::load_model(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// `max |Φ(q)|`.
fn closure_residual(model: &Model, q: &[f64]) -> f64 {
    model.constraint_residual(q).iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

#[test]
fn andrews_mechanism_is_charted_by_its_crank_and_the_tangent_keeps_the_loops_closed() {
    let model = shipped("andrews.toml");
    let q = &model.loops().initial().unwrap().q;
    let chart = model.chart(q).unwrap();
    let names = model.dof_names();
    let independent: Vec<&str> = chart.independent().iter().map(|&c| names[c].as_str()).collect();
    assert_eq!(independent, ["beta"]);
    assert_eq!(chart.dependent().len(), 6);
    assert_eq!(chart.held(), 3, "the basebody is fixed to the ground");
    // G R = 0: a unit crank rate moves the mechanism along its loops.
    let r = chart.tangent(&model, q);
    let g = model.constraint_jacobian(q);
    let moved = (&g * &r).amax();
    assert!(moved < 1e-12 * g.amax(), "G R = {moved:e}");
    assert_eq!(r[(chart.independent()[0], 0)], 1.0);
    // Placing the dependent coordinates from a moved crank closes the loops.
    let mut moved_q = q.clone();
    moved_q[3] += 0.1;
    let residual = chart.place(&model, &mut moved_q).unwrap();
    assert!(residual < 1e-12, "{residual:e}");
    assert!(closure_residual(&model, &moved_q) < 1e-12);
    assert_eq!(moved_q[3], q[3] + 0.1, "the independent coordinate is kept");
}

/// Every method's accelerations at `(q, 0)`.
fn rest_accelerations(model: &Arc<Model>, method: Method, q: &[f64]) -> Vec<f64> {
    struct Rest<'a> {
        model: &'a Arc<Model>,
        q: &'a [f64],
    }
    impl BuildJob for Rest<'_> {
        type Output = Vec<f64>;
        fn run<B: Build>(self, build: B) -> Vec<f64> {
            let mut f = build.build(Arc::clone(self.model)).unwrap();
            accelerations(&mut f, self.q, &vec![0.0; self.model.dof()]).unwrap()
        }
    }
    with_builder(method, &RunOptions::from_model(model), Rest { model, q })
}

#[test]
fn loop_models_rest_at_their_static_equilibrium_in_every_method() {
    for name in ["andrews.toml", "bricard.toml", "four-bar-chain.toml"] {
        let model = Arc::new(shipped(name));
        let eq = model.static_equilibrium(0.0, &EquilibriumOptions::default()).unwrap();
        assert!(eq.residual <= 1e-10, "{name}: residual {:e}", eq.residual);
        assert_eq!(eq.unknowns.len(), 1, "{name}: one degree of freedom");
        assert!(closure_residual(&model, &eq.q) < 1e-12, "{name}: the loops close");
        // Not where the run starts (except the four-bar chain's upright
        // cranks, an equilibrium itself): the solve moved the mechanism.
        let start = &model.loops().initial().unwrap().q;
        let moved = eq.q.iter().zip(start).fold(0.0, |m: f64, (a, b)| m.max((a - b).abs()));
        assert_eq!(moved > 1e-3, name != "four-bar-chain.toml", "{name}: moved {moved:e}");
        // At rest there, every method's accelerations vanish (the
        // residual's share: Andrews' small inertias make 1e-16 N m into
        // 1e-11 rad/s²).
        for method in Method::ALL {
            let a = rest_accelerations(&model, method, &eq.q);
            let worst = a.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
            assert!(worst < 1e-8, "{name} {}: |q̈| = {worst:e} at rest", method.name());
        }
        // Away from it the same methods accelerate: the check can fail.
        let mut off = eq.q.clone();
        let chart = model.chart(&eq.q).unwrap();
        off[chart.independent()[0] + model.tree().nq() - model.tree().nv()] += 0.05;
        chart.place(&model, &mut off).unwrap();
        let a = rest_accelerations(&model, Method::Recursive, &off);
        assert!(a.iter().any(|x| x.abs() > 1e-3), "{name}: {a:?}");
    }
}

#[test]
fn the_four_bar_chains_upright_equilibrium_diverges_at_the_reduced_equations_rate() {
    // All cranks upright (θ = π/2) is an equilibrium of
    // ((N+1)/3 + N) m L² θ̈ = −((N+1)/2 + N) m g L cos θ; near it
    // δθ̈ = λ² δθ with λ² = ((N+1)/2 + N) g / (((N+1)/3 + N) L): a pair
    // of real eigenvalues ±λ.
    for n in [1usize, 40] {
        let model =
            Model::from_toml(&vehsim::models::four_bar_chain_toml(n), Path::new(".")).unwrap();
        let x = n as f64;
        let lambda = (((x + 1.0) / 2.0 + x) * 9.81 / ((x + 1.0) / 3.0 + x)).sqrt();
        let sets =
            modes_by_methods(&model, &Method::ALL, &RunOptions::from_model(&model), Damping::Mean)
                .unwrap();
        assert!(sets.skipped.is_empty(), "{:?}", sets.skipped);
        for (method, modes) in &sets.sets {
            assert_eq!(modes.len(), 2, "N = {n} {}: {modes:?}", method.name());
            let mut ratios: Vec<f64> = modes.iter().map(|m| m.damping_ratio).collect();
            ratios.sort_by(f64::total_cmp);
            assert_eq!(ratios, [-1.0, 1.0], "N = {n} {}: one growing, one decaying", method.name());
            for mode in modes {
                let error =
                    (mode.frequency_hz * 2.0 * std::f64::consts::PI - lambda).abs() / lambda;
                assert!(error < 1e-8, "N = {n} {}: λ {:e} off", method.name(), error);
                assert_eq!(mode.shape[0].0, "c0");
            }
        }
        assert!(sets.difference.unwrap().within_tolerance());
    }
}

#[test]
fn bricard_and_andrews_modes_agree_across_the_four_methods() {
    for name in ["andrews.toml", "bricard.toml"] {
        let model = shipped(name);
        let sets =
            modes_by_methods(&model, &Method::ALL, &RunOptions::from_model(&model), Damping::Mean)
                .unwrap();
        assert_eq!(sets.sets.len(), 4, "{name}: {:?}", sets.skipped);
        let d = sets.difference.unwrap();
        assert!(d.within_tolerance(), "{name}: {d:?}");
        assert!(sets.sets.iter().all(|(_, m)| !m.is_empty() && m[0].frequency_hz > 0.0));
    }
}

#[test]
fn a_car_on_four_bar_suspensions_rests_on_its_tires_and_vibrates_alike_in_every_method() {
    // A free chassis with loops: the equilibrium's unknowns are the
    // chassis' height and pitch and each corner's arm (the chart), its
    // equations the forces on the constraint manifold.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/four-bar-car.toml");
    let model = Arc::new(vehsim::load_model(&path).unwrap());
    let eq = model.static_equilibrium(0.0, &EquilibriumOptions::default()).unwrap();
    let names: Vec<&str> = eq.unknowns.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["y_B", "theta_B", "phi_2", "phi_5"]);
    assert!(eq.residual < 1e-9, "{:e}", eq.residual);
    assert!(closure_residual(&model, &eq.q) < 1e-12);
    // The tires carry the weight.
    let weight = model.total_mass() * 9.81;
    let carried: f64 = eq.tire_forces.iter().sum();
    assert!((carried - weight).abs() < 1e-6 * weight, "{carried} N of {weight} N");
    for method in Method::ALL {
        let a = rest_accelerations(&model, method, &eq.q);
        let worst = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(worst < 1e-8, "{}: |q̈| = {worst:e} at rest", method.name());
    }
    let sets =
        modes_by_methods(&model, &Method::ALL, &RunOptions::from_model(&model), Damping::Mean)
            .unwrap();
    assert_eq!(sets.sets.len(), 4, "{:?}", sets.skipped);
    for (method, modes) in &sets.sets {
        // The forward motion rigid, four oscillating: the independent
        // coordinates' count.
        assert_eq!(modes.len(), 5, "{}", method.name());
        assert!(modes[0].rigid && modes[1..].iter().all(|m| m.frequency_hz > 1.0));
    }
    assert!(sets.difference.unwrap().within_tolerance(), "{:?}", sets.difference);
}
