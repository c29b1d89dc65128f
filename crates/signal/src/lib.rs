//! Signal processing for ride comfort, knowing nothing of mechanics: a
//! sampled signal in, numbers out (`shared/spec/ride.md` pins every
//! formula).
//!
//! - [`Weighting`]: the ISO 2631-1 frequency weightings Wk (vertical), Wd
//!   (horizontal) and We (rotational) as analog transfer functions, and as
//!   [`WeightingFilter`]s: each second-order section by the bilinear
//!   transform without prewarping at the signal's sample rate, zero
//!   initial state;
//! - [`Metrics`] and its streaming [`MetricsAccumulator`]: the weighted
//!   r.m.s. `a_w`, the maximum transient vibration value (1 s running
//!   r.m.s.), the vibration dose value and the crest factor over an
//!   evaluation window, and the [`Comfort`] reactions they fall in;
//! - [`welch`]: one-sided power and cross spectral densities by Welch's
//!   method (Hann window, 50 % overlap), on an FFT of any length.
//!
//! ```
//! use vehsim_signal::{MetricsAccumulator, Weighting};
//!
//! // A 1 m/s² sine at the 4 Hz band centre 10^0.6 = 3.98 Hz, sampled at
//! // 1 kHz for 20 s, weighted by Wk.
//! let (h, f) = (1e-3, 10f64.powf(0.6));
//! let mut filter = Weighting::Wk.filter(h);
//! let mut metrics = MetricsAccumulator::new(h, 10.0);
//! for k in 0..=20_000 {
//!     let t = k as f64 * h;
//!     let a = (2.0 * std::f64::consts::PI * f * t).sin();
//!     metrics.push(t, filter.apply(a));
//! }
//! let m = metrics.finish()?;
//! // The weighted r.m.s. is |Wk| / √2, |Wk| = 0.9648 there (ISO 8041-1).
//! assert!((m.a_w - 0.9648 / 2f64.sqrt()).abs() < 2e-3);
//! # Ok::<(), vehsim_signal::SignalError>(())
//! ```

mod comfort;
mod fft;
mod metrics;
mod spectrum;
mod weighting;

pub use comfort::Comfort;
pub use metrics::{Metrics, MetricsAccumulator, SignalError, sample_step};
pub use spectrum::{Spectrum, StreamingWelch, welch, welch_cross};
pub use weighting::{Biquad, Weighting, WeightingFilter};
