//! The model file: serde types that mirror the TOML a user writes.
//!
//! Every table rejects unknown keys, so a misspelt key is an error rather
//! than a silently ignored line. Numbers are checked later, by
//! [`Model::new`](crate::Model::new), which names the offending field.
//!
//! All geometry is given in the basebody's frame (origin at its mass
//! centre, X forward, and Y up in a planar model, Y left and Z up in a
//! spatial one) at the *reference configuration*: the basebody at the
//! origin and every joint variable zero. Vectors are `[x, y]` or
//! `[x, y, z]` in a planar model, `[x, y, z]` in a spatial one.

use serde::{Deserialize, Serialize};
use vehsim_forces::{
    AsymmetricDamper, BilinearSpring, DamperLaw, ForceTable, Interpolation, ParameterError,
    PointFollowerTire, RoadClass, SpringLaw, Track,
};
use vehsim_integrate::IntegratorKind;
use vehsim_kinematics::JointKind;

use crate::{ModelError, Space};

/// A whole model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelDescription {
    /// A short name, used in output and plots.
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// A planar model (the default: the X-Y plane, Y up) or a spatial one
    /// (ISO 8855 axes, Z up, a basebody with six degrees of freedom).
    #[serde(default, skip_serializing_if = "Space::is_planar")]
    pub space: Space,
    /// Gravitational acceleration, pointing down (-Y planar, -Z spatial), m/s².
    #[serde(default = "standard_gravity")]
    pub gravity: f64,
    /// The bodies; exactly one is the basebody.
    pub bodies: Vec<BodyDescription>,
    /// The joints, one per body other than the basebody.
    #[serde(default)]
    pub joints: Vec<JointDescription>,
    /// Springs along joints.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub springs: Vec<SpringDescription>,
    /// Dampers along joints.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dampers: Vec<DamperDescription>,
    /// Tires on bodies.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tires: Vec<TireDescription>,
    /// Cut constraints closing the tree's loops.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub constraints: Vec<ConstraintDescription>,
    /// Springs (and dampers) between two body points.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub point_springs: Vec<PointSpringDescription>,
    /// Dampers between two body points.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub point_dampers: Vec<PointDamperDescription>,
    /// Constant generalized forces on joints.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub actuators: Vec<ActuatorDescription>,
    /// The initial state, instead of the static equilibrium.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<InitialDescription>,
    /// Published values a run should reach (a benchmark's reference
    /// solution), which `vehsim compare` checks every method against.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceDescription>,
    /// The road under the tires.
    #[serde(default)]
    pub road: RoadDescription,
    /// How to run the model.
    pub run: RunDescription,
}

impl ModelDescription {
    /// Parses a model file's text. Only the shape is checked here (unknown
    /// keys, missing fields, wrong types); [`Model::new`](crate::Model::new)
    /// checks the numbers and names.
    ///
    /// # Errors
    /// [`ModelError::Syntax`] with the line and column of the mistake.
    pub fn from_toml(text: &str) -> Result<Self, ModelError> {
        toml::from_str(text).map_err(|e| ModelError::syntax(text, &e))
    }

    /// Writes the description as TOML that [`from_toml`](Self::from_toml)
    /// reads back to an equal description.
    ///
    /// # Errors
    /// When a value cannot be written as TOML.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(self)
    }

    /// The files the model reads besides its own (road tables), as
    /// written: relative to the model file's folder. What a model is made
    /// of is its text and these files' contents (a sweep's fingerprint
    /// covers both).
    pub fn files(&self) -> Vec<&str> {
        let mut files = Vec::new();
        self.road.files(&mut files);
        files
    }
}

impl RoadDescription {
    fn files<'a>(&'a self, out: &mut Vec<&'a str>) {
        match self {
            Self::Table { file: Some(file), .. } => out.push(file),
            Self::Tracks { left, right } => {
                left.files(out);
                right.files(out);
            }
            _ => {}
        }
    }
}

fn standard_gravity() -> f64 {
    9.81
}

