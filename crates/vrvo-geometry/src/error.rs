//! The errors of this crate.

use thiserror::Error;

/// Why a geometric construction could not be made.
///
/// Every variant names the offending input (by index where there is a list), so that a caller can
/// report it. No function of this crate panics on bad input: it returns one of these.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GeometryError {
    /// A coordinate, radius, speed or acceleration is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input (for example `"agent position"` or `"neighbour 3 radius"`).
        what: String,
    },
    /// A radius is zero or negative.
    #[error("{what} must be positive, got {value} m")]
    NonPositiveRadius {
        /// Which input.
        what: String,
        /// The value given, in metres.
        value: f64,
    },
    /// An acceleration bound is zero or negative.
    #[error("{what} must be positive, got {value} m/s²")]
    NonPositiveAcceleration {
        /// Which input.
        what: String,
        /// The value given, in m/s².
        value: f64,
    },
    /// A half-plane was given a zero (or non-finite) normal.
    #[error("half-plane normal must be a non-zero finite vector")]
    DegenerateNormal,
    /// Bounds whose `min` is not below `max` on both axes.
    #[error("bounds are empty: min {min:?} must be below max {max:?} on both axes")]
    EmptyBounds {
        /// Lower corner (m).
        min: [f64; 2],
        /// Upper corner (m).
        max: [f64; 2],
    },
    /// A polygon with fewer than three distinct vertices.
    #[error("a polygon needs at least 3 distinct vertices, got {count}")]
    TooFewVertices {
        /// Number of distinct vertices given.
        count: usize,
    },
    /// A polygon that is not convex (or whose vertices are not in order).
    #[error("polygon is not convex (vertex {vertex} turns the wrong way)")]
    NotConvex {
        /// Index of the first vertex at which the boundary turns clockwise.
        vertex: usize,
    },
    /// The agent and a neighbour have the same centre, so no separating line exists.
    #[error("agent and neighbour {neighbour} have the same position")]
    CoincidentAgents {
        /// Index of the neighbour in the slice given.
        neighbour: usize,
    },
    /// The agent overlaps a neighbour: centre distance below the sum of radii.
    #[error(
        "agent overlaps neighbour {neighbour}: centre distance {distance} m < sum of radii {min_distance} m"
    )]
    Overlap {
        /// Index of the neighbour in the slice given.
        neighbour: usize,
        /// Centre distance (m).
        distance: f64,
        /// Sum of the two radii (m).
        min_distance: f64,
    },
    /// The agent's disc overlaps a static obstacle.
    #[error("agent overlaps static obstacle {obstacle} (clearance {clearance} m)")]
    ObstacleOverlap {
        /// Index of the obstacle in the slice given.
        obstacle: usize,
        /// Distance from the agent's disc to the obstacle (m); negative or zero when inside.
        clearance: f64,
    },
    /// The agent's disc is not inside the workspace bounds.
    #[error("agent at {position:?} with radius {radius} m is not inside the workspace bounds")]
    OutsideBounds {
        /// Agent centre (m).
        position: [f64; 2],
        /// Agent radius (m).
        radius: f64,
    },
    /// The cell came out empty; the reason says which constraint removed the agent's position.
    #[error("cell is empty: {0}")]
    EmptyCell(EmptyCellReason),
    /// A finite number too large to compute with (beyond [`crate::MAX_COORDINATE`]).
    #[error("{what} is {value}, beyond the largest coordinate accepted ({max} m)", max = crate::MAX_COORDINATE)]
    TooLarge {
        /// Which input.
        what: String,
        /// Its magnitude (for a point, its largest absolute coordinate).
        value: f64,
    },
    /// The computed cell does not contain the agent's position, which every one of its half-planes
    /// does: rounding or overflow broke the construction, for input far beyond the scales of a
    /// robot (bounds of 1e300 m, say, whose area overflows). No usable cell; the agent should brake.
    #[error("the cell computed for the agent at {position:?} does not contain it (input too large to compute with)")]
    AgentOutsideCell {
        /// Agent centre (m).
        position: [f64; 2],
    },
}

/// Why a braking-aware cell is empty even though the input was valid.
///
/// This is not a defect of the input: in the middle of a run it means the agent cannot keep its
/// guarantee against that neighbour or obstacle, and should brake.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum EmptyCellReason {
    /// A moving obstacle is so close that its stopping distance removes the agent's own position
    /// from the cell (Eq. 8 of the paper assumes this does not happen).
    #[error("moving obstacle {obstacle} is within its stopping distance of the agent")]
    MovingObstacleTooClose {
        /// Index of the moving obstacle in the slice given.
        obstacle: usize,
    },
    /// The braking path of the agent comes closer to a neighbour's braking path than their radii.
    #[error("braking paths of the agent and neighbour {neighbour} come too close")]
    BrakingPathsTooClose {
        /// Index of the neighbour in the slice given.
        neighbour: usize,
    },
    /// The braking path of the agent comes closer to a moving obstacle's braking path than their radii.
    #[error("braking paths of the agent and moving obstacle {obstacle} come too close")]
    BrakingPathObstacleTooClose {
        /// Index of the moving obstacle in the slice given.
        obstacle: usize,
    },
    /// The braking path of the agent comes closer to a static obstacle than its radius.
    #[error("braking path of the agent comes within its radius of static obstacle {obstacle}")]
    BrakingPathHitsStaticObstacle {
        /// Index of the static obstacle in the slice given.
        obstacle: usize,
    },
}

/// Checks that a vector is finite.
pub(crate) fn check_finite(
    v: glam::DVec2,
    what: impl FnOnce() -> String,
) -> Result<(), GeometryError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(GeometryError::NonFinite { what: what() })
    }
}

/// Checks that a radius is finite and positive.
pub(crate) fn check_radius(r: f64, what: impl FnOnce() -> String) -> Result<(), GeometryError> {
    if !r.is_finite() {
        Err(GeometryError::NonFinite { what: what() })
    } else if r <= 0.0 {
        Err(GeometryError::NonPositiveRadius {
            what: what(),
            value: r,
        })
    } else {
        Ok(())
    }
}

/// Checks that an acceleration bound is finite and positive.
pub(crate) fn check_accel(a: f64, what: impl FnOnce() -> String) -> Result<(), GeometryError> {
    if !a.is_finite() {
        Err(GeometryError::NonFinite { what: what() })
    } else if a <= 0.0 {
        Err(GeometryError::NonPositiveAcceleration {
            what: what(),
            value: a,
        })
    } else {
        Ok(())
    }
}
