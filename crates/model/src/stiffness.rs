//! How fast the model can move: the modes an explicit integrator's fixed
//! step must resolve.

use nalgebra::Vector3;
use vehsim_integrate::IntegratorKind;
use vehsim_kinematics::JointKind;

use crate::{Model, Space};

/// The 1-DOF oscillator of one joint: its child body (mass, or moment of
/// inertia about the pivot) on the stiffest its springs can be plus its
/// tires' radial stiffness seen along the joint, with the larger of each
/// damper's coefficients plus the tires' damping. For the paper vehicle,
/// the wheel hop.
#[derive(Debug, Clone, PartialEq)]
pub struct JointMode {
    /// The joint's child body.
    pub body: String,
    /// Mass (translational joint, kg) or moment of inertia about the axis
    /// (revolute joint, kg·m²).
    pub inertia: f64,
    /// Stiffness along the joint, N/m or N·m/rad.
    pub stiffness: f64,
    /// Damping along the joint, N·s/m or N·m·s/rad.
    pub damping: f64,
}

impl JointMode {
    /// The root of `m s² + c s + k = 0` of largest modulus, `(re, im)`, 1/s:
    /// `-c/2m ± i √(k/m - (c/2m)²)` when underdamped, `-c/2m - √((c/2m)² - k/m)`
    /// otherwise.
    pub fn eigenvalue(&self) -> (f64, f64) {
        let half = self.damping / (2.0 * self.inertia);
        let discriminant = half * half - self.stiffness / self.inertia;
        if discriminant < 0.0 {
            (-half, (-discriminant).sqrt())
        } else {
            (-half - discriminant.sqrt(), 0.0)
        }
    }
}

/// The largest fixed step an explicit integrator can take on a model, and
/// the mode that sets it.
#[derive(Debug, Clone, PartialEq)]
pub struct StepLimit {
    /// The limiting mode.
    pub mode: JointMode,
    /// The largest stable step, s.
    pub step: f64,
}

impl Model {
    /// The oscillator of every joint with a spring, damper or tire on its
    /// child body, in body order. The estimate is per joint: the coupling
    /// through the basebody, much heavier than the wheels, shifts these
    /// modes little, and the basebody's own modes on its tires are slower.
    pub fn joint_modes(&self) -> Vec<JointMode> {
        let tree = self.tree();
        let frames = tree.reference_frames();
        let mut modes = Vec::new();
        for (i, frame) in frames.iter().enumerate().skip(1) {
            let body = &self.bodies()[i];
            let loads = &self.loads()[i];
            let rotation = frame.rotation;
            let kind = tree.joint(i).kind;
            let mut stiffness: f64 = loads
                .springs
                .iter()
                .map(|&s| {
                    let law = &self.springs()[s].law;
                    let beyond_knee = if law.knee.is_some() { law.stiffness_ratio } else { 1.0 };
                    law.stiffness * beyond_knee.max(1.0)
                })
                .sum();
            let mut damping: f64 = loads
                .dampers
                .iter()
                .map(|&d| {
                    let law = &self.dampers()[d].law;
                    law.rebound.max(law.compression)
                })
                .sum();
            let (space, axis) = (self.space(), frame.z_axis());
            for &t in &loads.tires {
                let tire = &self.tires()[t];
                // How far a vertical force at the tire moves the joint.
                let lever = match (kind, space) {
                    (JointKind::Translational, _) => space.height(&axis),
                    (JointKind::Revolute, Space::Planar) => {
                        let arm: Vector3<f64> = rotation * (tree.mass_centre(i) + tire.offset);
                        arm.x
                    }
                    (JointKind::Revolute, Space::Spatial) => {
                        let arm: Vector3<f64> = rotation * (tree.mass_centre(i) + tire.offset);
                        axis.dot(&arm.cross(&space.up()))
                    }
                };
                stiffness += tire.law.stiffness * lever * lever;
                damping += tire.law.damping * lever * lever;
            }
            if stiffness <= 0.0 && damping <= 0.0 {
                continue;
            }
            let inertia = match (kind, space) {
                (JointKind::Translational, _) => body.mass,
                (JointKind::Revolute, Space::Planar) => {
                    let rho = rotation * tree.mass_centre(i);
                    body.moment_about_z(&rotation) + body.mass * (rho.x * rho.x + rho.y * rho.y)
                }
                (JointKind::Revolute, Space::Spatial) => {
                    // About the axis through the joint: the body's own moment
                    // about it and its mass centre's distance from it.
                    let rho = rotation * tree.mass_centre(i);
                    let across = rho - axis * axis.dot(&rho);
                    let moment = axis.dot(&(rotation * body.inertia * rotation.transpose() * axis));
                    moment + body.mass * across.norm_squared()
                }
            };
            modes.push(JointMode { body: body.name.clone(), inertia, stiffness, damping });
        }
        modes
    }

