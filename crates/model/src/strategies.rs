//! Random valid models as proptest strategies (feature `proptest`), for
//! property tests of the formulations: random trees (branching, depth,
//! both joint kinds) with random masses, inertias, mass centres, springs,
//! dampers and tires, built through [`ModelDescription`] like a model file.

use std::path::Path;

use nalgebra::{Matrix3, Rotation3, Vector3};
use proptest::prelude::*;
use vehsim_forces::Track;
use vehsim_forces::{AsymmetricDamper, BilinearSpring, Gravity};
use vehsim_integrate::IntegratorKind;
pub use vehsim_kinematics::strategies::close;
use vehsim_kinematics::strategies::{deep_parents, parents, spatial_tree};

use crate::{
    Body, BodyDescription, DamperDescription, InertiaDescription, InertiaTensor, JointDamper,
    JointDescription, JointKindDescription, JointSpring, Model, ModelDescription, RoadDescription,
    RunDescription, Space, SpringDescription, TireDescription,
};

#[derive(Debug, Clone)]
struct RandomBody {
    mass: f64,
    inertia: f64,
    revolute: bool,
    point: [f64; 2],
    angle: f64,
    centre_offset: [f64; 2],
    spring: Option<(f64, f64, Option<f64>)>,
    damper: Option<(f64, f64)>,
    tire: bool,
}

fn random_body() -> impl Strategy<Value = RandomBody> {
    (
        (1.0..200.0f64, 0.05..20.0f64, any::<bool>()),
        // Some bodies have their mass centre at their origin (the
        // formulations skip the offset terms of those).
        (
            [-1.5..1.5f64, -1.0..0.5f64],
            -3.1..3.1f64,
            prop_oneof![Just([0.0, 0.0]), [-0.5..0.5f64, -0.5..0.5f64]],
        ),
        prop::option::of((1e3..1e5f64, -0.3..0.3f64, prop::option::of(0.05..0.3f64))),
        prop::option::of((0.0..3e3f64, 0.0..5e3f64)),
        any::<bool>(),
    )
        .prop_map(
            |((mass, inertia, revolute), (point, angle, centre_offset), spring, damper, tire)| {
                RandomBody {
                    mass,
                    inertia,
                    revolute,
                    point,
                    angle,
                    centre_offset,
                    spring,
                    damper,
                    tire,
                }
            },
        )
}

/// A random planar model of up to `max_bodies` bodies, every one with its
/// own random inertia and force elements; the road is flat or one bump.
pub fn planar_model(max_bodies: usize) -> impl Strategy<Value = Model> {
    planar_model_shaped(parents(max_bodies))
}

/// A random planar vehicle of the superelement catalogue's shape: up to
/// `max_suspensions` bodies, each on its own revolute or translational joint
/// at the chassis.
pub fn suspension_model(max_suspensions: usize) -> impl Strategy<Value = Model> {
    planar_model_shaped((1..=max_suspensions).prop_map(|n| vec![0; n]))
}

/// Random planar models whose tree shape (`parents[k]` of body `k + 1`)
/// comes from `shape`.
pub fn planar_model_shaped(
    shape: impl Strategy<Value = Vec<usize>>,
) -> impl Strategy<Value = Model> {
    shape.prop_flat_map(|parents| {
        let n = parents.len();
        (
            prop::collection::vec(random_body(), n),
            (100.0..2000.0f64, 50.0..5000.0f64),
            any::<bool>(),
        )
            .prop_map(move |(bodies, base, bump)| model_from(&parents, &bodies, base, bump))
    })
}

/// Body `k`'s name in a random model.
fn name(k: usize) -> String {
    format!("b{k}")
}

/// The run settings of every random model: 1 s at 4 m/s from x = 0, RK4
/// at 1 ms.
fn test_run() -> RunDescription {
    RunDescription {
        speed: 4.0,
        start_x: 0.0,
        heading: None,
        step: 1e-3,
        end_time: 1.0,
        integrator: IntegratorKind::Rk4,
        max_rate: None,
        max_acceleration: None,
    }
}

