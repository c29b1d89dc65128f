//! The ride analysis's figures: the road's profile and spectrum against
//! the ISO 8608 classes, the transmissibilities, and a ride's acceleration
//! spectra and time history.

use std::path::{Path, PathBuf};

use vehsim_analysis::Response;
use vehsim_forces::{N0, RoadClass};
use vehsim_topology::escape;

use super::{Figure, Line, PALETTE, Scale, write_all};
use crate::Error;
use crate::ride::{Axis, RideReport};
use vehsim_forces::RoadSample;

/// A line in the palette's `k`-th style.
fn line(k: usize, label: impl Into<String>, points: Vec<(f64, f64)>) -> Line {
    let (colour, dash) = PALETTE[k % PALETTE.len()];
    Line { label: Some(label.into()), points, colour, dash }
}

/// The distance of the profile figure, m: enough to see the texture.
const PROFILE_SHOWN: f64 = 200.0;

/// Writes `road-profile` (the first 200 m of each track) and `road-psd`
/// (each track's spectrum against the ISO 8608 class limits) into `dir`.
///
/// # Errors
/// [`Error::Write`] when a figure cannot be written.
pub fn write_road_figures(
    dir: &Path,
    model: &str,
    sample: &RoadSample,
) -> Result<Vec<PathBuf>, Error> {
    let end = sample.x.first().copied().unwrap_or(0.0) + PROFILE_SHOWN;
    let profile = Figure {
        file: "road-profile".into(),
        title: format!("Road profile ({})", escape(model)),
        x_label: "distance along the road (m)".into(),
        y_label: "height (m)".into(),
        scale: Scale::Linear,
        lines: sample
            .tracks
            .iter()
            .enumerate()
            .map(|(k, (name, z))| {
                let points = sample.x.iter().copied().zip(z.iter().copied());
                line(k, name.clone(), points.take_while(|(x, _)| *x <= end).collect())
            })
            .collect(),
        notes: Vec::new(),
    };
    // The class limits `Gd(n) = Gd(n0) (n/n0)^-2` between A and H over
    // 0.01-10 cycles/m, each class's letter at its geometric mean; the
    // spectra over that range down to a thousandth of class A's upper
    // limit (below is the leakage past the synthesized band).
    let (n_lo, n_hi) = (0.01, 10.0);
    let floor = |n: f64| 1e-3 * RoadClass::A.limits().1 * (n / N0).powi(-2);
    let mut lines: Vec<Line> = sample
        .tracks
        .iter()
        .zip(sample.spectra())
        .enumerate()
        .map(|(k, ((name, _), s))| {
            let points = s
                .frequency
                .iter()
                .copied()
                .zip(s.power())
                .filter(|(n, g)| (n_lo..=n_hi).contains(n) && *g >= floor(*n))
                .collect();
            line(k, format!("{name} (Welch, 8 segments)"), points)
        })
        .collect();
    let band = |g: f64| vec![(n_lo, g * (n_lo / N0).powi(-2)), (n_hi, g * (n_hi / N0).powi(-2))];
    let mut notes = Vec::new();
    for class in RoadClass::ALL {
        let (lower, _) = class.limits();
        if lower > 0.0 {
            lines.push(Line {
                label: (class == RoadClass::B).then(|| "ISO 8608 class limits".to_owned()),
                points: band(lower),
                colour: plotters::style::RGBColor(170, 170, 170),
                dash: (4, 4),
            });
        }
        let n = 6.0;
        notes.push((n, class.geometric_mean() * (n / N0).powi(-2), class.name().to_owned()));
    }
    let psd = Figure {
        file: "road-psd".into(),
        title: format!("Displacement PSD of the road ({})", escape(model)),
        x_label: "spatial frequency n (cycles/m)".into(),
        y_label: "Gd(n) (m³)".into(),
        scale: Scale::LogLog,
        lines,
        notes,
    };
    write_all(dir, &[profile, psd])
}

