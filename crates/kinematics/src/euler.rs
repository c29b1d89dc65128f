//! Euler parameters (unit quaternions, scalar first) of a body frame: the
//! rotation matrix, the rate `ė = ½ e ⊗ (0, ω)` for body-axes `ω`, and the
//! roll, pitch and yaw angles of ISO 8855 (`shared/spec/full-vehicle.md`).

use nalgebra::Matrix3;
#[cfg(test)]
use nalgebra::{Quaternion, Vector3};

/// `ė = ½ e ⊗ (0, ω)`: the rate of Euler parameters `e` (scalar first) of a
/// frame turning at `ω` in its own axes.
#[inline]
pub fn rate(e: &[f64; 4], w: &[f64; 3]) -> [f64; 4] {
    let [e0, e1, e2, e3] = *e;
    let [wx, wy, wz] = *w;
    [
        0.5 * (-e1 * wx - e2 * wy - e3 * wz),
        0.5 * (e0 * wx + e2 * wz - e3 * wy),
        0.5 * (e0 * wy + e3 * wx - e1 * wz),
        0.5 * (e0 * wz + e1 * wy - e2 * wx),
    ]
}

/// The rotation matrix `R(e)` of Euler parameters `e` (scalar first),
/// normalized: body-frame vectors to global.
#[inline]
pub fn rotation(e: &[f64]) -> Matrix3<f64> {
    let (e0, e1, e2, e3) = (e[0], e[1], e[2], e[3]);
    let s = 2.0 / (e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3);
    let (xx, yy, zz) = (e1 * e1 * s, e2 * e2 * s, e3 * e3 * s);
    let (xy, xz, yz) = (e1 * e2 * s, e1 * e3 * s, e2 * e3 * s);
    let (wx, wy, wz) = (e0 * e1 * s, e0 * e2 * s, e0 * e3 * s);
    Matrix3::new(
        1.0 - yy - zz,
        xy - wz,
        xz + wy,
        xy + wz,
        1.0 - xx - zz,
        yz - wx,
        xz - wy,
        yz + wx,
        1.0 - xx - yy,
    )
}

/// Roll, pitch and yaw of Euler parameters `e` (scalar first) in the Z-Y-X
/// sequence, `R(e) = R_z(yaw) R_y(pitch) R_x(roll)` (ISO 8855): each in
/// `(-π, π]`, pitch in `[-π/2, π/2]`.
pub fn roll_pitch_yaw(e: &[f64]) -> [f64; 3] {
    let r = rotation(e);
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    let pitch = (-r[(2, 0)]).atan2(r[(2, 1)].hypot(r[(2, 2)]));
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    [roll, pitch, yaw]
}

/// The Euler parameters (scalar first) of `R_z(yaw) R_y(pitch) R_x(roll)`.
pub fn from_roll_pitch_yaw(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
    let (sr, cr) = (0.5 * roll).sin_cos();
    let (sp, cp) = (0.5 * pitch).sin_cos();
    let (sy, cy) = (0.5 * yaw).sin_cos();
    [
        cy * cp * cr + sy * sp * sr,
        cy * cp * sr - sy * sp * cr,
        cy * sp * cr + sy * cp * sr,
        sy * cp * cr - cy * sp * sr,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_parameters_and_angles_round_trip() {
        for (roll, pitch, yaw) in [(0.1, -0.2, 0.3), (-1.0, 0.7, 3.0), (0.0, 0.0, -2.5)] {
            let e = from_roll_pitch_yaw(roll, pitch, yaw);
            let [r, p, y] = roll_pitch_yaw(&e);
            assert!((r - roll).abs() < 1e-14 && (p - pitch).abs() < 1e-14, "{r} {p}");
            assert!((y - yaw).abs() < 1e-14, "{y}");
            // R(e) is R_z R_y R_x.
            let expected = Matrix3::from(nalgebra::Rotation3::from_euler_angles(roll, pitch, yaw));
            assert!((rotation(&e) - expected).abs().max() < 1e-15);
        }
        // Positive pitch is nose down: the body's X axis tips below the horizon.
        let nose = rotation(&from_roll_pitch_yaw(0.0, 0.1, 0.0)) * Vector3::x();
        assert!(nose.z < 0.0);
    }

    #[test]
    fn the_rate_is_half_e_times_omega() {
        let e = from_roll_pitch_yaw(0.3, -0.4, 1.2);
        let w = [0.5, -1.5, 2.0];
        let rate = rate(&e, &w);
        let expected =
            Quaternion::new(e[0], e[1], e[2], e[3]) * Quaternion::new(0.0, w[0], w[1], w[2]) * 0.5;
        for (a, b) in rate.iter().zip([expected.w, expected.i, expected.j, expected.k]) {
            assert!((a - b).abs() < 1e-15);
        }
        // The global angular velocity is R(e) ω: Ṙ = R ω̃.
        let h = 1e-6;
        let plus: Vec<f64> = e.iter().zip(&rate).map(|(e, r)| e + h * r).collect();
        let minus: Vec<f64> = e.iter().zip(&rate).map(|(e, r)| e - h * r).collect();
        let r_dot = (rotation(&plus) - rotation(&minus)) / (2.0 * h);
        let w = Vector3::from(w);
        assert!((r_dot - rotation(&e) * w.cross_matrix()).abs().max() < 1e-8);
    }
}
