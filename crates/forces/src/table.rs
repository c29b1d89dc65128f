//! Force laws given as tables, and the laws of point-to-point springs and
//! dampers (`shared/spec/closed-loops.md`: spring linear, bilinear or a
//! table of force against deflection; damper linear, asymmetric or a table
//! of force against rate).

use crate::parameter::{ParameterError, finite, non_negative};
use crate::{AsymmetricDamper, BilinearSpring};

/// A function given by points `(x_k, y_k)`, `x` strictly increasing,
/// interpolated linearly between them and extrapolated by the end
/// segments (Chrono's convention for its spring and damper tables).
///
/// ```
/// use vehsim_forces::ForceTable;
/// let t = ForceTable::new(vec![[-0.1, -500.0], [0.0, 0.0], [0.1, 800.0]]).unwrap();
/// assert_eq!(t.value(0.05), 400.0);
/// assert_eq!(t.value(0.2), 1600.0); // the last segment, extended
/// assert!((t.integral(0.1) - 40.0).abs() < 1e-12); // ∫₀^0.1: ½ 0.1 · 800
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ForceTable {
    x: Vec<f64>,
    y: Vec<f64>,
}

impl ForceTable {
    /// The table of `points`.
    ///
    /// # Errors
    /// Fewer than two points, a value that is not finite, or `x` not
    /// strictly increasing.
    pub fn new(points: Vec<[f64; 2]>) -> Result<Self, ParameterError> {
        if points.len() < 2 {
            return Err(ParameterError {
                field: "table",
                value: points.len() as f64,
                expected: "at least two [x, value] points",
            });
        }
        for p in &points {
            finite("table", p[0])?;
            finite("table", p[1])?;
        }
        if let Some(w) = points.windows(2).find(|w| w[1][0] <= w[0][0]) {
            return Err(ParameterError {
                field: "table",
                value: w[1][0],
                expected: "points in strictly increasing x (each x above the one before)",
            });
        }
        Ok(Self {
            x: points.iter().map(|p| p[0]).collect(),
            y: points.iter().map(|p| p[1]).collect(),
        })
    }

    /// The points.
    pub fn points(&self) -> impl Iterator<Item = [f64; 2]> + '_ {
        self.x.iter().zip(&self.y).map(|(x, y)| [*x, *y])
    }

    /// The segment `k` (`x_k ≤ x < x_{k+1}`, the end ones extended) holding `x`.
    #[inline]
    fn segment(&self, x: f64) -> usize {
        let n = self.x.len();
        // partition_point: the first k with x_k > x.
        self.x.partition_point(|&xk| xk <= x).clamp(1, n - 1) - 1
    }

    /// The value at `x`.
    #[inline]
    pub fn value(&self, x: f64) -> f64 {
        let k = self.segment(x);
        let (x0, x1, y0, y1) = (self.x[k], self.x[k + 1], self.y[k], self.y[k + 1]);
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    }

    /// `∫₀ˣ value`: the trapezoids of the segments between 0 and `x`
    /// (exact for the piecewise-linear function).
    pub fn integral(&self, x: f64) -> f64 {
        self.antiderivative(x) - self.antiderivative(0.0)
    }

    /// An antiderivative: `∫` from the first point.
    fn antiderivative(&self, x: f64) -> f64 {
        let k = self.segment(x);
        let mut sum = 0.0;
        for j in 0..k {
            sum += 0.5 * (self.y[j] + self.y[j + 1]) * (self.x[j + 1] - self.x[j]);
        }
        let (a, b) = (self.x[k], x);
        sum + 0.5 * (self.value(a) + self.value(b)) * (b - a)
    }
}

