//! ISO 8608 random road profiles (`shared/spec/ride.md`): the classes, the
//! harmonic synthesis of one track or two correlated tracks, and the fit of
//! a profile's `Gd(n0)`.
//!
//! A profile is the same on every machine for a given seed: the phases come
//! from a SplitMix64 generator as unit phasors (pairs drawn uniformly from
//! the square `[-1, 1)²`, rejected outside the unit disc and divided by
//! their length: a uniform angle), and the harmonics are summed on a grid by
//! rotating each phasor by its step (`cos`, `sin` of the step by their Taylor
//! series): additions, multiplications, divisions and square roots only,
//! which IEEE 754 rounds the same everywhere.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::parameter::{ParameterError, finite, positive};
use crate::{Interpolation, RoadTable};

/// The reference spatial frequency `n0`, cycles/m.
pub const N0: f64 = 0.1;

/// The grid the synthesized profile is sampled on, m (the spline through it
/// resolves the shortest wavelength of the default band, 0.35 m, with 17
/// points).
pub const SPACING: f64 = 0.02;

/// An ISO 8608 road class by its displacement PSD at `n0`; read from its
/// letter, `"A"` to `"H"` (either case).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String")]
pub enum RoadClass {
    /// 16e-6 m³ (below 32e-6).
    A,
    /// 64e-6 m³ (32e-6 to 128e-6).
    B,
    /// 256e-6 m³.
    C,
    /// 1024e-6 m³.
    D,
    /// 4096e-6 m³.
    E,
    /// 16384e-6 m³.
    F,
    /// 65536e-6 m³.
    G,
    /// 262144e-6 m³ (above 131072e-6).
    H,
}

impl std::str::FromStr for RoadClass {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL.into_iter().find(|c| c.name().eq_ignore_ascii_case(s.trim())).ok_or_else(|| {
            format!(
                "unknown ISO 8608 road class '{}' (expected one of A, B, C, D, E, F, G, H)",
                s.escape_default()
            )
        })
    }
}

impl TryFrom<String> for RoadClass {
    type Error = String;

    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

impl RoadClass {
    /// Every class, smoothest first.
    pub const ALL: [RoadClass; 8] = [
        RoadClass::A,
        RoadClass::B,
        RoadClass::C,
        RoadClass::D,
        RoadClass::E,
        RoadClass::F,
        RoadClass::G,
        RoadClass::H,
    ];

    fn index(self) -> i32 {
        Self::ALL.iter().position(|c| *c == self).unwrap_or(0) as i32
    }

    /// The class's geometric mean `Gd(n0)`, m³: `16e-6 · 4^k` (what a class
    /// name means).
    pub fn geometric_mean(self) -> f64 {
        16e-6 * 4f64.powi(self.index())
    }

    /// The class's limits of `Gd(n0)`, m³: `(lower, upper)`, A unbounded
    /// below, H above.
    pub fn limits(self) -> (f64, f64) {
        let mean = self.geometric_mean();
        let lower = if self == Self::A { 0.0 } else { mean / 2.0 };
        let upper = if self == Self::H { f64::INFINITY } else { mean * 2.0 };
        (lower, upper)
    }

    /// The class a `Gd(n0)` falls in (`None` for a value that is not
    /// positive and finite).
    pub fn of(gd_n0: f64) -> Option<RoadClass> {
        if !(gd_n0 > 0.0 && gd_n0.is_finite()) {
            return None;
        }
        Self::ALL.into_iter().find(|c| {
            let (lower, upper) = c.limits();
            gd_n0 >= lower && gd_n0 < upper
        })
    }

    /// Löhe and Zehelein's coherence parameters `(Ω_p, p)` (rad/m) of the
    /// class, A to E; F to H are uncorrelated unless given.
    pub const fn coherence(self) -> Option<(f64, f64)> {
        match self {
            Self::A => Some((8.5, 3.5)),
            Self::B => Some((5.3, 2.2)),
            Self::C => Some((3.0, 1.3)),
            Self::D => Some((1.6, 0.8)),
            Self::E => Some((0.8, 0.5)),
            _ => None,
        }
    }

