//! The drop-in's static obstacles: as added (RVO2's vertex numbers and links), as the agents see
//! them after `processObstacles`, and as the convex shapes of V-RVO's cells.

use glam::DVec2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use vrvo_planner::StaticObstacles;
use vrvo_vo::{ObstacleSet, ObstacleVertex};

use super::engine::Engine;

/// Every obstacle added, and those the agents see.
pub(super) struct Obstacles {
    /// Every obstacle added, as RVO2 stores them (vertex numbers, links).
    added: ObstacleSet,
    /// The polygons added, as given.
    polygons: Vec<Vec<DVec2>>,
    /// The obstacles agents see: those added before the last `processObstacles`, as in RVO2.
    pub(super) processed: ObstacleSet,
    /// The same as convex shapes, for V-RVO's cells.
    pub(super) shapes: StaticObstacles,
}

impl Obstacles {
    /// No obstacles.
    pub(super) fn new() -> Self {
        Self {
            added: ObstacleSet::new(),
            polygons: Vec::new(),
            processed: ObstacleSet::new(),
            shapes: StaticObstacles::new(),
        }
    }

    /// Adds a polygon (m, counter-clockwise; two vertices make a segment); returns the number of
    /// its first vertex.
    pub(super) fn add(&mut self, polygon: Vec<DVec2>) -> PyResult<usize> {
        let first = self
            .added
            .add_polygon(&polygon)
            .map_err(|e| PyValueError::new_err(format!("obstacle: {e}")))?;
        self.polygons.push(polygon);
        Ok(first)
    }

    /// Makes the obstacles added so far visible to the agents, as `engine` takes them.
    pub(super) fn process(&mut self, engine: Engine) -> PyResult<()> {
        if engine.uses_cells() {
            // V-RVO's cells take convex polygons; RVO2's segments and concave shapes are refused.
            self.shapes = StaticObstacles::from_polygons(&self.polygons)
                .map_err(|e| PyValueError::new_err(format!("obstacle for V-RVO: {e}")))?;
        }
        self.processed = self.added.clone();
        Ok(())
    }

    /// Number of vertices added.
    pub(super) fn len(&self) -> usize {
        self.added.len()
    }

    /// An added vertex, or a `ValueError` naming it.
    pub(super) fn vertex(&self, vertex_no: usize) -> PyResult<&ObstacleVertex> {
        let n = self.added.len();
        self.added.vertices().get(vertex_no).ok_or_else(|| {
            PyValueError::new_err(format!(
                "obstacle vertex {vertex_no} does not exist: the simulator has {n} vertices"
            ))
        })
    }

    /// Whether the segment from `a` to `b` (m) keeps at least `radius` (m, finite, not negative)
    /// from every processed obstacle edge (for `radius = 0`: does not touch one).
    pub(super) fn visible(&self, a: DVec2, b: DVec2, radius: f64) -> bool {
        let vertices = self.processed.vertices();
        let limit = radius.max(vrvo_geometry::EPSILON);
        vertices.iter().all(|v| {
            let next = vertices[v.next].point;
            let (p, q) = vrvo_geometry::closest_points_segments(a, b, v.point, next);
            p.distance(q) >= limit
        })
    }
}
