//! `RowForces` places a planar model's bodies by the planar recursions:
//! the forces it gives are those of the general 3-D kinematics, on any
//! tree, at any state.

use proptest::prelude::*;
use vehsim_analysis::RowForces;
use vehsim_model::strategies::{planar_model, with_state};
use vehsim_model::{AppliedForces, Model};

/// The forces at `(q, v)` by the general kinematic state.
fn general(model: &Model, q: &[f64], v: &[f64]) -> AppliedForces {
    let tree = model.tree();
    let mut state = tree.new_state();
    tree.update(&mut state, q, v);
    let (nqb, nvb) = (tree.basebody().nq(), tree.basebody().nv());
    let mut out = model.new_applied_forces();
    model.applied_forces(&state, &q[nqb..], &v[nvb..], &mut out);
    out
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn planar_rows_give_the_forces_of_the_general_kinematics((model, q, v) in with_state(planar_model(6))) {
        let expected = general(&model, &q, &v);
        // A row: t, the positions, the velocities, the accelerations.
        let mut row = vec![0.25];
        row.extend(&q);
        row.extend(&v);
        row.extend(vec![0.0; v.len()]);
        let mut forces = RowForces::new(&model);
        let got = forces.at(&row);
        for (a, b) in got.bodies.iter().zip(&expected.bodies) {
            for k in 0..3 {
                prop_assert!(close(a.force[k], b.force[k]), "force {} against {}", a.force, b.force);
                prop_assert!(close(a.moment[k], b.moment[k]), "moment {} against {}", a.moment, b.moment);
            }
        }
        for (a, b) in got.joints.iter().zip(&expected.joints) {
            prop_assert!(close(*a, *b), "joint force {a} against {b}");
        }
        prop_assert_eq!(got.tires.len(), model.tires().len());
        for (a, b) in got.tires.iter().zip(&expected.tires) {
            prop_assert!(close(*a, *b), "tire force {a} against {b}");
        }
        prop_assert_eq!(forces.q(), &q[..]);
    }
}
