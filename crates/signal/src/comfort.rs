//! The comfort reactions of ISO 2631-1 (seated, axis factors 1).

use serde::{Deserialize, Serialize};

/// A comfort reaction to a weighted acceleration (`shared/spec/ride.md`).
/// The standard's bands overlap: a value falls in one or two of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Comfort {
    /// Below 0.315 m/s².
    NotUncomfortable,
    /// 0.315 to 0.63 m/s².
    ALittleUncomfortable,
    /// 0.5 to 1 m/s².
    FairlyUncomfortable,
    /// 0.8 to 1.6 m/s².
    Uncomfortable,
    /// 1.25 to 2.5 m/s².
    VeryUncomfortable,
    /// Above 2 m/s².
    ExtremelyUncomfortable,
}

impl Comfort {
    /// Every reaction, mildest first.
    pub const ALL: [Comfort; 6] = [
        Comfort::NotUncomfortable,
        Comfort::ALittleUncomfortable,
        Comfort::FairlyUncomfortable,
        Comfort::Uncomfortable,
        Comfort::VeryUncomfortable,
        Comfort::ExtremelyUncomfortable,
    ];

    /// The band `[low, high]`, m/s² (open at 0.315 for the first, unbounded
    /// above for the last).
    pub const fn band(self) -> (f64, f64) {
        match self {
            Self::NotUncomfortable => (0.0, 0.315),
            Self::ALittleUncomfortable => (0.315, 0.63),
            Self::FairlyUncomfortable => (0.5, 1.0),
            Self::Uncomfortable => (0.8, 1.6),
            Self::VeryUncomfortable => (1.25, 2.5),
            Self::ExtremelyUncomfortable => (2.0, f64::INFINITY),
        }
    }

    /// The standard's wording.
    pub const fn name(self) -> &'static str {
        match self {
            Self::NotUncomfortable => "not uncomfortable",
            Self::ALittleUncomfortable => "a little uncomfortable",
            Self::FairlyUncomfortable => "fairly uncomfortable",
            Self::Uncomfortable => "uncomfortable",
            Self::VeryUncomfortable => "very uncomfortable",
            Self::ExtremelyUncomfortable => "extremely uncomfortable",
        }
    }

    /// Every band the weighted acceleration `a_w` falls in: below 0.315
    /// (exclusive) the first, above 2 (exclusive) the last, the others with
    /// their limits included.
    pub fn of(a_w: f64) -> Vec<Comfort> {
        Self::ALL
            .into_iter()
            .filter(|c| {
                let (low, high) = c.band();
                match c {
                    Self::NotUncomfortable => a_w < high,
                    Self::ExtremelyUncomfortable => a_w > low,
                    _ => (low..=high).contains(&a_w),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_fall_in_every_band_they_are_in() {
        assert_eq!(Comfort::of(0.1), [Comfort::NotUncomfortable]);
        assert_eq!(Comfort::of(0.315), [Comfort::ALittleUncomfortable]);
        assert_eq!(
            Comfort::of(0.55),
            [Comfort::ALittleUncomfortable, Comfort::FairlyUncomfortable]
        );
        assert_eq!(Comfort::of(0.9), [Comfort::FairlyUncomfortable, Comfort::Uncomfortable]);
        assert_eq!(Comfort::of(1.3), [Comfort::Uncomfortable, Comfort::VeryUncomfortable]);
        assert_eq!(Comfort::of(2.2), [Comfort::VeryUncomfortable, Comfort::ExtremelyUncomfortable]);
        assert_eq!(Comfort::of(3.0), [Comfort::ExtremelyUncomfortable]);
    }
}
