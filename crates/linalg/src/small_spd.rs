//! The inverse of a small symmetric positive definite matrix whose size
//! is known at compile time, by `L D Lᵀ`: `N` divisions and no square
//! root, where a Cholesky inverse takes `N` square roots and
//! `N (N + 1) / 2 + N²` divisions (65 for a 5 × 5). The Cartesian
//! formulation inverts one 5 × 5 joint block per spatial joint and
//! evaluation with it.

use nalgebra::SMatrix;

/// `A⁻¹` of the symmetric positive definite `a` (its lower triangle
/// read), by `A = L D Lᵀ` (`L` unit lower triangular) and
/// `A⁻¹ = L⁻ᵀ D⁻¹ L⁻¹`; `None` at the first pivot `D_jj` that is not
/// positive (or NaN).
///
/// ```
/// use nalgebra::Matrix2;
/// use vehsim_linalg::spd_inverse;
///
/// let inverse = spd_inverse(&Matrix2::new(4.0, 2.0, 2.0, 3.0)).expect("positive definite");
/// assert!((inverse - Matrix2::new(3.0, -2.0, -2.0, 4.0) / 8.0).norm() < 1e-15);
/// assert!(spd_inverse(&Matrix2::new(1.0, 2.0, 2.0, 1.0)).is_none());
/// ```
#[inline]
pub fn spd_inverse<const N: usize>(a: &SMatrix<f64, N, N>) -> Option<SMatrix<f64, N, N>> {
    // `l[j][i]` is `L_ij` (by columns); `d`, the pivots; `d_inv`, theirs.
    let mut l = [[0.0f64; N]; N];
    let (mut d, mut d_inv) = ([0.0f64; N], [0.0f64; N]);
    for j in 0..N {
        let mut pivot = a[(j, j)];
        for k in 0..j {
            pivot -= l[k][j] * l[k][j] * d[k];
        }
        if pivot.is_nan() || pivot <= 0.0 {
            std::hint::cold_path();
            return None;
        }
        (d[j], d_inv[j]) = (pivot, 1.0 / pivot);
        for i in j + 1..N {
            let mut v = a[(i, j)];
            for k in 0..j {
                v -= l[k][i] * l[k][j] * d[k];
            }
            l[j][i] = v * d_inv[j];
        }
    }
    // L⁻¹, unit lower triangular, by columns: `l_inv[c][i]`.
    let mut l_inv = [[0.0f64; N]; N];
    for (c, column) in l_inv.iter_mut().enumerate() {
        column[c] = 1.0;
        for i in c + 1..N {
            let mut s = 0.0;
            for k in c..i {
                s -= l[k][i] * column[k];
            }
            column[i] = s;
        }
    }
    // (L⁻ᵀ D⁻¹ L⁻¹)_rc = Σ_k (L⁻¹)_kr (L⁻¹)_kc / D_kk over k ≥ max(r, c).
    let mut inverse = SMatrix::<f64, N, N>::zeros();
    for c in 0..N {
        for r in 0..=c {
            let mut s = 0.0;
            for k in c..N {
                s += l_inv[r][k] * d_inv[k] * l_inv[c][k];
            }
            inverse[(r, c)] = s;
            inverse[(c, r)] = s;
        }
    }
    Some(inverse)
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    proptest! {
        /// `A A⁻¹ = 1` to round-off of `A`'s condition, against nalgebra's
        /// Cholesky inverse; fails when any of the three stages is off.
        #[test]
        fn inverts_as_cholesky_does(
            entries in proptest::collection::vec(-100.0..100.0f64, 25),
            c in prop_oneof![Just(1e-2), Just(1.0), Just(1e3)],
        ) {
            let b = SMatrix::<f64, 5, 5>::from_column_slice(&entries);
            let a = b.transpose() * b + SMatrix::<f64, 5, 5>::identity() * c;
            let inverse = spd_inverse(&a).expect("positive definite");
            let expected = a.cholesky().expect("positive definite").inverse();
            prop_assert!((inverse - expected).norm() <= 1e-7 * expected.norm(), "{inverse} against {expected}");
            prop_assert_eq!(inverse, inverse.transpose());
        }

        /// A negative diagonal entry makes a symmetric matrix indefinite.
        #[test]
        fn refuses_what_is_not_positive_definite(
            entries in proptest::collection::vec(-10.0..10.0f64, 25),
            k in 0usize..5,
        ) {
            let b = SMatrix::<f64, 5, 5>::from_column_slice(&entries);
            let mut a = b.transpose() * b + SMatrix::<f64, 5, 5>::identity();
            a[(k, k)] = -1.0;
            prop_assert!(spd_inverse(&a).is_none());
        }
    }
}
