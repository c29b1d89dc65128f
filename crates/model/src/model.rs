//! The validated model, built once from a [`ModelDescription`].

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use vehsim_forces::{
    AsymmetricDamper, BilinearSpring, DamperLaw, Gravity, Ground, HaversineBump, Iso8608,
    PointFollowerTire, RoadProfile, RoadTable, SpringLaw, Track,
};
use vehsim_integrate::IntegratorKind;
use vehsim_kinematics::{JointKind, KinematicTree, ReferenceJoint};
use vehsim_topology::{BodyIndex, Topology, escape};

use crate::description::{InertiaDescription, ModelDescription, RoadDescription};
use crate::error::ModelError;
use crate::loops::Loops;
use crate::{Coordinates, Space};

/// The inertia of a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Its name.
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Inertia tensor about the mass centre, body-frame components, kg·m².
    /// A planar model file's scalar moment of inertia `J` (about Z) becomes
    /// `J·1`: isotropic, so a planar model has no out-of-plane inertia
    /// coupling. A spatial model file's tensor (basebody axes) is turned
    /// into the body's frame.
    pub inertia: Matrix3<f64>,
}

impl Body {
    /// The moment of inertia about the global Z axis through the mass
    /// centre with the body's axes at `rotation` (their global components):
    /// `(W I Wᵀ)_zz`, the one inertia a planar motion sees.
    pub fn moment_about_z(&self, rotation: &Matrix3<f64>) -> f64 {
        (rotation * self.inertia * rotation.transpose())[(2, 2)]
    }

    /// The principal moments of inertia, ascending.
    pub fn principal_moments(&self) -> [f64; 3] {
        let mut m: [f64; 3] = self.inertia.symmetric_eigenvalues().into();
        m.sort_by(f64::total_cmp);
        m
    }

    /// True when the largest principal moment exceeds the sum of the other
    /// two (beyond round-off): a tensor no mass distribution has, which
    /// vehsim accepts (the equations need only a positive definite one)
    /// and `vehsim model check` reports.
    pub fn breaks_triangle_inequality(&self) -> bool {
        let [a, b, c] = self.principal_moments();
        c > a + b + 1e-9 * c
    }
}

/// A spring along the variable of the joint of body `body`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSpring {
    /// The body whose joint the spring acts along.
    pub body: BodyIndex,
    /// The force law.
    pub law: BilinearSpring,
}

/// A damper along the variable of the joint of body `body`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointDamper {
    /// The body whose joint the damper acts along.
    pub body: BodyIndex,
    /// The force law.
    pub law: AsymmetricDamper,
}

/// A tire on a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Tire {
    /// Its name.
    pub name: String,
    /// The body carrying it.
    pub body: BodyIndex,
    /// The wheel centre relative to the body's mass centre, body frame.
    pub offset: Vector3<f64>,
    /// Whether the wheel centre is the mass centre (`offset` zero).
    pub at_mass_centre: bool,
    /// The index of its track in [`Model::ground`] (0 on a one-track road).
    pub track: usize,
    /// The force law.
    pub law: PointFollowerTire,
}

/// A point fixed on a body, or on the ground, as a force element holds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPoint {
    /// The body, `None` for the ground.
    pub body: Option<BodyIndex>,
    /// From the body's mass centre, in its frame (the global point for the
    /// ground).
    pub offset: Vector3<f64>,
}

/// A spring and a linear damper along the line between two points
/// (`shared/spec/closed-loops.md`, point-to-point elements): the force
/// pushing the points apart is `-F_s(l) - c l̇`.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSpring {
    /// Its name.
    pub name: String,
    /// The first point.
    pub a: BodyPoint,
    /// The second point.
    pub b: BodyPoint,
    /// The spring's law over the length `l`.
    pub law: SpringLaw,
    /// The damping coefficient, N·s/m.
    pub damping: f64,
}

/// Published values a run should reach ([`Model::reference`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// Where they come from.
    pub source: String,
    /// When, s.
    pub time: f64,
    /// How far a run may be from each, at most.
    pub tolerance: f64,
    /// The values by output column, in the column order of a run.
    pub values: Vec<(String, f64)>,
}

/// A damper between two body points, along the line between them.
#[derive(Debug, Clone, PartialEq)]
pub struct PointDamper {
    /// Its name.
    pub name: String,
    /// The first point.
    pub a: BodyPoint,
    /// The second point.
    pub b: BodyPoint,
    /// Its law over the rate `l̇` (tension-positive).
    pub law: DamperLaw,
}

/// A constant generalized force on the joint of body `body`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    /// The body whose joint it drives.
    pub body: BodyIndex,
    /// The force (torque), N (N·m).
    pub force: f64,
}

/// The force elements acting on one body, grouped once when the model is
/// built so that an evaluation visits each body's loads directly.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BodyLoads {
    /// The weight `m g`, N.
    pub weight: f64,
    /// The tires on the body (indices into [`Model::tires`]).
    pub tires: Vec<usize>,
    /// The springs on the body's joint (indices into [`Model::springs`]).
    pub springs: Vec<usize>,
    /// The dampers on the body's joint (indices into [`Model::dampers`]).
    pub dampers: Vec<usize>,
}

fn group_loads(
    bodies: &[Body],
    tires: &[Tire],
    springs: &[JointSpring],
    dampers: &[JointDamper],
    gravity: Gravity,
) -> Vec<BodyLoads> {
    let mut loads: Vec<BodyLoads> = bodies
        .iter()
        .map(|b| BodyLoads { weight: b.mass * gravity.acceleration, ..BodyLoads::default() })
        .collect();
    for (k, t) in tires.iter().enumerate() {
        loads[t.body].tires.push(k);
    }
    for (k, s) in springs.iter().enumerate() {
        loads[s.body].springs.push(k);
    }
    for (k, d) in dampers.iter().enumerate() {
        loads[d.body].dampers.push(k);
    }
    loads
}