/// Writes one figure per output of `response` (`response-vertical`,
/// `response-pitch` and in 3-D `response-roll`), a line per track, into
/// `dir`.
///
/// # Errors
/// [`Error::Write`] when a figure cannot be written.
pub fn write_response_figures(
    dir: &Path,
    model: &str,
    speed: f64,
    response: &Response,
) -> Result<Vec<PathBuf>, Error> {
    let kinds = [
        ("vertical", "vertical acceleration", "|a_z / h| (m/s² per m)"),
        ("pitch", "pitch acceleration", "|α_pitch / h| (rad/s² per m)"),
        ("roll", "roll acceleration", "|α_roll / h| (rad/s² per m)"),
    ];
    let figures: Vec<Figure> = kinds
        .iter()
        .filter_map(|(kind, what, unit)| {
            let lines: Vec<Line> = response
                .outputs
                .iter()
                .filter_map(|(name, magnitudes)| {
                    let track = name.strip_prefix(kind)?.strip_prefix('_')?;
                    Some((track, magnitudes))
                })
                .enumerate()
                .map(|(k, (track, magnitudes))| {
                    let points = response.frequency.iter().copied().zip(magnitudes.iter().copied());
                    line(k, format!("road under the {track} track"), points.collect())
                })
                .collect();
            (!lines.is_empty()).then(|| Figure {
                file: format!("response-{kind}"),
                title: format!(
                    "Transmissibility from the road to the chassis' {what} at {speed} m/s ({})",
                    escape(model)
                ),
                x_label: "frequency (Hz)".into(),
                y_label: (*unit).into(),
                scale: Scale::LogLog,
                lines,
                notes: Vec::new(),
            })
        })
        .collect();
    write_all(dir, &figures)
}

/// Writes a ride's figures into `dir`: `ride-psd-<axis>` (the unweighted
/// and weighted acceleration spectra of each axis) and `ride-history`
/// (the vertical acceleration, unweighted and Wk-weighted).
///
/// # Errors
/// [`Error::Write`] when a figure cannot be written.
pub fn write_ride_figures(dir: &Path, report: &RideReport) -> Result<Vec<PathBuf>, Error> {
    let model = escape(&report.run.model);
    let mut figures = Vec::new();
    for axis in &report.metrics.axes {
        let Some((plain, weighted)) = &axis.spectra else { continue };
        let spectrum = |s: &vehsim_signal::Spectrum| -> Vec<(f64, f64)> {
            s.frequency
                .iter()
                .copied()
                .zip(s.power())
                .filter(|(f, _)| (0.1..=100.0).contains(f))
                .collect()
        };
        let unit = axis.axis.unit();
        figures.push(Figure {
            file: format!("ride-psd-{}", axis.axis.name()),
            title: format!(
                "{} acceleration spectrum ({model}, from {} s)",
                axis_title(axis.axis),
                report.metrics.options.settle
            ),
            x_label: "frequency (Hz)".into(),
            y_label: format!("PSD (({unit})²/Hz)"),
            scale: Scale::LogLog,
            lines: vec![
                line(0, "unweighted", spectrum(plain)),
                line(1, format!("weighted ({})", axis.axis.weighting().name()), spectrum(weighted)),
            ],
            notes: Vec::new(),
        });
    }
    let history = |pick: fn(&(f64, f64, f64)) -> f64| -> Vec<(f64, f64)> {
        report.metrics.history.iter().map(|row| (row.0, pick(row))).collect()
    };
    let (start, end) = match (report.metrics.history.first(), report.metrics.history.last()) {
        (Some(a), Some(b)) => (a.0, b.0),
        _ => (0.0, 0.0),
    };
    let (grey, _) = PALETTE[0];
    let (blue, _) = PALETTE[1];
    figures.push(Figure {
        file: "ride-history".into(),
        title: format!(
            "Vertical acceleration of the chassis point, t = {start:.0}-{end:.0} s ({model})"
        ),
        x_label: "t (s)".into(),
        y_label: "a_z (m/s²)".into(),
        scale: Scale::Linear,
        lines: vec![
            Line {
                label: Some("unweighted".into()),
                points: history(|r| r.1),
                colour: plotters::style::RGBColor(grey.0 + 150, grey.1 + 150, grey.2 + 150),
                dash: (0, 0),
            },
            Line {
                label: Some("weighted (Wk)".into()),
                points: history(|r| r.2),
                colour: blue,
                dash: (0, 0),
            },
        ],
        notes: Vec::new(),
    });
    write_all(dir, &figures)
}

/// An axis as a figure's title says it.
fn axis_title(axis: Axis) -> &'static str {
    match axis {
        Axis::X => "Longitudinal",
        Axis::Y => "Lateral",
        Axis::Z => "Vertical",
        Axis::Roll => "Roll",
        Axis::Pitch => "Pitch",
        Axis::Yaw => "Yaw",
    }
}
