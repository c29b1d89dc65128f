//! Joints and the frames fixed on bodies (the paper's section 3.1).

use nalgebra::{Matrix3, Vector3};

/// The two joint kinds of the paper.
///
/// The paper writes a joint's kind as ε (Eq. 15): 0 for a revolute joint,
/// whose variable is the angle `φ` about the joint axis `Z_i`, and 1 for a
/// translational joint, whose variable is the distance `d` along `Z_i`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotation `φ` about the joint axis (ε = 0).
    Revolute,
    /// Translation `d` along the joint axis (ε = 1).
    Translational,
}

impl JointKind {
    /// The paper's ε (Eq. 15): 0.0 for revolute, 1.0 for translational.
    pub const fn epsilon(self) -> f64 {
        match self {
            Self::Revolute => 0.0,
            Self::Translational => 1.0,
        }
    }
}

/// A frame fixed on a body: its orientation and origin in the body's frame.
///
/// `rotation` maps vectors in the placed frame to the body frame, `origin` is
/// the placed frame's origin in body-frame components.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Orientation of the placed frame (orthonormal, columns are its axes).
    pub rotation: Matrix3<f64>,
    /// Origin of the placed frame.
    pub origin: Vector3<f64>,
}

impl Placement {
    /// The body frame itself.
    pub fn identity() -> Self {
        Self { rotation: Matrix3::identity(), origin: Vector3::zeros() }
    }

    /// Craig's modified Denavit-Hartenberg frame {i} relative to frame {i-1}
    /// (the paper's convention, section 3.1): rotate `alpha` (α_{i-1}) about
    /// X_{i-1}, translate `a` (a_{i-1}) along X_{i-1}, rotate `theta` (θ_i)
    /// about Z_i and translate `d` (d_i) along Z_i.
    ///
    /// For a joint, the parameter that is its variable (θ for revolute, d for
    /// translational) is the constant part only; the joint variable adds to it.
    /// The first joint of a chain has α₀ = a₀ = 0 (Eq. 15).
    pub fn dh(a: f64, alpha: f64, d: f64, theta: f64) -> Self {
        Self::tree_dh(0.0, 0.0, alpha, a, theta, d)
    }

    /// The Khalil-Kleinfinger extension of the modified DH convention to
    /// trees, where several joints share one parent frame: rotate `gamma`
    /// about Z_{i-1} and translate `b` along Z_{i-1} first, then as
    /// [`Placement::dh`]. With `gamma = b = 0` it is [`Placement::dh`].
    pub fn tree_dh(gamma: f64, b: f64, alpha: f64, a: f64, theta: f64, d: f64) -> Self {
        let r = rot_z(gamma) * rot_x(alpha) * rot_z(theta);
        let origin = Vector3::new(0.0, 0.0, b)
            + rot_z(gamma) * Vector3::new(a, 0.0, 0.0)
            + r * Vector3::z() * d;
        Self { rotation: r, origin }
    }

    /// The frame with origin `point` and Z axis along `axis`; its X axis is
    /// the body's X axis made orthogonal to `axis` (the body's Y axis when
    /// `axis` is nearly along X). Returns `None` for an axis of zero length.
    pub fn from_point_axis(point: Vector3<f64>, axis: Vector3<f64>) -> Option<Self> {
        let n = axis.norm();
        if n.is_nan() || n <= 1e-12 {
            return None;
        }
        let z = axis / n;
        let pick = if z.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let x = (pick - z * pick.dot(&z)).normalize();
        let y = z.cross(&x);
        Some(Self { rotation: Matrix3::from_columns(&[x, y, z]), origin: point })
    }

    /// `self` followed by `next`, where `next` is expressed in `self`'s frame.
    pub fn then(&self, next: &Placement) -> Placement {
        Placement {
            rotation: self.rotation * next.rotation,
            origin: self.origin + self.rotation * next.origin,
        }
    }

    /// The inverse placement: the body frame seen from the placed frame.
    pub fn inverse(&self) -> Placement {
        let rt = self.rotation.transpose();
        Placement { rotation: rt, origin: -(rt * self.origin) }
    }

    /// A point given in the placed frame, in body-frame components.
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.origin + self.rotation * p
    }

    /// The placed frame's Z axis in body-frame components.
    pub fn z_axis(&self) -> Vector3<f64> {
        self.rotation.column(2).into_owned()
    }
}

/// A joint of the tree: its kind and the frame {0} it moves from.
///
/// The joint's frame at zero joint variable is `placement`, fixed in the
/// parent body's frame, with its Z axis along the joint axis (the paper's
/// frame convention, section 3.1). The child body's frame {i} is that frame
/// rotated by `φ` about Z (revolute) or translated by `d` along Z
/// (translational).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// Revolute or translational.
    pub kind: JointKind,
    /// The joint frame at zero joint variable, in the parent body's frame.
    pub placement: Placement,
}

impl Joint {
    /// A revolute joint whose frame is `placement` at zero angle.
    pub fn revolute(placement: Placement) -> Self {
        Self { kind: JointKind::Revolute, placement }
    }

    /// A translational joint whose frame is `placement` at zero distance.
    pub fn translational(placement: Placement) -> Self {
        Self { kind: JointKind::Translational, placement }
    }

    /// The child's frame relative to the parent's for joint variable `q`.
    pub fn motion(&self, q: f64) -> Placement {
        match self.kind {
            JointKind::Revolute => Placement {
                rotation: self.placement.rotation * rot_z(q),
                origin: self.placement.origin,
            },
            JointKind::Translational => Placement {
                rotation: self.placement.rotation,
                origin: self.placement.origin + self.placement.z_axis() * q,
            },
        }
    }
}

/// The rotation by `angle` about Z.
pub fn rot_z(angle: f64) -> Matrix3<f64> {
    let (s, c) = crate::angle::sin_cos(angle);
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The rotation by `angle` about X.
pub fn rot_x(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