/// How the model is run: the initial state, the step and the duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSettings {
    /// Initial forward speed `ẋ_B`, m/s.
    pub speed: f64,
    /// Initial `x_B`, m (a spatial model's distance along the heading).
    pub start_x: f64,
    /// The direction of travel, rad from X toward Y (0 for a planar model).
    pub heading: f64,
    /// Fixed step, s.
    pub step: f64,
    /// Duration, s.
    pub end_time: f64,
    /// The integrator.
    pub integrator: IntegratorKind,
    /// The largest rate before the run stops as diverged, if the model
    /// sets one.
    pub max_rate: Option<f64>,
    /// The largest acceleration likewise.
    pub max_acceleration: Option<f64>,
}

impl RunSettings {
    /// The number of steps of the run, `round(end_time / step)`.
    pub fn steps(&self) -> usize {
        (self.end_time / self.step).round() as usize
    }
}

/// A validated vehicle model: the kinematic tree, the inertias, the force
/// elements, the road and the run settings.
///
/// Immutable once built; every formulation is built from it. Bodies are
/// numbered in the tree's parents-first order (the basebody is 0), and the
/// generalized coordinates are the basebody's (`x_B, y_B, theta_B` planar;
/// `x_B, y_B, z_B, e0_B, e1_B, e2_B, e3_B` spatial) followed by one joint
/// variable per body in that order ([`Coordinates`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    name: String,
    /// Generalized positions and velocities (cached: read every evaluation).
    nq: usize,
    nv: usize,
    description: Option<ModelDescription>,
    reference: Option<Reference>,
    tree: KinematicTree,
    bodies: Vec<Body>,
    springs: Vec<JointSpring>,
    dampers: Vec<JointDamper>,
    tires: Vec<Tire>,
    loads: Vec<BodyLoads>,
    space: Space,
    ground: Ground,
    gravity: Gravity,
    names: Coordinates,
    run: RunSettings,
    point_springs: Vec<PointSpring>,
    point_dampers: Vec<PointDamper>,
    actuators: Vec<Actuator>,
    loops: Loops,
}

/// Models with more steps than this are refused (their output alone would
/// not fit in memory).
pub const MAX_STEPS: usize = 50_000_000;

/// The largest mass of a body, kg (a loaded ore carrier is 4e8 kg). Beyond
/// it a model is refused with the mass named, before its arithmetic
/// overflows into an equilibrium or an inertia that merely looks singular.
pub const MAX_MASS: f64 = 1e9;

/// The largest entry of an inertia tensor (or planar moment), kg·m².
pub const MAX_INERTIA: f64 = 1e12;

/// The largest distance of a point from the model's origin, m, in any
/// coordinate (a chain of twenty thousand one-metre links fits).
pub const MAX_LENGTH: f64 = 1e6;

/// The largest gravitational acceleration, m/s² (a hundred times Earth's).
pub const MAX_GRAVITY: f64 = 1e3;

impl Model {
    /// Parses and validates a model from TOML text; road tables named by
    /// file are read relative to `dir`.
    ///
    /// # Errors
    /// A [`ModelError`] naming the first mistake.
    pub fn from_toml(text: &str, dir: &Path) -> Result<Self, ModelError> {
        Self::new(ModelDescription::from_toml(text)?, dir)
    }

