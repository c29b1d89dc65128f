//! Joints of several degrees of freedom, and welds, written as the
//! one-coordinate joints every formulation takes
//! (`shared/spec/closed-loops.md`'s tree joints; `docs/loops.md`).
//!
//! The paper's formulations carry one coordinate per body (Eq. 15's DH
//! frames, ε = 0 or 1). A joint of `k > 1` coordinates becomes a chain of
//! `k` revolute or translational joints through `k − 1` massless bodies at
//! the joint's point:
//!
//! - spherical: revolutes about the global X, Y and Z axes of the reference
//!   configuration, so the child turns by `R_x(a) R_y(b) R_z(c)` relative
//!   to the parent (Cardan angles; singular when `b = ±90°`);
//! - universal: a revolute about `axis`, then one about `axis_b`;
//! - cylindrical: a translation along `axis`, then a rotation about it.
//!
//! A massless body adds nothing to the mass matrix, so the motion is the
//! multi-degree-of-freedom joint's exactly. A fixed joint welds the child
//! to the parent: one rigid body of their summed mass, mass centre and
//! inertia (parallel axes), the child's name standing for the parent
//! everywhere else in the file.

use std::collections::{HashMap, HashSet};

use nalgebra::{Matrix3, Vector3};
use vehsim_topology::escape;

use crate::Space;
use crate::description::{
    BodyDescription, InertiaDescription, InertiaTensor, JointDescription, JointKindDescription,
    ModelDescription,
};
use crate::error::ModelError;
use crate::model::{element_name, format_vector, vector};

/// A description with every joint of several coordinates written as a
/// chain of one-coordinate joints and every fixed joint welded, and the
/// massless bodies the chains run through.
#[derive(Debug, Clone)]
pub(crate) struct Expanded {
    pub description: ModelDescription,
    pub massless: HashSet<String>,
}

