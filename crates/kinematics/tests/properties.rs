//! The design card's property tests on random trees (random branching and
//! depth, both joint kinds, random DH placements, planar and spatial):
//! `T q̇` equals the outward velocity recursion, `Ṫ q̇` is the time
//! derivative of `T(q(t)) q̇`, and the acceleration recursion equals
//! `T q̈ + Ṫ q̇`.

use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use vehsim_kinematics::strategies::{close, state, tree_and_state};
use vehsim_kinematics::{BodyAcceleration, CartesianLayout, KinematicTree};

/// Largest bodies count of the random trees (depth reaches 6 and more).
const MAX_BODIES: usize = 12;

fn layouts(tree: &KinematicTree) -> Vec<CartesianLayout> {
    if tree.is_planar() {
        vec![CartesianLayout::Planar, CartesianLayout::Spatial]
    } else {
        vec![CartesianLayout::Spatial]
    }
}

fn transform(tree: &KinematicTree, q: &[f64], layout: CartesianLayout) -> DMatrix<f64> {
    let mut s = tree.new_state();
    tree.update_positions(&mut s, q);
    let mut t = DMatrix::zeros(tree.cartesian_len(layout), tree.nv());
    tree.velocity_transform(&s, layout, &mut t);
    t
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Eq. (10) against Eqs. (28)-(29): `Q̇ = T q̇`.
    #[test]
    fn t_times_rates_equals_outward_velocities((tree, q, v) in tree_and_state(MAX_BODIES)) {
        let mut s = tree.new_state();
        tree.update(&mut s, &q, &v);
        for layout in layouts(&tree) {
            let t = transform(&tree, &q, layout);
            let tv = &t * DVector::from_column_slice(&v);
            let mut recursive = vec![0.0; tree.cartesian_len(layout)];
            tree.cartesian_velocities(&s, layout, &mut recursive);
            close(tv.as_slice(), &recursive, 1e-10)?;
        }
    }

    /// Eq. (11): `Ṫ q̇ = d/dt [T(q(t)) q̇]` at constant `q̇` (so `q̈ = 0`),
    /// by a central difference.
    #[test]
    fn t_dot_q_dot_is_the_time_derivative((tree, q, v) in tree_and_state(MAX_BODIES)) {
        let mut s = tree.new_state();
        tree.update(&mut s, &q, &v);
        let h = 1e-5;
        let (mut qp, mut qm) = (vec![0.0; tree.nq()], vec![0.0; tree.nq()]);
        tree.integrate_configuration(&q, &v, h, &mut qp);
        tree.integrate_configuration(&q, &v, -h, &mut qm);
        let vv = DVector::from_column_slice(&v);
        for layout in layouts(&tree) {
            let fd = (transform(&tree, &qp, layout) * &vv - transform(&tree, &qm, layout) * &vv) / (2.0 * h);
            let mut scratch = vec![BodyAcceleration::zero(); tree.len()];
            let mut tdqd = vec![0.0; tree.cartesian_len(layout)];
            tree.velocity_product_acceleration(&s, layout, &mut scratch, &mut tdqd);
            close(&tdqd, fd.as_slice(), 1e-6)?;
        }
    }

    /// Eq. (30) against Eq. (11): `Q̈ = T q̈ + Ṫ q̇`.
    #[test]
    fn outward_accelerations_equal_t_qdd_plus_t_dot_q_dot(
        (tree, q, v) in tree_and_state(MAX_BODIES),
        seed in prop::collection::vec(-1.0..1.0f64, 64),
    ) {
        let vdot: Vec<f64> = (0..tree.nv()).map(|k| seed[k % seed.len()] * (1.0 + k as f64).sqrt()).collect();
        let mut s = tree.new_state();
        tree.update(&mut s, &q, &v);
        let mut acc = vec![BodyAcceleration::zero(); tree.len()];
        tree.accelerations(&s, &vdot, &mut acc);
        for layout in layouts(&tree) {
            let mut recursive = vec![0.0; tree.cartesian_len(layout)];
            tree.write_mass_centre_accelerations(&s, layout, &acc, &mut recursive);
            let mut scratch = vec![BodyAcceleration::zero(); tree.len()];
            let mut tdqd = vec![0.0; tree.cartesian_len(layout)];
            tree.velocity_product_acceleration(&s, layout, &mut scratch, &mut tdqd);
            let expected = transform(&tree, &q, layout) * DVector::from_column_slice(&vdot)
                + DVector::from_column_slice(&tdqd);
            close(&recursive, expected.as_slice(), 1e-10)?;
        }
    }

    /// The random trees reach the depth the tests promise to cover.
    #[test]
    fn random_states_have_the_right_sizes((tree, q, v) in tree_and_state(MAX_BODIES)) {
        prop_assert_eq!(q.len(), tree.nq());
        prop_assert_eq!(v.len(), tree.nv());
        let _ = state(&tree);
    }
}

