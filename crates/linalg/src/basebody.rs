//! A basebody's equation, `K a = b` with `K` symmetric positive definite
//! and 3 × 3 (a planar basebody) or 6 × 6 (a spatial one), solved without a
//! square root: each 3 × 3 by its adjugate, `K⁻¹ = adj(K) / det K` (one
//! division, off the chain of the right-hand side), and the 6 × 6 by its
//! 3 × 3 blocks.
//!
//! Measured on the full car's evaluation (`docs/performance.md`, "The
//! basebody's equation by its blocks"): nalgebra's fixed-size 6 × 6
//! Cholesky takes six square roots and 27 divisions in one chain, this two
//! divisions. The recursive evaluation fell from 360 to 255 ns (medians of
//! nine alternating runs) while its instructions fell only from 4 817 to
//! 4 407: the chain of square roots and divisions was what it waited on.
//! The superelement's fell from 505 to 398 ns.

use nalgebra::{Cholesky, Const, Matrix3, SMatrix, SVector, Vector3};

/// `K⁻¹` of a symmetric positive definite 3 × 3 `K`, kept as its
/// cofactors and `1 / det K`.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use vehsim_linalg::Spd3;
///
/// let k = Matrix3::new(4.0, 1.0, 0.0, 1.0, 3.0, 0.0, 0.0, 0.0, 2.0);
/// let x = Spd3::new(&k).expect("positive definite").apply(&Vector3::new(5.0, 4.0, 2.0));
/// assert!((x - Vector3::new(1.0, 1.0, 1.0)).norm() < 1e-15);
/// assert!(Spd3::new(&-k).is_none());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spd3 {
    c_xx: f64,
    c_xy: f64,
    c_xz: f64,
    c_yy: f64,
    c_yz: f64,
    c_zz: f64,
    inv_det: f64,
}

impl Spd3 {
    /// The inverse of the symmetric `k` (its upper triangle read).
    #[inline]
    pub fn new(k: &Matrix3<f64>) -> Option<Self> {
        Self::from_upper(k.m11, k.m12, k.m13, k.m22, k.m23, k.m33)
    }

    /// The inverse of `K` of upper triangle `xx xy xz / yy yz / zz`;
    /// `None` unless `K` is positive definite (Sylvester's criterion: the
    /// leading minors `k_xx`, `k_xx k_yy - k_xy²` and `det K` positive; a
    /// NaN fails every comparison).
    #[inline]
    pub fn from_upper(xx: f64, xy: f64, xz: f64, yy: f64, yz: f64, zz: f64) -> Option<Self> {
        let c_xx = yy * zz - yz * yz;
        let c_xy = xz * yz - xy * zz;
        let c_xz = xy * yz - xz * yy;
        let c_yy = xx * zz - xz * xz;
        let c_yz = xy * xz - xx * yz;
        let c_zz = xx * yy - xy * xy;
        let det = xx * c_xx + xy * c_xy + xz * c_xz;
        if !(xx > 0.0 && c_zz > 0.0 && det > 0.0) {
            std::hint::cold_path();
            return None;
        }
        Some(Self { c_xx, c_xy, c_xz, c_yy, c_yz, c_zz, inv_det: 1.0 / det })
    }

    /// `K⁻¹ b`.
    #[inline]
    pub fn apply(&self, b: &Vector3<f64>) -> Vector3<f64> {
        let Self { c_xx, c_xy, c_xz, c_yy, c_yz, c_zz, inv_det } = *self;
        Vector3::new(
            (c_xx * b.x + c_xy * b.y + c_xz * b.z) * inv_det,
            (c_xy * b.x + c_yy * b.y + c_yz * b.z) * inv_det,
            (c_xz * b.x + c_yz * b.y + c_zz * b.z) * inv_det,
        )
    }

    /// `K⁻¹ B`, column by column.
    #[inline]
    pub fn apply_columns(&self, b: &Matrix3<f64>) -> Matrix3<f64> {
        // Entry by entry: nalgebra's `from_columns` and column views go
        // through its iterator adapters (some 300 instructions more on the
        // full car's superelement evaluation).
        let x = self.apply(&Vector3::new(b.m11, b.m21, b.m31));
        let y = self.apply(&Vector3::new(b.m12, b.m22, b.m32));
        let z = self.apply(&Vector3::new(b.m13, b.m23, b.m33));
        Matrix3::new(x.x, y.x, z.x, x.y, y.y, z.y, x.z, y.z, z.z)
    }
}

