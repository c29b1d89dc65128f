//! Road profiles: the height `h(x)` under a wheel and its slope `h'(x)`.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::parameter::{ParameterError, finite, positive};

/// A road: height `h(x)` (m, up) and slope `h'(x)` at distance `x` along
/// the global X axis.
pub trait Road {
    /// `(h(x), h'(x))` at once (the tire needs both).
    fn profile(&self, x: f64) -> (f64, f64);

    /// The height `h(x)`.
    fn height(&self, x: f64) -> f64 {
        self.profile(x).0
    }

    /// The slope `h'(x)`.
    fn slope(&self, x: f64) -> f64 {
        self.profile(x).1
    }
}

/// The flat road `h = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FlatRoad;

impl Road for FlatRoad {
    #[inline]
    fn profile(&self, _x: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
}

/// A single haversine bump on a flat road (the paper's Fig. 9, shape fixed by
/// the reference spec):
/// `h(x) = (H/2) (1 - cos(2π (x - x0) / L))` for `x0 <= x <= x0 + L`, else 0.
///
/// ```
/// use vehsim_forces::{HaversineBump, Road};
/// let bump = HaversineBump { height: 0.1, length: 1.2, start: 3.2 };
/// assert!((bump.height(3.8) - 0.1).abs() < 1e-15);
/// assert_eq!(bump.height(3.0), 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HaversineBump {
    /// Peak height `H`, m.
    pub height: f64,
    /// Length `L` along the road, m.
    pub length: f64,
    /// Where the bump starts, `x0`, m.
    pub start: f64,
}

impl HaversineBump {
    /// Checks the bump's parameters.
    ///
    /// # Errors
    /// The first parameter out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        finite("height", self.height)?;
        positive("length", self.length)?;
        finite("start", self.start)
    }
}

impl Road for HaversineBump {
    #[inline]
    fn profile(&self, x: f64) -> (f64, f64) {
        let s = x - self.start;
        if s < 0.0 || s > self.length {
            return (0.0, 0.0);
        }
        let w = 2.0 * PI / self.length;
        let (sin, cos) = (w * s).sin_cos();
        (0.5 * self.height * (1.0 - cos), 0.5 * self.height * w * sin)
    }
}

/// How a [`RoadTable`] interpolates between its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    /// Straight segments (slope constant on each).
    #[default]
    Linear,
    /// A natural cubic spline (continuous slope and curvature).
    Cubic,
}

/// Why a road table is not usable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RoadError {
    /// A line of the table that is not two numbers.
    #[error("line {line}: {message}")]
    Line {
        /// 1-based line number.
        line: usize,
        /// What is wrong with it.
        message: String,
    },
    /// Fewer than two points.
    #[error("a road table needs at least two points, got {0}")]
    TooFewPoints(usize),
    /// A distance that does not increase.
    #[error("distance {x} at point {index} is not greater than the one before ({previous})")]
    NotIncreasing {
        /// 1-based index of the offending point.
        index: usize,
        /// Its distance.
        x: f64,
        /// The previous point's distance.
        previous: f64,
    },
    /// A non-finite number.
    #[error("point {index} is not finite ({x}, {h})")]
    NonFinite {
        /// 1-based index of the offending point.
        index: usize,
        /// Its distance.
        x: f64,
        /// Its height.
        h: f64,
    },
}

/// A road measured as (distance, height) points, interpolated linearly or by
/// a natural cubic spline; the end heights continue flat beyond the table.
///
/// ```
/// use vehsim_forces::{Interpolation, Road, RoadTable};
/// let road = RoadTable::from_csv("x,h\n0,0\n1,0.1\n2,0\n", Interpolation::Linear)?;
/// assert!((road.height(0.5) - 0.05).abs() < 1e-15);
/// assert!((road.slope(1.5) + 0.1).abs() < 1e-15);
/// # Ok::<(), vehsim_forces::RoadError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RoadTable {
    x: Vec<f64>,
    h: Vec<f64>,
    /// Second derivatives at the points (zero for linear interpolation).
    curvature: Vec<f64>,
    interpolation: Interpolation,
    /// `1 / Δx` of a table whose distances are evenly spaced (to a
    /// millionth of the spacing): its segment is found by a division, not
    /// a search (a random road has tens of thousands of points).
    inverse_spacing: Option<f64>,
}

impl RoadTable {
    /// A table from `(distance, height)` points.
    ///
    /// # Errors
    /// Fewer than two points, a non-finite number, or distances that do not
    /// strictly increase.
    pub fn new(points: &[[f64; 2]], interpolation: Interpolation) -> Result<Self, RoadError> {
        if points.len() < 2 {
            return Err(RoadError::TooFewPoints(points.len()));
        }
        for (k, p) in points.iter().enumerate() {
            if !(p[0].is_finite() && p[1].is_finite()) {
                return Err(RoadError::NonFinite { index: k + 1, x: p[0], h: p[1] });
            }
            if k > 0 && p[0] <= points[k - 1][0] {
                return Err(RoadError::NotIncreasing {
                    index: k + 1,
                    x: p[0],
                    previous: points[k - 1][0],
                });
            }
        }
        let x: Vec<f64> = points.iter().map(|p| p[0]).collect();
        let h: Vec<f64> = points.iter().map(|p| p[1]).collect();
        let curvature = match interpolation {
            Interpolation::Linear => vec![0.0; x.len()],
            Interpolation::Cubic => natural_spline(&x, &h),
        };
        let spacing = (x[x.len() - 1] - x[0]) / (x.len() - 1) as f64;
        let even = x.windows(2).all(|w| ((w[1] - w[0]) - spacing).abs() <= 1e-6 * spacing);
        let inverse_spacing = even.then(|| 1.0 / spacing);
        Ok(Self { x, h, curvature, interpolation, inverse_spacing })
    }

