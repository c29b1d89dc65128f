//! Symmetric positive *semi*definite systems: Cholesky with diagonal
//! pivoting, which stops at the numerical rank (Higham, *Accuracy and
//! Stability of Numerical Algorithms*, §10.3). For the loop closures'
//! `G M⁻¹ Gᵀ λ = r`, singular when constraint rows are redundant or a
//! mechanism passes a singular position.

/// `P A Pᵀ = L Lᵀ` of a symmetric positive semidefinite column-major
/// `n × n` matrix in place (its lower triangle; `L` is `n × rank`), the
/// permutation in `perm` (row `k` of `P A Pᵀ` is row `perm[k]` of `A`).
/// It stops when no remaining diagonal entry exceeds `tolerance` times the
/// largest diagonal entry of `A`: the rows and columns left are dependent
/// on the chosen ones to that tolerance. Returns the rank.
///
/// # Panics
/// If the buffers have the wrong lengths.
pub fn pivoted_cholesky_in_place(
    a: &mut [f64],
    n: usize,
    perm: &mut [usize],
    tolerance: f64,
) -> usize {
    assert_eq!(a.len(), n * n, "matrix storage");
    assert_eq!(perm.len(), n, "permutation");
    for (k, p) in perm.iter_mut().enumerate() {
        *p = k;
    }
    let largest = (0..n).map(|k| a[k * n + k]).fold(0.0, f64::max);
    let floor = tolerance * largest;
    // NaN or nothing positive: rank zero.
    if largest.is_nan() || largest <= 0.0 {
        return 0;
    }
    for k in 0..n {
        // The largest remaining diagonal entry (of the Schur complement).
        let (p, d) = (k..n)
            .map(|i| (i, a[i * n + i]))
            .fold((k, f64::NEG_INFINITY), |best, x| if x.1 > best.1 { x } else { best });
        if d.is_nan() || d <= floor {
            return k;
        }
        swap_symmetric(a, n, k, p);
        perm.swap(k, p);
        let d = d.sqrt();
        a[k * n + k] = d;
        for i in k + 1..n {
            a[k * n + i] /= d;
        }
        // The trailing Schur complement's lower triangle, column by column.
        for j in k + 1..n {
            let ljk = a[k * n + j];
            for i in j..n {
                a[j * n + i] -= a[k * n + i] * ljk;
            }
        }
    }
    n
}

/// Swaps rows and columns `k < p` of the symmetric matrix whose lower
/// triangle is stored, the first `k` columns (already `L`) included.
fn swap_symmetric(a: &mut [f64], n: usize, k: usize, p: usize) {
    if k == p {
        return;
    }
    let at = |i: usize, j: usize| if i >= j { j * n + i } else { i * n + j };
    for j in 0..n {
        if j == k || j == p {
            continue;
        }
        let (x, y) = (at(k, j), at(p, j));
        // Columns left of k hold L: swap its rows k and p there too.
        a.swap(x, y);
    }
    a.swap(k * n + k, p * n + p);
}

/// Solves `A x = b` in place with the factor of
/// [`pivoted_cholesky_in_place`] of rank `rank`: the chosen unknowns from
/// `L_r L_rᵀ`, the dependent ones zero. For a consistent `b` (in the range
/// of `A`) this is an exact solution; `work` holds `n` numbers.
///
/// # Panics
/// If the buffers have the wrong lengths.
pub fn pivoted_cholesky_solve(
    l: &[f64],
    n: usize,
    perm: &[usize],
    rank: usize,
    b: &mut [f64],
    work: &mut [f64],
) {
    assert_eq!(b.len(), n, "right-hand side");
    assert_eq!(work.len(), n, "work");
    for (w, &p) in work.iter_mut().zip(perm) {
        *w = b[p];
    }
    let y = &mut work[..rank];
    for k in 0..rank {
        let yk = y[k] / l[k * n + k];
        y[k] = yk;
        for i in k + 1..rank {
            y[i] -= l[k * n + i] * yk;
        }
    }
    for i in (0..rank).rev() {
        let s: f64 = (i + 1..rank).map(|j| l[i * n + j] * y[j]).sum();
        y[i] = (y[i] - s) / l[i * n + i];
    }
    b.fill(0.0);
    for (k, &p) in perm.iter().enumerate().take(rank) {
        b[p] = work[k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `A = B Bᵀ` of a random `n × r` `B`: rank `r`.
    fn gram(n: usize, r: usize, seed: u64) -> Vec<f64> {
        let mut x = seed;
        let mut next = || {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let b: Vec<f64> = (0..n * r).map(|_| next()).collect();
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[j * n + i] = (0..r).map(|k| b[k * n + i] * b[k * n + j]).sum();
            }
        }
        a
    }

    fn times(a: &[f64], n: usize, x: &[f64]) -> Vec<f64> {
        (0..n).map(|i| (0..n).map(|j| a[j * n + i] * x[j]).sum()).collect()
    }

    #[test]
    fn full_rank_solves_like_cholesky() {
        let n = 7;
        let a = gram(n, n, 3);
        let x: Vec<f64> = (0..n).map(|i| i as f64 - 2.0).collect();
        let mut b = times(&a, n, &x);
        let (mut l, mut perm, mut work) = (a.clone(), vec![0; n], vec![0.0; n]);
        assert_eq!(pivoted_cholesky_in_place(&mut l, n, &mut perm, 1e-12), n);
        pivoted_cholesky_solve(&l, n, &perm, n, &mut b, &mut work);
        for (got, want) in b.iter().zip(&x) {
            assert!((got - want).abs() < 1e-9, "{got} against {want}");
        }
    }

    #[test]
    fn a_rank_deficient_system_is_solved_with_its_rank_found() {
        let (n, r) = (8, 5);
        let a = gram(n, r, 11);
        let x: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        // A consistent right-hand side: in A's range.
        let b = times(&a, n, &x);
        let (mut l, mut perm, mut work) = (a.clone(), vec![0; n], vec![0.0; n]);
        assert_eq!(pivoted_cholesky_in_place(&mut l, n, &mut perm, 1e-10), r);
        let mut solution = b.clone();
        pivoted_cholesky_solve(&l, n, &perm, r, &mut solution, &mut work);
        let back = times(&a, n, &solution);
        for (got, want) in back.iter().zip(&b) {
            assert!((got - want).abs() < 1e-9, "A x = {got} against b = {want}");
        }
    }

    #[test]
    fn zero_matrix_has_rank_zero() {
        let (mut a, mut perm) = (vec![0.0; 9], vec![0; 3]);
        assert_eq!(pivoted_cholesky_in_place(&mut a, 3, &mut perm, 1e-12), 0);
    }
}
