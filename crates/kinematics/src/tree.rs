//! The kinematic tree: topology, joints and mass-centre offsets.

use nalgebra::Vector3;
use vehsim_topology::{BodyIndex, Topology};

use crate::{Basebody, Joint, JointKind, KinematicsError, Placement};

/// A joint described in the basebody's frame at the reference configuration
/// (basebody at its origin, every joint variable zero), the way a vehicle's
/// hardpoints are drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceJoint {
    /// Revolute or translational.
    pub kind: JointKind,
    /// A point on the joint axis: the origin of the child body's frame.
    pub point: Vector3<f64>,
    /// The joint axis (need not be unit length).
    pub axis: Vector3<f64>,
}

/// The kinematic description of a tree of bodies on a moving basebody:
/// the [`Topology`], one [`Joint`] per non-basebody body and the position of
/// every body's mass centre in its own frame.
///
/// Body frames follow the paper (section 3.1): the basebody's frame sits at
/// its mass centre, body `i`'s frame is the frame {i} of joint `i`, with Z
/// along the joint axis. Generalized coordinates are the basebody's (see
/// [`Basebody`]) followed by one joint variable per body in body order.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicTree {
    topology: Topology,
    basebody: Basebody,
    joints: Vec<Joint>,
    axes: Vec<Vector3<f64>>,
    mass_centres: Vec<Vector3<f64>>,
}

impl KinematicTree {
    /// Assembles a tree from joints and mass centres given in body frames.
    ///
    /// `joints[i - 1]` is the joint of body `i` (its placement in the frame of
    /// body `i`'s parent); `mass_centres[i - 1]` is body `i`'s mass centre in
    /// its own frame. The basebody's mass centre is its frame's origin.
    ///
    /// # Errors
    /// A count that does not match the topology, or a non-finite number.
    pub fn new(
        topology: Topology,
        basebody: Basebody,
        joints: Vec<Joint>,
        mass_centres: Vec<Vector3<f64>>,
    ) -> Result<Self, KinematicsError> {
        let n = topology.len() - 1;
        for (what, got) in [("joints", joints.len()), ("mass centres", mass_centres.len())] {
            if got != n {
                return Err(KinematicsError::WrongCount { what, expected: n, got });
            }
        }
        for i in 1..=n {
            let j = &joints[i - 1];
            let name = vehsim_topology::escape(topology.joint_name(i).unwrap_or_default());
            let numbers = j.placement.rotation.iter().chain(j.placement.origin.iter());
            check_finite(&format!("joint '{name}' placement"), numbers)?;
            check_finite(
                &format!("body '{}' mass centre", vehsim_topology::escape(topology.body_name(i))),
                mass_centres[i - 1].iter(),
            )?;
        }
        let axes = joints.iter().map(|j| j.placement.z_axis()).collect();
        let mut mass_centres = mass_centres;
        mass_centres.insert(0, Vector3::zeros());
        Ok(Self { topology, basebody, joints, axes, mass_centres })
    }

    /// Assembles a tree from geometry given in the basebody's frame at the
    /// reference configuration (basebody at its origin, every joint variable
    /// zero): one [`ReferenceJoint`] and one mass centre per non-basebody body
    /// (`[i - 1]` for body `i`), both in basebody coordinates.
    ///
    /// Each joint frame gets its Z axis along the joint axis and its X axis
    /// from the parent's (see [`Placement::from_point_axis`]).
    ///
    /// # Errors
    /// A zero-length axis (naming the joint), a count that does not match the
    /// topology, or a non-finite number.
    pub fn from_reference_geometry(
        topology: Topology,
        basebody: Basebody,
        joints: &[ReferenceJoint],
        mass_centres: &[Vector3<f64>],
    ) -> Result<Self, KinematicsError> {
        let n = topology.len() - 1;
        for (what, got) in [("joints", joints.len()), ("mass centres", mass_centres.len())] {
            if got != n {
                return Err(KinematicsError::WrongCount { what, expected: n, got });
            }
        }
        // Reference pose of every body frame in the basebody frame.
        let mut reference = vec![Placement::identity(); n + 1];
        let mut placed = Vec::with_capacity(n);
        let mut local_mass_centres = Vec::with_capacity(n);
        for i in 1..=n {
            let name = vehsim_topology::escape(topology.joint_name(i).unwrap_or_default());
            let rj = &joints[i - 1];
            check_finite(&format!("joint '{name}' point"), rj.point.iter())?;
            check_finite(&format!("joint '{name}' axis"), rj.axis.iter())?;
            let parent = reference[topology.parent(i).expect("non-basebody body")];
            let inv = parent.inverse();
            let frame =
                Placement::from_point_axis(inv.transform_point(&rj.point), inv.rotation * rj.axis)
                    .ok_or_else(|| KinematicsError::ZeroAxis {
                        joint: topology.joint_name(i).unwrap_or_default().to_owned(),
                    })?;
            reference[i] = parent.then(&frame);
            placed.push(Joint { kind: rj.kind, placement: frame });
            local_mass_centres.push(reference[i].inverse().transform_point(&mass_centres[i - 1]));
        }
        Self::new(topology, basebody, placed, local_mass_centres)
    }

