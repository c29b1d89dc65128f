//! The road under a model's tracks, sampled for `vehsim road`: each
//! track's profile on one uniform grid, its spectrum and its ISO 8608
//! class.

use vehsim_forces::{Road, RoadClass, RoadProfile, SPACING, Track, fit_gd_n0};
use vehsim_model::Model;
use vehsim_signal::{Spectrum, welch};

/// The profile of each track on one grid.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadSample {
    /// Distances along the road, m, every [`SPACING`].
    pub x: Vec<f64>,
    /// `(column name, heights)`: `h` for a one-track model, `h_left` and
    /// `h_right` otherwise.
    pub tracks: Vec<(String, Vec<f64>)>,
}

/// The part of the road to sample: a table's range (a random road is a
/// table, tabulated from 0 to its length), a bump with a bump length
/// either side, or else the run's travel with 5 m either side.
fn extent(model: &Model) -> (f64, f64) {
    let run = model.run();
    let (a, b) = (run.start_x, run.start_x + run.speed * run.end_time);
    let travelled = (a.min(b) - 5.0, a.max(b) + 5.0);
    model
        .ground()
        .tracks()
        .iter()
        .filter_map(|profile| match profile {
            RoadProfile::Table(t) => {
                let p = t.points();
                Some((p[0][0], p[p.len() - 1][0]))
            }
            RoadProfile::Bump(bump) => {
                Some((bump.start - bump.length, bump.start + 2.0 * bump.length))
            }
            RoadProfile::Flat => None,
        })
        .reduce(|(a0, b0), (a1, b1)| (a0.min(a1), b0.max(b1)))
        .unwrap_or(travelled)
}

impl RoadSample {
    /// Samples `model`'s tracks every [`SPACING`] over the road's extent.
    /// On a random road the grid is the synthesis's own, so the heights
    /// are the synthesized ones exactly.
    pub fn of(model: &Model) -> Self {
        let (first, last) = extent(model);
        let points = ((last - first) / SPACING).round() as usize + 1;
        let x: Vec<f64> = (0..points).map(|k| first + k as f64 * SPACING).collect();
        let profiles = model.ground().tracks();
        // A spatial model's ground may hold more profiles than its two
        // tracks (never from a model file); the tracks are the first.
        let tracks = match profiles.len() {
            1 => vec![("h".to_owned(), x.iter().map(|x| profiles[0].height(*x)).collect())],
            _ => Track::ALL
                .iter()
                .zip(profiles)
                .map(|(track, profile)| {
                    (format!("h_{}", track.name()), x.iter().map(|x| profile.height(*x)).collect())
                })
                .collect(),
        };
        Self { x, tracks }
    }

    /// Each track's Welch spectrum (8 segments, as the fit) in cycles/m.
    pub fn spectra(&self) -> Vec<Spectrum> {
        self.tracks.iter().map(|(_, z)| welch(z, 1.0 / SPACING, 8)).collect()
    }

    /// Each track's fitted `Gd(n0)` (m³) and its class (`shared/spec/ride.md`);
    /// `None` for a profile too short to fit (about 225 m).
    pub fn classes(&self) -> Vec<Option<(f64, Option<RoadClass>)>> {
        self.tracks
            .iter()
            .map(|(_, z)| fit_gd_n0(z, SPACING).map(|g| (g, RoadClass::of(g))))
            .collect()
    }
}