    /// The largest fixed step `integrator` can take on this model, set by
    /// the joint mode whose eigenvalue leaves the integrator's stability
    /// region first ([`IntegratorKind::stable_step`]); `None` for a model
    /// with no stiff or damped joint.
    pub fn step_limit(&self, integrator: IntegratorKind) -> Option<StepLimit> {
        self.joint_modes()
            .into_iter()
            .map(|mode| {
                let (re, im) = mode.eigenvalue();
                let step = integrator.stable_step(re, im);
                StepLimit { mode, step }
            })
            .min_by(|a, b| a.step.total_cmp(&b.step))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use approx::assert_relative_eq;

    #[test]
    fn strut_and_trailing_arm_modes() {
        let model = crate::tests::load(crate::tests::BASE).unwrap();
        let modes = model.joint_modes();
        let [strut, arm] = &modes[..] else { panic!("two joint modes: {modes:?}") };
        // The strut: wheel mass on spring + tire, compression damping + tire.
        assert_eq!(strut.body, "front");
        assert_eq!((strut.inertia, strut.stiffness, strut.damping), (50.0, 2.5e5, 2100.0));
        // The arm: 2 + 40·0.3² about the pivot; the tire 0.6 m behind it.
        assert_eq!(arm.body, "arm");
        assert_relative_eq!(arm.inertia, 5.6, epsilon = 1e-12);
        assert_relative_eq!(arm.stiffness, 2.0e4 + 2.0e5 * 0.36, epsilon = 1e-6);
        assert_relative_eq!(arm.damping, 100.0 * 0.36, epsilon = 1e-9);
        for mode in &modes {
            // A root of m s² + c s + k.
            let (re, im) = mode.eigenvalue();
            let (k, c, m) = (mode.stiffness, mode.damping, mode.inertia);
            assert!((m * (re * re - im * im) + c * re + k).abs() < 1e-9 * k);
            assert!((m * 2.0 * re * im + c * im).abs() < 1e-9 * k);
        }
        let limit = model.step_limit(IntegratorKind::Rk4).unwrap();
        let slowest_limit = modes
            .iter()
            .map(|m| IntegratorKind::Rk4.stable_step(m.eigenvalue().0, m.eigenvalue().1))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(limit.step, slowest_limit);
        assert_eq!(limit.mode.body, "arm"); // √(92000/5.6) = 128 1/s beats √(5000) = 71
    }

    #[test]
    fn a_model_without_force_elements_has_no_limit() {
        let bare: String = crate::tests::BASE.split("[[springs]]").next().unwrap().to_owned()
            + "[run]\nspeed = 2.0\nstep = 0.001\nend_time = 1.0\n";
        let model = crate::tests::load(&bare).unwrap();
        assert!(model.joint_modes().is_empty());
        assert_eq!(model.step_limit(IntegratorKind::Rk4), None);
    }

    #[test]
    fn overdamped_modes_are_real() {
        let mode = JointMode { body: "b".into(), inertia: 1.0, stiffness: 1.0, damping: 10.0 };
        let (re, im) = mode.eigenvalue();
        assert_eq!(im, 0.0);
        assert!((re * re + 10.0 * re + 1.0).abs() < 1e-12 && re < -9.0);
    }
}