    /// The class's letter.
    pub fn name(self) -> &'static str {
        ["A", "B", "C", "D", "E", "F", "G", "H"][self.index() as usize]
    }
}

/// The synthesis of an ISO 8608 road, one track or two a track width apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iso8608 {
    /// `Gd(n0)`, m³.
    pub gd_n0: f64,
    /// The phases' seed.
    pub seed: u64,
    /// The length of road synthesized from `x = 0`, m (it continues flat
    /// beyond).
    pub length: f64,
    /// The band `(n_min, n_max)`, cycles/m.
    pub band: (f64, f64),
    /// The number of harmonics `N`.
    pub harmonics: usize,
    /// The distance between the two tracks, m (`None`: one track).
    pub track_width: Option<f64>,
    /// The coherence model's `(Ω_p, p)` (rad/m; `None`: uncorrelated
    /// tracks).
    pub coherence: Option<(f64, f64)>,
}

/// SplitMix64 (Steele, Lea and Flood 2014): a small, fast generator whose
/// stream depends only on its seed (the same numbers on every machine).
/// The random roads' phases come from it, and so do a sweep's draws.
///
/// ```
/// use vehsim_forces::SplitMix64;
/// let mut rng = SplitMix64::new(7);
/// let u = rng.uniform();
/// assert!((0.0..1.0).contains(&u));
/// assert_eq!(SplitMix64::new(7).uniform(), u);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// The generator seeded with `seed`.
    pub const fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform on `[0, 1)`, 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform on `[-1, 1)`.
    fn symmetric(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// `(cos φ, sin φ)` of a phase `φ` uniform on `[0, 2π)`.
    fn phasor(&mut self) -> (f64, f64) {
        loop {
            let (u, v) = (self.symmetric(), self.symmetric());
            let r2 = u * u + v * v;
            if r2 <= 1.0 && r2 > 1e-12 {
                let r = r2.sqrt();
                return (u / r, v / r);
            }
        }
    }
}

/// `(cos θ, sin θ)` of a small `θ` (|θ| < 1) by their Taylor series, to the
/// last bit.
fn small_sin_cos(theta: f64) -> (f64, f64) {
    let t2 = theta * theta;
    let (mut c, mut s) = (1.0, theta);
    let (mut term_c, mut term_s) = (1.0, theta);
    for k in 1..12 {
        let k = k as f64;
        term_c *= -t2 / ((2.0 * k - 1.0) * (2.0 * k));
        term_s *= -t2 / ((2.0 * k) * (2.0 * k + 1.0));
        c += term_c;
        s += term_s;
    }
    (c, s)
}

/// `x^y` for `x > 0` by arithmetic alone (`exp(y ln x)`, each by its
/// series after an exact range reduction), to about 1e-14 relative (the
/// rounding of `y ln x` bounds it): the platform's `pow` may differ by a
/// unit in the last place between machines, and a profile for a seed must
/// not.
fn portable_pow(x: f64, y: f64) -> f64 {
    portable_exp(y * portable_ln(x))
}

/// `ln x` for a positive, finite, normal `x`: `x = m 2^e` with
/// `m` in `[√½, √2)`, `ln m = 2 atanh((m - 1)/(m + 1))`.
fn portable_ln(x: f64) -> f64 {
    let bits = x.to_bits();
    let mut e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mut m = f64::from_bits((bits & ((1 << 52) - 1)) | (1023 << 52));
    if m > std::f64::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    // |s| < 0.172: s^(2k+1)/(2k+1) is below 1e-17 of s by k = 11.
    let (mut sum, mut power) = (0.0, s);
    for k in 0..12 {
        sum += power / (2 * k + 1) as f64;
        power *= s2;
    }
    e as f64 * std::f64::consts::LN_2 + 2.0 * sum
}

