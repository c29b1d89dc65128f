//! A discrete Fourier transform of any length: radix-2 for powers of two,
//! Bluestein's chirp-z otherwise. Pure arithmetic after the twiddles.

use std::f64::consts::PI;

/// `(re, im)`.
pub(crate) type C = (f64, f64);

fn mul(a: C, b: C) -> C {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

/// In-place iterative radix-2 FFT, `x.len()` a power of two; `inverse`
/// flips the sign of the exponent (unscaled).
fn radix2(x: &mut [C], inverse: bool) {
    let n = x.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            x.swap(i, j);
        }
    }
    let sign = if inverse { 1.0 } else { -1.0 };
    let mut len = 2;
    while len <= n {
        let angle = sign * 2.0 * PI / len as f64;
        let half = len / 2;
        for start in (0..n).step_by(len) {
            for k in 0..half {
                let (s, c) = (angle * k as f64).sin_cos();
                let t = mul(x[start + k + half], (c, s));
                let u = x[start + k];
                x[start + k] = (u.0 + t.0, u.1 + t.1);
                x[start + k + half] = (u.0 - t.0, u.1 - t.1);
            }
        }
        len <<= 1;
    }
}

/// The DFT `X_k = Σ x_j e^{-2πi jk/n}` of `x`, any length.
pub(crate) fn dft(x: &[C]) -> Vec<C> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    if n.is_power_of_two() {
        let mut y = x.to_vec();
        radix2(&mut y, false);
        return y;
    }
    // Bluestein: jk = (j² + k² - (k - j)²)/2, a convolution with the chirp.
    let m = (2 * n - 1).next_power_of_two();
    let chirp: Vec<C> = (0..n)
        .map(|k| {
            // k² mod 2n keeps the angle small.
            let k2 = (k as u128 * k as u128 % (2 * n as u128)) as f64;
            let (s, c) = (PI * k2 / n as f64).sin_cos();
            (c, -s)
        })
        .collect();
    let mut a = vec![(0.0, 0.0); m];
    for k in 0..n {
        a[k] = mul(x[k], chirp[k]);
    }
    let mut b = vec![(0.0, 0.0); m];
    b[0] = (chirp[0].0, -chirp[0].1);
    for k in 1..n {
        let conj = (chirp[k].0, -chirp[k].1);
        b[k] = conj;
        b[m - k] = conj;
    }
    radix2(&mut a, false);
    radix2(&mut b, false);
    for (p, q) in a.iter_mut().zip(&b) {
        *p = mul(*p, *q);
    }
    radix2(&mut a, true);
    let scale = 1.0 / m as f64;
    (0..n).map(|k| mul((a[k].0 * scale, a[k].1 * scale), chirp[k])).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(x: &[C]) -> Vec<C> {
        let n = x.len();
        (0..n)
            .map(|k| {
                x.iter().enumerate().fold((0.0, 0.0), |s, (j, v)| {
                    let (sn, cs) = (-2.0 * PI * (j * k) as f64 / n as f64).sin_cos();
                    let t = mul(*v, (cs, sn));
                    (s.0 + t.0, s.1 + t.1)
                })
            })
            .collect()
    }

    #[test]
    fn every_length_matches_the_definition() {
        for n in [1, 2, 3, 5, 8, 12, 17, 64, 100] {
            let x: Vec<C> =
                (0..n).map(|k| ((k as f64 * 0.7).sin(), (k as f64 * 1.3).cos())).collect();
            let (fast, slow) = (dft(&x), naive(&x));
            for (a, b) in fast.iter().zip(&slow) {
                assert!((a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9, "n = {n}");
            }
        }
    }
}