/// A rigid body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyDescription {
    /// Unique name.
    pub name: String,
    /// True for the one moving basebody (the chassis).
    #[serde(default, skip_serializing_if = "is_false")]
    pub basebody: bool,
    /// Mass, kg.
    pub mass: f64,
    /// About the mass centre, kg·m²: the moment of inertia about Z (a
    /// planar model) or the inertia tensor in the basebody's axes (a
    /// spatial model).
    pub inertia: InertiaDescription,
    /// The mass centre at the reference configuration (not for the
    /// basebody, whose frame is at its mass centre). Default: the point of
    /// the body's joint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_centre: Option<Vec<f64>>,
    /// True for a basebody held to the ground at the origin (a mechanism,
    /// a test rig): its coordinates become constraint rows.
    #[serde(default, skip_serializing_if = "is_false")]
    pub fixed: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// A body's inertia about its mass centre, as a model file gives it: a
/// number, a table of the tensor's entries, or three rows. (Read by the
/// shape of the value, so a misspelt entry of a table is reported by name.)
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum InertiaDescription {
    /// The moment of inertia about Z, kg·m² (planar models).
    Moment(f64),
    /// The tensor by its entries (spatial models).
    Tensor(InertiaTensor),
    /// The tensor as three rows (spatial models; checked for symmetry).
    Rows([[f64; 3]; 3]),
}

