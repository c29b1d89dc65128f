//! Checking force-law parameters.

/// A force-law parameter outside its allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} must be {expected}, got {}", vehsim_text::Number(*.value))]
pub struct ParameterError {
    /// The parameter's field name, as in a model file.
    pub field: &'static str,
    /// The value given.
    pub value: f64,
    /// What is allowed, e.g. "a positive number".
    pub expected: &'static str,
}

/// `Ok` when `value` is finite and `> 0`.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), ParameterError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParameterError { field, value, expected: "a positive finite number" })
    }
}

/// `Ok` when `value` is finite and `>= 0`.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<(), ParameterError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ParameterError { field, value, expected: "a finite number >= 0" })
    }
}

/// `Ok` when `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<(), ParameterError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ParameterError { field, value, expected: "a finite number" })
    }
}
