//! Power and cross spectral densities by Welch's method.

use std::f64::consts::PI;

use crate::fft::{C, dft};

/// A one-sided spectral density: `frequency[k]` and its value, in the
/// signal's units squared per unit of frequency (m³ per cycle/m for a road
/// profile, (m/s²)²/Hz for an acceleration).
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Frequencies, from 0 to the Nyquist frequency.
    pub frequency: Vec<f64>,
    /// The density (`(re, im)` for a cross spectrum; `im = 0` for a power
    /// spectrum).
    pub density: Vec<(f64, f64)>,
}

impl Spectrum {
    /// The real part of the density (a power spectral density).
    pub fn power(&self) -> Vec<f64> {
        self.density.iter().map(|d| d.0).collect()
    }
}

/// One segment length's Hann window and the scaling that turns averaged
/// `|X Y*|` into a one-sided density, shared by the batch and the
/// streaming estimates.
#[derive(Debug, Clone)]
struct Segmenter {
    /// The periodic Hann window.
    window: Vec<f64>,
    /// `Σ w²`: the window's power.
    power: f64,
}

impl Segmenter {
    fn new(segment: usize) -> Self {
        let window: Vec<f64> = (0..segment)
            .map(|k| 0.5 * (1.0 - (2.0 * PI * k as f64 / segment as f64).cos()))
            .collect();
        let power = window.iter().map(|w| w * w).sum();
        Self { window, power }
    }

    fn len(&self) -> usize {
        self.window.len()
    }

    /// The transform of one segment, its mean removed and windowed.
    fn transform(&self, s: &[f64]) -> Vec<C> {
        let mean = s.iter().sum::<f64>() / s.len() as f64;
        let w: Vec<C> = s.iter().zip(&self.window).map(|(v, w)| ((v - mean) * w, 0.0)).collect();
        dft(&w)
    }

    /// The density from `sum` (the sum over `count` segments of `X Y*`,
    /// bin by bin) at sample rate `rate`: one-sided, so all but DC and
    /// (for an even length) Nyquist are doubled.
    fn density(&self, sum: &[C], count: usize, rate: f64) -> Spectrum {
        let segment = self.len();
        let bins = sum.len();
        let norm = count.max(1) as f64 * self.power * rate;
        let density = sum
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let edge = k == 0 || (segment.is_multiple_of(2) && k == bins - 1);
                let twice = if edge { 1.0 } else { 2.0 };
                (twice * s.0 / norm, twice * s.1 / norm)
            })
            .collect();
        let frequency = (0..bins).map(|k| k as f64 * rate / segment as f64).collect();
        Spectrum { frequency, density }
    }
}

/// The spectrum of segments: each of length `segment`, half overlapping,
/// the mean removed, Hann-windowed; `|X Y*|` averaged and scaled to a
/// one-sided density at sample rate `rate` (scipy's `welch` and `csd`
/// with `window="hann"`, `noverlap = nperseg // 2`, `detrend="constant"`).
fn spectrum(x: &[f64], y: Option<&[f64]>, rate: f64, segment: usize) -> Spectrum {
    let n = x.len();
    let segmenter = Segmenter::new(segment.clamp(2, n.max(2)));
    let segment = segmenter.len();
    let hop = segment - segment / 2;
    let mut sum = vec![(0.0, 0.0); segment / 2 + 1];
    let mut count = 0usize;
    let mut start = 0;
    while start + segment <= n {
        let fx = segmenter.transform(&x[start..start + segment]);
        let fy = match y {
            Some(y) => segmenter.transform(&y[start..start + segment]),
            None => fx.clone(),
        };
        for (k, s) in sum.iter_mut().enumerate() {
            // X conj(Y) ... scipy's csd is conj(X) Y; the magnitude is the same.
            let (a, b) = (fx[k], fy[k]);
            s.0 += a.0 * b.0 + a.1 * b.1;
            s.1 += a.0 * b.1 - a.1 * b.0;
        }
        count += 1;
        start += hop;
    }
    segmenter.density(&sum, count, rate)
}

/// The segment length that makes `segments` half-overlapping segments of
/// `n` samples: `floor(2 n / (segments + 1))`.
fn segment_for(n: usize, segments: usize) -> usize {
    (2 * n / (segments + 1)).max(2)
}

/// The one-sided power spectral density of `x` sampled at `rate` by
/// Welch's method over `segments` half-overlapping Hann segments.
pub fn welch(x: &[f64], rate: f64, segments: usize) -> Spectrum {
    spectrum(x, None, rate, segment_for(x.len(), segments))
}

