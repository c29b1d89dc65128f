//! The ISO 2631-1 frequency weightings (`shared/spec/ride.md`).

use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// One of the ISO 2631-1 frequency weightings, with its use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Weighting {
    /// Vertical (z) acceleration of a seated person.
    Wk,
    /// Horizontal (x, y) acceleration.
    Wd,
    /// Rotational (roll, pitch, yaw) acceleration.
    We,
}

/// The parameters of a weighting, Hz (`f64::INFINITY`: the factor is 1).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Parameters {
    f1: f64,
    f2: f64,
    f3: f64,
    f4: f64,
    q4: f64,
    f5: f64,
    q5: f64,
    f6: f64,
    q6: f64,
}

/// `(re, im)` arithmetic for the analog responses.
type Complex = (f64, f64);

fn mul(a: Complex, b: Complex) -> Complex {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

fn div(a: Complex, b: Complex) -> Complex {
    let d = b.0 * b.0 + b.1 * b.1;
    ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
}

/// A second-order section `(b2 s² + b1 s + b0) / (a2 s² + a1 s + a0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Analog {
    b: [f64; 3],
    a: [f64; 3],
}

impl Analog {
    /// At `s = jω`.
    fn at(&self, w: f64) -> Complex {
        let poly = |c: &[f64; 3]| (c[0] - c[2] * w * w, c[1] * w);
        div(poly(&self.b), poly(&self.a))
    }
}

impl Weighting {
    /// All three.
    pub const ALL: [Weighting; 3] = [Weighting::Wk, Weighting::Wd, Weighting::We];

    /// The weighting's name as ISO 2631-1 writes it (`Wk`, `Wd`, `We`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Wk => "Wk",
            Self::Wd => "Wd",
            Self::We => "We",
        }
    }

    fn parameters(self) -> Parameters {
        let inf = f64::INFINITY;
        match self {
            Self::Wk => Parameters {
                f1: 0.4,
                f2: 100.0,
                f3: 12.5,
                f4: 12.5,
                q4: 0.63,
                f5: 2.37,
                q5: 0.91,
                f6: 3.35,
                q6: 0.91,
            },
            Self::Wd => Parameters {
                f1: 0.4,
                f2: 100.0,
                f3: 2.0,
                f4: 2.0,
                q4: 0.63,
                f5: inf,
                q5: 1.0,
                f6: inf,
                q6: 1.0,
            },
            Self::We => Parameters {
                f1: 0.4,
                f2: 100.0,
                f3: 1.0,
                f4: 1.0,
                q4: 0.63,
                f5: inf,
                q5: 1.0,
                f6: inf,
                q6: 1.0,
            },
        }
    }

    /// The weighting's second-order sections `H_h`, `H_l`, `H_t` and (Wk
    /// only) `H_s`, in `s` (rad/s).
    fn sections(self) -> Vec<Analog> {
        let p = self.parameters();
        let w = |f: f64| 2.0 * PI * f;
        let q = FRAC_1_SQRT_2;
        let (w1, w2, w3, w4) = (w(p.f1), w(p.f2), w(p.f3), w(p.f4));
        let mut sections = vec![
            // High-pass s² / (s² + ω1 s / Q + ω1²).
            Analog { b: [0.0, 0.0, 1.0], a: [w1 * w1, w1 / q, 1.0] },
            // Low-pass ω2² / (s² + ω2 s / Q + ω2²).
            Analog { b: [w2 * w2, 0.0, 0.0], a: [w2 * w2, w2 / q, 1.0] },
            // Acceleration-velocity transition (1 + s/ω3) / (1 + s/(Q4 ω4) + s²/ω4²).
            Analog { b: [1.0, 1.0 / w3, 0.0], a: [1.0, 1.0 / (p.q4 * w4), 1.0 / (w4 * w4)] },
        ];
        if p.f5.is_finite() {
            let (w5, w6) = (w(p.f5), w(p.f6));
            let gain = (w5 / w6).powi(2);
            // Upward step (ω5/ω6)² (1 + s/(Q5 ω5) + s²/ω5²) / (1 + s/(Q6 ω6) + s²/ω6²).
            sections.push(Analog {
                b: [gain, gain / (p.q5 * w5), gain / (w5 * w5)],
                a: [1.0, 1.0 / (p.q6 * w6), 1.0 / (w6 * w6)],
            });
        }
        sections
    }

    /// `H(j 2π f)` of the analog weighting, `(re, im)`.
    pub fn response(self, frequency: f64) -> (f64, f64) {
        let w = 2.0 * PI * frequency;
        self.sections().iter().fold((1.0, 0.0), |h, s| mul(h, s.at(w)))
    }

    /// `|H(j 2π f)|` of the analog weighting.
    pub fn magnitude(self, frequency: f64) -> f64 {
        let (re, im) = self.response(frequency);
        re.hypot(im)
    }

    /// The digital filter of the weighting for samples `step` seconds apart:
    /// each section by the bilinear transform without prewarping,
    /// `s = (2 / h) (1 - z⁻¹) / (1 + z⁻¹)`, zero initial state.
    ///
    /// # Panics
    /// For a step that is not positive and finite.
    pub fn filter(self, step: f64) -> WeightingFilter {
        assert!(step > 0.0 && step.is_finite(), "the sample step must be positive, got {step}");
        let k = 2.0 / step;
        let sections = self.sections().iter().map(|s| Biquad::bilinear(&s.b, &s.a, k)).collect();
        WeightingFilter { sections }
    }
}

