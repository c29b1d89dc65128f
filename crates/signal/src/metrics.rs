//! Whole-body vibration metrics of a weighted acceleration over an
//! evaluation window (`shared/spec/ride.md`).

use std::collections::VecDeque;

use serde::Serialize;

use crate::Comfort;

/// The metrics of a weighted signal `a_w(t)` over the window
/// `[t_settle, t_end]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// Weighted r.m.s. `sqrt(mean(a_w²))` over the window's samples.
    pub a_w: f64,
    /// Maximum transient vibration value: the largest 1 s running r.m.s.
    /// over the sample times in `[t_settle + 1 s, t_end]` (full windows).
    pub mtvv: f64,
    /// Vibration dose value `(∫ a_w⁴ dt)^¼` over the window, unit·s^¾.
    pub vdv: f64,
    /// `max |a_w| / a_w` over the window.
    pub crest_factor: f64,
    /// `max |a_w|` over the window.
    pub peak: f64,
    /// The comfort reactions `a_w` falls in.
    pub comfort: Vec<Comfort>,
    /// The window's samples.
    pub samples: usize,
}

/// Why the metrics of a signal cannot be formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// The evaluation window holds no full 1 s running window.
    #[error(
        "the evaluation window [{settle} s, {end} s] is shorter than the 1 s running r.m.s. window: \
         the run must last at least 1 s past the settling time"
    )]
    WindowTooShort {
        /// `t_settle`, s.
        settle: f64,
        /// The last sample's time, s.
        end: f64,
    },
    /// A sample that is not finite.
    #[error("the signal is not finite at t = {time} s")]
    NonFinite {
        /// When.
        time: f64,
    },
    /// A record of fewer than two samples has no sample rate.
    #[error("a record needs at least two samples to have a sample rate, got {0}")]
    TooShort(usize),
    /// The time column and the signal differ in length.
    #[error("the time column has {times} samples but the signal {samples}")]
    Lengths {
        /// Samples of `t`.
        times: usize,
        /// Samples of the signal.
        samples: usize,
    },
    /// The sample times are not uniform (to a millionth of the step), or
    /// do not increase.
    #[error(
        "the time column is not uniform: a step of {} s at the start but {} s \
         between samples {} and {} (t = {} s)",
        significant(*.step), significant(*.found), .index + 1, .index + 2, significant(*.time)
    )]
    NotUniform {
        /// The first step, s.
        step: f64,
        /// The step found, s.
        found: f64,
        /// The index of the sample the odd step starts at.
        index: usize,
        /// Its time, s.
        time: f64,
    },
}

