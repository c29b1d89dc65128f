//! The validated model, built once from a [`ModelDescription`].

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use vehsim_forces::{
    AsymmetricDamper, BilinearSpring, Gravity, HaversineBump, PointFollowerTire, RoadProfile,
    RoadTable,
};
use vehsim_integrate::IntegratorKind;
use vehsim_kinematics::{Basebody, JointKind, KinematicTree, ReferenceJoint};
use vehsim_topology::{BodyIndex, Topology};

use crate::description::{ModelDescription, RoadDescription};
use crate::error::ModelError;

/// The inertia of a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Its name.
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Inertia tensor about the mass centre, body-frame components, kg·m².
    /// A model file's scalar moment of inertia `J` (about Z) becomes `J·1`:
    /// isotropic, so a planar model has no out-of-plane inertia coupling.
    pub inertia: Matrix3<f64>,
}

impl Body {
    /// The moment of inertia about the global Z axis through the mass
    /// centre with the body's axes at `rotation` (their global components):
    /// `(W I Wᵀ)_zz`, the one inertia a planar motion sees.
    pub fn moment_about_z(&self, rotation: &Matrix3<f64>) -> f64 {
        (rotation * self.inertia * rotation.transpose())[(2, 2)]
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
    /// The force law.
    pub law: PointFollowerTire,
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
    /// Initial `x_B`, m.
    pub start_x: f64,
    /// Fixed step, s.
    pub step: f64,
    /// Duration, s.
    pub end_time: f64,
    /// The integrator.
    pub integrator: IntegratorKind,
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
/// generalized coordinates are `x_B, y_B, theta_B` followed by one joint
/// variable per body in that order.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    name: String,
    /// Generalized positions and velocities (cached: read every evaluation).
    nq: usize,
    nv: usize,
    description: Option<ModelDescription>,
    tree: KinematicTree,
    bodies: Vec<Body>,
    springs: Vec<JointSpring>,
    dampers: Vec<JointDamper>,
    tires: Vec<Tire>,
    loads: Vec<BodyLoads>,
    road: RoadProfile,
    gravity: Gravity,
    coordinates: Vec<String>,
    run: RunSettings,
}

/// Names of the basebody's coordinates (the paper's Eq. 3).
pub const BASEBODY_COORDINATES: [&str; 3] = ["x_B", "y_B", "theta_B"];

/// Models with more steps than this are refused (their output alone would
/// not fit in memory).
pub const MAX_STEPS: usize = 50_000_000;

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
        let d = &description;
        finite_at_least("model", "gravity", d.gravity, 0.0)?;

        // Bodies and their inertias, and the tree's shape.
        let mut builder = Topology::builder();
        for b in &d.bodies {
            let location = format!("body '{}'", b.name);
            positive(&location, "mass", b.mass)?;
            positive(&location, "inertia", b.inertia)?;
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
            let location = format!("joint '{}'", jd.name);
            let point = vector(&location, "point", &jd.point)?;
            let kind = JointKind::from(jd.kind);
            let axis = match (&jd.axis, kind) {
                (Some(a), _) => vector(&location, "axis", a)?,
                (None, JointKind::Revolute) => Vector3::z(),
                (None, JointKind::Translational) => {
                    return Err(ModelError::Joint {
                        joint: jd.name.clone(),
                        problem: "a translational joint needs an axis".into(),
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
            let planar = match kind {
                JointKind::Revolute => u.x.abs() < 1e-9 && u.y.abs() < 1e-9,
                JointKind::Translational => u.z.abs() < 1e-9,
            };
            if !planar {
                let want = match kind {
                    JointKind::Revolute => "along Z, [0, 0, 1]",
                    JointKind::Translational => "in the X-Y plane",
                };
                return Err(ModelError::Joint {
                    joint: jd.name.clone(),
                    problem: format!(
                        "axis {} is not planar: model files describe planar vehicles, whose {} axes are {want}",
                        format_vector(axis.as_slice()),
                        if kind == JointKind::Revolute { "revolute" } else { "translational" },
                    ),
                });
            }
            joints.push(ReferenceJoint { kind, point, axis: u });
            let bd = &d.bodies[topology.declared_body_index(i)];
            mass_centres.push(match &bd.mass_centre {
                Some(c) => vector(&format!("body '{}'", bd.name), "mass_centre", c)?,
                None => point,
            });
        }
        let tree = KinematicTree::from_reference_geometry(
            topology,
            Basebody::Planar,
            &joints,
            &mass_centres,
        )?;
        let topology = tree.topology();
        let frames = tree.reference_frames();

        let bodies: Vec<Body> = (0..n)
            .map(|i| {
                let bd = &d.bodies[topology.declared_body_index(i)];
                Body {
                    name: bd.name.clone(),
                    mass: bd.mass,
                    inertia: Matrix3::identity() * bd.inertia,
                }
            })
            .collect();

        // Generalized coordinate names.
        let mut coordinates: Vec<String> =
            BASEBODY_COORDINATES.iter().map(|s| (*s).to_owned()).collect();
        for i in 1..n {
            let jd = &d.joints[topology.declared_joint_index(i).expect("non-basebody body")];
            let name = jd.coordinate.clone().unwrap_or_else(|| {
                let k = topology.declared_body_index(i) + 1;
                match jd.kind.into() {
                    JointKind::Translational => format!("d_{k}"),
                    JointKind::Revolute => format!("phi_{k}"),
                }
            });
            check_coordinate(&name, &coordinates)?;
            coordinates.push(name);
        }

        // Force elements.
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
                    frames[body].inverse().transform_point(&vector(&element, "point", p)?)
                        - local_centre
                }
                None => Vector3::zeros(),
            };
            let name = t.name.clone().unwrap_or_else(|| format!("tires[{k}]"));
            let at_mass_centre = offset.norm() < 1e-12;
            tires.push(Tire { name, body, offset, at_mass_centre, law });
        }

        let road = road(&d.road, dir)?;
        let run = run_settings(d)?;
        let gravity = Gravity { acceleration: d.gravity };
        Ok(Self {
            name: description.name.clone(),
            nq: tree.nq(),
            nv: tree.nv(),
            loads: group_loads(&bodies, &tires, &springs, &dampers, gravity),
            tree,
            bodies,
            springs,
            dampers,
            tires,
            road,
            gravity,
            coordinates,
            run,
            description: Some(description),
        })
    }