/// The strategies produce chains of depth 6 or more (checked over a fixed
/// sample, so the coverage claim above does not depend on luck).
#[test]
fn random_trees_reach_depth_six() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let strategy = vehsim_kinematics::strategies::tree(MAX_BODIES);
    let deepest = (0..200)
        .map(|_| {
            let tree = strategy.new_tree(&mut runner).unwrap().current();
            (0..tree.len()).map(|i| tree.topology().depth(i)).max().unwrap()
        })
        .max()
        .unwrap();
    assert!(deepest >= 6, "deepest random tree has depth {deepest}");
}

proptest! {
    /// `q̇` from [`KinematicTree::configuration_rate`] is the time derivative
    /// of the configuration advanced at constant velocity.
    #[test]
    fn configuration_rate_is_the_derivative_of_integration((tree, q, v) in tree_and_state(MAX_BODIES)) {
        let h = 1e-6;
        let (mut qp, mut qm, mut rate) = (vec![0.0; tree.nq()], vec![0.0; tree.nq()], vec![0.0; tree.nq()]);
        tree.integrate_configuration(&q, &v, h, &mut qp);
        tree.integrate_configuration(&q, &v, -h, &mut qm);
        tree.configuration_rate(&q, &v, &mut rate);
        let fd: Vec<f64> = qp.iter().zip(&qm).map(|(a, b)| (a - b) / (2.0 * h)).collect();
        close(&rate, &fd, 1e-7)?;
    }
}

proptest! {
    /// The planar special case computes what the 3-D recursions compute:
    /// `T`, the Cartesian velocities, `Ṫ q̇` and the mass centres.
    #[test]
    fn planar_recursions_equal_the_3d_ones(
        (tree, q, v) in vehsim_kinematics::strategies::planar_tree(MAX_BODIES)
            .prop_flat_map(|t| { let s = state(&t); (Just(t), s).prop_map(|(t, (q, v))| (t, q, v)) })
    ) {
        use vehsim_kinematics::planar::{PlanarBody, PlanarTree};
        let planar = PlanarTree::new(&tree).expect("planar");
        let mut ps = vec![PlanarBody::default(); tree.len()];
        planar.update(&mut ps, &q, &v);
        let mut s = tree.new_state();
        tree.update(&mut s, &q, &v);
        let layout = CartesianLayout::Planar;
        let t3 = transform(&tree, &q, layout);
        let mut t2 = DMatrix::zeros(tree.cartesian_len(layout), tree.nv());
        planar.velocity_transform(&ps, &mut t2);
        close(t2.as_slice(), t3.as_slice(), 1e-12)?;
        let mut qdot = vec![0.0; tree.cartesian_len(layout)];
        tree.cartesian_velocities(&s, layout, &mut qdot);
        let planar_qdot: Vec<f64> = ps.iter().flat_map(|b| { let v = b.mass_centre_velocity(); [v.x, v.y, b.omega] }).collect();
        close(&planar_qdot, &qdot, 1e-12)?;
        let mut scratch = vec![BodyAcceleration::zero(); tree.len()];
        let mut tdqd = vec![0.0; tree.cartesian_len(layout)];
        tree.velocity_product_acceleration(&s, layout, &mut scratch, &mut tdqd);
        let mut pa = vec![nalgebra::Vector3::zeros(); tree.len()];
        planar.velocity_product_accelerations(&ps, &mut pa);
        let planar_tdqd: Vec<f64> = pa.iter().flat_map(|a| [a.x, a.y, a.z]).collect();
        close(&planar_tdqd, &tdqd, 1e-12)?;
        for (i, b) in ps.iter().enumerate() {
            let c = s.body(i).mass_centre();
            close(&[b.mass_centre().x, b.mass_centre().y], &[c.x, c.y], 1e-12)?;
        }
    }
}
