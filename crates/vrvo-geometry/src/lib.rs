#![doc = include_str!("../README.md")]

mod bounds;
mod cell;
mod error;
mod half_plane;
mod obstacle;
mod polygon;
mod segment;

pub use bounds::{Aabb, Bounds};
pub use cell::{
    babvc, babvc_into, braking_cell, braking_cell_into, braking_disc_cell_into, bvc, bvc_into,
    Cell, Constraint, ConstraintSource, Constraints, Disc, MovingDisc,
};
pub use error::{EmptyCellReason, GeometryError};
pub use half_plane::HalfPlane;
pub use obstacle::StaticObstacle;
pub use polygon::{closest_on_segment, ConvexPolygon, Edge, RayHit, Vertices, INLINE_VERTICES};
pub use segment::closest_points_segments;

/// The geometric tolerance of this crate (m): vertices closer than this are merged, and discs
/// closer than their radii by less than this count as touching, not overlapping.
pub const EPSILON: f64 = 1e-9;

/// The largest coordinate (m) the obstacle constructions accept: squared distances of points this
/// far out still fit in an `f64`. Obstacle vertices beyond it are refused
/// ([`GeometryError::TooLarge`]); robots work some 140 orders of magnitude below it.
pub const MAX_COORDINATE: f64 = 1e150;

/// `glam`'s double-precision vector, re-exported so users need not depend on the same glam.
pub use glam::DVec2;
