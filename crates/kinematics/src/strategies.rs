//! Random kinematic trees and states, as proptest strategies (feature
//! `proptest`): random branching and depth, random joint kinds, random DH
//! placements and mass centres, planar or spatial.

use nalgebra::Vector3;
use proptest::prelude::*;
use proptest::sample::Index;
use vehsim_topology::Topology;

use crate::{Basebody, Joint, JointKind, KinematicTree, Placement, ReferenceJoint};

/// A random tree shape: the parent of each non-basebody body. With
/// probability one half a body continues the chain of the previous one, so
/// deep chains (depth 6 and more) are common, the rest branch at random.
pub fn parents(max_bodies: usize) -> impl Strategy<Value = Vec<usize>> {
    prop::collection::vec((any::<Index>(), any::<bool>()), 1..max_bodies).prop_map(|picks| {
        picks
            .iter()
            .enumerate()
            .map(|(k, (index, chain))| if *chain { k } else { index.index(k + 1) })
            .collect()
    })
}

/// A random tree shape at least `depth` links deep: a chain of `depth`
/// bodies from the basebody, then up to `max_bodies - depth - 1` more,
/// chained or branching at random as in [`parents`].
pub fn deep_parents(depth: usize, max_bodies: usize) -> impl Strategy<Value = Vec<usize>> {
    let more = max_bodies.saturating_sub(depth + 1).max(1);
    prop::collection::vec((any::<Index>(), any::<bool>()), 0..more).prop_map(move |picks| {
        let mut parents: Vec<usize> = (0..depth).collect();
        for (index, chain) in picks {
            let k = parents.len();
            parents.push(if chain { k } else { index.index(k + 1) });
        }
        parents
    })
}

/// The topology of a tree whose body `k + 1` hangs from `parents[k]`, bodies
/// named `b0` (the basebody), `b1`, ... and joints `j1`, `j2`, ...
pub fn topology_of(parents: &[usize]) -> Topology {
    let mut builder = Topology::builder().basebody("b0");
    for k in 1..=parents.len() {
        builder = builder.body(format!("b{k}"));
    }
    for (k, &p) in parents.iter().enumerate() {
        builder = builder.joint(format!("j{}", k + 1), format!("b{p}"), format!("b{}", k + 1));
    }
    builder.build().expect("parents[k] <= k always gives a tree")
}

fn kind() -> impl Strategy<Value = JointKind> {
    prop_oneof![Just(JointKind::Revolute), Just(JointKind::Translational)]
}

fn vector(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    [-scale..scale, -scale..scale, -scale..scale].prop_map(|[x, y, z]| Vector3::new(x, y, z))
}

/// A random planar tree: a planar basebody, revolute axes along Z and
/// translational axes in the X-Y plane, joint points and mass centres
/// anywhere within ±1 m (some mass centres at their body's origin).
pub fn planar_tree(max_bodies: usize) -> impl Strategy<Value = KinematicTree> {
    parents(max_bodies).prop_flat_map(|parents| {
        let n = parents.len();
        let joint = (kind(), vector(1.0), -3.2..3.2f64).prop_map(|(kind, point, angle)| {
            let axis = match kind {
                // Revolute axes along +Z or -Z.
                JointKind::Revolute => Vector3::z() * angle.signum(),
                JointKind::Translational => Vector3::new(angle.cos(), angle.sin(), 0.0),
            };
            ReferenceJoint { kind, point, axis }
        });
        let mass_centre = prop_oneof![Just(Vector3::zeros()), vector(1.0)];
        (prop::collection::vec(joint, n), prop::collection::vec(mass_centre, n)).prop_map(
            move |(joints, mass_centres)| {
                KinematicTree::from_reference_geometry(
                    topology_of(&parents),
                    Basebody::Planar,
                    &joints,
                    &mass_centres,
                )
                .expect("random planar tree")
            },
        )
    })
}

/// A random spatial tree: at least four links deep ([`deep_parents`]),
/// joint frames placed by random Khalil-Kleinfinger (tree DH) parameters,
/// mass centres within ±0.5 m, on a planar or a spatial basebody.
pub fn spatial_tree(max_bodies: usize) -> impl Strategy<Value = KinematicTree> {
    let base = prop_oneof![Just(Basebody::Planar), Just(Basebody::Spatial)];
    (deep_parents(4, max_bodies.max(5)), base).prop_flat_map(|(parents, base)| {
        let n = parents.len();
        let angle = || -3.2..3.2f64;
        let length = || -0.8..0.8f64;
        let joint = (kind(), angle(), length(), angle(), length(), angle(), length()).prop_map(
            |(kind, gamma, b, alpha, a, theta, d)| Joint {
                kind,
                placement: Placement::tree_dh(gamma, b, alpha, a, theta, d),
            },
        );
        (prop::collection::vec(joint, n), prop::collection::vec(vector(0.5), n)).prop_map(
            move |(joints, mass_centres)| {
                KinematicTree::new(topology_of(&parents), base, joints, mass_centres)
                    .expect("random spatial tree")
            },
        )
    })
}

/// Random planar or spatial trees, half of each.
pub fn tree(max_bodies: usize) -> impl Strategy<Value = KinematicTree> {
    prop_oneof![planar_tree(max_bodies), spatial_tree(max_bodies)]
}

/// Random generalized positions and velocities for `tree`: joint variables
/// and rates within ±1, basebody anywhere within ±2 m with any orientation.
pub fn state(tree: &KinematicTree) -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> + use<> {
    let base = tree.basebody();
    let joints = tree.len() - 1;
    let base_q = prop::collection::vec(-2.0..2.0f64, base.nq()).prop_map(move |mut q| {
        if base == Basebody::Spatial {
            // A unit quaternion from four random numbers (never all near zero).
            let norm = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-3);
            q[3..7].iter_mut().for_each(|x| *x /= norm);
            if norm <= 1e-3 {
                q[3..7].copy_from_slice(&[1.0, 0.0, 0.0, 0.0]);
            }
        }
        q
    });
    let q = (base_q, prop::collection::vec(-1.0..1.0f64, joints)).prop_map(|(mut b, j)| {
        b.extend(j);
        b
    });
    (q, prop::collection::vec(-1.0..1.0f64, tree.nv()))
}

/// A random tree together with a random state of it.
pub fn tree_and_state(
    max_bodies: usize,
) -> impl Strategy<Value = (KinematicTree, Vec<f64>, Vec<f64>)> {
    tree(max_bodies).prop_flat_map(|t| {
        let s = state(&t);
        (Just(t), s).prop_map(|(t, (q, v))| (t, q, v))
    })
}

/// Passes when `|a - b| <= tol (1 + max|b|)` in the max norm; otherwise
/// fails the property with the deviation and both vectors.
///
/// # Errors
/// The failed property.
pub fn close(a: &[f64], b: &[f64], tol: f64) -> Result<(), TestCaseError> {
    let scale = 1.0 + b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let err = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    prop_assert!(
        err <= tol * scale,
        "deviation {err:e} > {tol:e} x {scale:e}\n  a = {a:?}\n  b = {b:?}"
    );
    Ok(())
}