    /// The topology.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// How the basebody moves.
    pub fn basebody(&self) -> Basebody {
        self.basebody
    }

    /// The number of bodies, the basebody included.
    pub fn len(&self) -> usize {
        self.topology.len()
    }

    /// Always false: a tree has at least its basebody.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The joint of body `i` (`i >= 1`).
    pub fn joint(&self, i: BodyIndex) -> &Joint {
        &self.joints[i - 1]
    }

    /// The joint axis `Z_i` of body `i` in its parent's frame (`i >= 1`).
    pub fn joint_axis(&self, i: BodyIndex) -> &Vector3<f64> {
        &self.axes[i - 1]
    }

    /// Body `i`'s mass centre in its own frame (zero for the basebody).
    pub fn mass_centre(&self, i: BodyIndex) -> &Vector3<f64> {
        &self.mass_centres[i]
    }

    /// Number of generalized position coordinates.
    pub fn nq(&self) -> usize {
        self.basebody.nq() + self.len() - 1
    }

    /// Number of generalized velocities: the degrees of freedom.
    pub fn nv(&self) -> usize {
        self.basebody.nv() + self.len() - 1
    }

    /// Index of body `i`'s joint variable in the position coordinates.
    pub fn q_index(&self, i: BodyIndex) -> usize {
        self.basebody.nq() + i - 1
    }

    /// Index of body `i`'s joint rate in the velocity coordinates.
    pub fn v_index(&self, i: BodyIndex) -> usize {
        self.basebody.nv() + i - 1
    }

    /// The rate of the generalized positions, `q̇`, for the velocities `v`
    /// (length [`nq`](Self::nq)): the joint rates themselves, and the
    /// basebody's by [`Basebody::coordinate_rate`].
    ///
    /// # Panics
    /// If a slice has the wrong length.
    #[inline]
    pub fn configuration_rate(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        assert_eq!(out.len(), self.nq(), "position rates");
        if self.basebody == Basebody::Planar {
            out.copy_from_slice(v);
            return;
        }
        let (bq, bv) = (self.basebody.nq(), self.basebody.nv());
        self.basebody.coordinate_rate(&q[..bq], &v[..bv], &mut out[..bq]);
        out[bq..].copy_from_slice(&v[bv..]);
    }

    /// Advances the generalized positions `q` by the velocities `v` held
    /// constant for `dt`: joint variables linearly, the basebody by
    /// [`Basebody::integrate`].
    ///
    /// # Panics
    /// If a slice has the wrong length.
    pub fn integrate_configuration(&self, q: &[f64], v: &[f64], dt: f64, out: &mut [f64]) {
        assert_eq!(q.len(), self.nq(), "generalized positions");
        assert_eq!(v.len(), self.nv(), "generalized velocities");
        assert_eq!(out.len(), self.nq(), "output positions");
        let (bq, bv) = (self.basebody.nq(), self.basebody.nv());
        self.basebody.integrate(&q[..bq], &v[..bv], dt, &mut out[..bq]);
        for ((o, qi), vi) in out[bq..].iter_mut().zip(&q[bq..]).zip(&v[bv..]) {
            *o = qi + vi * dt;
        }
    }

    /// The pose of every body frame in the basebody frame at the reference
    /// configuration (every joint variable zero).
    pub fn reference_frames(&self) -> Vec<Placement> {
        let mut frames = vec![Placement::identity(); self.len()];
        for i in 1..self.len() {
            let p = self.topology.parent(i).expect("non-basebody body");
            frames[i] = frames[p].then(&self.joint(i).placement);
        }
        frames
    }

    /// Whether every motion stays in the global X-Y plane: a planar basebody,
    /// revolute axes along Z and translational axes in the X-Y plane.
    pub fn is_planar(&self) -> bool {
        self.basebody == Basebody::Planar
            && self.reference_frames().iter().skip(1).zip(&self.joints).all(|(f, j)| {
                let z = f.z_axis();
                match j.kind {
                    JointKind::Revolute => z.x.abs() < 1e-12 && z.y.abs() < 1e-12,
                    JointKind::Translational => z.z.abs() < 1e-12,
                }
            })
    }
}

fn check_finite<'a>(
    what: &str,
    values: impl Iterator<Item = &'a f64>,
) -> Result<(), KinematicsError> {
    for v in values {
        if !v.is_finite() {
            return Err(KinematicsError::NonFinite { what: what.to_owned(), value: v.to_string() });
        }
    }
    Ok(())
}