/// Adds the joint `j<child>` carrying body `child` on body `parent`
/// (`edge`), at `point`, revolute or translational along `axis`, with its
/// spring (`stiffness, free_length, knee`: a knee makes it 3 times stiffer
/// past it) and damper (`rebound, compression`).
fn attach(
    d: &mut ModelDescription,
    (parent, child): (usize, usize),
    point: &[f64],
    revolute: bool,
    axis: Option<Vec<f64>>,
    spring: Option<(f64, f64, Option<f64>)>,
    damper: Option<(f64, f64)>,
) {
    let joint = format!("j{child}");
    d.joints.push(JointDescription {
        name: joint.clone(),
        kind: if revolute {
            JointKindDescription::Revolute
        } else {
            JointKindDescription::Translational
        },
        parent: name(parent),
        child: name(child),
        point: point.to_vec(),
        axis,
        axis_b: None,
        coordinate: None,
    });
    if let Some((stiffness, free_length, knee)) = spring {
        d.springs.push(SpringDescription {
            name: None,
            joint: joint.clone(),
            stiffness,
            free_length,
            knee,
            stiffness_ratio: knee.map(|_| 3.0),
        });
    }
    if let Some((rebound, compression)) = damper {
        d.dampers.push(DamperDescription { name: None, joint, rebound, compression });
    }
}

fn model_from(parents: &[usize], bodies: &[RandomBody], base: (f64, f64), bump: bool) -> Model {
    let mut d = ModelDescription {
        name: "random".into(),
        description: String::new(),
        space: Space::Planar,
        gravity: 9.81,
        bodies: vec![BodyDescription {
            name: name(0),
            basebody: true,
            fixed: false,
            mass: base.0,
            inertia: base.1.into(),
            mass_centre: None,
        }],
        joints: Vec::new(),
        springs: Vec::new(),
        dampers: Vec::new(),
        tires: Vec::new(),
        constraints: Vec::new(),
        point_springs: Vec::new(),
        point_dampers: Vec::new(),
        actuators: Vec::new(),
        initial: None,
        reference: None,
        road: if bump {
            RoadDescription::Bump { height: 0.1, length: 1.2, start: 0.5 }
        } else {
            RoadDescription::Flat {}
        },
        run: test_run(),
    };
    // Reference points accumulate down each chain so deep trees spread out.
    let mut points = vec![[0.0, 0.0]];
    for (k, (b, &p)) in bodies.iter().zip(parents).enumerate() {
        let child = k + 1;
        let point = [points[p][0] + b.point[0], points[p][1] + b.point[1]];
        points.push(point);
        d.bodies.push(BodyDescription {
            name: name(child),
            basebody: false,
            fixed: false,
            mass: b.mass,
            inertia: b.inertia.into(),
            mass_centre: Some(vec![point[0] + b.centre_offset[0], point[1] + b.centre_offset[1]]),
        });
        let axis = (!b.revolute).then(|| vec![b.angle.cos(), b.angle.sin()]);
        attach(&mut d, (p, child), &point, b.revolute, axis, b.spring, b.damper);
        if b.tire {
            d.tires.push(TireDescription {
                name: None,
                body: name(child),
                point: Some(point.to_vec()),
                track: None,
                radius: 0.3,
                stiffness: 2e5,
                damping: 500.0,
            });
        }
    }
    Model::new(d, Path::new(".")).expect("random models are valid by construction")
}

/// A random model and a random state of it: generalized positions and
/// velocities (basebody within ±2 m and any angle, joints within ±1).
pub fn model_and_state(max_bodies: usize) -> impl Strategy<Value = (Model, Vec<f64>, Vec<f64>)> {
    with_state(planar_model(max_bodies))
}

/// Models from `models`, each with a random state.
pub fn with_state(
    models: impl Strategy<Value = Model>,
) -> impl Strategy<Value = (Model, Vec<f64>, Vec<f64>)> {
    models.prop_flat_map(|m| {
        let s = vehsim_kinematics::strategies::state(m.tree());
        (Just(m), s).prop_map(|(m, (q, v))| (m, q, v))
    })
}

