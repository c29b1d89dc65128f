use approx::assert_relative_eq;
use nalgebra::{DMatrix, Matrix4, Vector3};
use vehsim_topology::Topology;

use crate::*;

fn paper_tree() -> KinematicTree {
    let topology = Topology::builder()
        .basebody("chassis")
        .body("front")
        .body("rear")
        .joint("front_strut", "chassis", "front")
        .joint("rear_strut", "chassis", "rear")
        .build()
        .unwrap();
    let strut = |x: f64| ReferenceJoint {
        kind: JointKind::Translational,
        point: Vector3::new(x, -0.2, 0.0),
        axis: Vector3::new(0.0, -1.0, 0.0),
    };
    KinematicTree::from_reference_geometry(
        topology,
        Basebody::Planar,
        &[strut(1.2), strut(-1.6)],
        &[Vector3::new(1.2, -0.2, 0.0), Vector3::new(-1.6, -0.2, 0.0)],
    )
    .unwrap()
}

/// The paper's Eq. (12), written out for the vehicle: wheel `i` at
/// `r_i = r_B + A(θ)(s_i + u d_i)`.
#[test]
fn paper_vehicle_t_is_eq_12() {
    let tree = paper_tree();
    assert!(tree.is_planar());
    assert_eq!((tree.nq(), tree.nv()), (5, 5));
    let (theta, d2, d3) = (0.03, 0.47, 0.52);
    let q = [0.5, 1.24, theta, d2, d3];
    let mut s = tree.new_state();
    tree.update_positions(&mut s, &q);
    let mut t = DMatrix::zeros(9, 5);
    tree.velocity_transform(&s, CartesianLayout::Planar, &mut t);

    let a = rot_z(theta).fixed_view::<2, 2>(0, 0).into_owned();
    let u = a * nalgebra::Vector2::new(0.0, -1.0);
    let mut expected = DMatrix::zeros(9, 5);
    for k in 0..3 {
        expected[(k, k)] = 1.0;
    }
    for (block, (sx, d)) in [(1usize, (1.2, d2)), (2, (-1.6, d3))] {
        let r = a * nalgebra::Vector2::new(sx, -0.2 - d); // r_{B i} in global components
        let row = 3 * block;
        expected[(row, 0)] = 1.0;
        expected[(row + 1, 1)] = 1.0;
        expected[(row, 2)] = -r.y; // -r̃ column: e_z × r
        expected[(row + 1, 2)] = r.x;
        expected[(row + 2, 2)] = 1.0;
        expected[(row, 2 + block)] = u.x;
        expected[(row + 1, 2 + block)] = u.y;
    }
    assert_relative_eq!(t, expected, epsilon = 1e-14);
    // The wheel does not rotate relative to the chassis: θ_i = θ_B.
    assert_relative_eq!(
        s.body(1).rotation * tree.reference_frames()[1].rotation.transpose(),
        rot_z(theta),
        epsilon = 1e-14
    );
    assert_relative_eq!(
        s.body(1).mass_centre(),
        Vector3::new(0.5, 1.24, 0.0) + rot_z(theta) * Vector3::new(1.2, -0.2 - d2, 0.0),
        epsilon = 1e-14
    );
}

fn homogeneous(p: &Placement) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&p.rotation);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&p.origin);
    m
}

fn trans(x: f64, y: f64, z: f64) -> Matrix4<f64> {
    Matrix4::new_translation(&Vector3::new(x, y, z))
}

fn rot(r: nalgebra::Matrix3<f64>) -> Matrix4<f64> {
    homogeneous(&Placement { rotation: r, origin: Vector3::zeros() })
}

/// Craig's modified DH transform `RotX(α) TransX(a) RotZ(θ) TransZ(d)`, and
/// the Khalil-Kleinfinger prefix `RotZ(γ) TransZ(b)`.
#[test]
fn dh_placements_are_the_textbook_products() {
    let (gamma, b, alpha, a, theta, d) = (0.3, -0.2, 1.1, 0.7, -0.4, 0.25);
    let craig = rot(rot_x(alpha)) * trans(a, 0.0, 0.0) * rot(rot_z(theta)) * trans(0.0, 0.0, d);
    assert_relative_eq!(homogeneous(&Placement::dh(a, alpha, d, theta)), craig, epsilon = 1e-14);
    let kk = rot(rot_z(gamma)) * trans(0.0, 0.0, b) * craig;
    assert_relative_eq!(
        homogeneous(&Placement::tree_dh(gamma, b, alpha, a, theta, d)),
        kk,
        epsilon = 1e-14
    );
    let p = Placement::tree_dh(gamma, b, alpha, a, theta, d);
    assert_relative_eq!(homogeneous(&p.then(&p.inverse())), Matrix4::identity(), epsilon = 1e-14);
}

