//! The catalogue of suspension superelement types: one body on one joint
//! at the chassis, each with the closed-form path of its points in the
//! chassis frame as the joint variable `s` moves. A kinematic
//! superelement (`crate::kinematic`) gives its bodies' paths in the same
//! form, found numerically.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// A point of a superelement's body on its path, chassis frame: where it
/// is, how it moves with `s`, and how the body turns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Position `p(s)` relative to the chassis mass centre.
    pub p: Vector3<f64>,
    /// `p'(s) = ∂p/∂s`.
    pub dp: Vector3<f64>,
    /// `p''(s)`.
    pub ddp: Vector3<f64>,
    /// The body's rotation relative to the chassis, `R(s)`.
    pub rotation: Matrix3<f64>,
    /// The body's angular velocity relative to the chassis per unit `ṡ`,
    /// `k` (constant along the path for both types of the catalogue).
    pub turn: Vector3<f64>,
    /// `k'(s)`: the body's angular acceleration relative to the chassis
    /// per `ṡ²` at `s̈ = 0` (zero for both types of the catalogue; a body of
    /// a kinematic superelement turns about an axis that moves).
    pub dturn: Vector3<f64>,
}

/// A body of a superelement on its path without its rates' columns,
/// chassis frame: where it is, how it is turned, and its velocity-product
/// accelerations per `σ²` (`σ = |ṡ|`; the catalogue's and a one-coordinate
/// element's `p''` and `k'`, per `ṡ²`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PathPose {
    /// Position relative to the chassis mass centre.
    pub(crate) p: Vector3<f64>,
    /// The body's rotation relative to the chassis.
    pub(crate) rotation: Matrix3<f64>,
    /// The mass centre's acceleration at `s̈ = 0`, per `σ²`.
    pub(crate) ddp: Vector3<f64>,
    /// The angular acceleration relative to the chassis at `s̈ = 0`, per
    /// `σ²`.
    pub(crate) dturn: Vector3<f64>,
}

impl PathPose {
    /// A body at the chassis' mass centre, not turned, at rest.
    pub(crate) const REST: Self = Self {
        p: Vector3::new(0.0, 0.0, 0.0),
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        ddp: Vector3::new(0.0, 0.0, 0.0),
        dturn: Vector3::new(0.0, 0.0, 0.0),
    };
}

/// One column of a body's path Jacobian, chassis frame: its mass centre's
/// velocity and its angular velocity relative to the chassis per unit rate
/// of one independent coordinate (`∂p/∂s_a`, `k_a`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PathColumn {
    /// `∂p/∂s_a`.
    pub(crate) dp: Vector3<f64>,
    /// `k_a`.
    pub(crate) turn: Vector3<f64>,
}

impl PathColumn {
    /// No motion.
    pub(crate) const ZERO: Self =
        Self { dp: Vector3::new(0.0, 0.0, 0.0), turn: Vector3::new(0.0, 0.0, 0.0) };
}

impl PathPoint {
    /// The point's pose and its one column.
    pub(crate) fn split(&self) -> (PathPose, PathColumn) {
        (
            PathPose { p: self.p, rotation: self.rotation, ddp: self.ddp, dturn: self.dturn },
            PathColumn { dp: self.dp, turn: self.turn },
        )
    }
}

/// A suspension superelement type, its geometry in the chassis frame
/// (origin at the chassis mass centre) at `s = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SuperelementKind {
    /// The paper's suspension (Eqs. 4-7): a wheel assembly sliding along a
    /// fixed axis `u` of the chassis from its attachment point `s₀`,
    /// without rotating relative to it. A body point `ρ` from the joint
    /// origin moves as `p(d) = s₀ + u d + ρ`.
    TranslationalStrut {
        /// Attachment point `s₀`, chassis frame.
        attachment: Vector3<f64>,
        /// Unit axis `u`, chassis frame.
        axis: Vector3<f64>,
    },
    /// A trailing arm: one link pivoting about the chassis at `s₀` about the
    /// unit axis `a` (any direction: along the chassis' Y for a plain
    /// trailing arm, tilted in plan view for a semi-trailing one), the
    /// wheel at its end. A body point `ρ` from the pivot (at `φ = 0`) moves
    /// as `p(φ) = s₀ + R(a, φ) ρ`.
    TrailingArm {
        /// The pivot, chassis frame.
        pivot: Vector3<f64>,
        /// Unit axis `a`, chassis frame.
        axis: Vector3<f64>,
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
    /// frame at `s = 0`) at joint variable `s`:
    ///
    /// ```text
    /// strut:  p = s₀ + u s + ρ,   p' = u,       p'' = 0,             R = 1,        k = 0
    /// arm:    p = s₀ + R ρ,       p' = a × Rρ,  p'' = a × (a × Rρ),  R = R(a, s),  k = a
    /// ```
    #[inline]
    pub fn path(&self, s: f64, rho: &Vector3<f64>) -> PathPoint {
        match *self {
            Self::TranslationalStrut { attachment, axis } => PathPoint {
                p: attachment + axis * s + rho,
                dp: axis,
                ddp: Vector3::zeros(),
                rotation: Matrix3::identity(),
                turn: Vector3::zeros(),
                dturn: Vector3::zeros(),
            },
            Self::TrailingArm { pivot, axis } => {
                let rotation = Rotation3::from_scaled_axis(axis * s).into_inner();
                let r = rotation * rho;
                let dp = axis.cross(&r);
                PathPoint {
                    p: pivot + r,
                    dp,
                    ddp: axis.cross(&dp),
                    rotation,
                    turn: axis,
                    dturn: Vector3::zeros(),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_path_derivatives_are_those_of_its_position() {
        let kinds = [
            SuperelementKind::TranslationalStrut {
                attachment: Vector3::new(1.2, 0.75, -0.2),
                axis: Vector3::new(0.1, 0.0, -1.0).normalize(),
            },
            SuperelementKind::TrailingArm {
                pivot: Vector3::new(-1.0, 0.6, 0.1),
                axis: Vector3::new(0.3, 1.0, 0.05).normalize(),
            },
        ];
        let rho = Vector3::new(-0.4, 0.1, -0.2);
        let h = 1e-6;
        for kind in kinds {
            let (at, plus, minus) =
                (kind.path(0.3, &rho), kind.path(0.3 + h, &rho), kind.path(0.3 - h, &rho));
            assert!(((plus.p - minus.p) / (2.0 * h) - at.dp).norm() < 1e-8, "{}", kind.name());
            assert!(((plus.dp - minus.dp) / (2.0 * h) - at.ddp).norm() < 1e-8, "{}", kind.name());
            // The relative rotation turns at k: Ṙ = k̃ R.
            let rate = (plus.rotation - minus.rotation) / (2.0 * h);
            assert!((rate - at.turn.cross_matrix() * at.rotation).abs().max() < 1e-8);
        }
    }
}
