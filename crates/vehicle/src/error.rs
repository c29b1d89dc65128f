//! The facade's errors: everything a command can fail with.

use std::path::PathBuf;

/// Why a vehsim command failed. The CLI prints it as one line.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A model file is not a valid model.
    #[error("{}: {source}", path.display())]
    Model {
        /// The file.
        path: PathBuf,
        /// The first mistake in it.
        source: vehsim_model::ModelError,
    },
    /// A simulation stopped.
    #[error(transparent)]
    Simulation(#[from] crate::SimulationError),
    /// A comparison of the methods could not be made.
    #[error(transparent)]
    Compare(#[from] vehsim_study::CompareError),
    /// A linear analysis (modes, frequency response) failed.
    #[error(transparent)]
    Analysis(#[from] vehsim_analysis::AnalysisError),
    /// A kinematics and compliance analysis failed (a corner that does
    /// not exist, a travel its loops cannot reach).
    #[error(transparent)]
    Kinematics(#[from] vehsim_suspension::KinematicsError),
    /// A signal's metrics could not be formed (a window too short ...).
    #[error(transparent)]
    Signal(#[from] vehsim_signal::SignalError),
    /// A sweep file is not a valid sweep, or its output folder cannot be
    /// used.
    #[error("{}: {source}", path.display())]
    Sweep {
        /// The sweep file.
        path: PathBuf,
        /// The first mistake.
        source: Box<vehsim_sweep::SweepError>,
    },
    /// Output could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// Where.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}