/// A joint's motion is `RotZ(φ)` or `TransZ(d)` after its placement.
#[test]
fn joint_motion_is_about_and_along_z() {
    let p = Placement::dh(0.5, 0.3, 0.0, 0.0);
    let r = Joint::revolute(p).motion(0.8);
    assert_relative_eq!(homogeneous(&r), homogeneous(&p) * rot(rot_z(0.8)), epsilon = 1e-14);
    let t = Joint::translational(p).motion(0.8);
    assert_relative_eq!(homogeneous(&t), homogeneous(&p) * trans(0.0, 0.0, 0.8), epsilon = 1e-14);
}

#[test]
fn point_axis_frames_are_orthonormal_with_z_on_the_axis() {
    for axis in
        [Vector3::z(), Vector3::x(), Vector3::new(0.0, -1.0, 0.0), Vector3::new(1.0, 2.0, -3.0)]
    {
        let p = Placement::from_point_axis(Vector3::new(1.0, 2.0, 3.0), axis).unwrap();
        assert_relative_eq!(
            p.rotation.transpose() * p.rotation,
            nalgebra::Matrix3::identity(),
            epsilon = 1e-14
        );
        assert_relative_eq!(p.rotation.determinant(), 1.0, epsilon = 1e-14);
        assert_relative_eq!(p.z_axis(), axis.normalize(), epsilon = 1e-14);
    }
    // A planar revolute joint frame is aligned with its parent.
    let p = Placement::from_point_axis(Vector3::zeros(), Vector3::z()).unwrap();
    assert_relative_eq!(p.rotation, nalgebra::Matrix3::identity());
    assert!(Placement::from_point_axis(Vector3::zeros(), Vector3::zeros()).is_none());
}

/// A planar double pendulum on a fixed-orientation basebody, by hand.
#[test]
fn revolute_chain_positions_and_velocities() {
    let topology = Topology::builder()
        .basebody("b")
        .body("l1")
        .body("l2")
        .joint("j1", "b", "l1")
        .joint("j2", "l1", "l2")
        .build()
        .unwrap();
    let pin = |x: f64| ReferenceJoint {
        kind: JointKind::Revolute,
        point: Vector3::new(x, 0.0, 0.0),
        axis: Vector3::z(),
    };
    let tree = KinematicTree::from_reference_geometry(
        topology,
        Basebody::Planar,
        &[pin(0.0), pin(1.0)],
        &[Vector3::new(0.5, 0.0, 0.0), Vector3::new(2.0, 0.0, 0.0)],
    )
    .unwrap();
    let (p1, p2, w1, w2) = (0.4, -0.9, 0.7, 1.3);
    let mut s = tree.new_state();
    tree.update(&mut s, &[0.0, 0.0, 0.0, p1, p2], &[0.0, 0.0, 0.0, w1, w2]);
    let e = |a: f64| Vector3::new(a.cos(), a.sin(), 0.0);
    let n = |a: f64| Vector3::new(-a.sin(), a.cos(), 0.0);
    assert_relative_eq!(s.body(2).origin, e(p1), epsilon = 1e-14);
    assert_relative_eq!(s.body(2).mass_centre(), e(p1) + e(p1 + p2), epsilon = 1e-14);
    assert_relative_eq!(
        s.body(2).mass_centre_velocity(),
        n(p1) * w1 + n(p1 + p2) * (w1 + w2),
        epsilon = 1e-14
    );
    assert_relative_eq!(s.body(2).angular_velocity, Vector3::z() * (w1 + w2), epsilon = 1e-14);
}

#[test]
fn errors_name_the_joint() {
    let topology =
        Topology::builder().basebody("b").body("c").joint("hinge", "b", "c").build().unwrap();
    let bad = ReferenceJoint {
        kind: JointKind::Revolute,
        point: Vector3::zeros(),
        axis: Vector3::zeros(),
    };
    let e = KinematicTree::from_reference_geometry(
        topology.clone(),
        Basebody::Planar,
        &[bad],
        &[Vector3::zeros()],
    )
    .unwrap_err();
    assert_eq!(e, KinematicsError::ZeroAxis { joint: "hinge".into() });
    let nan = ReferenceJoint { point: Vector3::new(f64::NAN, 0.0, 0.0), axis: Vector3::z(), ..bad };
    let e = KinematicTree::from_reference_geometry(
        topology.clone(),
        Basebody::Planar,
        &[nan],
        &[Vector3::zeros()],
    )
    .unwrap_err();
    assert!(e.to_string().contains("joint 'hinge' point"), "{e}");
    let e = KinematicTree::new(topology, Basebody::Planar, vec![], vec![]).unwrap_err();
    assert_eq!(e, KinematicsError::WrongCount { what: "joints", expected: 1, got: 0 });
}