    /// Validates a description; road tables named by file are read relative
    /// to `dir`.
    ///
    /// # Errors
    /// A [`ModelError`] naming the first mistake.
    pub fn new(description: ModelDescription, dir: &Path) -> Result<Self, ModelError> {
        // Joints of several coordinates as chains through massless bodies,
        // welds as one body (`crate::joints`); the file's own description
        // is what the model keeps.
        let expanded = crate::joints::expand(&description)?;
        let none = std::collections::HashSet::new();
        let (d, massless) = match &expanded {
            Some(e) => (&e.description, &e.massless),
            None => (&description, &none),
        };
        let space = d.space;
        finite_at_least("model", "gravity", d.gravity, 0.0)?;
        at_most("model", "gravity", d.gravity, MAX_GRAVITY, "m/s²")?;

        // Bodies and their inertias, and the tree's shape.
        let mut builder = Topology::builder();
        for b in &d.bodies {
            let location = format!("body '{}'", escape(&b.name));
            if !massless.contains(&b.name) {
                positive(&location, "mass", b.mass)?;
                at_most(&location, "mass", b.mass, MAX_MASS, "kg")?;
                inertia(space, &location, &b.inertia)?;
            }
            if b.basebody && b.mass_centre.is_some() {
                return Err(ModelError::field(
                    location,
                    "mass_centre",
                    "absent: the basebody's frame is its mass centre, all points are given relative to it",
                    format_vector(b.mass_centre.as_deref().unwrap_or_default()),
                ));
            }
            builder = if b.basebody { builder.basebody(&b.name) } else { builder.body(&b.name) };
        }
        for j in &d.joints {
            builder = builder.joint(&j.name, &j.parent, &j.child);
        }
        let topology = builder.build()?;
        let n = topology.len();

        // Joints and mass centres at the reference configuration, in body order.
        let mut joints = Vec::with_capacity(n - 1);
        let mut mass_centres = Vec::with_capacity(n - 1);
        for i in 1..n {
            let jd = &d.joints[topology.declared_joint_index(i).expect("non-basebody body")];
            let location = format!("joint '{}'", escape(&jd.name));
            let point = vector(space, &location, "point", &jd.point)?;
            // Joints of several coordinates were expanded (a leftover one
            // is a joint the topology could not place).
            let Some(kind) = jd.kind.single() else {
                return Err(ModelError::Joint {
                    joint: jd.name.clone(),
                    problem: format!("a {} joint could not be placed in the tree", jd.kind.name()),
                });
            };
            let axis = match (&jd.axis, kind, space) {
                (Some(a), _, _) => vector(space, &location, "axis", a)?,
                (None, JointKind::Revolute, Space::Planar) => Vector3::z(),
                (None, _, _) => {
                    return Err(ModelError::Joint {
                        joint: jd.name.clone(),
                        problem: match kind {
                            JointKind::Translational => "a translational joint needs an axis",
                            JointKind::Revolute => {
                                "a revolute joint in a spatial model needs an axis"
                            }
                        }
                        .into(),
                    });
                }
            };
            let norm = axis.norm();
            if norm < 1e-9 {
                return Err(ModelError::Joint {
                    joint: jd.name.clone(),
                    problem: format!("the axis {} has zero length", format_vector(axis.as_slice())),
                });
            }
            let u = axis / norm;
            if space == Space::Planar {
                check_planar_axis(&jd.name, kind, &axis, &u)?;
            }
            joints.push(ReferenceJoint { kind, point, axis: u });
            let bd = &d.bodies[topology.declared_body_index(i)];
            mass_centres.push(match &bd.mass_centre {
                Some(c) => {
                    vector(space, &format!("body '{}'", escape(&bd.name)), "mass_centre", c)?
                }
                None => point,
            });
        }
        let tree = KinematicTree::from_reference_geometry(
            topology,
            space.basebody(),
            &joints,
            &mass_centres,
        )?;
        let topology = tree.topology();
        let frames = tree.reference_frames();

        let bodies: Vec<Body> = (0..n)
            .map(|i| {
                let bd = &d.bodies[topology.declared_body_index(i)];
                let location = format!("body '{}'", escape(&bd.name));
                // Checked above; the tensor in the model's axes turned into the body's frame.
                let inertia = if massless.contains(&bd.name) {
                    Matrix3::zeros()
                } else {
                    inertia(space, &location, &bd.inertia).expect("validated")
                };
                let rotation = frames[i].rotation;
                Body {
                    name: bd.name.clone(),
                    mass: bd.mass,
                    inertia: match space {
                        Space::Planar => inertia,
                        Space::Spatial => rotation.transpose() * inertia * rotation,
                    },
                }
            })
            .collect();

        // Generalized coordinate names.
        // A set: a model of thousands of joints checks each name once.
        let mut taken: std::collections::HashSet<String> =
            Coordinates::reserved(space).iter().map(|s| (*s).to_owned()).collect();
        let mut joint_names = Vec::with_capacity(n - 1);
        for i in 1..n {
            let jd = &d.joints[topology.declared_joint_index(i).expect("non-basebody body")];
            let name = jd.coordinate.clone().unwrap_or_else(|| {
                let k = topology.declared_body_index(i) + 1;
                match jd.kind.single() {
                    Some(JointKind::Translational) => format!("d_{k}"),
                    _ => format!("phi_{k}"),
                }
            });
            check_coordinate(&name, &taken)?;
            taken.insert(name.clone());
            joint_names.push(name);
        }
        let names = Coordinates::new(space, &joint_names);

        // Force elements, each named once within its kind.
        unique_names("spring", "springs", d.springs.iter().map(|s| &s.name))?;
        unique_names("damper", "dampers", d.dampers.iter().map(|s| &s.name))?;
        unique_names("tire", "tires", d.tires.iter().map(|t| &t.name))?;
        let joint_body = |element: String, joint: &str| {
            topology
                .joint_index(joint)
                .ok_or_else(|| ModelError::UnknownJoint { element, joint: joint.to_owned() })
        };
        let mut springs = Vec::with_capacity(d.springs.len());
        for (k, s) in d.springs.iter().enumerate() {
            let element = element_name("spring", "springs", k, &s.name);
            let body = joint_body(element.clone(), &s.joint)?;
            let law = s.law();
            law.validate()
                .map_err(|e| ModelError::field(&element, e.field, e.expected, e.value))?;
            springs.push(JointSpring { body, law });
        }
        let mut dampers = Vec::with_capacity(d.dampers.len());
        for (k, s) in d.dampers.iter().enumerate() {
            let element = element_name("damper", "dampers", k, &s.name);
            let body = joint_body(element.clone(), &s.joint)?;
            let law = s.law();
            law.validate()
                .map_err(|e| ModelError::field(&element, e.field, e.expected, e.value))?;
            dampers.push(JointDamper { body, law });
        }
        let run = run_settings(d)?;
        let ground = ground(&d.road, space, run.heading, dir)?;
        let mut tires = Vec::with_capacity(d.tires.len());
        for (k, t) in d.tires.iter().enumerate() {
            let element = element_name("tire", "tires", k, &t.name);
            let body = topology.body_index(&t.body).ok_or_else(|| ModelError::UnknownBody {
                element: element.clone(),
                body: t.body.clone(),
            })?;
            let law = t.law();
            law.validate()
                .map_err(|e| ModelError::field(&element, e.field, e.expected, e.value))?;
            let local_centre = tree.mass_centre(body);
            let offset = match &t.point {
                Some(p) => {
                    frames[body].inverse().transform_point(&vector(space, &element, "point", p)?)
                        - local_centre
                }
                None => Vector3::zeros(),
            };
            let track = tire_track(space, &ground, &element, t.track)?;
            let name = t.name.clone().unwrap_or_else(|| format!("tires[{k}]"));
            let at_mass_centre = offset.norm() < 1e-12;
            tires.push(Tire { name, body, offset, at_mass_centre, track, law });
        }

        // Point-to-point springs, actuators, the loops and the initial state.
        let body_point = |element: &str, body: &str, field: &str, p: &[f64]| {
            let point = vector(space, element, field, p)?;
            match topology.body_index(body) {
                Some(i) => Ok(BodyPoint {
                    body: Some(i),
                    offset: frames[i].inverse().transform_point(&point) - tree.mass_centre(i),
                }),
                None if body == "ground" => Ok(BodyPoint { body: None, offset: point }),
                None => Err(ModelError::UnknownBody {
                    element: element.to_owned(),
                    body: body.to_owned(),
                }),
            }
        };
        unique_names(
            "point spring",
            "point_springs",
            d.point_springs.iter().map(|s| Some(s.name.clone())).collect::<Vec<_>>().iter(),
        )?;
        let mut point_springs = Vec::with_capacity(d.point_springs.len());
        for s in &d.point_springs {
            let element = format!("point spring '{}'", escape(&s.name));
            let law = s
                .law()
                .and_then(|law| law.validate().map(|()| law))
                .map_err(|e| ModelError::field(&element, e.field, e.expected, e.value))?;
            let damping = s.damping.unwrap_or(0.0);
            finite_at_least(&element, "damping", damping, 0.0)?;
            point_springs.push(PointSpring {
                name: s.name.clone(),
                a: body_point(&element, &s.body_a, "point_a", &s.point_a)?,
                b: body_point(&element, &s.body_b, "point_b", &s.point_b)?,
                law,
                damping,
            });
        }
        unique_names(
            "point damper",
            "point_dampers",
            d.point_dampers.iter().map(|s| Some(s.name.clone())).collect::<Vec<_>>().iter(),
        )?;
        let mut point_dampers = Vec::with_capacity(d.point_dampers.len());
        for s in &d.point_dampers {
            let element = format!("point damper '{}'", escape(&s.name));
            let law = s
                .law()
                .and_then(|law| law.validate().map(|()| law))
                .map_err(|e| ModelError::field(&element, e.field, e.expected, e.value))?;
            point_dampers.push(PointDamper {
                name: s.name.clone(),
                a: body_point(&element, &s.body_a, "point_a", &s.point_a)?,
                b: body_point(&element, &s.body_b, "point_b", &s.point_b)?,
                law,
            });
        }
        unique_names("actuator", "actuators", d.actuators.iter().map(|a| &a.name))?;
        let mut actuators = Vec::with_capacity(d.actuators.len());
        for (k, a) in d.actuators.iter().enumerate() {
            let element = element_name("actuator", "actuators", k, &a.name);
            let body = joint_body(element.clone(), &a.joint)?;
            if !a.force.is_finite() {
                return Err(ModelError::field(&element, "force", "a finite number", a.force));
            }
            actuators.push(Actuator { body, force: a.force });
        }
        let loops = Loops::new(d, space, &tree, &frames, &names)?;
        let reference = reference(d, &names, &run)?;

        let gravity = Gravity { acceleration: d.gravity };
        Ok(Self {
            point_springs,
            point_dampers,
            actuators,
            loops,
            name: description.name.clone(),
            nq: tree.nq(),
            nv: tree.nv(),
            loads: group_loads(&bodies, &tires, &springs, &dampers, gravity),
            tree,
            bodies,
            springs,
            dampers,
            tires,
            space,
            ground,
            gravity,
            names,
            run,
            description: Some(description),
            reference,
        })
    }