/// `e^y` for `|y| < 700`: `y = k ln 2 + r` with `|r| <= ½ ln 2`, `e^r` by
/// its Taylor series, times `2^k` exactly.
fn portable_exp(y: f64) -> f64 {
    let k = (y / std::f64::consts::LN_2).round();
    let r = y - k * std::f64::consts::LN_2;
    // |r| < 0.35: r^n/n! is below 1e-17 by n = 17.
    let (mut sum, mut term) = (1.0, 1.0);
    for n in 1..20 {
        term *= r / n as f64;
        sum += term;
    }
    sum * f64::from_bits(((k as i64 + 1023) as u64) << 52)
}

impl Iso8608 {
    /// The default band *(pinned)*: 0.011 to 2.83 cycles/m.
    pub const BAND: (f64, f64) = (0.011, 2.83);
    /// The default number of harmonics *(pinned)*.
    pub const HARMONICS: usize = 1000;

    /// The displacement PSD `Gd(n) = Gd(n0) (n/n0)^-2`, m³.
    pub fn psd(&self, n: f64) -> f64 {
        self.gd_n0 * (n / N0).powi(-2)
    }

    /// The magnitude-squared coherence `Ξ(Ω) = [1 + (Ω b / Ω_p)²]^-p` of the
    /// two tracks at spatial frequency `n` (`Ω = 2πn`); 0 without a
    /// coherence model, 1 with one track.
    pub fn coherence_at(&self, n: f64) -> f64 {
        match (self.track_width, self.coherence) {
            (None, _) => 1.0,
            (Some(_), None) => 0.0,
            (Some(b), Some((omega_p, p))) => {
                portable_pow(1.0 + (2.0 * PI * n * b / omega_p).powi(2), -p)
            }
        }
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// The first parameter out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        positive("gd_n0", self.gd_n0)?;
        positive("length", self.length)?;
        let (lo, hi) = self.band;
        positive("band", lo)?;
        finite("band", hi)?;
        if hi <= lo {
            return Err(ParameterError {
                field: "band",
                expected: "[n_min, n_max] cycles/m with n_max above n_min, n_max",
                value: hi,
            });
        }
        if self.harmonics == 0 || self.harmonics > 100_000 {
            return Err(ParameterError {
                field: "harmonics",
                expected: "an integer from 1 to 100000",
                value: self.harmonics as f64,
            });
        }
        if let Some(b) = self.track_width {
            positive("track_width", b)?;
        }
        if let Some((omega_p, p)) = self.coherence {
            positive("coherence", omega_p)?;
            positive("coherence", p)?;
        }
        if self.length / SPACING > 5e7 {
            return Err(ParameterError {
                field: "length",
                expected: "at most 1e6 m",
                value: self.length,
            });
        }
        Ok(())
    }

    /// The profile of each track (one, or left and right) sampled every
    /// `spacing` metres from `x = 0` to the length:
    ///
    /// ```text
    /// z_L(x) = Σ A_i cos(2π n_i x + φ_Li)
    /// z_R(x) = Σ A_i [ρ_i cos(2π n_i x + φ_Li) + √(1 − ρ_i²) cos(2π n_i x + φ_Ri)]
    /// A_i = √(2 Gd(n_i) Δn),  n_i = n_min + (i + ½) Δn,  Δn = (n_max − n_min)/N,  ρ_i = √Ξ(2π n_i)
    /// ```
    ///
    /// The left phases are drawn first, then the right ones.
    pub fn sample(&self, spacing: f64) -> Vec<Vec<f64>> {
        let points = (self.length / spacing).ceil() as usize + 1;
        let n = self.harmonics;
        let (lo, hi) = self.band;
        let dn = (hi - lo) / n as f64;
        let mut rng = SplitMix64::new(self.seed);
        let left: Vec<(f64, f64)> = (0..n).map(|_| rng.phasor()).collect();
        let right: Option<Vec<(f64, f64)>> =
            self.track_width.map(|_| (0..n).map(|_| rng.phasor()).collect());
        let mut tracks = vec![vec![0.0; points]];
        if right.is_some() {
            tracks.push(vec![0.0; points]);
        }
        for i in 0..n {
            let ni = lo + (i as f64 + 0.5) * dn;
            let amplitude = (2.0 * self.psd(ni) * dn).sqrt();
            let rho = self.coherence_at(ni).sqrt();
            let step = small_sin_cos(2.0 * PI * ni * spacing);
            let rotate = |p: (f64, f64)| (p.0 * step.0 - p.1 * step.1, p.0 * step.1 + p.1 * step.0);
            let (mut pl, mut pr) = (left[i], right.as_ref().map_or((1.0, 0.0), |r| r[i]));
            let independent = (1.0 - rho * rho).max(0.0).sqrt();
            for k in 0..points {
                tracks[0][k] += amplitude * pl.0;
                if let Some(z) = tracks.get_mut(1) {
                    z[k] += amplitude * (rho * pl.0 + independent * pr.0);
                }
                pl = rotate(pl);
                pr = rotate(pr);
            }
        }
        tracks
    }

