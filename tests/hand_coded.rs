//! The hand-coded reference of the benchmarks computes what the recursive
//! formula computes, on and off the bump.

#[test]
fn hand_coded_reference_equals_the_recursive_formula() {
    let model = vehsim::paper_vehicle();
    let (eq, v) = vehsim::initial_state(&model).unwrap();
    let mut rec = vehsim::recursive::Recursive::new(model);
    for (dx_b, dy, dtheta, rate) in [
        (0.0, 0.01, 0.0, 0.0),
        (3.1, -0.02, 0.01, 0.3),
        (3.6, 0.05, -0.02, -0.5),
        (4.2, -0.03, 0.03, 1.0),
    ] {
        let mut x = vehsim_suite::hand_coded::state(&eq.q, &v);
        x[0] += dx_b;
        x[1] += dy;
        x[2] += dtheta;
        x[6] = rate;
        x[8] = -rate;
        let mut dx = [0.0; 10];
        vehsim_suite::hand_coded::derivative(&x, &mut dx);
        let mut qdd = [0.0; 5];
        rec.forward_dynamics(&x[..5], &x[5..], &mut qdd).unwrap();
        for k in 0..5 {
            assert!(
                (dx[5 + k] - qdd[k]).abs() <= 1e-9 * (1.0 + qdd[k].abs()),
                "x_B + {dx_b}: {:?} vs {qdd:?}",
                &dx[5..]
            );
            assert_eq!(dx[k], x[5 + k]);
        }
    }
}

/// The benchmark's hand-coded run integrates what `vehsim::simulate` does:
/// its final state is the recursive run's last row.
#[test]
fn hand_coded_run_ends_where_the_recursive_run_ends() {
    let model = std::sync::Arc::new(vehsim::paper_vehicle());
    let options = vehsim::RunOptions::from_model(&model);
    let (eq, v) = vehsim::initial_state(&model).unwrap();
    let x = vehsim_suite::hand_coded::run(&eq.q, &v, options.steps(), options.step);
    let run = vehsim::simulate(&model, vehsim::Method::Recursive, &options).unwrap();
    let last = run.row(run.len() - 1);
    assert_eq!(last[0], options.steps() as f64 * options.step);
    for k in 0..10 {
        assert!((x[k] - last[1 + k]).abs() <= 1e-8 * (1.0 + x[k].abs()), "{k}: {x:?} vs {last:?}");
    }
}
