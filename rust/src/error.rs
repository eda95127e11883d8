//! The one error type of the crate: invalid input, named by parameter.

use std::fmt;

/// Invalid input to the model. The message names the parameter and the value.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError(pub String);

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ModelError {}

/// Build an `Err(ModelError)` from a format string.
#[macro_export]
macro_rules! bail {
    ($($arg:tt)*) => { return Err($crate::error::ModelError(format!($($arg)*))) };
}

/// Check that every value of `xs` is finite.
pub fn check_finite(name: &str, xs: &[f64]) -> Result<(), ModelError> {
    if let Some((i, x)) = xs.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        bail!("{name} must be finite; entry {i} is {x}");
    }
    Ok(())
}

/// Check that a scalar is finite (and > 0 when `positive`).
pub fn check_scalar(name: &str, x: f64, positive: bool) -> Result<(), ModelError> {
    if !x.is_finite() {
        bail!("{name} must be finite, got {x}");
    }
    if positive && !(x > 0.0) {
        bail!("{name} must be > 0, got {x}");
    }
    Ok(())
}
