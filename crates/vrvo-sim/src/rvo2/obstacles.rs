//! The simulator's static obstacles: as added (RVO2's vertex numbers and links), as the agents
//! see them after `processObstacles`, and as the convex shapes of the cells.

use glam::DVec2;
use vrvo_planner::StaticObstacles;
use vrvo_vo::{ObstacleSet, ObstacleVertex};

use super::error::Rvo2Error;

/// Every obstacle added, and those the agents see.
pub(super) struct Obstacles {
    /// Every obstacle added, as RVO2 stores them (vertex numbers, links).
    added: ObstacleSet,
    /// The polygons added, as given.
    polygons: Vec<Vec<DVec2>>,
    /// The obstacles agents see: those added before the last `processObstacles`, as in RVO2.
    pub(super) processed: ObstacleSet,
    /// The same as convex shapes, for the cells of V-RVO and BVC; `Err` with the reason when the
    /// processed polygons are not all convex (segments, concave shapes), which ORCA alone takes.
    pub(super) shapes: Result<StaticObstacles, String>,
}

impl Obstacles {
    /// No obstacles.
    pub(super) fn new() -> Self {
        Self {
            added: ObstacleSet::new(),
            polygons: Vec::new(),
            processed: ObstacleSet::new(),
            shapes: Ok(StaticObstacles::new()),
        }
    }

    /// Adds a polygon (m, counter-clockwise; two vertices make a segment); returns the number of
    /// its first vertex.
    pub(super) fn add(&mut self, polygon: &[DVec2]) -> Result<usize, Rvo2Error> {
        let first = self
            .added
            .add_polygon(polygon)
            .map_err(|e| Rvo2Error::Obstacle(e.to_string()))?;
        self.polygons.push(polygon.to_vec());
        Ok(first)
    }

    /// Makes the obstacles added so far visible to the agents. With `cells` (an agent plans in
    /// cells, or new agents will) polygons that are not convex are refused and nothing changes.
    pub(super) fn process(&mut self, cells: bool) -> Result<(), Rvo2Error> {
        let shapes = StaticObstacles::from_polygons(&self.polygons).map_err(|e| e.to_string());
        if let (true, Err(e)) = (cells, &shapes) {
            return Err(Rvo2Error::CellObstacle(e.clone()));
        }
        self.shapes = shapes;
        self.processed = self.added.clone();
        Ok(())
    }

    /// The shapes for the cells, or the reason they could not be made.
    pub(super) fn cell_shapes(&self) -> Result<&StaticObstacles, &str> {
        self.shapes.as_ref().map_err(String::as_str)
    }

    /// Number of vertices added.
    pub(super) fn len(&self) -> usize {
        self.added.len()
    }

    /// An added vertex.
    pub(super) fn vertex(&self, vertex_no: usize) -> Result<&ObstacleVertex, Rvo2Error> {
        let count = self.added.len();
        self.added
            .vertices()
            .get(vertex_no)
            .ok_or(Rvo2Error::NoVertex {
                vertex: vertex_no,
                count,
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
