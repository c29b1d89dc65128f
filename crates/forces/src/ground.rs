//! The ground under a vehicle: a road profile per track, running along a
//! heading.

use serde::{Deserialize, Serialize};

use crate::{Road, RoadProfile};

/// The tracks a wheel can roll on.
///
/// A planar model has one track; a spatial one has one (every wheel on
/// the same profile) or two, left and right (`shared/spec/full-vehicle.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Track {
    /// The left track (+Y side in ISO 8855 axes), index 0.
    Left,
    /// The right track, index 1.
    Right,
}

impl Track {
    /// Both tracks, in index order.
    pub const ALL: [Track; 2] = [Track::Left, Track::Right];

    /// The track's index in a two-track [`Ground`].
    pub const fn index(self) -> usize {
        match self {
            Self::Left => 0,
            Self::Right => 1,
        }
    }

    /// Its name in model files and outputs.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Left => "left",
            Self::Right => "right",
        }
    }
}

/// One road profile per track, every profile a function of the distance
/// `s` travelled along the ground's heading `ψ`: a point at `(x, y)` is
/// over `s = x cos ψ + y sin ψ`.
///
/// ```
/// use vehsim_forces::{Ground, HaversineBump, Road, RoadProfile};
/// let bump = RoadProfile::Bump(HaversineBump { height: 0.1, length: 1.2, start: 3.2 });
/// let ground = Ground::new(vec![bump, RoadProfile::Flat], 0.0);
/// assert_eq!(ground.tracks().len(), 2);
/// assert!((ground.track(0).height(ground.distance(3.8, 0.75)) - 0.1).abs() < 1e-15);
/// assert_eq!(ground.track(1).height(3.8), 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Ground {
    tracks: Vec<RoadProfile>,
    heading: f64,
    cos: f64,
    sin: f64,
}

impl Ground {
    /// Profiles by track index (one, or left and right), along heading
    /// `heading` (rad, from X toward Y).
    ///
    /// # Panics
    /// With no profile.
    pub fn new(tracks: Vec<RoadProfile>, heading: f64) -> Self {
        assert!(!tracks.is_empty(), "a ground has at least one track");
        let (sin, cos) = heading.sin_cos();
        Self { tracks, heading, cos, sin }
    }

    /// One profile under every wheel, along X.
    pub fn single(profile: RoadProfile) -> Self {
        Self::new(vec![profile], 0.0)
    }

    /// The profile of track `k` (index into [`tracks`](Self::tracks)).
    #[inline]
    pub fn track(&self, k: usize) -> &RoadProfile {
        &self.tracks[k]
    }

    /// Every track's profile.
    pub fn tracks(&self) -> &[RoadProfile] {
        &self.tracks
    }

    /// The heading `ψ` the road runs along, rad.
    pub fn heading(&self) -> f64 {
        self.heading
    }

    /// The distance along the road of the point `(x, y)` (or the rate of it
    /// for a velocity): `x cos ψ + y sin ψ`.
    #[inline]
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        x * self.cos + y * self.sin
    }

    /// The height of track `k` at distance `s`.
    pub fn height(&self, k: usize, s: f64) -> f64 {
        self.tracks[k].height(s)
    }
}
