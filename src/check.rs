//! Range checks of configuration values. Each configuration struct has a `validate` method
//! built from these; its errors name the key (dotted, from the struct down) and the
//! allowed range, and the configuration file's loader adds the file name and the path to
//! the struct.

use std::fmt::Display;

/// A configuration value outside its allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: expected {expected}, found {found}")]
pub struct InvalidValue {
    /// The key, dotted from the struct that was validated (e.g. `sim.dt`).
    pub key: String,
    /// The allowed range, in words.
    pub expected: String,
    /// The value that was given.
    pub found: String,
}

impl InvalidValue {
    /// A value `found` of `key` that is not `expected`.
    pub fn new(key: &str, expected: impl Into<String>, found: impl Display) -> Self {
        Self {
            key: key.to_string(),
            expected: expected.into(),
            found: found.to_string(),
        }
    }

    /// The same error with its key inside `parent` (`parent.key`).
    pub fn within(mut self, parent: &str) -> Self {
        self.key = format!("{parent}.{}", self.key);
        self
    }
}

/// `value` must lie in `[lo, hi]` (a NaN never does).
pub fn in_range<T: PartialOrd + Display>(
    key: &str,
    value: T,
    lo: T,
    hi: T,
) -> Result<(), InvalidValue> {
    if value >= lo && value <= hi {
        Ok(())
    } else {
        Err(InvalidValue::new(
            key,
            format!("a value in [{lo}, {hi}]"),
            value,
        ))
    }
}

/// `value` must lie in `(0, hi]` (a NaN never does).
pub fn positive(key: &str, value: f32, hi: f32) -> Result<(), InvalidValue> {
    if value > 0.0 && value <= hi {
        Ok(())
    } else {
        Err(InvalidValue::new(
            key,
            format!("a value in (0, {hi}]"),
            value,
        ))
    }
}

/// Each hidden layer size must lie in `[1, 4096]`.
pub fn layer_sizes(key: &str, sizes: &[usize]) -> Result<(), InvalidValue> {
    sizes
        .iter()
        .enumerate()
        .try_for_each(|(i, &n)| in_range(&format!("{key}[{i}]"), n, 1, MAX_LAYER))
}

/// Largest hidden layer accepted (units): far beyond the paper's 64, small enough that a
/// typo cannot ask for gigabytes.
const MAX_LAYER: usize = 4096;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_reject_nan_infinity_and_the_outside() {
        assert!(in_range("a", 0.5f32, 0.0, 1.0).is_ok());
        assert!(in_range("a", 1.0f32, 0.0, 1.0).is_ok());
        for bad in [f32::NAN, f32::INFINITY, -0.1, 1.1] {
            let e = in_range("a", bad, 0.0, 1.0).unwrap_err();
            assert_eq!(e.key, "a");
            assert!(e.to_string().contains("[0, 1]"), "{e}");
        }
        for bad in [0.0, -1.0, f32::NAN, 2.0] {
            assert!(positive("b", bad, 1.0).is_err());
        }
        let e = layer_sizes("hidden", &[16, 0]).unwrap_err().within("agent");
        assert_eq!(e.key, "agent.hidden[1]");
    }
}