    /// A table from CSV text: two numeric columns (distance, height) per
    /// line, separated by a comma, semicolon, tab or spaces; an optional
    /// header line, blank lines and `#` comments are skipped.
    ///
    /// # Errors
    /// A line that is not two numbers (with its line number), or any error
    /// of [`RoadTable::new`].
    pub fn from_csv(text: &str, interpolation: Interpolation) -> Result<Self, RoadError> {
        let mut points = Vec::new();
        let mut header_allowed = true;
        for (k, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line
                .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
                .filter(|f| !f.is_empty())
                .collect();
            let numbers: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
            match numbers {
                Ok(v) if v.len() == 2 => points.push([v[0], v[1]]),
                Ok(v) => {
                    return Err(RoadError::Line {
                        line: k + 1,
                        message: format!(
                            "expected 2 columns (distance, height), found {}",
                            v.len()
                        ),
                    });
                }
                Err(_) if header_allowed => {}
                Err(_) => {
                    return Err(RoadError::Line {
                        line: k + 1,
                        message: format!("'{line}' is not two numbers (distance, height)"),
                    });
                }
            }
            header_allowed = false;
        }
        Self::new(&points, interpolation)
    }

    /// The table's points as `(distance, height)`.
    pub fn points(&self) -> Vec<[f64; 2]> {
        self.x.iter().zip(&self.h).map(|(&x, &h)| [x, h]).collect()
    }

    /// How the table interpolates.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }
}

impl RoadTable {
    /// The segment `[x_k, x_{k+1}]` that holds `x` (`x_0 < x < x_{n-1}`):
    /// the last `k` with `x_k <= x`, as a binary search finds it; on an
    /// even grid the division's guess, corrected for rounding.
    #[inline]
    pub(crate) fn segment(&self, x: f64) -> usize {
        let last = self.x.len() - 2;
        match self.inverse_spacing {
            Some(inverse) => {
                let mut k = (((x - self.x[0]) * inverse) as usize).min(last);
                while k > 0 && self.x[k] > x {
                    k -= 1;
                }
                while k < last && self.x[k + 1] <= x {
                    k += 1;
                }
                k
            }
            None => self.x.partition_point(|&xi| xi <= x) - 1,
        }
    }
}

impl Road for RoadTable {
    fn profile(&self, x: f64) -> (f64, f64) {
        let n = self.x.len();
        if x <= self.x[0] {
            return (self.h[0], 0.0);
        }
        if x >= self.x[n - 1] {
            return (self.h[n - 1], 0.0);
        }
        let k = self.segment(x);
        let (x0, x1, h0, h1) = (self.x[k], self.x[k + 1], self.h[k], self.h[k + 1]);
        let dx = x1 - x0;
        let (m0, m1) = (self.curvature[k], self.curvature[k + 1]);
        let (a, b) = ((x1 - x) / dx, (x - x0) / dx);
        let h = a * h0 + b * h1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * dx * dx / 6.0;
        let slope =
            (h1 - h0) / dx + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * dx / 6.0;
        (h, slope)
    }
}

/// Second derivatives of the natural cubic spline through `(x, h)`
/// (zero at both ends), by the tridiagonal (Thomas) solve.
fn natural_spline(x: &[f64], h: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    // Interior equations k = 1..n-2:
    // dx_{k-1} m_{k-1} + 2 (dx_{k-1} + dx_k) m_k + dx_k m_{k+1} = 6 (s_k - s_{k-1})
    let mut diag = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    for k in 1..n - 1 {
        let (d0, d1) = (x[k] - x[k - 1], x[k + 1] - x[k]);
        diag[k] = 2.0 * (d0 + d1);
        rhs[k] = 6.0 * ((h[k + 1] - h[k]) / d1 - (h[k] - h[k - 1]) / d0);
    }
    for k in 2..n - 1 {
        let w = (x[k] - x[k - 1]) / diag[k - 1];
        diag[k] -= w * (x[k] - x[k - 1]);
        rhs[k] -= w * rhs[k - 1];
    }
    for k in (1..n - 1).rev() {
        m[k] = (rhs[k] - (x[k + 1] - x[k]) * m[k + 1]) / diag[k];
    }
    m
}

/// The road profiles a model can name, dispatched without indirection.
#[derive(Debug, Clone, PartialEq)]
pub enum RoadProfile {
    /// `h = 0` everywhere.
    Flat,
    /// One haversine bump.
    Bump(HaversineBump),
    /// A measured table.
    Table(RoadTable),
}

impl Road for RoadProfile {
    #[inline]
    fn profile(&self, x: f64) -> (f64, f64) {
        match self {
            Self::Flat => FlatRoad.profile(x),
            Self::Bump(b) => b.profile(x),
            Self::Table(t) => t.profile(x),
        }
    }
}
