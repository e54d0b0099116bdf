//! The errors of this crate.

use thiserror::Error;

/// Why a roadmap could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GuidanceError {
    /// The agent radius or the margin is NaN, infinite, or out of range.
    #[error("{what} must be a finite number {range}, got {value} m")]
    BadLength {
        /// Which input (`"radius"` or `"margin"`).
        what: &'static str,
        /// What it must be (`"above 0"`, `"at least 0"`).
        range: &'static str,
        /// The value given (m).
        value: f64,
    },
}