impl<'de> Deserialize<'de> for InertiaDescription {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
        struct Shape;
        impl<'de> serde::de::Visitor<'de> for Shape {
            type Value = InertiaDescription;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(
                    "a moment of inertia about Z (a number, in a planar model) or an inertia \
                     tensor (in a spatial model: a table { xx, yy, zz, xy, xz, yz } or three rows \
                     of three numbers)",
                )
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
                Ok(InertiaDescription::Moment(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
                Ok(InertiaDescription::Moment(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Self::Value, E> {
                Ok(InertiaDescription::Moment(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                seq: A,
            ) -> Result<Self::Value, A::Error> {
                Deserialize::deserialize(SeqAccessDeserializer::new(seq))
                    .map(InertiaDescription::Rows)
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<Self::Value, A::Error> {
                Deserialize::deserialize(MapAccessDeserializer::new(map))
                    .map(InertiaDescription::Tensor)
            }
        }
        deserializer.deserialize_any(Shape)
    }
}

impl From<f64> for InertiaDescription {
    fn from(moment: f64) -> Self {
        Self::Moment(moment)
    }
}

/// An inertia tensor by its entries, kg·m², in the basebody's axes at the
/// reference configuration: the moments `xx`, `yy`, `zz` on the diagonal
/// and the off-diagonal entries `xy`, `xz`, `yz` of the tensor itself
/// (minus the products of inertia, `I_xy = -∫ x y dm`), zero by default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaTensor {
    /// `I_xx`.
    pub xx: f64,
    /// `I_yy`.
    pub yy: f64,
    /// `I_zz`.
    pub zz: f64,
    /// `I_xy = I_yx`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub xy: f64,
    /// `I_xz = I_zx`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub xz: f64,
    /// `I_yz = I_zy`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub yz: f64,
}

impl InertiaTensor {
    /// The tensor's rows.
    pub fn rows(&self) -> [[f64; 3]; 3] {
        [[self.xx, self.xy, self.xz], [self.xy, self.yy, self.yz], [self.xz, self.yz, self.zz]]
    }
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// The joint kinds, as written in a model file
/// (`shared/spec/closed-loops.md`): revolute and translational (one
/// coordinate each: the paper's ε = 0 and 1), and, in spatial models,
/// spherical (3), universal (2) and cylindrical (2); fixed (0) welds two
/// bodies into one. The joints of several coordinates are written as
/// chains of revolute and translational joints through massless bodies
/// (`docs/loops.md`, "Joints of several degrees of freedom").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JointKindDescription {
    /// Rotation about the axis (ε = 0).
    Revolute,
    /// Translation along the axis (ε = 1).
    Translational,
    /// Rotation about a point: Cardan angles about the global X, Y and Z
    /// axes of the reference configuration, in that order (singular when
    /// the second is ±90°).
    Spherical,
    /// Rotation about `axis`, then about `axis_b` (perpendicular to it,
    /// through the same point).
    Universal,
    /// Translation along the axis, then rotation about it.
    Cylindrical,
    /// No relative motion: the child is welded to the parent (its mass
    /// and inertia added to the parent's).
    Fixed,
}

impl JointKindDescription {
    /// The joint kind of a one-coordinate joint (none for the others).
    pub fn single(self) -> Option<JointKind> {
        match self {
            Self::Revolute => Some(JointKind::Revolute),
            Self::Translational => Some(JointKind::Translational),
            _ => None,
        }
    }

    /// The number of coordinates it carries.
    pub fn coordinates(self) -> usize {
        match self {
            Self::Revolute | Self::Translational => 1,
            Self::Universal | Self::Cylindrical => 2,
            Self::Spherical => 3,
            Self::Fixed => 0,
        }
    }

    /// Its name in a model file.
    pub fn name(self) -> &'static str {
        match self {
            Self::Revolute => "revolute",
            Self::Translational => "translational",
            Self::Spherical => "spherical",
            Self::Universal => "universal",
            Self::Cylindrical => "cylindrical",
            Self::Fixed => "fixed",
        }
    }
}

/// A joint: `child` moves relative to `parent`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointDescription {
    /// Unique name.
    pub name: String,
    /// Revolute or translational.
    pub kind: JointKindDescription,
    /// The body it hangs from.
    pub parent: String,
    /// The body it carries.
    pub child: String,
    /// A point on the joint axis (the attachment point on the parent), at
    /// the reference configuration.
    pub point: Vec<f64>,
    /// The axis. In a planar model: along Z for a revolute joint (the
    /// default), in the X-Y plane for a translational one; in a spatial
    /// model any direction, always given (none for a spherical or fixed
    /// joint). The joint variable grows along it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Vec<f64>>,
    /// A universal joint's second axis, perpendicular to `axis`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis_b: Option<Vec<f64>>,
    /// The name of the joint variable in outputs. Default: `d_K`
    /// (translational) or `phi_K` (revolute), with `K` the 1-based position
    /// of the child in the list of bodies. A joint of several variables
    /// names them after it (default: after the joint): `NAME_x`, `NAME_y`,
    /// `NAME_z` (spherical), `NAME_1`, `NAME_2` (universal), `NAME_d`,
    /// `NAME_phi` (cylindrical).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordinate: Option<String>,
}

/// A bilinear spring along a joint's variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringDescription {
    /// A name for messages (default: `springs[K]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The joint it acts along.
    pub joint: String,
    /// Stiffness within the knee, N/m (N·m/rad on a revolute joint).
    pub stiffness: f64,
    /// The joint variable at which the spring is relaxed, m (rad).
    pub free_length: f64,
    /// The deformation beyond which the stiffness changes (none: linear).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub knee: Option<f64>,
    /// Stiffness beyond the knee over stiffness within it (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_ratio: Option<f64>,
}

impl SpringDescription {
    /// The force law.
    pub fn law(&self) -> BilinearSpring {
        bilinear(self.stiffness, self.free_length, self.knee, self.stiffness_ratio)
    }
}

/// A bilinear spring as a model file gives one (the ratio 1 when absent:
/// linear).
fn bilinear(
    stiffness: f64,
    free_length: f64,
    knee: Option<f64>,
    ratio: Option<f64>,
) -> BilinearSpring {
    BilinearSpring { stiffness, free_length, knee, stiffness_ratio: ratio.unwrap_or(1.0) }
}

/// An asymmetric damper along a joint's variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamperDescription {
    /// A name for messages (default: `dampers[K]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The joint it acts along.
    pub joint: String,
    /// Coefficient in rebound (extension), N·s/m.
    pub rebound: f64,
    /// Coefficient in compression, N·s/m.
    pub compression: f64,
}

impl DamperDescription {
    /// The force law.
    pub fn law(&self) -> AsymmetricDamper {
        AsymmetricDamper { rebound: self.rebound, compression: self.compression }
    }
}

/// A point-follower tire on a body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TireDescription {
    /// A name for messages (default: `tires[K]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The body carrying the wheel.
    pub body: String,
    /// The wheel centre at the reference configuration (default: the
    /// body's mass centre).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec<f64>>,
    /// The track the wheel rolls on, `left` or `right` (a spatial model on
    /// a two-track road).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track: Option<Track>,
    /// Radius, m.
    pub radius: f64,
    /// Radial stiffness, N/m.
    pub stiffness: f64,
    /// Radial damping, N·s/m.
    pub damping: f64,
}

