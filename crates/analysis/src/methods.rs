//! The analyses by method: each method linearizes its own equations of
//! motion (its formulation from the driver's factory, [`with_builder`]),
//! and the modes of several methods side by side, the recursive formula
//! the reference, a method that cannot take the model skipped with its
//! reason (`vehsim modes --method all`, `vehsim response`).

use std::sync::Arc;

use nalgebra::Vector3;
use vehsim_driver::{Build, BuildJob, Method, RunOptions, with_builder};
use vehsim_model::{EquilibriumOptions, Model};

use crate::{
    AnalysisError, Damping, Mode, ModeDifference, Response, STEP, frequency_response, linear_model,
    linearize, mode_difference,
};

/// The modes of `model` by `method` (with `options`' solver and
/// stabilization), its dampers linear by `damping`: rigid-body modes
/// first, then by frequency.
///
/// # Errors
/// [`AnalysisError::Unsupported`] when the method cannot take the model;
/// when the equilibrium is not found, or the linearization or the
/// eigenvalues fail.
pub fn modes_by(
    model: &Model,
    method: Method,
    options: &RunOptions,
    damping: Damping,
) -> Result<Vec<Mode>, AnalysisError> {
    let linear = Arc::new(linear_model(model, damping));
    let eq = linear.static_equilibrium(linear.run().start_x, &EquilibriumOptions::default())?;

    struct Modes<'a> {
        linear: &'a Arc<Model>,
        q: &'a [f64],
    }
    impl BuildJob for Modes<'_> {
        type Output = Result<Vec<Mode>, AnalysisError>;
        fn run<B: Build>(self, build: B) -> Self::Output {
            let mut f = build.build(Arc::clone(self.linear))?;
            let v = vec![0.0; self.linear.dof()];
            let linear = linearize(&mut f, self.q, &v, STEP)?;
            crate::modes(&linear, self.linear)
        }
    }
    with_builder(method, options, Modes { linear: &linear, q: &eq.q })
}

/// The transmissibility from the road under each track to the chassis'
/// accelerations at `point` ([`frequency_response`]), by `method`, at
/// `speed` and the frequencies `frequency` (Hz).
///
/// # Errors
/// As [`frequency_response`], and [`AnalysisError::Unsupported`].
pub fn response_by(
    model: &Model,
    method: Method,
    options: &RunOptions,
    damping: Damping,
    point: Vector3<f64>,
    speed: f64,
    frequency: &[f64],
) -> Result<Response, AnalysisError> {
    struct Respond<'a> {
        model: &'a Model,
        damping: Damping,
        point: Vector3<f64>,
        speed: f64,
        frequency: &'a [f64],
    }
    impl BuildJob for Respond<'_> {
        type Output = Result<Response, AnalysisError>;
        fn run<B: Build>(self, build: B) -> Self::Output {
            frequency_response(
                self.model,
                &build,
                self.damping,
                self.point,
                self.speed,
                self.frequency,
            )
        }
    }
    with_builder(method, options, Respond { model, damping, point, speed, frequency })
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

/// The modes of several methods side by side.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeSets {
    /// Each method's modes, in the order asked.
    pub sets: Vec<(Method, Vec<Mode>)>,
    /// The methods that cannot take the model, and why.
    pub skipped: Vec<(Method, String)>,
    /// Which set the others are compared with: the recursive formula's,
    /// as in `vehsim compare`, else the first.
    pub reference: usize,
    /// With two or more sets, the largest differences from the reference.
    pub difference: Option<ModeDifference>,
}

/// The modes by each of `methods` ([`modes_by`]) and their largest
/// difference. With one method, its refusal is an error; with several, a
/// method that cannot take the model (a model outside the superelement
/// catalogue) is skipped and the others compared.
///
/// # Errors
/// As [`modes_by`]; [`AnalysisError::Correspondence`] when the sets do not
/// correspond mode by mode.
pub fn modes_by_methods(
    model: &Model,
    methods: &[Method],
    options: &RunOptions,
    damping: Damping,
) -> Result<ModeSets, AnalysisError> {
    let mut sets: Vec<(Method, Vec<Mode>)> = Vec::new();
    let mut skipped = Vec::new();
    for &method in methods {
        match modes_by(model, method, options, damping) {
            Ok(m) => sets.push((method, m)),
            Err(AnalysisError::Unsupported(e)) if methods.len() > 1 => {
                skipped.push((method, e.reason));
            }
            Err(e) => return Err(e),
        }
    }
    let reference = sets.iter().position(|(m, _)| *m == Method::Recursive).unwrap_or(0);
    let difference = if sets.len() > 1 {
        let others: Vec<&[Mode]> = sets
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != reference)
            .map(|(_, (_, m))| m.as_slice())
            .collect();
        Some(mode_difference(&sets[reference].1, &others).map_err(AnalysisError::Correspondence)?)
    } else {
        None
    };
    Ok(ModeSets { sets, skipped, reference, difference })
}
