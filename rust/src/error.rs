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

/// Check that every value of `xs` is finite. `name` is formatted only for the message (callers
/// on hot paths pass `format_args!`, which costs nothing until then).
pub fn check_finite(name: impl std::fmt::Display, xs: &[f64]) -> Result<(), ModelError> {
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

/// Run `f`, turning a panic into `Err(message)` (the bindings' guard: no panic reaches Python).
///
/// The kernel has no known panic; this is defence in depth, so a bug surfaces as an error
/// with a message instead of unwinding into the interpreter.
pub fn catch_panic<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|p| {
        let msg = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "(no message)".to_string());
        format!("internal error in the mothbem kernel (a Rust panic): {msg}; please report it")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catch_panic_returns_the_value_or_the_message() {
        assert_eq!(catch_panic(|| 2 + 2), Ok(4));
        let e = catch_panic(|| -> i32 { panic!("boom {}", 7) }).unwrap_err();
        assert!(e.contains("boom 7") && e.contains("Rust panic"), "{e}");
        let e = catch_panic(|| -> i32 { panic!("static") }).unwrap_err();
        assert!(e.contains(": static;"), "{e}");
        // A panic on a rayon worker is resumed on the caller, and caught there too.
        use rayon::prelude::*;
        let e = catch_panic(|| {
            (0..64)
                .into_par_iter()
                .map(|i| if i == 40 { panic!("item {i}") } else { i })
                .sum::<i32>()
        })
        .unwrap_err();
        assert!(e.contains("item 40"), "{e}");
    }
}
