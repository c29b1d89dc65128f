//! The linear analyses behind `vehsim modes` and `vehsim response`, through
//! any method: [`modes`] linearizes the method's own equations of motion at
//! the static equilibrium; [`response`] adds the road inputs.

use std::sync::Arc;

use nalgebra::Vector3;
use vehsim_analysis::{Damping, Mode, Response, STEP, frequency_response, linear_model, linearize};
pub use vehsim_analysis::{ModeDifference, mode_difference};
use vehsim_cartesian::Cartesian;
use vehsim_model::{EquilibriumOptions, Formulation, Model};
use vehsim_recursive::Recursive;
use vehsim_superelement::Superelement;
use vehsim_velocity_transform::VelocityTransform;

use crate::{Error, Job, Method, RunOptions, SimulationError, with_method};

/// The modes of `model` by `method` (with `options`' solver and
/// stabilization), its dampers linear by `damping`: rigid-body modes
/// first, then by frequency.
///
/// # Errors
/// When the method cannot take the model, the equilibrium is not found,
/// or the linearization or the eigenvalues fail.
pub fn modes(
    model: &Model,
    method: Method,
    options: &RunOptions,
    damping: Damping,
) -> Result<Vec<Mode>, Error> {
    let linear = Arc::new(linear_model(model, damping));
    let eq = linear
        .static_equilibrium(linear.run().start_x, &EquilibriumOptions::default())
        .map_err(SimulationError::from)?;

    struct Modes<'a> {
        q: &'a [f64],
    }
    impl Job for Modes<'_> {
        type Output = Result<Vec<Mode>, vehsim_analysis::AnalysisError>;
        fn run<F: Formulation>(self, mut f: F) -> Result<Self::Output, SimulationError> {
            let v = vec![0.0; f.model().dof()];
            Ok(linearize(&mut f, self.q, &v, STEP)
                .and_then(|linear| vehsim_analysis::modes(&linear, f.model())))
        }
    }
    Ok(with_method(&linear, method, options, Modes { q: &eq.q })??)
}

/// `n` frequencies from `low` to `high` (Hz), evenly spaced on a log scale.
///
/// # Panics
/// For fewer than two frequencies.
pub fn log_frequencies(low: f64, high: f64, n: usize) -> Vec<f64> {
    assert!(n >= 2, "a log-spaced range has at least two ends");
    let (a, b) = (low.ln(), high.ln());
    (0..n).map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).exp()).collect()
}

/// The transmissibility from the road under each track to the chassis'
/// accelerations at `point` ([`frequency_response`]), by `method`, at
/// `speed` and the frequencies `frequency` (Hz).
///
/// # Errors
/// When the method cannot take the model, the speed is not positive, or
/// the linear model cannot be formed.
pub fn response(
    model: &Model,
    method: Method,
    options: &RunOptions,
    damping: Damping,
    point: Vector3<f64>,
    speed: f64,
    frequency: &[f64],
) -> Result<Response, Error> {
    let to_string = |e: &dyn std::fmt::Display| e.to_string();
    let result = match method {
        Method::Cartesian => frequency_response(
            model,
            |m| Cartesian::new(m, options.cartesian()).map_err(|e| to_string(&e)),
            damping,
            point,
            speed,
            frequency,
        ),
        Method::VelocityTransform => frequency_response(
            model,
            |m| Ok(VelocityTransform::with_solver(m, options.velocity_transform_solver())),
            damping,
            point,
            speed,
            frequency,
        ),
        Method::Superelement => frequency_response(
            model,
            |m| Superelement::new(m).map_err(|e| to_string(&e)),
            damping,
            point,
            speed,
            frequency,
        ),
        Method::Recursive => {
            frequency_response(model, |m| Ok(Recursive::new(m)), damping, point, speed, frequency)
        }
    };
    Ok(result?)
}
