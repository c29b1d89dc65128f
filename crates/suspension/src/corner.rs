//! A model's corners: each tire's wheel, the bodies and coordinates that
//! move it when the chassis is held, and the suspension's geometry (its
//! arms, a strut) as the model file describes it.

use std::collections::{BTreeSet, HashMap};

use nalgebra::Vector3;
use vehsim_kinematics::KinematicState;
use vehsim_model::{ConstraintKind, JointKindDescription, Model, ModelDescription};
use vehsim_topology::BodyIndex;

use crate::KinematicsError;

/// Which side of the vehicle a corner is on (the sign of its wheel
/// centre's `y` at the design pose, ISO 8855: `+y` is left).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// `y > 0`.
    Left,
    /// `y < 0`.
    Right,
}

impl Side {
    /// `left` or `right`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Left => "left",
            Self::Right => "right",
        }
    }

    /// `+1` on the left, `−1` on the right: outboard along `y`.
    pub fn sign(self) -> f64 {
        match self {
            Self::Left => 1.0,
            Self::Right => -1.0,
        }
    }
}

/// A point fixed on a body: its coordinates in the body's frame, from the
/// design pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Fixed {
    pub body: BodyIndex,
    pub local: Vector3<f64>,
}

impl Fixed {
    /// The body's point at `p` (global, design pose `design`).
    pub fn at(design: &KinematicState, body: BodyIndex, p: &Vector3<f64>) -> Self {
        let b = design.body(body);
        Self { body, local: b.rotation.transpose() * (p - b.origin) }
    }

    /// Where it is in `state`.
    pub fn position(&self, state: &KinematicState) -> Vector3<f64> {
        let b = state.body(self.body);
        b.origin + b.rotation * self.local
    }

    /// Its velocity in `state`.
    pub fn velocity(&self, state: &KinematicState) -> Vector3<f64> {
        let b = state.body(self.body);
        b.point_velocity(&self.position(state))
    }
}

/// A control arm: a revolute joint to the chassis about a fixed line, and
/// a ball joint on the wheel's body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Arm {
    /// A point of the inner axis and its direction (fixed: the chassis is
    /// held).
    pub pivot: Vector3<f64>,
    pub axis: Vector3<f64>,
    /// The ball joint, on the wheel's body.
    pub ball: Fixed,
}

/// The suspension's linkage, as far as the K&C quantities need it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Geometry {
    /// Two arms (a double wishbone): the kingpin through their ball joints.
    Wishbones { lower: Arm, upper: Arm },
    /// One arm and a strut the wheel's body slides on (a MacPherson
    /// strut): the kingpin from the arm's ball joint to the strut's top
    /// mount.
    Strut {
        arm: Arm,
        /// The strut's mount on the chassis (fixed).
        top: Vector3<f64>,
        /// The strut's axis, on the strut body.
        strut: BodyIndex,
        axis: Vector3<f64>,
    },
    /// Neither (a translational strut, a trailing arm): no kingpin and no
    /// roll centre.
    Plain,
}

/// A force element acting on a corner, whose motion ratio is reported.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Element {
    /// Between two body points (or a body point and the ground).
    Points { name: String, a: Endpoint, b: Endpoint },
    /// Along a joint variable: its length changes as the coordinate.
    Joint { name: String, velocity: usize },
}

/// One end of a point element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Endpoint {
    Body(Fixed),
    Ground(Vector3<f64>),
}

impl Endpoint {
    pub fn position(&self, state: &KinematicState) -> Vector3<f64> {
        match self {
            Self::Body(f) => f.position(state),
            Self::Ground(p) => *p,
        }
    }

    pub fn velocity(&self, state: &KinematicState) -> Vector3<f64> {
        match self {
            Self::Body(f) => f.velocity(state),
            Self::Ground(_) => Vector3::zeros(),
        }
    }
}