/// `v` to nine significant digits, as a message prints a time read from a
/// file (`0.15`, not the `0.14999999999999997` of a difference).
fn significant(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(8 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

/// The sample step of the times `t`: uniform to a millionth of the step,
/// and increasing.
///
/// # Errors
/// [`SignalError::TooShort`] for fewer than two samples,
/// [`SignalError::NotUniform`] for a step that differs from the first (or
/// a first step that is not positive).
pub fn sample_step(t: &[f64]) -> Result<f64, SignalError> {
    if t.len() < 2 {
        return Err(SignalError::TooShort(t.len()));
    }
    let step = t[1] - t[0];
    for (index, pair) in t.windows(2).enumerate() {
        let found = pair[1] - pair[0];
        if !(step > 0.0 && step.is_finite()) || (found - step).abs() > 1e-6 * step {
            return Err(SignalError::NotUniform { step, found, index, time: pair[0] });
        }
    }
    Ok(step)
}

/// The metrics of a weighted signal computed as it arrives, sample by
/// sample: memory bounded by the 1 s running window, whatever the length of
/// the record.
#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    step: f64,
    settle: f64,
    /// Samples per running window (`round(1 s / step)`).
    window: usize,
    /// The last `window` squares, and their sum.
    squares: VecDeque<f64>,
    running: f64,
    /// Pushes since the running sum was last summed afresh.
    since_exact: usize,
    count: usize,
    sum_squares: f64,
    sum_fourth: f64,
    peak: f64,
    mtvv: f64,
    last: f64,
    non_finite: Option<f64>,
}

impl MetricsAccumulator {
    /// The metrics of a signal sampled every `step` seconds over the window
    /// from `settle` seconds on.
    ///
    /// # Panics
    /// For a step that is not positive and finite or a negative settle time.
    pub fn new(step: f64, settle: f64) -> Self {
        assert!(step > 0.0 && step.is_finite(), "the sample step must be positive");
        assert!(settle >= 0.0, "the settling time cannot be negative");
        let window = (1.0 / step).round().max(1.0) as usize;
        Self {
            step,
            settle,
            window,
            squares: VecDeque::with_capacity(window + 1),
            running: 0.0,
            since_exact: 0,
            count: 0,
            sum_squares: 0.0,
            sum_fourth: 0.0,
            peak: 0.0,
            mtvv: 0.0,
            last: f64::NEG_INFINITY,
            non_finite: None,
        }
    }

    /// Takes the weighted sample `a` at time `t` (times increasing by the
    /// step).
    pub fn push(&mut self, t: f64, a: f64) {
        if !a.is_finite() {
            self.non_finite.get_or_insert(t);
            return;
        }
        let a2 = a * a;
        self.squares.push_back(a2);
        self.running += a2;
        if self.squares.len() > self.window {
            self.running -= self.squares.pop_front().unwrap_or(0.0);
        }
        // The running sum, summed afresh once per window: the rounding of
        // the additions and subtractions does not build up.
        self.since_exact += 1;
        if self.since_exact >= self.window {
            self.running = self.squares.iter().sum();
            self.since_exact = 0;
        }
        // A tolerance of a thousandth of a step on the window's edges, so
        // that `k h` a hair below `t_settle` still counts.
        let edge = 1e-3 * self.step;
        if t >= self.settle - edge {
            self.count += 1;
            self.sum_squares += a2;
            self.sum_fourth += a2 * a2;
            self.peak = self.peak.max(a.abs());
            if t >= self.settle + 1.0 - edge && self.squares.len() == self.window {
                self.mtvv = self.mtvv.max((self.running.max(0.0) / self.window as f64).sqrt());
            }
        }
        self.last = t;
    }

    /// The metrics of the samples so far.
    ///
    /// # Errors
    /// [`SignalError::NonFinite`] at the first sample that was not finite;
    /// [`SignalError::WindowTooShort`] when no full running window ends in
    /// the evaluation window.
    pub fn finish(&self) -> Result<Metrics, SignalError> {
        if let Some(time) = self.non_finite {
            return Err(SignalError::NonFinite { time });
        }
        if self.last < self.settle + 1.0 - 1e-3 * self.step || self.count == 0 {
            return Err(SignalError::WindowTooShort {
                settle: self.settle,
                end: self.last.max(0.0),
            });
        }
        let a_w = (self.sum_squares / self.count as f64).sqrt();
        Ok(Metrics {
            a_w,
            mtvv: self.mtvv,
            vdv: (self.sum_fourth * self.step).powf(0.25),
            crest_factor: if a_w > 0.0 { self.peak / a_w } else { 0.0 },
            peak: self.peak,
            comfort: Comfort::of(a_w),
            samples: self.count,
        })
    }
}

impl Metrics {
    /// The metrics of a whole weighted record `signal` sampled every `step`
    /// from `t = 0`, over the window from `settle` on.
    ///
    /// # Errors
    /// As [`MetricsAccumulator::finish`].
    pub fn of(signal: &[f64], step: f64, settle: f64) -> Result<Metrics, SignalError> {
        let mut acc = MetricsAccumulator::new(step, settle);
        for (k, a) in signal.iter().enumerate() {
            acc.push(k as f64 * step, *a);
        }
        acc.finish()
    }

    /// The metrics of a recorded, unweighted signal: `signal` sampled at
    /// the times `t` (uniform), weighted by `weighting` from its first
    /// sample, over the window from `settle` seconds after that sample.
    ///
    /// # Errors
    /// As [`sample_step`], [`SignalError::Lengths`] when `t` and `signal`
    /// differ in length, and as [`MetricsAccumulator::finish`].
    pub fn of_record(
        t: &[f64],
        signal: &[f64],
        weighting: crate::Weighting,
        settle: f64,
    ) -> Result<Metrics, SignalError> {
        if t.len() != signal.len() {
            return Err(SignalError::Lengths { times: t.len(), samples: signal.len() });
        }
        let step = sample_step(t)?;
        let mut filter = weighting.filter(step);
        let mut acc = MetricsAccumulator::new(step, t[0] + settle);
        for (time, a) in t.iter().zip(signal) {
            acc.push(*time, filter.apply(*a));
        }
        acc.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_record_needs_uniform_increasing_times() {
        assert_eq!(sample_step(&[0.0]), Err(SignalError::TooShort(1)));
        assert_eq!(sample_step(&[0.0, 0.5, 1.0]), Ok(0.5));
        let e = sample_step(&[0.0, 0.5, 1.0, 1.6]).unwrap_err();
        assert_eq!(
            e,
            SignalError::NotUniform { step: 0.5, found: 0.6000000000000001, index: 2, time: 1.0 }
        );
        assert!(e.to_string().contains("between samples 3 and 4"), "{e}");
        assert!(matches!(sample_step(&[1.0, 0.5, 0.0]), Err(SignalError::NotUniform { .. })));
        let t: Vec<f64> = (0..4001).map(|k| k as f64 * 1e-3).collect();
        let x: Vec<f64> = t.iter().map(|t| (2.0 * PI * 3.0 * t).sin()).collect();
        assert!(matches!(
            Metrics::of_record(&t, &x[1..], crate::Weighting::Wk, 2.0),
            Err(SignalError::Lengths { times: 4001, samples: 4000 })
        ));
        // A record that starts late: the window is counted from its start.
        let late: Vec<f64> = t.iter().map(|t| t + 100.0).collect();
        let a = Metrics::of_record(&t, &x, crate::Weighting::Wd, 2.0).unwrap();
        let b = Metrics::of_record(&late, &x, crate::Weighting::Wd, 2.0).unwrap();
        assert_eq!(a.samples, b.samples);
        // (The late record's step differs from 1 ms by rounding: 1e-11.)
        assert!((a.a_w / b.a_w - 1.0).abs() < 1e-9, "{} {}", a.a_w, b.a_w);
    }

    #[test]
    fn a_constant_signal() {
        let m = Metrics::of(&vec![0.5; 5001], 1e-3, 2.0).unwrap();
        assert!((m.a_w - 0.5).abs() < 1e-12 && (m.mtvv - 0.5).abs() < 1e-12);
        assert!((m.crest_factor - 1.0).abs() < 1e-12);
        // ∫ a⁴ dt over [2, 5]: 3001 samples of 0.0625 · 1e-3.
        assert!((m.vdv - (0.0625 * 3001.0 * 1e-3f64).powf(0.25)).abs() < 1e-12);
        assert_eq!(m.samples, 3001);
        // 0.5 m/s² is in two of the standard's overlapping bands.
        assert_eq!(m.comfort, [Comfort::ALittleUncomfortable, Comfort::FairlyUncomfortable]);
    }

    #[test]
    fn a_sine() {
        let h = 1e-3;
        let s: Vec<f64> =
            (0..=20_000).map(|k| 2.0 * (2.0 * PI * 5.0 * k as f64 * h).sin()).collect();
        let m = Metrics::of(&s, h, 2.0).unwrap();
        // 18 001 samples over 90 periods: the mean square is 2 to 1e-4.
        assert!((m.a_w - 2.0 / 2f64.sqrt()).abs() < 1e-4, "{}", m.a_w);
        assert!((m.mtvv - 2.0 / 2f64.sqrt()).abs() < 1e-3);
        assert!((m.crest_factor - 2f64.sqrt()).abs() < 1e-4);
        // ∫ (2 sin)⁴ dt = 16 · 3/8 · T.
        let expected = (16.0 * 3.0 / 8.0 * 18.0f64).powf(0.25);
        assert!((m.vdv / expected - 1.0).abs() < 1e-4, "{} against {expected}", m.vdv);
    }

    #[test]
    fn a_burst_raises_the_mtvv_the_vdv_and_the_crest_factor() {
        // 1 m/s² for 10 s, with 0.5 s of 5 m/s² at t = 6 s.
        let h = 1e-3;
        let s: Vec<f64> = (0..=10_000)
            .map(|k| {
                let t = k as f64 * h;
                if (6.0..6.5).contains(&t) { 5.0 } else { 1.0 }
            })
            .collect();
        let m = Metrics::of(&s, h, 2.0).unwrap();
        // The window [2, 10]: 8001 samples, 500 of them at 25.
        let mean = (7501.0 + 500.0 * 25.0) / 8001.0;
        assert!((m.a_w - f64::sqrt(mean)).abs() < 1e-12);
        // A running window holding the whole burst: 500 at 25, 500 at 1.
        assert!((m.mtvv - 13f64.sqrt()).abs() < 1e-9, "{}", m.mtvv);
        assert!((m.crest_factor - 5.0 / m.a_w).abs() < 1e-12);
        let vdv = ((7501.0 + 500.0 * 625.0) * h).powf(0.25);
        assert!((m.vdv - vdv).abs() < 1e-9);
    }

    #[test]
    fn a_window_shorter_than_a_second_is_an_error() {
        let e = Metrics::of(&[1.0; 2500], 1e-3, 2.0).unwrap_err();
        assert!(matches!(e, SignalError::WindowTooShort { .. }), "{e}");
        let e = Metrics::of(&[1.0, f64::NAN, 1.0], 1e-3, 0.0).unwrap_err();
        assert_eq!(e, SignalError::NonFinite { time: 1e-3 });
    }
}
