//! The catalogue of suspension superelement types: one body on one joint
//! at the chassis, each with the closed-form path of its points in the
//! chassis frame as the joint variable `s` moves.

use nalgebra::Vector2;
use vehsim_kinematics::angle::sin_cos;
use vehsim_kinematics::planar::{perp, rotate};

/// A point of a superelement's body on its path, in chassis coordinates:
/// where it is, how it moves with `s`, and the body's angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Position `p(s)` relative to the chassis mass centre.
    pub p: Vector2<f64>,
    /// `p'(s) = ∂p/∂s`.
    pub dp: Vector2<f64>,
    /// `p''(s)`.
    pub ddp: Vector2<f64>,
    /// The body's angle relative to the chassis, `φ(s)`.
    pub angle: f64,
    /// `φ'(s)`.
    pub dangle: f64,
}

/// A suspension superelement type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SuperelementKind {
    /// The paper's suspension (Eqs. 4-7): a wheel assembly sliding along a
    /// fixed axis `u` of the chassis from its attachment point `s₀`,
    /// without rotating relative to it. A body point `ρ` from the joint
    /// origin moves as `p(d) = s₀ + u d + ρ`.
    TranslationalStrut {
        /// Attachment point `s₀`, chassis frame.
        attachment: Vector2<f64>,
        /// Unit axis `u`, chassis frame.
        axis: Vector2<f64>,
    },
    /// A trailing arm: one link pivoting about the chassis at `s₀` (axis
    /// along Z), the wheel at its end. A body point `ρ` from the pivot (at
    /// `φ = 0`) moves as `p(φ) = s₀ + R(φ) ρ`.
    TrailingArm {
        /// The pivot, chassis frame.
        pivot: Vector2<f64>,
    },
}

impl SuperelementKind {
    /// The type's name, for messages.
    pub fn name(&self) -> &'static str {
        match self {
            Self::TranslationalStrut { .. } => "translational strut",
            Self::TrailingArm { .. } => "trailing arm",
        }
    }

    /// The path of the body point `rho` (from the joint origin, chassis
    /// frame at `s = 0`) at joint variable `s`.
    #[inline]
    pub fn path(&self, s: f64, rho: &Vector2<f64>) -> PathPoint {
        match *self {
            Self::TranslationalStrut { attachment, axis } => PathPoint {
                p: attachment + axis * s + rho,
                dp: axis,
                ddp: Vector2::zeros(),
                angle: 0.0,
                dangle: 0.0,
            },
            Self::TrailingArm { pivot } => {
                let (sin, cos) = sin_cos(s);
                let r = rotate(cos, sin, rho);
                PathPoint { p: pivot + r, dp: perp(&r), ddp: -r, angle: s, dangle: 1.0 }
            }
        }
    }
}