/// A wheel of the model and what moves it with the chassis held.
#[derive(Debug, Clone, PartialEq)]
pub struct Corner {
    /// The tire's name less a leading `tire_` (`fl` for `tire_fl`).
    pub(crate) name: String,
    pub(crate) tire: String,
    /// The wheel's body and centre.
    pub(crate) wheel: Fixed,
    /// The tire's radius, m.
    pub(crate) radius: f64,
    /// The body held (the chassis, or a rig's sprung mass).
    pub(crate) chassis: BodyIndex,
    /// The joint velocities (= joint positions less the basebody's) that
    /// move with the wheel.
    pub(crate) velocities: Vec<usize>,
    pub(crate) side: Side,
    /// The wheel's spin axis in its body's frame, outboard.
    pub(crate) spin: Vector3<f64>,
    pub(crate) geometry: Geometry,
    pub(crate) elements: Vec<Element>,
    /// The bodies of the corner (for their weights).
    pub(crate) bodies: Vec<BodyIndex>,
}

impl Corner {
    /// The corner's name (`fl`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its tire's name (`tire_fl`).
    pub fn tire(&self) -> &str {
        &self.tire
    }

    /// Its side.
    pub fn side(&self) -> Side {
        self.side
    }

    /// The body held while it travels.
    pub fn chassis(&self) -> BodyIndex {
        self.chassis
    }

    /// The generalized velocities (indices in the model's `dofs`) that
    /// move with its wheel.
    pub fn velocities(&self) -> &[usize] {
        &self.velocities
    }

    /// The names of the force elements whose motion ratios are reported,
    /// in order.
    pub fn element_names(&self) -> Vec<String> {
        self.elements
            .iter()
            .map(|e| match e {
                Element::Points { name, .. } | Element::Joint { name, .. } => name.clone(),
            })
            .collect()
    }

    /// Whether the corner has a kingpin axis and a roll centre (arms, or
    /// an arm and a strut).
    pub fn has_linkage(&self) -> bool {
        self.geometry != Geometry::Plain
    }
}

/// The corner of each tire of `model` at the design pose `design`.
pub(crate) fn corners(
    model: &Model,
    design: &KinematicState,
) -> Result<Vec<Corner>, KinematicsError> {
    let topology = model.topology();
    let tree = model.tree();
    let closure = model.loops().closure();
    let nvb = tree.basebody().nv();
    let cuts: Vec<(Option<BodyIndex>, Option<BodyIndex>)> =
        closure.cuts().iter().map(|c| (c.a.body, c.b.body)).collect();
    let description = model.description();
    let welded = description.map(welds).unwrap_or_default();
    let index = |name: &str| -> Option<BodyIndex> {
        let mut name = name;
        while let Some(parent) = welded.get(name) {
            name = parent;
        }
        topology.body_index(name)
    };
    let mut out = Vec::new();
    for tire in model.tires() {
        let wheel_body = tire.body;
        let chassis = held_body(model, wheel_body, &cuts)?;
        let members = members(model, chassis, wheel_body, &cuts);
        let mut velocities: Vec<usize> = members.iter().map(|&b| nvb + b - 1).collect();
        velocities.sort_unstable();
        let centre =
            design.body(wheel_body).mass_centre() + design.body(wheel_body).rotation * tire.offset;
        let wheel = Fixed::at(design, wheel_body, &centre);
        let side = if centre.y >= 0.0 { Side::Left } else { Side::Right };
        let spin = design.body(wheel_body).rotation.transpose() * Vector3::y() * side.sign();
        let geometry = match description {
            Some(d) => geometry(d, &index, design, chassis, wheel_body),
            None => Geometry::Plain,
        };
        let elements = elements(model, design, &members);
        let name = tire.name.strip_prefix("tire_").unwrap_or(&tire.name).to_owned();
        out.push(Corner {
            name,
            tire: tire.name.clone(),
            wheel,
            radius: tire.law.radius,
            chassis,
            velocities,
            side,
            spin,
            geometry,
            elements,
            bodies: members.into_iter().collect(),
        });
    }
    Ok(out)
}

/// The welded bodies of a description: child → parent.
fn welds(d: &ModelDescription) -> HashMap<String, String> {
    d.joints
        .iter()
        .filter(|j| j.kind == JointKindDescription::Fixed)
        .map(|j| (j.child.clone(), j.parent.clone()))
        .collect()
}

/// The lowest common ancestor of `a` and `b`.
fn common_ancestor(model: &Model, a: BodyIndex, b: BodyIndex) -> BodyIndex {
    let topology = model.topology();
    let path: BTreeSet<BodyIndex> = topology.path_to_basebody(a).collect();
    topology.path_to_basebody(b).find(|k| path.contains(k)).unwrap_or(0)
}