    /// Each track's profile as a road table (cubic spline through the
    /// profile sampled every [`SPACING`]).
    ///
    /// # Errors
    /// When the parameters, each in its range, still make a profile that
    /// is not finite (a track width or coherence so large that the
    /// coherence overflows, a `Gd(n0)` so large that the heights do).
    pub fn tracks(&self) -> Result<Vec<RoadTable>, ParameterError> {
        self.sample(SPACING)
            .iter()
            .map(|z| {
                if let Some(h) = z.iter().find(|h| !h.is_finite()) {
                    return Err(ParameterError {
                        field: "the profile",
                        expected: "finite: gd_n0, band, track_width and coherence this large \
                                   overflow the synthesis",
                        value: *h,
                    });
                }
                let points: Vec<[f64; 2]> =
                    z.iter().enumerate().map(|(k, h)| [k as f64 * SPACING, *h]).collect();
                Ok(RoadTable::new(&points, Interpolation::Cubic)
                    .expect("a synthesized profile has increasing, finite points"))
            })
            .collect()
    }
}

/// The band of spatial frequencies a profile's `Gd(n0)` is fitted over,
/// cycles/m *(pinned)*.
pub const FIT_BAND: (f64, f64) = (0.02, 2.5);

/// The fitted `Gd(n0)` of a profile sampled every `spacing` metres
/// (`shared/spec/ride.md`): its Welch PSD (Hann, 50 % overlap, 8
/// segments), then `log Gd(n0)` the mean over the bins in 0.02-2.5
/// cycles/m of `log G(n_i) + 2 log(n_i / n0)`. `None` when the segments
/// do not resolve the band's low end (their first bin above 0.02
/// cycles/m: a profile shorter than 225 m).
pub fn fit_gd_n0(profile: &[f64], spacing: f64) -> Option<f64> {
    let spectrum = vehsim_signal::welch(profile, 1.0 / spacing, 8);
    if spectrum.frequency.get(1).is_none_or(|n| *n > FIT_BAND.0 * (1.0 + 1e-9)) {
        return None;
    }
    let logs: Vec<f64> = spectrum
        .frequency
        .iter()
        .zip(spectrum.power())
        .filter(|(n, g)| (FIT_BAND.0..=FIT_BAND.1).contains(*n) && *g > 0.0)
        .map(|(n, g)| g.log10() + 2.0 * (n / N0).log10())
        .collect();
    (!logs.is_empty()).then(|| 10f64.powf(logs.iter().sum::<f64>() / logs.len() as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_profile_too_short_to_resolve_the_band_is_not_fitted() {
        let r = Iso8608 { length: 224.0, ..road(RoadClass::C, 3) };
        assert_eq!(fit_gd_n0(&r.sample(SPACING)[0], SPACING), None);
        let r = Iso8608 { length: 226.0, ..road(RoadClass::C, 3) };
        assert!(fit_gd_n0(&r.sample(SPACING)[0], SPACING).is_some());
    }

    fn road(class: RoadClass, seed: u64) -> Iso8608 {
        Iso8608 {
            gd_n0: class.geometric_mean(),
            seed,
            length: 1000.0,
            band: Iso8608::BAND,
            harmonics: Iso8608::HARMONICS,
            track_width: Some(1.5),
            coherence: class.coherence(),
        }
    }

    #[test]
    fn class_values_are_geometric_means_and_limits() {
        assert_eq!(RoadClass::C.geometric_mean(), 256e-6);
        assert_eq!(RoadClass::C.limits(), (128e-6, 512e-6));
        assert_eq!(RoadClass::of(100e-6), Some(RoadClass::B));
        assert_eq!(RoadClass::of(5e-6), Some(RoadClass::A));
        assert_eq!(RoadClass::of(1.0), Some(RoadClass::H));
        assert_eq!(RoadClass::of(-1.0), None);
    }

    #[test]
    fn a_generated_road_fits_inside_its_class_for_every_class_and_several_seeds() {
        for class in RoadClass::ALL {
            for seed in [1, 2, 42] {
                let r = Iso8608 { length: 500.0, ..road(class, seed) };
                for (k, track) in r.sample(0.05).iter().enumerate() {
                    let fit = fit_gd_n0(track, 0.05).unwrap();
                    assert_eq!(
                        RoadClass::of(fit),
                        Some(class),
                        "class {} seed {seed} track {k}: fitted {fit:e}",
                        class.name()
                    );
                    // Close to the class value, not just inside the class.
                    assert!((fit / class.geometric_mean()).log2().abs() < 0.5, "{fit:e}");
                }
            }
        }
    }

    /// The band-averaged coherence of the two tracks over `seeds`
    /// realizations: the model is an ensemble property (within one
    /// realization a bin holding a few harmonics is nearly coherent
    /// whatever `ρ`), so the spectra are averaged over seeds first.
    fn ensemble_coherence(r: Iso8608, seeds: u64, bands: &[(f64, f64)]) -> Vec<(f64, f64)> {
        let (spacing, segments) = (0.1, 16);
        // Left, right and cross densities summed over the seeds.
        let mut sums: Option<[vehsim_signal::Spectrum; 3]> = None;
        for seed in 0..seeds {
            let z = Iso8608 { seed, ..r }.sample(spacing);
            let these = [
                vehsim_signal::welch(&z[0], 1.0 / spacing, segments),
                vehsim_signal::welch(&z[1], 1.0 / spacing, segments),
                vehsim_signal::welch_cross(&z[0], &z[1], 1.0 / spacing, segments),
            ];
            match &mut sums {
                None => sums = Some(these),
                Some(sums) => {
                    for (sum, this) in sums.iter_mut().zip(&these) {
                        for (s, d) in sum.density.iter_mut().zip(&this.density) {
                            s.0 += d.0;
                            s.1 += d.1;
                        }
                    }
                }
            }
        }
        let [ll, rr, lr] = sums.expect("at least one seed");
        let frequency = ll.frequency;
        let (ll, rr, lr) = (ll.density, rr.density, lr.density);
        bands
            .iter()
            .map(|&(a, b)| {
                let bins: Vec<usize> =
                    (0..frequency.len()).filter(|&k| (a..b).contains(&frequency[k])).collect();
                let mean = |f: &dyn Fn(usize) -> f64| {
                    bins.iter().map(|&k| f(k)).sum::<f64>() / bins.len() as f64
                };
                let estimated =
                    mean(&|k| (lr[k].0 * lr[k].0 + lr[k].1 * lr[k].1) / (ll[k].0 * rr[k].0));
                let model = mean(&|k| r.coherence_at(frequency[k]));
                (estimated, model)
            })
            .collect()
    }

    #[test]
    fn the_two_tracks_coherence_follows_the_model() {
        let bands = [(0.05, 0.1), (0.1, 0.2), (0.2, 0.4), (0.4, 0.8)];
        for class in [RoadClass::B, RoadClass::C, RoadClass::D] {
            let r = Iso8608 { length: 1000.0, ..road(class, 0) };
            for ((estimated, model), (a, b)) in
                ensemble_coherence(r, 24, &bands).into_iter().zip(bands)
            {
                assert!(
                    (estimated - model).abs() < 0.08,
                    "class {} {a}-{b} cycles/m: {estimated} against {model}",
                    class.name()
                );
            }
        }
        // Without a coherence model (class F) the tracks are uncorrelated.
        let f = Iso8608 { length: 1000.0, ..road(RoadClass::F, 0) };
        for (estimated, model) in ensemble_coherence(f, 24, &bands) {
            assert_eq!(model, 0.0);
            assert!(estimated < 0.08, "{estimated}");
        }
    }

    #[test]
    fn a_seed_gives_one_profile_and_another_seed_another() {
        let a = road(RoadClass::C, 1).sample(0.1);
        assert_eq!(a, road(RoadClass::C, 1).sample(0.1));
        assert_ne!(a[0], road(RoadClass::C, 2).sample(0.1)[0]);
        // The variance is the PSD's integral over the band.
        let r = road(RoadClass::C, 1);
        let variance = a[0].iter().map(|z| z * z).sum::<f64>() / a[0].len() as f64;
        let (lo, hi) = r.band;
        let expected = r.gd_n0 * N0 * N0 * (1.0 / lo - 1.0 / hi);
        assert!((variance / expected - 1.0).abs() < 0.3, "{variance:e} against {expected:e}");
    }

    /// The profile for a seed is the same on every machine: the phases come
    /// from SplitMix64 by rejection, the harmonics advance by rotations and
    /// the coherence is a power by arithmetic: no libm anywhere, so every
    /// height is pinned to the bit. These
    /// are `models/full-car-class-c.toml`'s tracks at x = 0, 246.88 and
    /// 1000 m.
    #[test]
    fn a_seed_gives_the_same_profile_on_every_machine() {
        let z = road(RoadClass::C, 1).sample(SPACING);
        let pinned = [
            (0, 0.004719940705204128, 0.0056509989268071084),
            (12344, -0.005101623468356902, -0.0004927098767588496),
            (50000, 0.005040710032555392, 0.006378881377669567),
        ];
        for (k, left, right) in pinned {
            assert_eq!((z[0][k], z[1][k]), (left, right), "at x = {} m", k as f64 * SPACING);
        }
    }

    #[test]
    fn the_portable_power_is_the_platforms_to_1e_14() {
        // The coherence model's range: bases 1 to about 1e4, exponents to
        // -3.5; the rounding of y ln x allows |y ln x| units in the last place.
        for k in 0..270 {
            let x = 1.0 + (k as f64 * 0.37).powi(2);
            for y in [-3.5, -2.2, -1.3, -0.8, -0.5, -0.25, 0.5, 1.7] {
                let (ours, theirs) = (portable_pow(x, y), x.powf(y));
                let allowed = 2.0 * f64::EPSILON * (2.0 + (y * x.ln()).abs());
                assert!((ours / theirs - 1.0).abs() <= allowed, "{x}^{y}: {ours} against {theirs}");
            }
        }
        assert_eq!(portable_pow(1.0, -1.3), 1.0);
        assert!((portable_ln(0.001) - 0.001f64.ln()).abs() < 4.0 * f64::EPSILON * 7.0);
    }

    #[test]
    fn the_phasors_are_unit_and_the_rotation_exact() {
        let mut rng = SplitMix64(3);
        for _ in 0..100 {
            let (c, s) = rng.phasor();
            assert!((c * c + s * s - 1.0).abs() < 1e-15);
        }
        for theta in [0.0, 1e-3, 0.1, 0.18, 0.5] {
            let (c, s) = small_sin_cos(theta);
            // Within two units in the last place of libm's.
            assert!((c - f64::cos(theta)).abs() < 2.3e-16 && (s - f64::sin(theta)).abs() < 2.3e-16);
        }
    }
}