/// A random spatial model: a [`spatial_tree`] (3-D joint axes by random
/// tree-DH placements, on a planar or a spatial basebody) with random
/// masses, physically possible inertia tensors in random orientations, and
/// random springs and dampers on its joints; gravity, no tires.
pub fn spatial_model(max_bodies: usize) -> impl Strategy<Value = Model> {
    spatial_tree(max_bodies).prop_flat_map(|tree| {
        let n = tree.len();
        let body = (
            1.0..100.0f64,
            [0.05..2.0f64, 0.05..2.0f64, 0.05..2.0f64],
            [-3.2..3.2f64, -3.2..3.2f64, -3.2..3.2f64],
        );
        let spring = prop::option::of((1e2..1e4f64, -0.5..0.5f64));
        let damper = prop::option::of((0.0..100.0f64, 0.0..200.0f64));
        (Just(tree), prop::collection::vec(body, n), prop::collection::vec((spring, damper), n - 1))
            .prop_map(|(tree, bodies, elements)| {
                let bodies = bodies
                    .iter()
                    .enumerate()
                    .map(|(i, (mass, [x, y, z], axis_angle))| {
                        // Principal moments of a distribution of point masses
                        // (always satisfying the triangle inequality), rotated.
                        let principal =
                            Matrix3::from_diagonal(&Vector3::new(y + z, x + z, x + y)) * *mass;
                        let r =
                            Rotation3::from_scaled_axis(Vector3::from(*axis_angle)).into_inner();
                        Body {
                            name: format!("b{i}"),
                            mass: *mass,
                            inertia: r * principal * r.transpose(),
                        }
                    })
                    .collect();
                let mut springs = Vec::new();
                let mut dampers = Vec::new();
                for (k, (spring, damper)) in elements.iter().enumerate() {
                    if let Some((stiffness, free_length)) = spring {
                        springs.push(JointSpring {
                            body: k + 1,
                            law: BilinearSpring {
                                stiffness: *stiffness,
                                free_length: *free_length,
                                knee: None,
                                stiffness_ratio: 1.0,
                            },
                        });
                    }
                    if let Some((rebound, compression)) = damper {
                        dampers.push(JointDamper {
                            body: k + 1,
                            law: AsymmetricDamper { rebound: *rebound, compression: *compression },
                        });
                    }
                }
                Model::from_tree(
                    "random-spatial",
                    tree,
                    bodies,
                    springs,
                    dampers,
                    Gravity::STANDARD,
                )
                .expect("random spatial models are valid by construction")
            })
    })
}

/// A random spatial model and a random state of it.
pub fn spatial_model_and_state(
    max_bodies: usize,
) -> impl Strategy<Value = (Model, Vec<f64>, Vec<f64>)> {
    with_state(spatial_model(max_bodies))
}

/// A random physical inertia tensor: the principal moments of a box of
/// mass `mass` and half-widths `widths` (so the triangle inequality holds),
/// turned by the rotation vector `turn`.
fn tensor(mass: f64, widths: [f64; 3], turn: [f64; 3]) -> Matrix3<f64> {
    let [x, y, z] = widths.map(|w| w * w);
    let principal = Matrix3::from_diagonal(&Vector3::new(y + z, x + z, x + y)) * (mass / 3.0);
    let r = Rotation3::from_scaled_axis(Vector3::from(turn)).into_inner();
    r * principal * r.transpose()
}

#[derive(Debug, Clone)]
struct RandomSpatialBody {
    mass: f64,
    widths: [f64; 3],
    turn: [f64; 3],
    revolute: bool,
    point: [f64; 3],
    axis: [f64; 3],
    centre_offset: [f64; 3],
    spring: Option<(f64, f64)>,
    damper: Option<(f64, f64)>,
    tire: Option<bool>,
}

fn random_spatial_body(damped: bool) -> impl Strategy<Value = RandomSpatialBody> {
    let unit = || [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64];
    let damper: BoxedStrategy<Option<(f64, f64)>> = if damped {
        prop::option::of((0.0..3e3f64, 0.0..5e3f64)).boxed()
    } else {
        Just(None).boxed()
    };
    (
        (1.0..200.0f64, [0.05..0.6f64, 0.05..0.6f64, 0.05..0.6f64], unit(), any::<bool>()),
        (
            [-0.8..0.8f64, -0.8..0.8f64, -0.6..0.3f64],
            unit().prop_filter("a joint axis of some length", |a| {
                a.iter().map(|x| x * x).sum::<f64>() > 0.01
            }),
            prop_oneof![Just([0.0; 3]), [-0.4..0.4f64, -0.4..0.4f64, -0.4..0.4f64]],
        ),
        prop::option::of((1e3..1e5f64, -0.3..0.3f64)),
        damper,
        prop::option::of(any::<bool>()),
    )
        .prop_map(
            |(
                (mass, widths, turn, revolute),
                (point, axis, centre_offset),
                spring,
                damper,
                tire,
            )| {
                RandomSpatialBody {
                    mass,
                    widths,
                    turn,
                    revolute,
                    point,
                    axis,
                    centre_offset,
                    spring,
                    damper,
                    tire,
                }
            },
        )
}

/// A random spatial vehicle of up to `max_bodies` bodies, built through a
/// model file's description (`space = "spatial"`): a tree at least four
/// links deep ([`deep_parents`]), joints of both kinds on random 3-D axes
/// at random points, random inertia tensors (products of inertia
/// included), springs, dampers (when `damped`) and tires on either track
/// of a two-track road (the paper's bump on the left, flat or a bump on the
/// right); tire damping only when `damped`. An undamped vehicle rolls on
/// two flat tracks: it is conservative (a point-follower tire pushes only
/// up, so on a sloped road the road does work on the wheel).
pub fn spatial_vehicle(max_bodies: usize, damped: bool) -> impl Strategy<Value = Model> {
    spatial_vehicle_shaped(deep_parents(4, max_bodies.max(5)), damped)
}

