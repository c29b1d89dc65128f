//! A ground's tracks sampled on one uniform grid (`vehsim road`): each
//! track's profile, its spectrum and its fitted ISO 8608 class.

use vehsim_signal::{Spectrum, welch};

use crate::{Ground, Road, RoadClass, RoadProfile, SPACING, Track, fit_gd_n0};

/// The profile of each track on one grid.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadSample {
    /// Distances along the road, m, every [`SPACING`].
    pub x: Vec<f64>,
    /// `(column name, heights)`: `h` for a one-track ground, `h_left` and
    /// `h_right` otherwise.
    pub tracks: Vec<(String, Vec<f64>)>,
}

impl Ground {
    /// The part of the road worth sampling: a table's range (a random road
    /// is a table, tabulated from 0 to its length), a bump with a bump
    /// length either side; `None` on flat ground.
    pub fn extent(&self) -> Option<(f64, f64)> {
        self.tracks()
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
    }

    /// Samples the tracks every [`SPACING`] from `first` to `last`. On a
    /// random road sampled from 0 the grid is the synthesis's own, so the
    /// heights are the synthesized ones exactly.
    pub fn sample(&self, first: f64, last: f64) -> RoadSample {
        let points = ((last - first) / SPACING).round() as usize + 1;
        let x: Vec<f64> = (0..points).map(|k| first + k as f64 * SPACING).collect();
        let profiles = self.tracks();
        // A spatial ground may hold more profiles than its two tracks
        // (never from a model file); the tracks are the first.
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
        RoadSample { x, tracks }
    }
}

impl RoadSample {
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