    /// A model assembled in Rust from a kinematic tree, planar or spatial
    /// (a spatial basebody, 3-D joint axes): one [`Body`] per tree body (in
    /// body order), springs and dampers on the joints, gravity, a flat road,
    /// no tires. Its coordinates are `x_B, y_B, theta_B` (planar basebody)
    /// or `x_B, y_B, z_B, e0_B, e1_B, e2_B, e3_B` (spatial), then
    /// `q_1, q_2, ...`; a spatial basebody makes it a spatial model (Z up).
    ///
    /// This is how the formulations are used, and tested, on trees that no
    /// model file describes (a planar basebody with 3-D joints, ...).
    ///
    /// # Errors
    /// A body count that does not match the tree, a mass that is not
    /// positive, an inertia tensor that is not symmetric positive definite,
    /// a force element on a body without a joint, or a bad force law.
    pub fn from_tree(
        name: impl Into<String>,
        tree: KinematicTree,
        bodies: Vec<Body>,
        springs: Vec<JointSpring>,
        dampers: Vec<JointDamper>,
        gravity: Gravity,
    ) -> Result<Self, ModelError> {
        let n = tree.len();
        if bodies.len() != n {
            return Err(ModelError::field(
                "model",
                "bodies",
                format!("one per tree body ({n})"),
                bodies.len(),
            ));
        }
        for b in &bodies {
            let location = format!("body '{}'", escape(&b.name));
            positive(&location, "mass", b.mass)?;
            check_tensor(&location, &b.inertia)?;
        }
        let elements = springs
            .iter()
            .map(|s| (s.body, "spring"))
            .chain(dampers.iter().map(|d| (d.body, "damper")));
        for (body, what) in elements {
            if body == 0 || body >= n {
                return Err(ModelError::field(
                    "model",
                    what,
                    format!("on a joint's body (1..{n})"),
                    body,
                ));
            }
        }
        for s in &springs {
            s.law
                .validate()
                .map_err(|e| ModelError::field("spring", e.field, e.expected, e.value))?;
        }
        for d in &dampers {
            d.law
                .validate()
                .map_err(|e| ModelError::field("damper", e.field, e.expected, e.value))?;
        }
        gravity.validate().map_err(|e| ModelError::field("model", e.field, e.expected, e.value))?;
        let space = Space::of(tree.basebody());
        let joints: Vec<String> = (1..n).map(|i| format!("q_{i}")).collect();
        Ok(Self {
            name: name.into(),
            description: None,
            reference: None,
            nq: tree.nq(),
            nv: tree.nv(),
            loads: group_loads(&bodies, &[], &springs, &dampers, gravity),
            point_springs: Vec::new(),
            point_dampers: Vec::new(),
            actuators: Vec::new(),
            loops: Loops::tree(&tree),
            tree,
            bodies,
            springs,
            dampers,
            tires: Vec::new(),
            space,
            ground: Ground::single(RoadProfile::Flat),
            gravity,
            names: Coordinates::new(space, &joints),
            run: RunSettings {
                speed: 0.0,
                start_x: 0.0,
                heading: 0.0,
                step: 1e-3,
                end_time: 1.0,
                integrator: IntegratorKind::Rk4,
                max_rate: None,
                max_acceleration: None,
            },
        })
    }

