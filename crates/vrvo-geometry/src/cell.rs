//! Buffered Voronoi cells: [`bvc`] (Eq. 1), the braking-aware [`babvc`] (Eq. 8) and the
//! passive-safe [`braking_cell`] built from braking segments.
//!
//! This module holds what the constructions take and give: the discs ([`Disc`], [`MovingDisc`]),
//! the [`Cell`] and its [`Constraint`]s. The constructions are in `voronoi` ([`bvc`], [`babvc`])
//! and `braking` ([`braking_cell`]), on the shared `builder`.

mod braking;
mod builder;
mod voronoi;

use glam::DVec2;
use smallvec::SmallVec;

use crate::error::{check_accel, check_finite, check_radius};
use crate::{ConvexPolygon, GeometryError, HalfPlane};

pub use braking::{braking_cell, braking_cell_into};
pub use voronoi::{babvc, babvc_into, braking_disc_cell_into, bvc, bvc_into};

/// A disc: an agent or neighbour as the cell construction sees it (centre in m, radius in m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre (m).
    pub center: DVec2,
    /// Radius (m), positive.
    pub radius: f64,
}

impl Disc {
    /// A disc with centre `center` (m) and radius `radius` (m).
    pub fn new(center: DVec2, radius: f64) -> Self {
        Self { center, radius }
    }

    fn validate(&self, what: impl Fn() -> String) -> Result<(), GeometryError> {
        check_finite(self.center, || format!("{} position", what()))?;
        check_radius(self.radius, || format!("{} radius", what()))
    }
}

/// A disc that moves and can brake: a double-integrator agent or a moving obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingDisc {
    /// Centre (m).
    pub center: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Radius (m), positive.
    pub radius: f64,
    /// Largest deceleration it can brake with (m/s²), positive.
    pub max_accel: f64,
}

impl MovingDisc {
    /// The disc at its current position.
    pub fn disc(&self) -> Disc {
        Disc::new(self.center, self.radius)
    }

    /// Distance it travels when braking at `max_accel` from now until it stops: `|v|² / (2 a)` (m).
    pub fn stopping_distance(&self) -> f64 {
        self.velocity.length_squared() / (2.0 * self.max_accel)
    }

    /// Where it stops when braking at `max_accel` now: `p + v |v| / (2 a)` (m).
    pub fn stopping_point(&self) -> DVec2 {
        self.center + self.velocity * self.velocity.length() / (2.0 * self.max_accel)
    }

    fn validate(&self, what: impl Fn() -> String) -> Result<(), GeometryError> {
        self.disc().validate(&what)?;
        check_finite(self.velocity, || format!("{} velocity", what()))?;
        check_accel(self.max_accel, || format!("{} max acceleration", what()))?;
        // A tiny deceleration (5e-324 m/s², say) puts the stopping point at infinity.
        check_finite(self.stopping_point(), || {
            format!("{} stopping point", what())
        })
    }
}

/// What a cell constraint comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ConstraintSource {
    /// A side of the bounding box.
    Bounds,
    /// The neighbour with this index in the slice given.
    Neighbour(usize),
    /// The static obstacle with this index.
    StaticObstacle(usize),
    /// The moving obstacle with this index.
    MovingObstacle(usize),
}

/// One half-plane of a cell and where it comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    /// The half-plane.
    pub plane: HalfPlane,
    /// Where it comes from.
    pub source: ConstraintSource,
}

/// The constraints of a cell, stored inline for up to 32.
pub type Constraints = SmallVec<[Constraint; 32]>;

/// A cell: the convex polygon an agent's centre must stay in, with the half-planes that cut it.
///
/// The default is the empty cell (no vertices, no constraints), a buffer for [`bvc_into`] and
/// its siblings.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cell {
    /// The polygon (m), counter-clockwise; always contains the agent's position.
    pub polygon: ConvexPolygon,
    /// Every half-plane intersected, bounds first.
    pub constraints: Constraints,
}

impl Cell {
    /// Whether `p` is in the cell, up to `tolerance` metres outside.
    pub fn contains(&self, p: DVec2, tolerance: f64) -> bool {
        self.polygon.contains(p, tolerance)
    }

    /// Whether `p` is within `tolerance` metres of the cell's boundary.
    pub fn on_boundary(&self, p: DVec2, tolerance: f64) -> bool {
        self.polygon.boundary_distance(p) <= tolerance
    }

    /// The sources whose half-plane carries part of the boundary (within `tolerance` m): for a BVC
    /// these are the Voronoi neighbours, `N̄_i` in the paper.
    pub fn touching(&self, tolerance: f64) -> impl Iterator<Item = ConstraintSource> + '_ {
        self.constraints.iter().filter_map(move |c| {
            let on_line = self
                .polygon
                .vertices()
                .iter()
                .filter(|v| c.plane.signed_distance(**v).abs() <= tolerance)
                .count();
            (on_line >= 2 || (on_line == 1 && self.polygon.len() == 1)).then_some(c.source)
        })
    }
}

#[cfg(test)]
mod tests;
