//! Errors of building a kinematic tree.

/// Why a kinematic tree cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// A joint axis of (nearly) zero length.
    #[error("joint '{}': the axis has zero length", vehsim_topology::escape(.joint))]
    ZeroAxis {
        /// The joint whose axis is degenerate.
        joint: String,
    },
    /// A geometric quantity is NaN or infinite.
    #[error("{what}: {value} is not a finite number")]
    NonFinite {
        /// Which quantity (names the body or joint).
        what: String,
        /// The offending value, as printed.
        value: String,
    },
    /// The number of joints or mass centres does not match the topology.
    #[error("expected {expected} {what}, got {got}")]
    WrongCount {
        /// What was counted.
        what: &'static str,
        /// One per body, or one per joint.
        expected: usize,
        /// What was passed.
        got: usize,
    },
}