    /// The same model with tire `tire` on a road of its own, `profile`
    /// (along the same heading): what a linearization perturbs to find the
    /// response to the road under one wheel.
    ///
    /// # Panics
    /// If there is no tire `tire`.
    pub fn with_tire_road(&self, tire: usize, profile: RoadProfile) -> Model {
        let mut m = self.clone();
        let mut tracks = m.ground.tracks().to_vec();
        tracks.push(profile);
        m.tires[tire].track = tracks.len() - 1;
        m.ground = Ground::new(tracks, self.ground.heading());
        m
    }

    /// The same model on flat ground (every track flat): the vehicle alone,
    /// whose modes do not depend on where it stands.
    pub fn on_flat_road(&self) -> Model {
        let mut m = self.clone();
        let flat = vec![RoadProfile::Flat; self.ground.tracks().len()];
        m.ground = Ground::new(flat, self.ground.heading());
        m
    }

    /// The same model with every damper linear, of the coefficient
    /// `coefficient(law)` in rebound and in compression (the linearization
    /// of an asymmetric damper, which has no slope at zero rate).
    pub fn with_linear_dampers(&self, coefficient: impl Fn(&AsymmetricDamper) -> f64) -> Model {
        let mut m = self.clone();
        for d in &mut m.dampers {
            let c = coefficient(&d.law);
            d.law = AsymmetricDamper { rebound: c, compression: c };
        }
        // Point dampers alike (a table keeps its own law: its slope at zero
        // is what the linearization takes).
        for d in &mut m.point_dampers {
            let law = match d.law {
                DamperLaw::Linear(c) => AsymmetricDamper { rebound: c, compression: c },
                DamperLaw::Asymmetric(a) => a,
                DamperLaw::Table(_) => continue,
            };
            d.law = DamperLaw::Linear(coefficient(&law));
        }
        m
    }

    /// The same model starting at forward speed `speed` (m/s).
    ///
    /// # Errors
    /// [`ModelError::Field`] for a speed that is not finite.
    pub fn with_speed(&self, speed: f64) -> Result<Model, ModelError> {
        if !speed.is_finite() {
            return Err(ModelError::field("run", "speed", "a finite number", speed));
        }
        let mut m = self.clone();
        m.run.speed = speed;
        if let Some(d) = &mut m.description {
            d.run.speed = speed;
        }
        Ok(m)
    }

    /// The same model with every tire's damping `damping(law)`, N·s/m (the
    /// undamped linear model takes it to 0).
    pub fn with_tire_damping(&self, damping: impl Fn(&PointFollowerTire) -> f64) -> Model {
        let mut m = self.clone();
        for t in &mut m.tires {
            t.law.damping = damping(&t.law);
        }
        m
    }

    /// The description the model was built from (for writing it back out);
    /// `None` for a model assembled with [`Model::from_tree`].
    pub fn reference(&self) -> Option<&Reference> {
        self.reference.as_ref()
    }

    /// The description the model was built from (`None` for a model built
    /// in Rust).
    pub fn description(&self) -> Option<&ModelDescription> {
        self.description.as_ref()
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The kinematic tree.
    pub fn tree(&self) -> &KinematicTree {
        &self.tree
    }

    /// The topology.
    pub fn topology(&self) -> &Topology {
        self.tree.topology()
    }

    /// The bodies in body order (the basebody first).
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The springs.
    pub fn springs(&self) -> &[JointSpring] {
        &self.springs
    }

    /// The springs and dampers between body points.
    pub fn point_springs(&self) -> &[PointSpring] {
        &self.point_springs
    }

    /// The dampers between body points.
    pub fn point_dampers(&self) -> &[PointDamper] {
        &self.point_dampers
    }

    /// The constant joint forces.
    pub fn actuators(&self) -> &[Actuator] {
        &self.actuators
    }

    /// The model's loops: cut constraints, a held basebody, the file's
    /// initial state.
    pub fn loops(&self) -> &Loops {
        &self.loops
    }

    /// The dampers.
    pub fn dampers(&self) -> &[JointDamper] {
        &self.dampers
    }

    /// The tires.
    pub fn tires(&self) -> &[Tire] {
        &self.tires
    }

    /// The force elements of each body, in body order.
    pub fn loads(&self) -> &[BodyLoads] {
        &self.loads
    }

    /// Planar or spatial.
    pub fn space(&self) -> Space {
        self.space
    }

    /// The road under each track, and the heading it runs along.
    pub fn ground(&self) -> &Ground {
        &self.ground
    }

    /// Gravity.
    pub fn gravity(&self) -> Gravity {
        self.gravity
    }

    /// The names of the generalized positions, in order.
    pub fn coordinates(&self) -> &[String] {
        self.names.positions()
    }

    /// The name of each degree of freedom, in order ([`Coordinates::dofs`]).
    pub fn dof_names(&self) -> &[String] {
        self.names.dofs()
    }

    /// Every name of the model's coordinates and output columns.
    pub fn names(&self) -> &Coordinates {
        &self.names
    }

    /// The number of degrees of freedom (generalized velocities).
    pub fn dof(&self) -> usize {
        self.nv
    }

    /// The number of generalized positions (the degrees of freedom, plus one
    /// for a spatial basebody's quaternion).
    pub fn nq(&self) -> usize {
        self.nq
    }

    /// The run settings.
    pub fn run(&self) -> &RunSettings {
        &self.run
    }

    /// The model's road sampled every [`vehsim_forces::SPACING`] over its
    /// extent ([`Ground::extent`]), or on flat ground over the run's travel
    /// with 5 m either side (`vehsim road`).
    pub fn road_sample(&self) -> vehsim_forces::RoadSample {
        let run = &self.run;
        let (a, b) = (run.start_x, run.start_x + run.speed * run.end_time);
        let (first, last) = self.ground.extent().unwrap_or((a.min(b) - 5.0, a.max(b) + 5.0));
        self.ground.sample(first, last)
    }

    /// The total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }
}

/// Refuses two elements of one kind with the same name (an unnamed element
/// is `list[k]`, as its columns are headed).
fn unique_names<'a>(
    kind: &'static str,
    list: &str,
    names: impl Iterator<Item = &'a Option<String>>,
) -> Result<(), ModelError> {
    let mut seen = std::collections::HashSet::new();
    for (k, name) in names.enumerate() {
        let name = name.clone().unwrap_or_else(|| format!("{list}[{k}]"));
        if !seen.insert(name.clone()) {
            return Err(ModelError::DuplicateElement { kind, name });
        }
    }
    Ok(())
}

