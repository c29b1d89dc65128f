//! The loop closures' derivatives on random trees with random cuts
//! (coincident points and distances between random bodies or the ground,
//! planar and spatial; revolute and universal cuts with random axes in
//! spatial trees): `G v` is the rate of `Φ(q(t))` and `b` the rate of
//! `G(q(t)) v` along the motion with constant `v`, by central differences.

use nalgebra::{DMatrix, DVector, Vector3};
use proptest::prelude::*;
use vehsim_kinematics::strategies::{close, tree_and_state};
use vehsim_kinematics::{
    Attachment, BodyAcceleration, Closure, CutConstraint, CutKind, KinematicTree,
};

fn attachment(tree: &KinematicTree, pick: usize, point: [f64; 3]) -> Attachment {
    // One pick in (bodies + 1) is the ground.
    let body = (pick % (tree.len() + 1)).checked_sub(1);
    Attachment { body, point: Vector3::from(point) }
}

/// A random cut: two picks of body (or ground), two points, a kind (0 a
/// coincidence, 1 a distance, 2 a revolute, 3 a universal joint; the last
/// two a coincidence in a planar tree), a length and two axes.
type Pick = (usize, usize, [f64; 3], [f64; 3], usize, f64, [[f64; 3]; 2]);

fn closure(tree: &KinematicTree, picks: &[Pick]) -> Closure {
    let cuts = picks
        .iter()
        .map(|&(a, b, pa, pb, kind, length, [axis_a, axis_b])| {
            let (axis_a, axis_b) = (Vector3::from(axis_a), Vector3::from(axis_b));
            let kind = match kind {
                1 => CutKind::Distance { length },
                2 if !tree.is_planar() => CutKind::revolute(&axis_a, &axis_b),
                3 if !tree.is_planar() => CutKind::Universal { axis_a, axis_b },
                _ => CutKind::Coincident,
            };
            CutConstraint { kind, a: attachment(tree, a, pa), b: attachment(tree, b, pb) }
        })
        .collect();
    Closure::new(tree, cuts, picks.len().is_multiple_of(2), tree.is_planar())
}

fn residual(tree: &KinematicTree, closure: &Closure, q: &[f64]) -> DVector<f64> {
    let mut s = tree.new_state();
    tree.update_positions(&mut s, q);
    let mut out = DVector::zeros(closure.rows());
    closure.residual(tree, &s, out.as_mut_slice());
    out
}

fn jacobian(tree: &KinematicTree, closure: &Closure, q: &[f64]) -> DMatrix<f64> {
    let mut s = tree.new_state();
    tree.update_positions(&mut s, q);
    let mut g = DMatrix::zeros(closure.rows(), tree.nv());
    closure.jacobian(tree, &s, &mut g);
    g
}

/// `q` moved for `t` with the velocities `v` held.
fn moved(tree: &KinematicTree, q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    let mut out = vec![0.0; q.len()];
    tree.integrate_configuration(q, v, t, &mut out);
    out
}

fn cut() -> impl Strategy<Value = Pick> {
    let point = || prop::array::uniform3(-1.0..1.0f64);
    // Axes away from zero, so that a revolute cut's normals are defined.
    let axis = || prop::array::uniform3(0.2..1.0f64);
    (0..64usize, 0..64usize, point(), point(), 0..4usize, 0.5..2.0f64, [axis(), axis()])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn the_jacobian_and_velocity_product_are_the_rates_of_the_residual(
        (tree, q, v) in tree_and_state(10),
        picks in prop::collection::vec(cut(), 1..4),
    ) {
        let closure = closure(&tree, &picks);
        let h = 1e-6;
        let g = jacobian(&tree, &closure, &q);
        let rate = (residual(&tree, &closure, &moved(&tree, &q, &v, h))
            - residual(&tree, &closure, &moved(&tree, &q, &v, -h)))
            / (2.0 * h);
        let gv = &g * DVector::from_column_slice(&v);
        // The held basebody's rows are first-order in its rotation: exact
        // only where it is held (at rest at the origin); the cuts' rows
        // are exact everywhere.
        let held = closure.held_rows();
        close(&gv.as_slice()[held..], &rate.as_slice()[held..], 1e-6)?;

        let vv = DVector::from_column_slice(&v);
        let g_rate = (jacobian(&tree, &closure, &moved(&tree, &q, &v, h)) * &vv
            - jacobian(&tree, &closure, &moved(&tree, &q, &v, -h)) * &vv)
            / (2.0 * h);
        let mut s = tree.new_state();
        tree.update(&mut s, &q, &v);
        let mut scratch = vec![BodyAcceleration::zero(); tree.len()];
        let mut b = vec![0.0; closure.rows()];
        closure.velocity_product(&tree, &s, &mut scratch, &mut b);
        close(&b[held..], &g_rate.as_slice()[held..], 1e-6)?;
    }
}
