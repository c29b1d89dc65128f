//! Overdetermined consistent systems `A x = b` (`m × n`, `m ≥ n`, full
//! column rank) by Householder QR, in place (Golub and Van Loan, *Matrix
//! Computations*, §5.2 and §5.3). For a kinematic superelement's `G_d Δz =
//! r`, where `G_d` nears rank loss at a mechanism's change point: the
//! error grows with `cond(A)`, where the normal equations' `AᵀA` would
//! square it.

/// `A = Q R` of a column-major `m × n` matrix (`m ≥ n`) in place: `R` in
/// the upper triangle, the Householder vectors below it (their first
/// entries, 1, implied), their factors in `tau`. Returns the ratio of the
/// smallest to the largest `|R_kk|`, an estimate of `1 / cond(A)` (zero for
/// a column that is a combination of the earlier ones).
///
/// # Panics
/// If the buffers have the wrong lengths or `m < n`.
pub fn qr_in_place(a: &mut [f64], m: usize, n: usize, tau: &mut [f64]) -> f64 {
    assert!(m >= n, "at least as many rows as columns");
    assert_eq!(a.len(), m * n, "matrix storage");
    assert_eq!(tau.len(), n, "one factor per column");
    let (mut smallest, mut largest) = (f64::INFINITY, 0.0f64);
    for k in 0..n {
        let (done, rest) = a.split_at_mut((k + 1) * m);
        let column = &mut done[k * m..];
        let norm = column[k..].iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 || norm.is_nan() {
            tau[k] = 0.0;
            smallest = if norm.is_nan() { f64::NAN } else { 0.0 };
            continue;
        }
        // v = x − α e₁ with α = −sign(x₁)|x|, scaled so that v₁ = 1.
        let alpha = if column[k] > 0.0 { -norm } else { norm };
        let v1 = column[k] - alpha;
        for x in &mut column[k + 1..] {
            *x /= v1;
        }
        tau[k] = -v1 / alpha;
        column[k] = alpha;
        smallest = smallest.min(alpha.abs());
        largest = largest.max(alpha.abs());
        // The columns to the right: c ← c − τ v (vᵀ c).
        for other in rest.chunks_exact_mut(m) {
            let dot = other[k] + (k + 1..m).map(|i| column[i] * other[i]).sum::<f64>();
            let f = tau[k] * dot;
            other[k] -= f;
            for i in k + 1..m {
                other[i] -= f * column[i];
            }
        }
    }
    if largest == 0.0 { 0.0 } else { smallest / largest }
}

/// Solves `A x = b` in the least-squares sense with the factor of
/// [`qr_in_place`]: `b` (length `m`) becomes `Qᵀ b`, and its first `n`
/// entries `x = R⁻¹ (Qᵀ b)₁..ₙ`.
///
/// # Panics
/// If the buffers have the wrong lengths.
pub fn qr_solve(qr: &[f64], m: usize, n: usize, tau: &[f64], b: &mut [f64]) {
    assert_eq!(qr.len(), m * n, "matrix storage");
    assert_eq!(b.len(), m, "right-hand side");
    for k in 0..n {
        let v = &qr[k * m..(k + 1) * m];
        let dot = b[k] + (k + 1..m).map(|i| v[i] * b[i]).sum::<f64>();
        let f = tau[k] * dot;
        b[k] -= f;
        for i in k + 1..m {
            b[i] -= f * v[i];
        }
    }
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|j| qr[j * m + k] * b[j]).sum();
        b[k] = (b[k] - s) / qr[k * m + k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_consistent_tall_system_is_solved_exactly() {
        // A (4 × 2, column-major) and x = [2, −1]: b = A x.
        let a = [1.0, 2.0, 0.0, 1.0, 3.0, -1.0, 1.0, 0.5];
        let x = [2.0, -1.0];
        let mut b: Vec<f64> = (0..4).map(|i| a[i] * x[0] + a[4 + i] * x[1]).collect();
        let (mut qr, mut tau) = (a, [0.0; 2]);
        let inverse_condition = qr_in_place(&mut qr, 4, 2, &mut tau);
        assert!(inverse_condition > 0.1, "{inverse_condition}");
        qr_solve(&qr, 4, 2, &tau, &mut b);
        assert!((b[0] - 2.0).abs() < 1e-14 && (b[1] + 1.0).abs() < 1e-14, "{b:?}");
    }

    #[test]
    fn an_inconsistent_system_gets_its_least_squares_solution() {
        // Fitting y = c to [1, 2, 3]: c = 2, residual orthogonal to A.
        let (mut qr, mut tau) = ([1.0; 3], [0.0]);
        qr_in_place(&mut qr, 3, 1, &mut tau);
        let mut b = [1.0, 2.0, 3.0];
        qr_solve(&qr, 3, 1, &tau, &mut b);
        assert!((b[0] - 2.0).abs() < 1e-15, "{b:?}");
    }

    #[test]
    fn dependent_columns_are_reported() {
        let (mut qr, mut tau) = ([1.0, 2.0, 3.0, 2.0, 4.0, 6.0], [0.0; 2]);
        assert!(qr_in_place(&mut qr, 3, 2, &mut tau) < 1e-15);
    }

    #[test]
    fn near_rank_loss_the_error_grows_with_the_condition_not_its_square() {
        // Columns 1e-6 apart in angle: cond ≈ 1e6; the normal equations
        // would lose 1e-4 of x, QR keeps 1e-9.
        let e = 1e-6;
        let a = [1.0, 0.0, 0.0, 1.0, e, 0.0];
        let x = [1.0, 1.0];
        let mut b: Vec<f64> = (0..3).map(|i| a[i] * x[0] + a[3 + i] * x[1]).collect();
        let (mut qr, mut tau) = (a, [0.0; 2]);
        let inverse_condition = qr_in_place(&mut qr, 3, 2, &mut tau);
        assert!(inverse_condition < 1e-5, "{inverse_condition}");
        qr_solve(&qr, 3, 2, &tau, &mut b);
        assert!((b[0] - 1.0).abs() < 1e-9 && (b[1] - 1.0).abs() < 1e-9, "{b:?}");
    }
}