/// The law of a point-to-point spring: tension-positive force against the
/// deflection `l − l0`.
#[derive(Debug, Clone, PartialEq)]
pub enum SpringLaw {
    /// Linear or bilinear (the paper's).
    Bilinear(BilinearSpring),
    /// A table of the force pulling the points together against the
    /// deflection (the force pushing them apart `−table(l − l0)`).
    Table {
        /// The free length `l0`, m.
        free_length: f64,
        /// Force (N) against deflection (m).
        table: ForceTable,
    },
}

impl SpringLaw {
    /// The free length `l0`.
    pub fn free_length(&self) -> f64 {
        match self {
            Self::Bilinear(s) => s.free_length,
            Self::Table { free_length, .. } => *free_length,
        }
    }

    /// The tension-positive force at length `length`.
    #[inline]
    pub fn force_at(&self, length: f64) -> f64 {
        match self {
            Self::Bilinear(s) => s.force_at(length),
            Self::Table { free_length, table } => table.value(length - free_length),
        }
    }

    /// The stored energy `∫₀^Δl F` at deflection `Δl`, J.
    pub fn potential_energy(&self, deformation: f64) -> f64 {
        match self {
            Self::Bilinear(s) => s.potential_energy(deformation),
            Self::Table { table, .. } => table.integral(deformation),
        }
    }

    /// Checks that every parameter is in range.
    ///
    /// # Errors
    /// The first parameter out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        match self {
            Self::Bilinear(s) => s.validate(),
            Self::Table { free_length, .. } => finite("free_length", *free_length),
        }
    }
}

/// The law of a point-to-point damper: tension-positive force against the
/// rate `l̇` of the points' distance.
#[derive(Debug, Clone, PartialEq)]
pub enum DamperLaw {
    /// `c l̇`.
    Linear(f64),
    /// Rebound when the length grows, compression when it shrinks.
    Asymmetric(AsymmetricDamper),
    /// A table of the force against `l̇` (the force pushing the points
    /// apart `−table(l̇)`).
    Table(ForceTable),
}

impl DamperLaw {
    /// The tension-positive force at rate `rate`.
    #[inline]
    pub fn force(&self, rate: f64) -> f64 {
        match self {
            Self::Linear(c) => c * rate,
            Self::Asymmetric(d) => d.force(rate),
            Self::Table(t) => t.value(rate),
        }
    }

    /// Checks that every parameter is in range.
    ///
    /// # Errors
    /// The first parameter out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        match self {
            Self::Linear(c) => non_negative("damping", *c),
            Self::Asymmetric(d) => d.validate(),
            Self::Table(_) => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_interpolates_extends_its_ends_and_integrates_exactly() {
        let t = ForceTable::new(vec![[0.0, 0.0], [0.02, 3629.923], [0.04, 8991.945]]).unwrap();
        assert!((t.value(0.01) - 1814.9615).abs() < 1e-9);
        // Beyond the last point: the last segment's slope.
        let slope = (8991.945 - 3629.923) / 0.02;
        assert!((t.value(0.05) - (8991.945 + slope * 0.01)).abs() < 1e-9);
        // Below the first: the first segment's.
        assert!((t.value(-0.01) + 1814.9615).abs() < 1e-9);
        // The integral against a fine midpoint sum, inside and beyond.
        for x in [0.013, 0.031, 0.055, -0.007] {
            let n = 200_000;
            let h = x / n as f64;
            let sum: f64 = (0..n).map(|k| t.value((k as f64 + 0.5) * h) * h).sum();
            assert!((t.integral(x) - sum).abs() < 1e-9 * sum.abs().max(1.0), "{x}");
        }
    }

    #[test]
    fn tables_given_wrong_are_refused() {
        assert!(ForceTable::new(vec![[0.0, 1.0]]).is_err());
        assert!(ForceTable::new(vec![[0.0, 1.0], [0.0, 2.0]]).is_err());
        assert!(ForceTable::new(vec![[0.1, 1.0], [0.0, 2.0]]).is_err());
        assert!(ForceTable::new(vec![[0.0, f64::NAN], [1.0, 2.0]]).is_err());
    }
}
