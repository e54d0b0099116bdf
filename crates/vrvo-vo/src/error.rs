//! The error type of this crate.

use thiserror::Error;

/// Errors of `vrvo-vo`. Every public function that takes user data returns one of these instead of
/// panicking.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum VoError {
    /// A parameter that must be a finite number was NaN or infinite.
    #[error("{name} must be finite, got {value}")]
    NotFinite {
        /// Which parameter.
        name: &'static str,
        /// The value passed.
        value: f64,
    },
    /// A parameter that must be strictly positive was zero or negative.
    #[error("{name} must be > 0, got {value}")]
    NotPositive {
        /// Which parameter.
        name: &'static str,
        /// The value passed.
        value: f64,
    },
    /// A parameter that must be non-negative was negative.
    #[error("{name} must be >= 0, got {value}")]
    Negative {
        /// Which parameter.
        name: &'static str,
        /// The value passed.
        value: f64,
    },
    /// A share (of the avoidance) was above 1.
    #[error("{name} must be <= 1, got {value}")]
    AboveOne {
        /// Which parameter.
        name: &'static str,
        /// The value passed.
        value: f64,
    },
    /// An obstacle polygon had fewer than two vertices.
    #[error("an obstacle needs at least 2 vertices, got {0}")]
    TooFewVertices(usize),
    /// Two consecutive vertices of an obstacle polygon coincide, so the edge between them has no
    /// direction.
    #[error("obstacle vertices {0} and {1} coincide (zero-length edge)")]
    ZeroLengthEdge(usize, usize),
    /// An obstacle vertex index (an obstacle neighbour) is not a vertex of the obstacle set.
    #[error("obstacle vertex {index} out of range (the set has {len} vertices)")]
    NoSuchObstacleVertex {
        /// The index passed.
        index: usize,
        /// The number of vertices in the set.
        len: usize,
    },
    /// `num_obstacle_lines` is larger than the number of lines.
    #[error("{num_obstacle_lines} obstacle lines but only {num_lines} lines")]
    TooManyObstacleLines {
        /// The count passed.
        num_obstacle_lines: usize,
        /// The number of lines.
        num_lines: usize,
    },
    /// Building or updating the clarabel problem failed.
    #[error("clarabel set-up failed: {0}")]
    ClarabelSetup(String),
    /// clarabel ended with a status that is neither solved nor infeasible.
    #[error("clarabel did not solve the program: status {0}")]
    ClarabelStatus(String),
}

/// Checks that `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, VoError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(VoError::NotFinite { name, value })
    }
}

/// Checks that `value` is finite and > 0.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, VoError> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(VoError::NotPositive { name, value })
    }
}

/// Checks that `value` is in (0, 1].
pub(crate) fn share(name: &'static str, value: f64) -> Result<f64, VoError> {
    positive(name, value)?;
    if value <= 1.0 {
        Ok(value)
    } else {
        Err(VoError::AboveOne { name, value })
    }
}

/// Checks that `value` is finite and >= 0.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, VoError> {
    finite(name, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(VoError::Negative { name, value })
    }
}

/// Checks that both components of `v` are finite.
pub(crate) fn finite_vec(name: &'static str, v: glam::DVec2) -> Result<glam::DVec2, VoError> {
    finite(name, v.x)?;
    finite(name, v.y)?;
    Ok(v)
}