/// The child of `ancestor` on the path from `body` up to it.
fn child_towards(model: &Model, ancestor: BodyIndex, body: BodyIndex) -> Option<BodyIndex> {
    let topology = model.topology();
    topology.path_to_basebody(body).find(|&k| topology.parent(k) == Some(ancestor))
}

/// The body held while the wheel of `wheel` travels: the lowest ancestor
/// of the wheel at which every loop through the wheel's side of the tree
/// closes (the chassis of a double wishbone, a rig's sprung mass of a
/// MacPherson strut), at least the wheel's parent.
fn held_body(
    model: &Model,
    wheel: BodyIndex,
    cuts: &[(Option<BodyIndex>, Option<BodyIndex>)],
) -> Result<BodyIndex, KinematicsError> {
    let topology = model.topology();
    let mut chassis = topology.parent(wheel).ok_or_else(|| KinematicsError::Corner {
        corner: topology.body_name(wheel).to_owned(),
        problem: "its tire is on the basebody: there is no suspension to move".into(),
    })?;
    loop {
        let members = members(model, chassis, wheel, cuts);
        let mut moved = false;
        for &(a, b) in cuts {
            for (this, other) in [(a, b), (b, a)] {
                let Some(this) = this else { continue };
                if !members.contains(&this) {
                    continue;
                }
                match other {
                    Some(o) if o == chassis || members.contains(&o) => {}
                    Some(o) if topology.on_path(o, chassis) && o != chassis => {
                        // Below the chassis on another branch: `members`
                        // takes it in (the cut joins the branches).
                    }
                    Some(o) => {
                        let up = common_ancestor(model, chassis, o);
                        if up != chassis {
                            chassis = up;
                            moved = true;
                        }
                    }
                    None => {
                        // A loop to the ground: held with the basebody.
                        if chassis != 0 {
                            chassis = 0;
                            moved = true;
                        }
                    }
                }
            }
        }
        if !moved {
            return Ok(chassis);
        }
    }
}

/// The bodies that move with the wheel when `chassis` is held: the
/// chassis' child subtree holding the wheel, and every sibling subtree a
/// cut joins to it.
fn members(
    model: &Model,
    chassis: BodyIndex,
    wheel: BodyIndex,
    cuts: &[(Option<BodyIndex>, Option<BodyIndex>)],
) -> BTreeSet<BodyIndex> {
    let topology = model.topology();
    let subtree = |root: BodyIndex| -> Vec<BodyIndex> {
        let mut out = vec![root];
        let mut k = 0;
        while k < out.len() {
            out.extend_from_slice(topology.children(out[k]));
            k += 1;
        }
        out
    };
    let mut roots: BTreeSet<BodyIndex> = BTreeSet::new();
    let mut members: BTreeSet<BodyIndex> = BTreeSet::new();
    let Some(first) = child_towards(model, chassis, wheel) else { return members };
    roots.insert(first);
    members.extend(subtree(first));
    loop {
        let mut added = false;
        for &(a, b) in cuts {
            for (this, other) in [(a, b), (b, a)] {
                let (Some(this), Some(other)) = (this, other) else { continue };
                if !members.contains(&this) || members.contains(&other) || other == chassis {
                    continue;
                }
                if let Some(root) = child_towards(model, chassis, other)
                    && roots.insert(root)
                {
                    members.extend(subtree(root));
                    added = true;
                }
            }
        }
        if !added {
            return members;
        }
    }
}

fn vector(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v.get(2).copied().unwrap_or(0.0))
}