/// `d` with its joints of several coordinates and its welds written out
/// ([`Expanded`]); `None` when every joint has one coordinate.
///
/// # Errors
/// [`ModelError::Joint`] for a joint kind the model's space does not have,
/// a missing, zero or misplaced axis, a weld to the basebody, and a
/// spring, damper or actuator on a joint without exactly one coordinate.
pub(crate) fn expand(d: &ModelDescription) -> Result<Option<Expanded>, ModelError> {
    if d.joints.iter().all(|j| j.kind.coordinates() == 1 && j.axis_b.is_none()) {
        return Ok(None);
    }
    let problem =
        |joint: &str, problem: String| ModelError::Joint { joint: joint.to_owned(), problem };
    for j in &d.joints {
        if j.axis_b.is_some() && j.kind != JointKindDescription::Universal {
            return Err(problem(&j.name, "axis_b is for a universal joint only".into()));
        }
        if d.space == Space::Planar && j.kind.coordinates() > 1 {
            return Err(problem(
                &j.name,
                format!("a {} joint needs a spatial model (space = \"spatial\")", j.kind.name()),
            ));
        }
    }
    // Springs, dampers and actuators act along one joint variable.
    let single = |element: String, joint: &str| -> Result<(), ModelError> {
        match d.joints.iter().find(|j| j.name == joint) {
            Some(j) if j.kind.coordinates() != 1 => Err(problem(
                joint,
                format!(
                    "{element} acts along one joint variable, and a {} joint has {}",
                    j.kind.name(),
                    j.kind.coordinates()
                ),
            )),
            _ => Ok(()),
        }
    };
    for (k, s) in d.springs.iter().enumerate() {
        single(element_name("spring", "springs", k, &s.name), &s.joint)?;
    }
    for (k, s) in d.dampers.iter().enumerate() {
        single(element_name("damper", "dampers", k, &s.name), &s.joint)?;
    }
    for (k, a) in d.actuators.iter().enumerate() {
        single(element_name("actuator", "actuators", k, &a.name), &a.joint)?;
    }

    let mut out = d.clone();
    let mut massless = HashSet::new();
    weld(&mut out)?;
    let mut bodies = Vec::with_capacity(out.bodies.len());
    let mut joints = Vec::with_capacity(out.joints.len());
    // Each body's joint (the first naming it; a second parent, or a joint
    // naming no body, is passed on for the topology to report).
    let mut by_child: HashMap<&str, usize> = HashMap::new();
    for (k, j) in out.joints.iter().enumerate() {
        by_child.entry(j.child.as_str()).or_insert(k);
    }
    let mut emitted = vec![false; out.joints.len()];
    let taken: HashSet<&str> = out.bodies.iter().map(|b| b.name.as_str()).collect();
    for b in &out.bodies {
        let Some(&k) = by_child.get(b.name.as_str()) else {
            bodies.push(b.clone());
            continue;
        };
        emitted[k] = true;
        let j = &out.joints[k];
        let location = format!("joint '{}'", escape(&j.name));
        let prefix = j.coordinate.clone().unwrap_or_else(|| j.name.clone());
        let axis = |field: &str, v: &Option<Vec<f64>>| -> Result<Vector3<f64>, ModelError> {
            let Some(v) = v else {
                return Err(problem(&j.name, format!("a {} joint needs {field}", j.kind.name())));
            };
            let a = vector(d.space, &location, field, v)?;
            if a.norm() <= 1e-9 || !a.norm().is_finite() {
                return Err(problem(
                    &j.name,
                    format!("the {field} {} has zero length", format_vector(v)),
                ));
            }
            Ok(a.normalize())
        };
        // The chain: (kind, axis, coordinate suffix) from the parent out.
        let chain: Vec<(JointKindDescription, Vector3<f64>, &str)> = match j.kind {
            JointKindDescription::Revolute | JointKindDescription::Translational => {
                bodies.push(b.clone());
                joints.push(j.clone());
                continue;
            }
            JointKindDescription::Spherical => {
                if j.axis.is_some() {
                    return Err(problem(
                        &j.name,
                        "a spherical joint has no axis (it turns about the global X, Y and Z \
                         axes in turn)"
                            .into(),
                    ));
                }
                vec![
                    (JointKindDescription::Revolute, Vector3::x(), "x"),
                    (JointKindDescription::Revolute, Vector3::y(), "y"),
                    (JointKindDescription::Revolute, Vector3::z(), "z"),
                ]
            }
            JointKindDescription::Universal => {
                let (a, b) = (axis("axis", &j.axis)?, axis("axis_b", &j.axis_b)?);
                if a.dot(&b).abs() > 1e-6 {
                    return Err(problem(
                        &j.name,
                        format!(
                            "a universal joint's axes must be perpendicular, and axis and axis_b \
                             are {:.3} degrees apart",
                            a.dot(&b).clamp(-1.0, 1.0).acos().to_degrees()
                        ),
                    ));
                }
                vec![
                    (JointKindDescription::Revolute, a, "1"),
                    (JointKindDescription::Revolute, b, "2"),
                ]
            }
            JointKindDescription::Cylindrical => {
                let a = axis("axis", &j.axis)?;
                vec![
                    (JointKindDescription::Translational, a, "d"),
                    (JointKindDescription::Revolute, a, "phi"),
                ]
            }
            JointKindDescription::Fixed => unreachable!("welded above"),
        };
        let mut parent = j.parent.clone();
        for (k, (kind, u, suffix)) in chain.iter().enumerate() {
            let last = k + 1 == chain.len();
            let child = if last {
                b.name.clone()
            } else {
                let name = format!("{}.{suffix}", j.name);
                if taken.contains(name.as_str()) {
                    return Err(problem(
                        &j.name,
                        format!(
                            "its massless link would be named '{}', which a body of the file \
                             already is",
                            escape(&name)
                        ),
                    ));
                }
                bodies.push(BodyDescription {
                    name: name.clone(),
                    basebody: false,
                    mass: 0.0,
                    inertia: zero_inertia(d.space),
                    mass_centre: Some(j.point.clone()),
                    fixed: false,
                });
                massless.insert(name.clone());
                name
            };
            joints.push(JointDescription {
                name: if last { j.name.clone() } else { format!("{}.{suffix}", j.name) },
                kind: *kind,
                parent: std::mem::replace(&mut parent, child.clone()),
                child,
                point: j.point.clone(),
                axis: Some(u.as_slice().to_vec()),
                axis_b: None,
                coordinate: Some(format!("{prefix}_{suffix}")),
            });
        }
        bodies.push(b.clone());
    }
    joints.extend(out.joints.iter().zip(&emitted).filter(|(_, e)| !**e).map(|(j, _)| j.clone()));
    out.bodies = bodies;
    out.joints = joints;
    Ok(Some(Expanded { description: out, massless }))
}