/// The one-sided cross spectral density of `x` and `y` (of one length),
/// as [`welch`].
///
/// # Panics
/// If the lengths differ.
pub fn welch_cross(x: &[f64], y: &[f64], rate: f64, segments: usize) -> Spectrum {
    assert_eq!(x.len(), y.len(), "the two signals must have one length");
    spectrum(x, Some(y), rate, segment_for(x.len(), segments))
}

/// A power spectral density by Welch's method built as the samples
/// arrive: half-overlapping Hann segments of a fixed length, each
/// transformed as soon as it is full, so the memory is one segment and the
/// density whatever the length of the record.
#[derive(Debug, Clone)]
pub struct StreamingWelch {
    rate: f64,
    segmenter: Segmenter,
    buffer: Vec<f64>,
    sum: Vec<C>,
    segments: usize,
}

impl StreamingWelch {
    /// Segments of `segment` samples at sample rate `rate`.
    ///
    /// # Panics
    /// For a segment shorter than 2 samples.
    pub fn new(rate: f64, segment: usize) -> Self {
        assert!(segment >= 2, "a segment has at least two samples");
        Self {
            rate,
            segmenter: Segmenter::new(segment),
            buffer: Vec::with_capacity(segment),
            sum: vec![(0.0, 0.0); segment / 2 + 1],
            segments: 0,
        }
    }

    /// Takes one sample.
    pub fn push(&mut self, x: f64) {
        self.buffer.push(x);
        let segment = self.segmenter.len();
        if self.buffer.len() == segment {
            let f = self.segmenter.transform(&self.buffer);
            for (s, c) in self.sum.iter_mut().zip(&f) {
                s.0 += c.0 * c.0 + c.1 * c.1;
            }
            self.segments += 1;
            // Keep the second half: the next segment overlaps it.
            self.buffer.drain(..segment - segment / 2);
        }
    }

    /// The density of the segments so far (`None` before the first).
    pub fn finish(&self) -> Option<Spectrum> {
        (self.segments > 0).then(|| self.segmenter.density(&self.sum, self.segments, self.rate))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_puts_its_power_at_its_frequency() {
        // 2 sin(2π 10 t) at 1 kHz: power 2 (variance) in the 10 Hz bin's
        // neighbourhood; the density integrates to the variance.
        let rate = 1000.0;
        let x: Vec<f64> =
            (0..90_000).map(|k| 2.0 * (2.0 * PI * 10.0 * k as f64 / rate).sin()).collect();
        let s = welch(&x, rate, 8);
        let df = s.frequency[1];
        let total: f64 = s.power().iter().sum::<f64>() * df;
        assert!((total - 2.0).abs() < 0.02, "{total}");
        let peak = s.power().iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap().0;
        assert!((s.frequency[peak] - 10.0).abs() <= df, "{}", s.frequency[peak]);
        // 8 segments of floor(2 n / 9).
        assert_eq!((s.frequency.len() - 1) * 2, 20_000);
    }

    #[test]
    fn the_streaming_estimate_is_the_batch_one() {
        let x: Vec<f64> =
            (0..9000).map(|k| (k as f64 * 0.37).sin() + (k as f64 * 0.011).cos()).collect();
        let batch = welch(&x, 50.0, 8);
        let mut stream = StreamingWelch::new(50.0, 2000);
        x.iter().for_each(|v| stream.push(*v));
        let s = stream.finish().unwrap();
        assert_eq!(s.frequency, batch.frequency);
        for (a, b) in s.density.iter().zip(&batch.density) {
            assert!((a.0 - b.0).abs() <= 1e-12 * (1.0 + b.0.abs()));
        }
    }

    #[test]
    fn white_noise_has_a_flat_density() {
        // A deterministic pseudo-random sequence of variance 1/12 at rate 100:
        // density 1/12 · 2/100.
        let mut seed = 7u64;
        let x: Vec<f64> = (0..200_000)
            .map(|_| {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        let s = welch(&x, 100.0, 8);
        let mean =
            s.power()[10..s.power().len() - 10].iter().sum::<f64>() / (s.power().len() - 20) as f64;
        assert!((mean / (2.0 / 12.0 / 100.0) - 1.0).abs() < 0.02, "{mean}");
        // The cross spectrum of a signal with itself is its power spectrum.
        let c = welch_cross(&x, &x, 100.0, 8);
        assert!(
            c.density
                .iter()
                .zip(&s.density)
                .all(|(a, b)| (a.0 - b.0).abs() < 1e-15 && a.1.abs() < 1e-15)
        );
    }
}