    /// A model assembled in Rust from a kinematic tree, planar or spatial
    /// (a spatial basebody, 3-D joint axes): one [`Body`] per tree body (in
    /// body order), springs and dampers on the joints, gravity, a flat road,
    /// no tires. Its coordinates are `x_B, y_B, theta_B` (planar basebody)
    /// or `x_B, y_B, z_B, qw_B, qx_B, qy_B, qz_B` (spatial), then `q_1, q_2, ...`.
    ///
    /// Model files describe planar vehicles; this is how the formulations
    /// are used, and tested, on spatial trees.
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
            let location = format!("body '{}'", b.name);
            positive(&location, "mass", b.mass)?;
            let scale = b.inertia.abs().max();
            let symmetric = (b.inertia - b.inertia.transpose()).abs().max() <= 1e-12 * scale;
            if !symmetric || b.inertia.cholesky().is_none() {
                return Err(ModelError::field(
                    location,
                    "inertia",
                    "a symmetric positive definite tensor",
                    format!("{:?}", b.inertia.as_slice()),
                ));
            }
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
        let mut coordinates: Vec<String> = match tree.basebody() {
            Basebody::Planar => BASEBODY_COORDINATES.iter().map(|s| (*s).to_owned()).collect(),
            Basebody::Spatial => {
                ["x_B", "y_B", "z_B", "qw_B", "qx_B", "qy_B", "qz_B"].map(String::from).to_vec()
            }
        };
        coordinates.extend((1..n).map(|i| format!("q_{i}")));
        Ok(Self {
            name: name.into(),
            description: None,
            nq: tree.nq(),
            nv: tree.nv(),
            loads: group_loads(&bodies, &[], &springs, &dampers, gravity),
            tree,
            bodies,
            springs,
            dampers,
            tires: Vec::new(),
            road: RoadProfile::Flat,
            gravity,
            coordinates,
            run: RunSettings {
                speed: 0.0,
                start_x: 0.0,
                step: 1e-3,
                end_time: 1.0,
                integrator: IntegratorKind::Rk4,
            },
        })
    }

    /// The description the model was built from (for writing it back out);
    /// `None` for a model assembled with [`Model::from_tree`].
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

    /// The road.
    pub fn road(&self) -> &RoadProfile {
        &self.road
    }

    /// Gravity.
    pub fn gravity(&self) -> Gravity {
        self.gravity
    }

    /// The names of the generalized positions, in order.
    pub fn coordinates(&self) -> &[String] {
        &self.coordinates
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

    /// The total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }
}

fn element_name(kind: &str, list: &str, k: usize, name: &Option<String>) -> String {
    match name {
        Some(n) => format!("{kind} '{n}'"),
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

fn finite_at_least(location: &str, field: &str, value: f64, min: f64) -> Result<(), ModelError> {
    if value.is_finite() && value >= min {
        Ok(())
    } else {
        Err(ModelError::field(location, field, format!("a finite number >= {min}"), value))
    }
}

fn format_vector(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| x.to_string()).collect();
    format!("[{}]", parts.join(", "))
}

/// A vector of two (z = 0) or three finite numbers.
fn vector(location: &str, field: &str, v: &[f64]) -> Result<Vector3<f64>, ModelError> {
    let out = match v {
        [x, y] => Vector3::new(*x, *y, 0.0),
        [x, y, z] => Vector3::new(*x, *y, *z),
        _ => {
            return Err(ModelError::field(
                location,
                field,
                "a vector of 2 or 3 numbers",
                format_vector(v),
            ));
        }
    };
    if out.iter().all(|x| x.is_finite()) {
        Ok(out)
    } else {
        Err(ModelError::field(location, field, "a vector of finite numbers", format_vector(v)))
    }
}

fn check_coordinate(name: &str, taken: &[String]) -> Result<(), ModelError> {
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
    } else if taken.iter().any(|t| t == name) {
        Some("two coordinates have this name".into())
    } else {
        None
    };
    match problem {
        Some(problem) => Err(ModelError::Coordinate { name: name.to_owned(), problem }),
        None => Ok(()),
    }
}

fn road(r: &RoadDescription, dir: &Path) -> Result<RoadProfile, ModelError> {
    match r {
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

fn run_settings(d: &ModelDescription) -> Result<RunSettings, ModelError> {
    let r = &d.run;
    for (field, value) in [("speed", r.speed), ("start_x", r.start_x)] {
        if !value.is_finite() {
            return Err(ModelError::field("run", field, "a finite number", value));
        }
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
        step: r.step,
        end_time: r.end_time,
        integrator: r.integrator,
    };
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