/// `K⁻¹` of a symmetric positive definite 6 × 6 `K = [M H; Hᵀ J]` by its
/// 3 × 3 blocks: with `Y = M⁻¹ H` and the Schur complement
/// `S = J - Hᵀ Y`, the solution of `K (x, y) = (f, n)` is
///
/// ```text
/// y = S⁻¹ (n - Hᵀ M⁻¹ f),   x = M⁻¹ f - Y y,
/// ```
///
/// `M⁻¹` and `S⁻¹` by their adjugates ([`Spd3`]). `K` is positive definite
/// exactly when `M` and `S` both are.
///
/// The adjugates are Cramer's rule, which is not backward stable the way
/// a Cholesky is. On random matrices of condition up to about 1e9 the
/// solution agrees with nalgebra's Cholesky to 1e-6 relative (the module's
/// proptest). A vehicle's basebody matrix is far better conditioned than
/// that.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use vehsim_linalg::Spd6;
///
/// // A rigid body of mass 2 with its centre 0.5 along x from the origin.
/// let (m, r) = (2.0, Vector3::new(0.5, 0.0, 0.0).cross_matrix());
/// let k = Spd6::new(&(Matrix3::identity() * m), &(r * -m), &(Matrix3::identity() - r * r * m));
/// let (a, alpha) = k.expect("positive definite").solve(&Vector3::new(0.0, 2.0, 0.0), &Vector3::zeros());
/// // A force through the origin, off the centre: it turns the body too.
/// assert!(alpha.z < 0.0 && a.y > 1.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spd6 {
    m_inv: Spd3,
    s_inv: Spd3,
    h: Matrix3<f64>,
    y: Matrix3<f64>,
}

impl Spd6 {
    /// The inverse of `[m h; hᵀ j]` (`m`, `j` symmetric: their upper
    /// triangles read); `None` unless it is positive definite.
    #[inline]
    pub fn new(m: &Matrix3<f64>, h: &Matrix3<f64>, j: &Matrix3<f64>) -> Option<Self> {
        let m_inv = Spd3::new(m)?;
        let y = m_inv.apply_columns(h);
        let s_inv = Spd3::new(&(j - h.tr_mul(&y)))?;
        Some(Self { m_inv, s_inv, h: *h, y })
    }

    /// `(x, y)` with `K (x, y) = (f, n)`.
    #[inline]
    pub fn solve(&self, f: &Vector3<f64>, n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let x = self.m_inv.apply(f);
        let y = self.s_inv.apply(&(n - self.h.tr_mul(&x)));
        (x - self.y * y, y)
    }
}

/// The 3 × 3 block of `k` from row `r`, column `c`, entry by entry
/// (nalgebra's views go through its iterator adapters: some 300
/// instructions more on the full car's superelement evaluation).
#[inline]
fn block<const N: usize>(k: &SMatrix<f64, N, N>, r: usize, c: usize) -> Matrix3<f64> {
    Matrix3::new(
        k[(r, c)],
        k[(r, c + 1)],
        k[(r, c + 2)],
        k[(r + 1, c)],
        k[(r + 1, c + 1)],
        k[(r + 1, c + 2)],
        k[(r + 2, c)],
        k[(r + 2, c + 1)],
        k[(r + 2, c + 2)],
    )
}

/// The factor of a basebody's `N × N` symmetric positive definite
/// equation, for code generic over the basebody's freedoms: [`Spd6`] for a
/// spatial basebody's 6, nalgebra's Cholesky for any other size.
///
/// A planar basebody's 3 × 3 keeps the Cholesky (of three square roots):
/// [`Spd3`] in its place moved the velocity transformation's run of the
/// IFToMM four-bar chain by 3.7e-11 (relative) at 2.8 s, where the golden outputs
/// (`tests/golden.rs`) allow 1e-12; its speed is not where the planar runs
/// lose time.
///
/// ```
/// use nalgebra::{Matrix6, Vector6};
/// use vehsim_linalg::BasebodyFactor;
///
/// let k = Matrix6::from_diagonal(&Vector6::new(1.0, 2.0, 4.0, 1.0, 2.0, 4.0));
/// let x = BasebodyFactor::new(&k).expect("positive definite").solve(&Vector6::repeat(4.0));
/// assert_eq!(x, Vector6::new(4.0, 2.0, 1.0, 4.0, 2.0, 1.0));
/// ```
#[derive(Debug, Clone)]
pub struct BasebodyFactor<const N: usize>(Factor<N>);

/// One variant per size: for a given `N` only one is ever built (clippy
/// sizes `Other` at `N = 0`).
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Factor<const N: usize> {
    Six(Spd6),
    Other(Cholesky<f64, Const<N>>),
}