/// A digital second-order section in transposed direct form II,
/// `y = (b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²) x`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Numerator `b0, b1, b2`.
    pub b: [f64; 3],
    /// Denominator `a1, a2` (`a0 = 1`).
    pub a: [f64; 2],
    state: [f64; 2],
}

impl Biquad {
    /// The bilinear transform `s = k (1 - z⁻¹)/(1 + z⁻¹)` of the analog
    /// section `(b2 s² + b1 s + b0) / (a2 s² + a1 s + a0)` (coefficients
    /// lowest power first), normalized to `a0 = 1`.
    pub fn bilinear(b: &[f64; 3], a: &[f64; 3], k: f64) -> Self {
        let k2 = k * k;
        let z = |c: &[f64; 3]| {
            [c[2] * k2 + c[1] * k + c[0], 2.0 * (c[0] - c[2] * k2), c[2] * k2 - c[1] * k + c[0]]
        };
        let (nb, na) = (z(b), z(a));
        Self {
            b: [nb[0] / na[0], nb[1] / na[0], nb[2] / na[0]],
            a: [na[1] / na[0], na[2] / na[0]],
            state: [0.0; 2],
        }
    }

    /// Filters one sample.
    #[inline]
    pub fn apply(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.state[0];
        self.state[0] = self.b[1] * x - self.a[0] * y + self.state[1];
        self.state[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    /// `|H(e^{jωh})|` at frequency `f` for samples `step` apart.
    pub fn magnitude(&self, frequency: f64, step: f64) -> f64 {
        let w = 2.0 * PI * frequency * step;
        let z1 = (w.cos(), -w.sin());
        let z2 = mul(z1, z1);
        let num =
            (self.b[0] + self.b[1] * z1.0 + self.b[2] * z2.0, self.b[1] * z1.1 + self.b[2] * z2.1);
        let den = (1.0 + self.a[0] * z1.0 + self.a[1] * z2.0, self.a[0] * z1.1 + self.a[1] * z2.1);
        let (re, im) = div(num, den);
        re.hypot(im)
    }
}

/// A weighting's cascade of [`Biquad`]s, filtering a signal sample by
/// sample from zero initial state.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightingFilter {
    sections: Vec<Biquad>,
}

impl WeightingFilter {
    /// Filters one sample.
    #[inline]
    pub fn apply(&mut self, x: f64) -> f64 {
        self.sections.iter_mut().fold(x, |x, s| s.apply(x))
    }

    /// The sections.
    pub fn sections(&self) -> &[Biquad] {
        &self.sections
    }

    /// `|H|` of the cascade at frequency `f` for samples `step` apart.
    pub fn magnitude(&self, frequency: f64, step: f64) -> f64 {
        self.sections.iter().map(|s| s.magnitude(frequency, step)).product()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ISO 8041-1 Annex B's |W| at 1, 2, 4, 8, 16 Hz (`shared/spec/ride.md`).
    const PUBLISHED: [(Weighting, [f64; 5]); 3] = [
        (Weighting::Wk, [0.4825, 0.5308, 0.9648, 1.037, 0.7743]),
        (Weighting::Wd, [1.011, 0.8913, 0.5143, 0.255, 0.1266]),
        (Weighting::We, [0.8798, 0.5127, 0.2543, 0.1263, 0.06314]),
    ];

    fn db(x: f64) -> f64 {
        20.0 * x.log10()
    }

    #[test]
    fn analog_magnitudes_are_the_published_values_to_a_hundredth_of_a_decibel() {
        for (w, values) in PUBLISHED {
            for (k, expected) in [0, 3, 6, 9, 12].iter().zip(values) {
                let f = 10f64.powf(*k as f64 / 10.0);
                let got = w.magnitude(f);
                assert!(
                    (db(got) - db(expected)).abs() < 0.01,
                    "{w:?} at {f} Hz: {got} against {expected}"
                );
            }
        }
    }

    #[test]
    fn more_bands_follow_the_asymptotes() {
        // Far below f1 the high-pass falls by 40 dB a decade; far above f2
        // the low-pass too; above f4 the transition falls by 20 dB a decade.
        for w in Weighting::ALL {
            assert!((db(w.magnitude(0.001)) - db(w.magnitude(0.01)) + 40.0).abs() < 0.1, "{w:?}");
            let slope = db(w.magnitude(5000.0)) - db(w.magnitude(500.0));
            assert!((slope + 60.0).abs() < 0.5, "{w:?}: {slope} dB per decade above f2");
        }
        assert!((db(Weighting::Wd.magnitude(0.8)) - 0.0).abs() < 0.5);
        // Every weighting stays below unity gain plus a few per cent.
        for w in Weighting::ALL {
            for k in -20..=25 {
                assert!(w.magnitude(10f64.powf(k as f64 / 10.0)) < 1.1, "{w:?}");
            }
        }
    }

    #[test]
    fn the_bilinear_transform_matches_the_analog_section_at_low_frequency() {
        // At 1 kHz sampling the digital cascade follows the analog one
        // closely below 10 Hz (no prewarping: the warp is (ω h / 2)²).
        for w in Weighting::ALL {
            let filter = w.filter(1e-3);
            for f in [0.5, 1.0, 2.0, 4.0, 8.0] {
                let (digital, analog) = (filter.magnitude(f, 1e-3), w.magnitude(f));
                assert!((digital / analog - 1.0).abs() < 2e-3, "{w:?} at {f} Hz");
            }
        }
    }
}