/// Welds the child of every fixed joint to its parent, in the file's
/// order (a chain of welds ends in one body).
fn weld(d: &mut ModelDescription) -> Result<(), ModelError> {
    while let Some(k) = d.joints.iter().position(|j| j.kind == JointKindDescription::Fixed) {
        let j = d.joints.remove(k);
        let location = format!("joint '{}'", escape(&j.name));
        if j.axis.is_some() {
            return Err(ModelError::Joint {
                joint: j.name.clone(),
                problem: "a fixed joint has no axis".into(),
            });
        }
        let find = |name: &str| d.bodies.iter().position(|b| b.name == name);
        let (p, c) = match (find(&j.parent), find(&j.child)) {
            (Some(p), Some(c)) => (p, c),
            (None, _) => return Err(unknown(&j.name, &j.parent)),
            (_, None) => return Err(unknown(&j.name, &j.child)),
        };
        if d.bodies[p].basebody {
            return Err(ModelError::Joint {
                joint: j.name.clone(),
                problem: "a fixed joint to the basebody: give the basebody the welded body's \
                          mass and inertia instead (its frame is its mass centre)"
                    .into(),
            });
        }
        // Each body's mass centre at the reference: given, or its joint's point.
        let centre = |d: &ModelDescription, i: usize| -> Result<Vector3<f64>, ModelError> {
            let b = &d.bodies[i];
            let point = match &b.mass_centre {
                Some(c) => c.clone(),
                None => match d.joints.iter().find(|x| x.child == b.name) {
                    Some(x) => x.point.clone(),
                    None => j.point.clone(),
                },
            };
            vector(d.space, &location, "point", &point)
        };
        let (cp, cc) = (
            centre(d, p)?,
            if d.bodies[c].mass_centre.is_some() {
                centre(d, c)?
            } else {
                vector(d.space, &location, "point", &j.point)?
            },
        );
        // A tire at its body's mass centre stays at that point: the welded
        // body's mass centre is another.
        let dimension = match d.space {
            Space::Planar => 2,
            Space::Spatial => 3,
        };
        for t in d.tires.iter_mut().filter(|t| t.point.is_none()) {
            if t.body == d.bodies[c].name {
                t.point = Some(cc.as_slice()[..dimension].to_vec());
            } else if t.body == d.bodies[p].name {
                t.point = Some(cp.as_slice()[..dimension].to_vec());
            }
        }
        let (mp, mc) = (d.bodies[p].mass, d.bodies[c].mass);
        let (ip, ic) = (tensor(&d.bodies[p].inertia), tensor(&d.bodies[c].inertia));
        let m = mp + mc;
        let centre_of_mass = (cp * mp + cc * mc) / m;
        let shifted = |i: Matrix3<f64>, mass: f64, at: Vector3<f64>| {
            let r = at - centre_of_mass;
            i + mass * (Matrix3::identity() * r.norm_squared() - r * r.transpose())
        };
        let inertia = shifted(ip, mp, cp) + shifted(ic, mc, cc);
        let child = d.bodies.remove(c);
        let p = body_index(d, &j.parent);
        let parent = &mut d.bodies[p];
        parent.mass = m;
        parent.mass_centre = Some(centre_of_mass.as_slice()[..dimension].to_vec());
        parent.inertia = match d.space {
            Space::Planar => InertiaDescription::Moment(inertia[(2, 2)]),
            Space::Spatial => InertiaDescription::Rows([
                [inertia[(0, 0)], inertia[(0, 1)], inertia[(0, 2)]],
                [inertia[(1, 0)], inertia[(1, 1)], inertia[(1, 2)]],
                [inertia[(2, 0)], inertia[(2, 1)], inertia[(2, 2)]],
            ]),
        };
        rename(d, &child.name, &j.parent);
    }
    Ok(())
}

/// The topology's error for a joint naming no body.
fn unknown(joint: &str, body: &str) -> ModelError {
    vehsim_topology::TopologyError::UnknownBody { joint: joint.to_owned(), body: body.to_owned() }
        .into()
}

fn body_index(d: &ModelDescription, name: &str) -> usize {
    d.bodies.iter().position(|b| b.name == name).expect("the parent is still there")
}

/// Every reference to body `from` made to body `to`.
fn rename(d: &mut ModelDescription, from: &str, to: &str) {
    let fix = |s: &mut String| {
        if s == from {
            *s = to.to_owned();
        }
    };
    for j in &mut d.joints {
        fix(&mut j.parent);
    }
    for t in &mut d.tires {
        fix(&mut t.body);
    }
    for c in &mut d.constraints {
        fix(&mut c.body_a);
        fix(&mut c.body_b);
    }
    for s in &mut d.point_springs {
        fix(&mut s.body_a);
        fix(&mut s.body_b);
    }
    for s in &mut d.point_dampers {
        fix(&mut s.body_a);
        fix(&mut s.body_b);
    }
}

/// An inertia as a tensor (a planar moment about Z).
fn tensor(i: &InertiaDescription) -> Matrix3<f64> {
    match i {
        InertiaDescription::Moment(j) => Matrix3::from_diagonal(&Vector3::new(0.0, 0.0, *j)),
        InertiaDescription::Tensor(t) => Matrix3::from_row_slice(&t.rows().concat()),
        InertiaDescription::Rows(r) => Matrix3::from_row_slice(&r.concat()),
    }
}

fn zero_inertia(space: Space) -> InertiaDescription {
    match space {
        Space::Planar => InertiaDescription::Moment(0.0),
        Space::Spatial => InertiaDescription::Tensor(InertiaTensor {
            xx: 0.0,
            yy: 0.0,
            zz: 0.0,
            xy: 0.0,
            xz: 0.0,
            yz: 0.0,
        }),
    }
}