impl<const N: usize> BasebodyFactor<N> {
    /// The factor of the symmetric `k` (its upper triangle read for 6, its
    /// lower one otherwise); `None` unless `k` is positive definite.
    #[inline]
    pub fn new(k: &SMatrix<f64, N, N>) -> Option<Self> {
        // `N` is a constant: the compiler keeps one branch.
        let factor = match N {
            6 => Factor::Six(Spd6::new(&block(k, 0, 0), &block(k, 0, 3), &block(k, 3, 3))?),
            _ => Factor::Other(Cholesky::new(*k)?),
        };
        Some(Self(factor))
    }

    /// `K⁻¹ b`.
    #[inline]
    pub fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let mut x = *b;
        match &self.0 {
            Factor::Six(k) => {
                let (y, z) =
                    k.solve(&Vector3::new(b[0], b[1], b[2]), &Vector3::new(b[3], b[4], b[5]));
                (x[0], x[1], x[2], x[3], x[4], x[5]) = (y.x, y.y, y.z, z.x, z.y, z.z);
            }
            Factor::Other(k) => k.solve_mut(&mut x),
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix6, Vector6};
    use proptest::prelude::*;

    use super::*;

    /// `AᵀA + c 1` of a random `A`: symmetric positive definite, of
    /// condition up to about 1e9 for the smallest `c`.
    fn spd<const N: usize>(entries: &[f64], c: f64) -> SMatrix<f64, N, N> {
        let a = SMatrix::<f64, N, N>::from_iterator(entries.iter().copied());
        a.transpose() * a + SMatrix::identity() * c
    }

    proptest! {
        /// Against nalgebra's Cholesky, to round-off of the system's
        /// condition; fails if any block term is dropped or mis-signed.
        #[test]
        fn solves_as_cholesky_does(
            a in proptest::collection::vec(-100.0..100.0f64, 36),
            c in prop_oneof![Just(1e-4), Just(1.0), Just(1e3)],
            b in proptest::collection::vec(-1e4..1e4f64, 6),
        ) {
            let k6: Matrix6<f64> = spd(&a, c);
            let b6 = Vector6::from_column_slice(&b);
            let expected = k6.cholesky().expect("positive definite").solve(&b6);
            let (f, n) = Spd6::new(&block(&k6, 0, 0), &block(&k6, 0, 3), &block(&k6, 3, 3))
                .expect("positive definite")
                .solve(&Vector3::new(b[0], b[1], b[2]), &Vector3::new(b[3], b[4], b[5]));
            let x = Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
            let tolerance = 1e-6 * expected.norm() + 1e-9;
            prop_assert!((x - expected).norm() <= tolerance, "{x} against {expected}");

            let by_size = BasebodyFactor::new(&k6).expect("positive definite").solve(&b6);
            prop_assert_eq!(by_size, x);
            let k4: SMatrix<f64, 4, 4> = spd(&a[..16], c);
            let b4 = SVector::<f64, 4>::from_column_slice(&b[..4]);
            let by_size = BasebodyFactor::new(&k4).expect("positive definite").solve(&b4);
            prop_assert_eq!(by_size, k4.cholesky().unwrap().solve(&b4));

            let k3: Matrix3<f64> = spd(&a[..9], c);
            let b3 = SVector::<f64, 3>::from_column_slice(&b[..3]);
            let expected = k3.cholesky().expect("positive definite").solve(&b3);
            let x = Spd3::new(&k3).expect("positive definite").apply(&b3);
            prop_assert!((x - expected).norm() <= 1e-6 * expected.norm() + 1e-9);
            let by_size = BasebodyFactor::new(&k3).expect("positive definite").solve(&b3);
            prop_assert_eq!(by_size, k3.cholesky().unwrap().solve(&b3));
        }

        /// A negative diagonal entry makes a symmetric matrix indefinite:
        /// refused, in either block.
        #[test]
        fn refuses_what_is_not_positive_definite(
            a in proptest::collection::vec(-10.0..10.0f64, 36),
            shift in 0usize..6,
        ) {
            let mut k: Matrix6<f64> = spd(&a, 1.0);
            k[(shift, shift)] = -1.0;
            prop_assert!(Spd6::new(&block(&k, 0, 0), &block(&k, 0, 3), &block(&k, 3, 3)).is_none());
            prop_assert!(BasebodyFactor::new(&k).is_none());
        }
    }

    #[test]
    fn refuses_singular_and_nan_blocks() {
        let id = Matrix3::identity();
        let singular = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.0));
        assert!(Spd3::new(&singular).is_none());
        assert!(Spd6::new(&singular, &Matrix3::zeros(), &id).is_none());
        assert!(Spd6::new(&id, &Matrix3::zeros(), &singular).is_none());
        // J - Hᵀ M⁻¹ H singular although J alone is not.
        assert!(Spd6::new(&id, &id, &id).is_none());
        let mut nan = id;
        nan[(0, 1)] = f64::NAN;
        assert!(Spd3::new(&nan).is_none());
    }
}
