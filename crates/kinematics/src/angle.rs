//! `sin` and `cos` of the angles of the planar recursions.
//!
//! Vehicle bodies turn through small angles (a chassis pitches by
//! hundredths of a radian), and every planar evaluation needs `sin θ` and
//! `cos θ` of several of them. For `|θ| <= π/4` [`sin_cos`] evaluates the
//! minimax polynomials of fdlibm's `__kernel_sin` / `__kernel_cos`
//! (Sun Microsystems, 1993), accurate to within one unit in the last place
//! and a fraction of the cost of the general routine; beyond, it defers to
//! `f64::sin_cos`.

const S1: f64 = -0.16666666666666632;
const S2: f64 = 0.00833333333332249;
const S3: f64 = -0.0001984126982985795;
const S4: f64 = 2.7557313707070068e-06;
const S5: f64 = -2.5050760253406863e-08;
const S6: f64 = 1.58969099521155e-10;

const C1: f64 = 0.0416666666666666;
const C2: f64 = -0.001388888888887411;
const C3: f64 = 2.480158728947673e-05;
const C4: f64 = -2.7557314351390663e-07;
const C5: f64 = 2.087572321298175e-09;
const C6: f64 = -1.1359647557788195e-11;

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() > std::f64::consts::FRAC_PI_4 || x.is_nan() {
        return x.sin_cos();
    }
    if x.abs() < 7.450_580_596_923_828e-9 {
        // |x| < 2⁻²⁷: sin x = x and cos x = 1 to the last bit (and -0 stays -0).
        return (x, 1.0);
    }
    let z = x * x;
    let sin = x + x * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    // cos x = 1 - z/2 + z² r, with fdlibm's rearrangement for |x| > 0.3
    // that keeps the subtraction exact.
    let half = 0.5 * z;
    let cos = if x.abs() < 0.3 {
        1.0 - (half - z * r)
    } else {
        let qx = if x.abs() > 0.78125 { 0.28125 } else { z * 0.25 };
        (1.0 - qx) - ((half - qx) - z * r)
    };
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Units in the last place between two doubles of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn matches_the_standard_library_to_one_ulp() {
        let mut worst = (0, 0);
        for k in -200_000..=200_000 {
            let x = k as f64 * (std::f64::consts::FRAC_PI_4 / 200_000.0);
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            if es != 0.0 {
                worst.0 = worst.0.max(ulps(s, es));
            }
            worst.1 = worst.1.max(ulps(c, ec));
        }
        assert!(worst.0 <= 1 && worst.1 <= 1, "ulps {worst:?}");
        // Beyond π/4 and at the edges it is the standard routine.
        for x in [0.0, -0.0, 1e-300, 0.8, -3.0, 100.0, 1e10] {
            let (s, c) = sin_cos(x);
            assert!(ulps(s, x.sin()) <= 1 && ulps(c, x.cos()) <= 1, "{x}");
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }
}
