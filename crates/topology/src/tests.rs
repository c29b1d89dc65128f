use super::*;
use proptest::prelude::*;

fn paper() -> TopologyBuilder {
    Topology::builder()
        .basebody("chassis")
        .body("front_wheel")
        .body("rear_wheel")
        .joint("front_strut", "chassis", "front_wheel")
        .joint("rear_strut", "chassis", "rear_wheel")
}

#[test]
fn paper_vehicle_path_matrix_is_eq_8() {
    let t = paper().build().unwrap();
    assert_eq!(t.path_matrix().to_rows(), vec![vec![1, 0, 0], vec![1, 1, 0], vec![1, 0, 1]]);
    assert_eq!(t.body_name(0), "chassis");
    assert_eq!(t.joint_name(1), Some("front_strut"));
    assert_eq!(t.joint_name(0), None);
    assert_eq!(t.trees(), &[vec![1], vec![2]]);
    assert_eq!(t.children(0), &[1, 2]);
    assert_eq!(t.depth(2), 1);
    assert_eq!(t.joint_index("rear_strut"), Some(2));
}

#[test]
fn declared_order_is_kept_when_it_is_parents_first() {
    let t = Topology::builder()
        .basebody("b")
        .body("arm1")
        .body("arm2")
        .body("hub1")
        .body("hub2")
        .joint("j1", "b", "arm1")
        .joint("j2", "b", "arm2")
        .joint("j3", "arm1", "hub1")
        .joint("j4", "arm2", "hub2")
        .build()
        .unwrap();
    let names: Vec<_> = (0..t.len()).map(|i| t.body_name(i)).collect();
    assert_eq!(names, ["b", "arm1", "arm2", "hub1", "hub2"]);
    assert_eq!(t.trees(), &[vec![1, 3], vec![2, 4]]);
    assert_eq!(t.parent(3), Some(1));
    assert_eq!(t.path_to_basebody(4).collect::<Vec<_>>(), vec![4, 2, 0]);
}

#[test]
fn children_declared_before_parents_are_reordered() {
    let t = Topology::builder()
        .body("hub")
        .body("arm")
        .basebody("b")
        .joint("j_hub", "arm", "hub")
        .joint("j_arm", "b", "arm")
        .build()
        .unwrap();
    let names: Vec<_> = (0..t.len()).map(|i| t.body_name(i)).collect();
    assert_eq!(names, ["b", "arm", "hub"]);
    assert_eq!(t.declared_body_index(0), 2);
    assert_eq!(t.joint_name(2), Some("j_hub"));
    assert_eq!(t.declared_joint_index(2), Some(0));
}

#[test]
fn unknown_body_names_joint_and_body() {
    let e = paper().joint("j", "chassis", "ghost").build().unwrap_err();
    assert_eq!(e, TopologyError::UnknownBody { joint: "j".into(), body: "ghost".into() });
    assert_eq!(e.to_string(), "joint 'j' refers to unknown body 'ghost'");
}

#[test]
fn two_parents_is_a_loop() {
    let e = paper().joint("extra", "rear_wheel", "front_wheel").build().unwrap_err();
    assert_eq!(
        e,
        TopologyError::TwoParents {
            body: "front_wheel".into(),
            first: "front_strut".into(),
            second: "extra".into()
        }
    );
    assert!(e.to_string().contains("a loop is closed by a [[constraints]] cut"));
}

#[test]
fn disconnected_body_is_named() {
    let e = paper().body("spare").build().unwrap_err();
    assert_eq!(e, TopologyError::Disconnected { body: "spare".into(), basebody: "chassis".into() });
}

#[test]
fn loop_away_from_the_basebody_is_named() {
    let e = paper()
        .body("a")
        .body("b")
        .joint("ab", "a", "b")
        .joint("ba", "b", "a")
        .build()
        .unwrap_err();
    assert_eq!(e, TopologyError::Loop(vec!["a".into(), "b".into()]));
}

#[test]
fn no_and_several_basebodies() {
    let e = Topology::builder().body("a").build().unwrap_err();
    assert_eq!(e, TopologyError::NoBasebody);
    let e = paper().basebody("trailer").build().unwrap_err();
    assert_eq!(e, TopologyError::SeveralBasebodies(vec!["chassis".into(), "trailer".into()]));
    assert!(e.to_string().contains("chassis, trailer"));
}

#[test]
fn duplicate_names() {
    let e = paper().body("front_wheel").build().unwrap_err();
    assert_eq!(e, TopologyError::DuplicateBody("front_wheel".into()));
    let e = paper().body("x").joint("rear_strut", "chassis", "x").build().unwrap_err();
    assert_eq!(e, TopologyError::DuplicateJoint("rear_strut".into()));
}

#[test]
fn basebody_as_child_and_self_joint() {
    let e = paper().joint("j", "front_wheel", "chassis").build().unwrap_err();
    assert_eq!(e, TopologyError::BasebodyHasParent { body: "chassis".into(), joint: "j".into() });
    let e = paper().body("x").joint("j", "x", "x").build().unwrap_err();
    assert_eq!(e, TopologyError::SelfJoint { joint: "j".into(), body: "x".into() });
}

/// A random tree: `parents[k]` picks the parent of body `k + 1` among bodies `0..=k`,
/// then the declaration order is shuffled.
fn random_tree() -> impl Strategy<Value = (Vec<usize>, Vec<usize>)> {
    (1usize..24).prop_flat_map(|n| {
        let parents = (0..n).map(|k| 0..=k).collect::<Vec<_>>();
        (parents, Just((0..=n).collect::<Vec<_>>()).prop_shuffle())
    })
}

proptest! {
    #[test]
    fn any_tree_is_numbered_parents_first((parents, perm) in random_tree()) {
        let n = parents.len() + 1;
        let name = |k: usize| format!("body{k}");
        let mut b = Topology::builder();
        for &k in &perm {
            b = if k == 0 { b.basebody(name(0)) } else { b.body(name(k)) };
        }
        for (k, &p) in parents.iter().enumerate() {
            b = b.joint(format!("joint{}", k + 1), name(p), name(k + 1));
        }
        let t = b.build().unwrap();
        prop_assert_eq!(t.len(), n);
        prop_assert_eq!(t.body_name(0), "body0");
        let pi = t.path_matrix();
        for i in 1..n {
            let p = t.parent(i).unwrap();
            prop_assert!(p < i);
            // Parent in the declaration matches.
            let k: usize = t.body_name(i)[4..].parse().unwrap();
            let pk: usize = t.body_name(p)[4..].parse().unwrap();
            prop_assert_eq!(parents[k - 1], pk);
            prop_assert_eq!(t.depth(i), t.depth(p) + 1);
            // A row of π is the parent's row plus the diagonal entry.
            for j in 0..n {
                prop_assert_eq!(pi.get(i, j), pi.get(p, j) || i == j);
                prop_assert_eq!(pi.get(i, j), t.on_path(i, j));
            }
        }
        let in_trees: usize = t.trees().iter().map(Vec::len).sum();
        prop_assert_eq!(in_trees, n - 1);
    }
}