impl TireDescription {
    /// The force law.
    pub fn law(&self) -> PointFollowerTire {
        PointFollowerTire { radius: self.radius, stiffness: self.stiffness, damping: self.damping }
    }
}

/// The road profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RoadDescription {
    /// `h = 0`.
    Flat {},
    /// One haversine bump: `h = H/2 (1 - cos(2π (x - start) / length))` on
    /// `[start, start + length]`.
    Bump {
        /// Peak height `H`, m.
        height: f64,
        /// Length, m.
        length: f64,
        /// Where it starts, m.
        start: f64,
    },
    /// A measured profile: `(distance, height)` points, inline or from a
    /// CSV file (relative to the model file).
    Table {
        /// A CSV file of two columns, distance and height.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        file: Option<String>,
        /// The points, inline.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        points: Option<Vec<[f64; 2]>>,
        /// Linear (default) or cubic.
        #[serde(default)]
        interpolation: Interpolation,
    },
    /// An ISO 8608 random road (`shared/spec/ride.md`): a class or an
    /// explicit `Gd(n0)`, synthesized from `x = 0` over `length` metres by
    /// `harmonics` harmonics in `band`, phases from `seed`; in a spatial
    /// model, two correlated tracks `track_width` apart (or one profile
    /// under every wheel without it).
    Iso8608 {
        /// The class, `"A"` to `"H"` (its geometric mean).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        class: Option<RoadClass>,
        /// `Gd(n0)` instead of a class, m³ (`n0 = 0.1` cycles/m).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gd_n0: Option<f64>,
        /// The phases' seed, a non-negative integer.
        #[serde(deserialize_with = "seed")]
        seed: i64,
        /// The synthesized length, m.
        length: f64,
        /// `[n_min, n_max]`, cycles/m (default `[0.011, 2.83]`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        band: Option<[f64; 2]>,
        /// The number of harmonics (default 1000).
        #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "harmonics")]
        harmonics: Option<i64>,
        /// The distance between the left and right tracks, m (spatial
        /// models: two correlated tracks).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        track_width: Option<f64>,
        /// The coherence model's `[Ω_p, p]` (rad/m; default the class's,
        /// classes A-E; F-H and an explicit `Gd(n0)` uncorrelated).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        coherence: Option<[f64; 2]>,
    },
    /// A profile per track (a spatial model): `[road.left]` and
    /// `[road.right]`, each flat, a bump, a table or a random road.
    Tracks {
        /// Under the left wheels.
        left: Box<RoadDescription>,
        /// Under the right wheels.
        right: Box<RoadDescription>,
    },
}

impl Default for RoadDescription {
    fn default() -> Self {
        Self::Flat {}
    }
}

/// The run: initial state, step, duration and integrator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunDescription {
    /// Initial forward speed of every body, m/s (`ẋ_B`).
    pub speed: f64,
    /// Initial `x_B`, m (the vehicle starts at rest in static equilibrium
    /// there); in a spatial model the distance along the heading.
    #[serde(default)]
    pub start_x: f64,
    /// The direction of travel, rad from X toward Y (a spatial model): the
    /// chassis starts at this yaw, moving along it, and the road runs along
    /// it. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
    /// Fixed time step, s.
    pub step: f64,
    /// Duration, s.
    pub end_time: f64,
    /// The integrator.
    #[serde(default)]
    pub integrator: IntegratorKind,
    /// The largest joint or basebody rate, m/s or rad/s, beyond which the
    /// run stops as diverged (default 1e3: far beyond any road vehicle; a
    /// fast mechanism raises it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_rate: Option<f64>,
    /// The largest acceleration, m/s² or rad/s², likewise (default 1e6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_acceleration: Option<f64>,
}

