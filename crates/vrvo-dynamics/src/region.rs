//! The convex regions a motion can be checked against.

use glam::DVec2;
use vrvo_geometry::{Cell, ConvexPolygon};

use crate::StepMotion;

/// A closed convex region (m) that points and motions are checked against.
///
/// Implemented by [`ConvexPolygon`] (its edges) and by [`Cell`] (its exact half-planes). Prefer
/// the cell: its half-planes are the constraints themselves, while polygon vertices carry the
/// clipping tolerance.
pub trait ConvexRegion {
    /// Whether `p` is in the region, up to `tolerance` m outside.
    fn contains_point(&self, p: DVec2, tolerance: f64) -> bool;
    /// Whether the whole motion stays in the region, up to `tolerance` m outside.
    fn contains_motion(&self, motion: &StepMotion, tolerance: f64) -> bool;
}

impl ConvexRegion for ConvexPolygon {
    fn contains_point(&self, p: DVec2, tolerance: f64) -> bool {
        self.contains(p, tolerance)
    }

    fn contains_motion(&self, motion: &StepMotion, tolerance: f64) -> bool {
        motion.stays_in(self, tolerance)
    }
}

impl ConvexRegion for Cell {
    fn contains_point(&self, p: DVec2, tolerance: f64) -> bool {
        !self.polygon.is_empty()
            && self
                .constraints
                .iter()
                .all(|c| c.plane.contains(p, tolerance))
    }

    fn contains_motion(&self, motion: &StepMotion, tolerance: f64) -> bool {
        !self.polygon.is_empty()
            && motion.stays_in_planes(self.constraints.iter().map(|c| &c.plane), tolerance)
    }
}