/// A random spatial vehicle of the superelement catalogue's shape: up to
/// `max_suspensions` bodies, each on its own joint at the chassis, on any
/// 3-D axis.
pub fn spatial_suspension_vehicle(max_suspensions: usize) -> impl Strategy<Value = Model> {
    spatial_vehicle_shaped((1..=max_suspensions).prop_map(|n| vec![0; n]), true)
}

/// Random spatial vehicles whose tree shape (`parents[k]` of body `k + 1`)
/// comes from `shape`.
pub fn spatial_vehicle_shaped(
    shape: impl Strategy<Value = Vec<usize>>,
    damped: bool,
) -> impl Strategy<Value = Model> {
    shape.prop_flat_map(move |parents| {
        let n = parents.len();
        (
            prop::collection::vec(random_spatial_body(damped), n),
            (
                100.0..2000.0f64,
                [0.3..1.5f64, 0.2..1.0f64, 0.1..0.6f64],
                [-0.3..0.3f64, -0.3..0.3f64, -0.3..0.3f64],
            ),
            any::<bool>(),
        )
            .prop_map(move |(bodies, base, bump)| {
                spatial_model_from(&parents, &bodies, base, bump, damped)
            })
    })
}

fn tensor_description(t: &Matrix3<f64>) -> InertiaDescription {
    InertiaDescription::Tensor(InertiaTensor {
        xx: t[(0, 0)],
        yy: t[(1, 1)],
        zz: t[(2, 2)],
        xy: t[(0, 1)],
        xz: t[(0, 2)],
        yz: t[(1, 2)],
    })
}

fn spatial_model_from(
    parents: &[usize],
    bodies: &[RandomSpatialBody],
    (mass, widths, turn): (f64, [f64; 3], [f64; 3]),
    bump: bool,
    damped: bool,
) -> Model {
    let bump_road = || match damped {
        true => RoadDescription::Bump { height: 0.1, length: 1.2, start: 0.5 },
        false => RoadDescription::Flat {},
    };
    let mut d = ModelDescription {
        name: "random-spatial-vehicle".into(),
        description: String::new(),
        space: Space::Spatial,
        gravity: 9.81,
        bodies: vec![BodyDescription {
            name: name(0),
            basebody: true,
            fixed: false,
            mass,
            inertia: tensor_description(&tensor(mass, widths, turn)),
            mass_centre: None,
        }],
        joints: Vec::new(),
        springs: Vec::new(),
        dampers: Vec::new(),
        tires: Vec::new(),
        constraints: Vec::new(),
        point_springs: Vec::new(),
        point_dampers: Vec::new(),
        actuators: Vec::new(),
        initial: None,
        reference: None,
        road: RoadDescription::Tracks {
            left: Box::new(bump_road()),
            right: Box::new(if bump { bump_road() } else { RoadDescription::Flat {} }),
        },
        run: test_run(),
    };
    // Reference points accumulate down each chain so deep trees spread out.
    let mut points = vec![[0.0; 3]];
    for (k, (b, &p)) in bodies.iter().zip(parents).enumerate() {
        let child = k + 1;
        let point: [f64; 3] = std::array::from_fn(|c| points[p][c] + b.point[c]);
        points.push(point);
        d.bodies.push(BodyDescription {
            name: name(child),
            basebody: false,
            fixed: false,
            mass: b.mass,
            inertia: tensor_description(&tensor(b.mass, b.widths, b.turn)),
            mass_centre: Some((0..3).map(|c| point[c] + b.centre_offset[c]).collect()),
        });
        let spring = b.spring.map(|(stiffness, free_length)| (stiffness, free_length, None));
        attach(&mut d, (p, child), &point, b.revolute, Some(b.axis.to_vec()), spring, b.damper);
        if let Some(left) = b.tire {
            d.tires.push(TireDescription {
                name: None,
                body: name(child),
                point: Some(point.to_vec()),
                track: Some(if left { Track::Left } else { Track::Right }),
                radius: 0.3,
                stiffness: 2e5,
                damping: if damped { 500.0 } else { 0.0 },
            });
        }
    }
    Model::new(d, Path::new(".")).expect("random spatial vehicles are valid by construction")
}