pub(crate) fn element_name(kind: &str, list: &str, k: usize, name: &Option<String>) -> String {
    match name {
        Some(n) => format!("{kind} '{}'", escape(n)),
        None => format!("{list}[{k}]"),
    }
}

fn positive(location: &str, field: &str, value: f64) -> Result<(), ModelError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ModelError::field(location, field, "a positive finite number", value))
    }
}

/// `value` no larger than `max` (a physical bound, named with its unit).
fn at_most(
    location: &str,
    field: &str,
    value: f64,
    max: f64,
    unit: &str,
) -> Result<(), ModelError> {
    if value.abs() <= max {
        Ok(())
    } else {
        Err(ModelError::field(
            location,
            field,
            format!("at most {} {unit} in size", vehsim_text::number(max)),
            value,
        ))
    }
}

fn finite_at_least(location: &str, field: &str, value: f64, min: f64) -> Result<(), ModelError> {
    if value.is_finite() && value >= min {
        Ok(())
    } else {
        Err(ModelError::field(location, field, format!("a finite number >= {min}"), value))
    }
}

pub(crate) fn format_vector(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| vehsim_text::number(*x)).collect();
    format!("[{}]", parts.join(", "))
}

/// A vector of two (z = 0) or three finite numbers in a planar model, of
/// three in a spatial one.
pub(crate) fn vector(
    space: Space,
    location: &str,
    field: &str,
    v: &[f64],
) -> Result<Vector3<f64>, ModelError> {
    let out = match (v, space) {
        ([x, y], Space::Planar) => Vector3::new(*x, *y, 0.0),
        ([x, y, z], _) => Vector3::new(*x, *y, *z),
        (_, Space::Planar) => {
            return Err(ModelError::field(
                location,
                field,
                "a vector of 2 or 3 numbers",
                format_vector(v),
            ));
        }
        (_, Space::Spatial) => {
            return Err(ModelError::field(
                location,
                field,
                "a vector of 3 numbers [x, y, z] in a spatial model",
                format_vector(v),
            ));
        }
    };
    if !out.iter().all(|x| x.is_finite()) {
        return Err(ModelError::field(
            location,
            field,
            "a vector of finite numbers",
            format_vector(v),
        ));
    }
    if out.iter().any(|x| x.abs() > MAX_LENGTH) {
        return Err(ModelError::field(
            location,
            field,
            format!("a vector within ±{} m of the origin", vehsim_text::number(MAX_LENGTH)),
            format_vector(v),
        ));
    }
    Ok(out)
}

fn check_coordinate(
    name: &str,
    taken: &std::collections::HashSet<String>,
) -> Result<(), ModelError> {
    let problem = if name.is_empty() {
        Some("a coordinate name cannot be empty".to_owned())
    } else if !name.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    {
        Some(
            "use letters, digits and '_' only, starting with a letter (it heads output columns)"
                .into(),
        )
    } else if name == "t" {
        Some("'t' is the time column".into())
    } else if taken.contains(name) {
        Some("two coordinates have this name".into())
    } else {
        None
    };
    match problem {
        Some(problem) => Err(ModelError::Coordinate { name: name.to_owned(), problem }),
        None => Ok(()),
    }
}

/// The ground of a model: one profile, or one per track (spatial models).
fn ground(
    r: &RoadDescription,
    space: Space,
    heading: f64,
    dir: &Path,
) -> Result<Ground, ModelError> {
    match (r, space) {
        (RoadDescription::Tracks { .. }, Space::Planar) => Err(ModelError::Road(
            "kind 'tracks' (a profile per track) needs a spatial model (space = \"spatial\"); \
             a planar model has one road"
                .into(),
        )),
        (RoadDescription::Tracks { left, right }, Space::Spatial) => {
            let track = |t: Track, d: &RoadDescription| {
                let single = match d {
                    RoadDescription::Iso8608 { track_width: Some(_), .. } => Err(ModelError::Road(
                        "track_width: absent: one track's random road is one profile".into(),
                    )),
                    d => road(d, dir),
                };
                single.map_err(|e| match e {
                    ModelError::Road(m) => ModelError::Road(format!("{}: {m}", t.name())),
                    e => e,
                })
            };
            Ok(Ground::new(vec![track(Track::Left, left)?, track(Track::Right, right)?], heading))
        }
        (RoadDescription::Iso8608 { .. }, _) => {
            let synthesis = iso8608(r, space)?;
            let tracks = synthesis
                .tracks()
                .map_err(road_error)?
                .into_iter()
                .map(RoadProfile::Table)
                .collect();
            Ok(Ground::new(tracks, heading))
        }
        (r, _) => Ok(Ground::new(vec![road(r, dir)?], heading)),
    }
}