/// The arms and strut of the corner of `wheel` held at `chassis`, from the
/// model file's joints and cut constraints.
fn geometry(
    d: &ModelDescription,
    index: &dyn Fn(&str) -> Option<BodyIndex>,
    design: &KinematicState,
    chassis: BodyIndex,
    wheel: BodyIndex,
) -> Geometry {
    // Ball joints on the wheel's body, tree joints or cuts: (the other
    // body, the point).
    let spherical = d
        .joints
        .iter()
        .filter(|j| j.kind == JointKindDescription::Spherical)
        .map(|j| (&j.parent, &j.child, &j.point))
        .chain(
            d.constraints
                .iter()
                .filter(|c| c.kind == ConstraintKind::Spherical)
                .map(|c| (&c.body_a, &c.body_b, &c.point_a)),
        );
    let mut balls: Vec<(BodyIndex, Vector3<f64>)> = Vec::new();
    for (a, b, point) in spherical {
        match (index(a), index(b)) {
            (Some(a), Some(b)) if b == wheel => balls.push((a, vector(point))),
            (Some(a), Some(b)) if a == wheel => balls.push((b, vector(point))),
            _ => {}
        }
    }
    // Arms: a revolute to the chassis and a ball joint on the wheel.
    let mut arms: Vec<Arm> = balls
        .iter()
        .filter_map(|&(arm, ball)| {
            let joint = d.joints.iter().find(|j| {
                j.kind == JointKindDescription::Revolute
                    && index(&j.child) == Some(arm)
                    && index(&j.parent) == Some(chassis)
            })?;
            Some(Arm {
                pivot: vector(&joint.point),
                axis: vector(joint.axis.as_deref()?).normalize(),
                ball: Fixed::at(design, wheel, &ball),
            })
        })
        .collect();
    arms.sort_by(|a, b| a.ball.position(design).z.total_cmp(&b.ball.position(design).z));
    // A strut: a cylindrical joint between the wheel's body and a body
    // mounted on the chassis.
    let strut = d.joints.iter().find_map(|j| {
        if j.kind != JointKindDescription::Cylindrical {
            return None;
        }
        let (p, c) = (index(&j.parent)?, index(&j.child)?);
        let strut = if c == wheel && p != wheel {
            p
        } else if p == wheel && c != wheel {
            c
        } else {
            return None;
        };
        let mount = d
            .joints
            .iter()
            .find(|m| index(&m.child) == Some(strut) && index(&m.parent) == Some(chassis))?;
        let axis = vector(j.axis.as_deref()?).normalize();
        let b = design.body(strut);
        Some((vector(&mount.point), strut, b.rotation.transpose() * axis))
    });
    match (arms.as_slice(), strut) {
        ([lower, upper], _) => Geometry::Wishbones { lower: *lower, upper: *upper },
        ([arm], Some((top, strut, axis))) => Geometry::Strut { arm: *arm, top, strut, axis },
        _ => Geometry::Plain,
    }
}

/// The springs and dampers acting on the corner's bodies.
fn elements(model: &Model, design: &KinematicState, members: &BTreeSet<BodyIndex>) -> Vec<Element> {
    let nvb = model.tree().basebody().nv();
    let endpoint = |p: &vehsim_model::BodyPoint| match p.body {
        Some(b) => {
            let body = design.body(b);
            let global = body.mass_centre() + body.rotation * p.offset;
            Endpoint::Body(Fixed::at(design, b, &global))
        }
        None => Endpoint::Ground(p.offset),
    };
    let touches = |a: &vehsim_model::BodyPoint, b: &vehsim_model::BodyPoint| {
        [a.body, b.body].iter().any(|x| x.is_some_and(|k| members.contains(&k)))
    };
    let mut out = Vec::new();
    let points = model
        .point_springs()
        .iter()
        .map(|s| (&s.name, &s.a, &s.b))
        .chain(model.point_dampers().iter().map(|d| (&d.name, &d.a, &d.b)));
    for (name, a, b) in points.filter(|(_, a, b)| touches(a, b)) {
        out.push(Element::Points { name: name.clone(), a: endpoint(a), b: endpoint(b) });
    }
    // Joint springs and dampers by their file names (in the file's order).
    let topology = model.topology();
    let description = model.description();
    let springs =
        model.springs().iter().enumerate().map(|(k, s)| {
            (s.body, description.and_then(|d| d.springs.get(k)?.name.clone()), "spring")
        });
    let dampers =
        model.dampers().iter().enumerate().map(|(k, s)| {
            (s.body, description.and_then(|d| d.dampers.get(k)?.name.clone()), "damper")
        });
    for (body, given, what) in springs.chain(dampers).filter(|(b, ..)| members.contains(b)) {
        let name = given
            .unwrap_or_else(|| format!("{what} on {}", topology.joint_name(body).unwrap_or("?")));
        out.push(Element::Joint { name, velocity: nvb + body - 1 });
    }
    out
}
