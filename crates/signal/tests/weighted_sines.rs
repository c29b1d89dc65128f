//! A sampled sine's weighted r.m.s. is `|W(f)| / √2` of its amplitude: the
//! discretized weightings (bilinear transform at the run's 1 kHz) against
//! the analog ones, for every weighting over the bands where vehicles
//! excite a seated person.

use std::f64::consts::PI;

use vehsim_signal::{Metrics, Weighting};

#[test]
fn a_sines_weighted_rms_is_the_weightings_gain_over_root_two() {
    let h = 1e-3;
    for w in Weighting::ALL {
        for k in [-3, 0, 3, 6, 9, 12] {
            let f = 10f64.powf(k as f64 / 10.0);
            let mut filter = w.filter(h);
            // 40 s, the first 10 s left for the filter to settle.
            let signal: Vec<f64> =
                (0..=40_000).map(|n| filter.apply((2.0 * PI * f * n as f64 * h).sin())).collect();
            let m = Metrics::of(&signal, h, 10.0).unwrap();
            let expected = w.magnitude(f) / 2f64.sqrt();
            // The bilinear transform's warp, (π f h)², and the record's
            // whole number of periods to within one sample: 0.3 % here.
            assert!(
                (m.a_w / expected - 1.0).abs() < 3e-3,
                "{w:?} at {f:.3} Hz: {} against {expected}",
                m.a_w
            );
            assert!((m.crest_factor - 2f64.sqrt()).abs() < 0.01, "{w:?} at {f:.3} Hz");
        }
    }
}