/// A whole number, the field named when the value is another kind of
/// number (an enum's buffered content carries no field names of its own).
fn whole<'de, D: serde::Deserializer<'de>>(d: D, field: &'static str) -> Result<i64, D::Error> {
    struct Whole(&'static str);
    impl serde::de::Visitor<'_> for Whole {
        type Value = i64;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "{}: an integer", self.0)
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<i64, E> {
            Ok(v)
        }
        fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<i64, E> {
            i64::try_from(v).map_err(|_| {
                E::custom(format!("{} must be an integer below 2^63, got {v}", self.0))
            })
        }
        fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<i64, E> {
            Err(E::custom(format!("{} must be an integer, got {v}", self.0)))
        }
    }
    d.deserialize_any(Whole(field))
}

fn seed<'de, D: serde::Deserializer<'de>>(d: D) -> Result<i64, D::Error> {
    whole(d, "seed")
}

fn harmonics<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<i64>, D::Error> {
    whole(d, "harmonics").map(Some)
}

/// What a cut constraint holds (`shared/spec/closed-loops.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ConstraintKind {
    /// The two points coincide (3 rows; 2 in a planar model).
    Spherical,
    /// A revolute joint: in a planar model the two points coincide (2
    /// rows); in a spatial one the axes stay aligned too (5 rows).
    Revolute,
    /// A universal joint (spatial models): the points coincide and the
    /// two bodies' axes stay normal to each other (4 rows).
    Universal,
    /// The two points stay a fixed distance apart (1 row).
    Distance,
}

/// A cut constraint between points of two bodies (`"ground"` for the
/// world), each given at the reference configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintDescription {
    /// A name for messages and for `model check`.
    pub name: String,
    /// What it holds.
    pub kind: ConstraintKind,
    /// The first body, or `"ground"`.
    pub body_a: String,
    /// The first body's point at the reference configuration.
    pub point_a: Vec<f64>,
    /// The second body, or `"ground"`.
    pub body_b: String,
    /// The second body's point at the reference configuration (default:
    /// `point_a`, for a joint that is closed there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point_b: Option<Vec<f64>>,
    /// A distance constraint's length, m (default: the points' distance at
    /// the reference configuration).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// A spatial revolute's axis, or a universal joint's axis on
    /// `body_a`, at the reference configuration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Vec<f64>>,
    /// A universal joint's axis on `body_b` (normal to `axis` where the
    /// joint is closed), or a revolute's on `body_b` when the loop is open
    /// at the reference configuration (default: `axis`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis_b: Option<Vec<f64>>,
}

/// A spring, with an optional linear damper beside it, along the line
/// between points of two bodies (`"ground"` for the world), pushing them
/// apart when compressed below its free length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSpringDescription {
    /// A name for messages.
    pub name: String,
    /// The first body, or `"ground"`.
    pub body_a: String,
    /// The first point at the reference configuration.
    pub point_a: Vec<f64>,
    /// The second body, or `"ground"`.
    pub body_b: String,
    /// The second point at the reference configuration.
    pub point_b: Vec<f64>,
    /// Stiffness within the knee, N/m (a linear or bilinear spring).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// The length at which the spring is relaxed, m.
    pub free_length: f64,
    /// The deformation beyond which the stiffness changes (none: linear).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub knee: Option<f64>,
    /// Stiffness beyond the knee over stiffness within it (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_ratio: Option<f64>,
    /// Instead of `stiffness`: `[deflection l − l0 (m), force (N)]`
    /// points, the force pushing the points apart `−table(l − l0)`,
    /// interpolated linearly and extrapolated by the end segments.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<Vec<[f64; 2]>>,
    /// A linear damper along the same line, N·s/m (default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
}

/// A damper between two body points (either may be the ground), along
/// the line between them: linear (`damping`), asymmetric (`rebound` as
/// the length grows, `compression` as it shrinks) or a `table` of force
/// against the rate `l̇`; the force pushing the points apart is `−F(l̇)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointDamperDescription {
    /// A name for messages.
    pub name: String,
    /// The first body, or `"ground"`.
    pub body_a: String,
    /// The first point at the reference configuration.
    pub point_a: Vec<f64>,
    /// The second body, or `"ground"`.
    pub body_b: String,
    /// The second point at the reference configuration.
    pub point_b: Vec<f64>,
    /// A linear damper's coefficient, N·s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// An asymmetric damper's coefficient as the length grows, N·s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rebound: Option<f64>,
    /// An asymmetric damper's coefficient as the length shrinks, N·s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compression: Option<f64>,
    /// `[rate l̇ (m/s), force (N)]` points, interpolated linearly and
    /// extrapolated by the end segments.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<Vec<[f64; 2]>>,
}

