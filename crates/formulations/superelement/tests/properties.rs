//! The superelement formulation against the recursive formula on random
//! vehicles built from the catalogue (random number of struts and trailing
//! arms, random geometry, masses and force elements), and its refusal of
//! what the catalogue does not cover.

use proptest::prelude::*;
use vehsim_model::strategies::{
    close, model_and_state, spatial_suspension_vehicle, suspension_model, with_state,
};
use vehsim_recursive::Recursive;
use vehsim_superelement::{Superelement, SuperelementError};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Closed-form superelement `q̈` equals the recursive formula's.
    #[test]
    fn superelement_accelerations_are_the_recursive_ones((model, q, v) in with_state(suspension_model(10))) {
        let n = model.dof();
        let (mut se, mut rec) = (vec![0.0; n], vec![0.0; n]);
        Superelement::new(model.clone()).unwrap().forward_dynamics(&q, &v, &mut se).unwrap();
        Recursive::new(model).forward_dynamics(&q, &v, &mut rec).unwrap();
        close(&se, &rec, 1e-9)?;
    }

    /// In 3-D: struts and trailing arms on random axes, inertia tensors,
    /// tires on two tracks.
    #[test]
    fn spatial_superelement_accelerations_are_the_recursive_ones((model, q, v) in with_state(spatial_suspension_vehicle(10))) {
        let n = model.dof();
        let (mut se, mut rec) = (vec![0.0; n], vec![0.0; n]);
        Superelement::new(model.clone()).unwrap().forward_dynamics(&q, &v, &mut se).unwrap();
        Recursive::new(model).forward_dynamics(&q, &v, &mut rec).unwrap();
        close(&se, &rec, 1e-9)?;
    }

    /// Any body that is not one body on one joint at the chassis is refused,
    /// by name.
    #[test]
    fn deeper_trees_are_refused_by_name((model, _q, _v) in model_and_state(8)) {
        let topology = model.topology();
        let deep = (1..topology.len()).find(|&i| topology.parent(i) != Some(0) || !topology.children(i).is_empty());
        match (Superelement::new(model.clone()), deep) {
            (Ok(_), None) => {}
            (Err(SuperelementError::NotCovered { body, .. }), Some(_)) => {
                let i = topology.body_index(&body).unwrap();
                prop_assert!(topology.parent(i) != Some(0) || !topology.children(i).is_empty());
            }
            (other, deep) => prop_assert!(false, "{other:?} for a tree whose first deep body is {deep:?}"),
        }
    }
}

#[test]
fn the_message_names_the_body_and_what_is_not_covered() {
    let text = r#"
        name = "chain"
        [[bodies]]
        name = "chassis"
        basebody = true
        mass = 1000.0
        inertia = 1000.0
        [[bodies]]
        name = "arm"
        mass = 20.0
        inertia = 1.0
        [[bodies]]
        name = "hub"
        mass = 20.0
        inertia = 1.0
        [[joints]]
        name = "pivot"
        kind = "revolute"
        parent = "chassis"
        child = "arm"
        point = [1.0, -0.3]
        [[joints]]
        name = "slider"
        kind = "translational"
        parent = "arm"
        child = "hub"
        point = [0.6, -0.3]
        axis = [0.0, -1.0]
        [run]
        speed = 0.0
        step = 0.001
        end_time = 1.0
    "#;
    let model = vehsim_model::Model::from_toml(text, std::path::Path::new(".")).unwrap();
    let e = Superelement::new(model).unwrap_err();
    assert_eq!(
        e.to_string(),
        "the superelement method does not cover body 'arm': it carries body 'hub' (a chain of more than one link); \
         its catalogue (translational strut, trailing arm) has one body on one joint at the basebody, its kinematic superelements a subsystem closed by its own loops with one degree of freedom"
    );
}
