//! RVO2's directed line: a half-plane of permitted velocities.

use glam::DVec2;

use crate::vecmath::det;

/// A directed line in velocity space (RVO2's `Line`). The permitted half-plane is on the **left** of
/// `direction` (counter-clockwise side), boundary included.
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::Line;
/// // The half-plane y >= 1 (m/s): a line through (0, 1) pointing in +x has y >= 1 on its left.
/// let line = Line { point: DVec2::new(0.0, 1.0), direction: DVec2::new(1.0, 0.0) };
/// assert!(line.is_satisfied(DVec2::new(0.0, 2.0)));
/// assert!(!line.is_satisfied(DVec2::new(0.0, 0.0)));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// A point on the line (m/s).
    pub point: DVec2,
    /// The unit direction of the line (dimensionless). The solvers assume unit length, as RVO2 does.
    pub direction: DVec2,
}

impl Line {
    /// Signed violation of `v` (m/s): `det(direction, point - v)`, RVO2's test. Positive when `v` is on
    /// the right of the line (not permitted), by the distance to the line for a unit direction.
    #[inline]
    pub fn violation(&self, v: DVec2) -> f64 {
        det(self.direction, self.point - v)
    }

    /// Whether `v` (m/s) lies in the permitted half-plane, boundary included (`violation(v) <= 0`).
    #[inline]
    pub fn is_satisfied(&self, v: DVec2) -> bool {
        self.violation(v) <= 0.0
    }
}