/// The ISO 8608 synthesis a road description asks for.
fn iso8608(r: &RoadDescription, space: Space) -> Result<Iso8608, ModelError> {
    let RoadDescription::Iso8608 {
        class,
        gd_n0,
        seed,
        length,
        band,
        harmonics,
        track_width,
        coherence,
    } = r
    else {
        unreachable!("called for an ISO 8608 road")
    };
    let field = |field: &str, expected: &str, value: String| {
        ModelError::Road(format!("{field} must be {expected}, got {value}"))
    };
    let gd_n0 = match (class, gd_n0) {
        (Some(c), None) => c.geometric_mean(),
        (None, Some(g)) => *g,
        (Some(c), Some(g)) => {
            return Err(field(
                "class",
                "absent when gd_n0 is given (one or the other)",
                format!("{} and gd_n0 = {g}", c.name()),
            ));
        }
        (None, None) => {
            return Err(ModelError::Road(
                "an iso8608 road needs a class (\"A\" to \"H\") or gd_n0 (m³)".into(),
            ));
        }
    };
    if *seed < 0 {
        return Err(field("seed", "a non-negative integer", seed.to_string()));
    }
    let harmonics = harmonics.unwrap_or(Iso8608::HARMONICS as i64);
    if !(1..=100_000).contains(&harmonics) {
        return Err(field("harmonics", "an integer from 1 to 100000", harmonics.to_string()));
    }
    if let (Some(b), Space::Planar) = (track_width, space) {
        return Err(field("track_width", "absent: a planar model has one track", b.to_string()));
    }
    let band = band.map_or(Iso8608::BAND, |[lo, hi]| (lo, hi));
    let synthesis = Iso8608 {
        gd_n0,
        seed: *seed as u64,
        length: *length,
        band,
        harmonics: harmonics as usize,
        track_width: *track_width,
        coherence: match coherence {
            Some([omega_p, p]) => Some((*omega_p, *p)),
            None => class.and_then(|c| c.coherence()),
        },
    };
    synthesis.validate().map_err(|e| {
        let expected = match e.field {
            "band" => "[n_min, n_max] cycles/m, 0 < n_min < n_max, finite".to_owned(),
            _ => e.expected.to_owned(),
        };
        let value = match (e.field, band) {
            ("band", (lo, hi)) => format!("[{lo}, {hi}]"),
            _ => e.value.to_string(),
        };
        field(e.field, &expected, value)
    })?;
    Ok(synthesis)
}

/// A road parameter's error as the model reports it.
fn road_error(e: vehsim_forces::ParameterError) -> ModelError {
    ModelError::field("road", e.field, e.expected, e.value)
}

fn road(r: &RoadDescription, dir: &Path) -> Result<RoadProfile, ModelError> {
    match r {
        RoadDescription::Tracks { .. } => Err(ModelError::Road(
            "a track's profile is flat, a bump, a table or iso8608, not 'tracks'".into(),
        )),
        RoadDescription::Iso8608 { .. } => {
            let mut tables = iso8608(r, Space::Planar)?.tracks().map_err(road_error)?;
            Ok(RoadProfile::Table(tables.remove(0)))
        }
        RoadDescription::Flat {} => Ok(RoadProfile::Flat),
        RoadDescription::Bump { height, length, start } => {
            let bump = HaversineBump { height: *height, length: *length, start: *start };
            bump.validate().map_err(|e| ModelError::field("road", e.field, e.expected, e.value))?;
            Ok(RoadProfile::Bump(bump))
        }
        RoadDescription::Table { file, points, interpolation } => {
            let table = match (file, points) {
                (Some(file), None) => {
                    let path = dir.join(file);
                    let text = std::fs::read_to_string(&path).map_err(|e| {
                        ModelError::Road(format!("cannot read table '{}': {e}", path.display()))
                    })?;
                    RoadTable::from_csv(&text, *interpolation)
                        .map_err(|e| ModelError::Road(format!("table '{}': {e}", path.display())))?
                }
                (None, Some(points)) => RoadTable::new(points, *interpolation)
                    .map_err(|e| ModelError::Road(format!("points: {e}")))?,
                _ => {
                    return Err(ModelError::Road(
                        "a table road needs exactly one of 'file' (a CSV of distance, height) or 'points'"
                            .into(),
                    ));
                }
            };
            Ok(RoadProfile::Table(table))
        }
    }
}

/// The file's `[reference]`, checked: a time the run reaches, a positive
/// tolerance, values of the run's own columns.
fn reference(
    d: &ModelDescription,
    names: &Coordinates,
    run: &RunSettings,
) -> Result<Option<Reference>, ModelError> {
    let Some(r) = &d.reference else { return Ok(None) };
    let location = "reference";
    if !(r.time.is_finite() && (0.0..=run.end_time).contains(&r.time)) {
        return Err(ModelError::field(
            location,
            "time",
            format!("a time the run reaches, from 0 to its end_time {} s", run.end_time),
            r.time,
        ));
    }
    positive(location, "tolerance", r.tolerance)?;
    if r.values.is_empty() {
        return Err(ModelError::field(location, "values", "at least one column's value", "none"));
    }
    let columns: Vec<&String> = names
        .position_columns()
        .iter()
        .chain(names.velocities())
        .chain(names.accelerations())
        .collect();
    let mut values = Vec::with_capacity(r.values.len());
    for column in &columns {
        if let Some(&v) = r.values.get(column.as_str()) {
            if !v.is_finite() {
                return Err(ModelError::field(location, column.as_str(), "a finite number", v));
            }
            values.push(((*column).clone(), v));
        }
    }
    if let Some(unknown) = r.values.keys().find(|k| !columns.iter().any(|c| c == k)) {
        return Err(ModelError::field(
            location,
            "values",
            "the run's coordinate, rate and acceleration columns",
            format!("'{}'", escape(unknown)),
        ));
    }
    Ok(Some(Reference { source: r.source.clone(), time: r.time, tolerance: r.tolerance, values }))
}