impl PointSpringDescription {
    /// The spring's law along the points' distance: linear or bilinear
    /// with `stiffness`, or the `table`.
    ///
    /// # Errors
    /// Neither or both given, a knee or ratio with a table, a table that
    /// is not a function of increasing deflection.
    pub fn law(&self) -> Result<SpringLaw, ParameterError> {
        match (self.stiffness, &self.table) {
            (Some(k), None) => Ok(SpringLaw::Bilinear(bilinear(
                k,
                self.free_length,
                self.knee,
                self.stiffness_ratio,
            ))),
            (None, Some(points)) => {
                if self.knee.is_some() || self.stiffness_ratio.is_some() {
                    return Err(ParameterError {
                        field: "knee",
                        value: self.knee.or(self.stiffness_ratio).unwrap_or_default(),
                        expected: "absent for a table spring (knee and stiffness_ratio shape a \
                                   bilinear one)",
                    });
                }
                Ok(SpringLaw::Table {
                    free_length: self.free_length,
                    table: ForceTable::new(points.clone())?,
                })
            }
            (Some(k), Some(_)) => Err(ParameterError {
                field: "stiffness",
                value: k,
                expected: "absent when a table is given (the spring is bilinear or a table)",
            }),
            (None, None) => Err(ParameterError {
                field: "stiffness",
                value: f64::NAN,
                expected: "given, or a table of force against deflection",
            }),
        }
    }
}

impl PointDamperDescription {
    /// The damper's law along the points' distance.
    ///
    /// # Errors
    /// No law or more than one, an asymmetric damper missing a coefficient.
    pub fn law(&self) -> Result<DamperLaw, ParameterError> {
        let asymmetric = self.rebound.is_some() || self.compression.is_some();
        let laws = usize::from(self.damping.is_some())
            + usize::from(asymmetric)
            + usize::from(self.table.is_some());
        if laws != 1 {
            return Err(ParameterError {
                field: "damping",
                value: laws as f64,
                expected: "one law: damping (linear), rebound and compression (asymmetric), or a \
                           table of force against rate",
            });
        }
        Ok(match (self.damping, &self.table) {
            (Some(c), _) => DamperLaw::Linear(c),
            (_, Some(points)) => DamperLaw::Table(ForceTable::new(points.clone())?),
            _ => match (self.rebound, self.compression) {
                (Some(rebound), Some(compression)) => {
                    DamperLaw::Asymmetric(AsymmetricDamper { rebound, compression })
                }
                (r, _) => {
                    return Err(ParameterError {
                        field: if r.is_none() { "rebound" } else { "compression" },
                        value: f64::NAN,
                        expected: "given with the other (an asymmetric damper has both)",
                    });
                }
            },
        })
    }
}

/// A constant generalized force on a joint: a torque on a revolute joint, a
/// force on a translational one, on the child body and reacting on its
/// parent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorDescription {
    /// A name for messages (default: `actuators[K]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The joint it drives.
    pub joint: String,
    /// The force, N (N·m on a revolute joint), along the joint's variable.
    pub force: f64,
}

/// Published values of a run at one time (`[reference]`): a benchmark's
/// reference solution, which `vehsim compare` checks every method
/// against.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceDescription {
    /// Where the values come from.
    pub source: String,
    /// When, s (a time the run reaches).
    pub time: f64,
    /// How far a run may be from each value (in its units), at most.
    pub tolerance: f64,
    /// The values by output column (`beta`, `beta_dot`, ...).
    pub values: std::collections::BTreeMap<String, f64>,
}

/// The initial state of a run that does not start from the static
/// equilibrium: joint positions and rates by coordinate name (the
/// basebody's too). Positions not given start at zero and, with loops, are
/// found by Newton's method on the constraints with the given ones kept;
/// rates not given start at zero.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialDescription {
    /// Positions by coordinate name, m or rad.
    #[serde(default)]
    pub positions: std::collections::BTreeMap<String, f64>,
    /// Rates by coordinate name, m/s or rad/s.
    #[serde(default)]
    pub rates: std::collections::BTreeMap<String, f64>,
}