fn run_settings(d: &ModelDescription) -> Result<RunSettings, ModelError> {
    let r = &d.run;
    let heading = r.heading.unwrap_or(0.0);
    for (field, value) in [("speed", r.speed), ("start_x", r.start_x), ("heading", heading)] {
        if !value.is_finite() {
            return Err(ModelError::field("run", field, "a finite number", value));
        }
    }
    if let (Some(h), Space::Planar) = (r.heading, d.space) {
        return Err(ModelError::field(
            "run",
            "heading",
            "absent: a planar model runs along X (heading is for spatial models)",
            h,
        ));
    }
    positive("run", "step", r.step)?;
    positive("run", "end_time", r.end_time)?;
    if r.step > r.end_time {
        return Err(ModelError::field(
            "run",
            "step",
            format!("no larger than end_time ({} s)", r.end_time),
            r.step,
        ));
    }
    let run = RunSettings {
        speed: r.speed,
        start_x: r.start_x,
        heading,
        step: r.step,
        end_time: r.end_time,
        integrator: r.integrator,
        max_rate: r.max_rate,
        max_acceleration: r.max_acceleration,
    };
    for (field, value) in [("max_rate", r.max_rate), ("max_acceleration", r.max_acceleration)] {
        if let Some(v) = value {
            positive("run", field, v)?;
        }
    }
    if run.steps() > MAX_STEPS {
        return Err(ModelError::field(
            "run",
            "step",
            format!("large enough for at most {MAX_STEPS} steps over end_time"),
            r.step,
        ));
    }
    Ok(run)
}

/// A planar model's joint axis: revolute along Z, translational in the X-Y plane.
fn check_planar_axis(
    joint: &str,
    kind: JointKind,
    axis: &Vector3<f64>,
    u: &Vector3<f64>,
) -> Result<(), ModelError> {
    let planar = match kind {
        JointKind::Revolute => u.x.abs() < 1e-9 && u.y.abs() < 1e-9,
        JointKind::Translational => u.z.abs() < 1e-9,
    };
    if planar {
        return Ok(());
    }
    let want = match kind {
        JointKind::Revolute => "along Z, [0, 0, 1]",
        JointKind::Translational => "in the X-Y plane",
    };
    Err(ModelError::Joint {
        joint: joint.to_owned(),
        problem: format!(
            "axis {} is not planar: a planar model's {} axes are {want} (space = \"spatial\" for a 3-D model)",
            format_vector(axis.as_slice()),
            if kind == JointKind::Revolute { "revolute" } else { "translational" },
        ),
    })
}

/// A body's inertia about its mass centre in the model's axes: `J·1` for a
/// planar model's moment `J`, the checked tensor of a spatial model.
fn inertia(
    space: Space,
    location: &str,
    d: &InertiaDescription,
) -> Result<Matrix3<f64>, ModelError> {
    let rows = match (d, space) {
        (InertiaDescription::Moment(j), Space::Planar) => {
            positive(location, "inertia", *j)?;
            at_most(location, "inertia", *j, MAX_INERTIA, "kg·m²")?;
            return Ok(Matrix3::identity() * *j);
        }
        (InertiaDescription::Moment(j), Space::Spatial) => {
            return Err(ModelError::field(
                location,
                "inertia",
                "an inertia tensor in a spatial model ({ xx, yy, zz, xy, xz, yz } or three rows), \
                 not a single moment",
                j,
            ));
        }
        (d, Space::Planar) => {
            let rows = match d {
                InertiaDescription::Tensor(t) => t.rows(),
                InertiaDescription::Rows(r) => *r,
                InertiaDescription::Moment(_) => unreachable!("matched above"),
            };
            return Err(ModelError::field(
                location,
                "inertia",
                "the moment of inertia about Z in a planar model (a number; a tensor needs \
                 space = \"spatial\")",
                format_rows(&rows),
            ));
        }
        (InertiaDescription::Tensor(t), Space::Spatial) => t.rows(),
        (InertiaDescription::Rows(r), Space::Spatial) => *r,
    };
    let tensor = Matrix3::from_fn(|r, c| rows[r][c]);
    check_tensor(location, &tensor)?;
    Ok(tensor)
}

/// An inertia tensor a body can be given: finite, symmetric and positive
/// definite. Its principal moments need not satisfy the triangle
/// inequality (published data sets break it, e.g. the HMMWV's lower
/// control arm); [`Body::breaks_triangle_inequality`] says when they do,
/// and `vehsim model check` reports it.
fn check_tensor(location: &str, tensor: &Matrix3<f64>) -> Result<(), ModelError> {
    let rows: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| tensor[(r, c)]));
    let fail =
        |expected: &str| Err(ModelError::field(location, "inertia", expected, format_rows(&rows)));
    if !tensor.iter().all(|x| x.is_finite()) {
        return fail("a tensor of finite numbers");
    }
    if tensor.iter().any(|x| x.abs() > MAX_INERTIA) {
        return fail(&format!(
            "a tensor of entries at most {} kg·m² in size",
            vehsim_text::number(MAX_INERTIA)
        ));
    }
    let scale = tensor.abs().max();
    if (tensor - tensor.transpose()).abs().max() > 1e-9 * scale {
        return fail("symmetric (xy = yx, xz = zx, yz = zy)");
    }
    let symmetric = (tensor + tensor.transpose()) * 0.5;
    let moments = symmetric.symmetric_eigenvalues();
    if !moments.iter().all(|m| *m > 1e-12 * scale) || scale == 0.0 {
        return fail("positive definite (every principal moment above zero)");
    }
    Ok(())
}

fn format_rows(rows: &[[f64; 3]; 3]) -> String {
    let r: Vec<String> = rows.iter().map(|row| format_vector(row)).collect();
    format!("[{}]", r.join(", "))
}

/// The track index of a tire: required on a two-track road, refused in a
/// planar model.
fn tire_track(
    space: Space,
    ground: &Ground,
    element: &str,
    track: Option<Track>,
) -> Result<usize, ModelError> {
    match (space, track, ground.tracks().len()) {
        (Space::Planar, Some(t), _) => Err(ModelError::field(
            element,
            "track",
            "absent: a planar model has one road under every tire",
            t.name(),
        )),
        (_, None, 2) => Err(ModelError::field(
            element,
            "track",
            "\"left\" or \"right\": the road has a profile per track",
            "none",
        )),
        (_, Some(t), 2) => Ok(t.index()),
        _ => Ok(0),
    }
}
