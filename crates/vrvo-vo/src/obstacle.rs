//! Static polygon obstacles in RVO2's representation, and RVO2's obstacle-neighbour query.

use glam::DVec2;

use crate::error::{finite_vec, VoError};
use crate::vecmath::{det, normalize};

/// One vertex of an obstacle polygon, with the edge that starts at it (RVO2's `Obstacle`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleVertex {
    /// The vertex (m).
    pub point: DVec2,
    /// Unit direction of the edge from this vertex to the next (dimensionless).
    pub unit_dir: DVec2,
    /// Whether the polygon is convex at this vertex (RVO2: `leftOf(prev, this, next) >= 0`; always
    /// true for a two-vertex obstacle).
    pub is_convex: bool,
    /// Index of the next vertex of the same polygon in the [`ObstacleSet`].
    pub next: usize,
    /// Index of the previous vertex of the same polygon in the [`ObstacleSet`].
    pub prev: usize,
}

/// An obstacle neighbour: an edge (named by its first vertex) and its squared distance (m²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleNeighbor {
    /// Squared distance from the agent to the edge segment (m²).
    pub dist_sq: f64,
    /// Index of the edge's first vertex in the [`ObstacleSet`].
    pub vertex: usize,
}

/// A set of static polygon obstacles, stored as RVO2 stores them after `addObstacle`: one
/// [`ObstacleVertex`] per vertex, linked to its neighbours in the same polygon.
///
/// Vertices are given in RVO2's order: counter-clockwise for an obstacle that agents stay outside
/// of, clockwise for a boundary that agents stay inside. A two-vertex obstacle is a line segment
/// (both of its "edges" are convex). Unlike RVO2's obstacle kd-tree, edges are never split, so
/// ties between equally distant edges are broken by vertex index (see
/// [`ObstacleSet::query_neighbors`]).
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::ObstacleSet;
/// let mut set = ObstacleSet::new();
/// let first = set.add_polygon(&[
///     DVec2::new(-1.0, -1.0), DVec2::new(1.0, -1.0), DVec2::new(1.0, 1.0), DVec2::new(-1.0, 1.0),
/// ])?;
/// assert_eq!(first, 0);
/// assert_eq!(set.vertices()[3].next, 0);
/// assert!(set.vertices().iter().all(|v| v.is_convex));
/// assert!(set.add_polygon(&[DVec2::ZERO]).is_err());
/// # Ok::<(), vrvo_vo::VoError>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObstacleSet {
    vertices: Vec<ObstacleVertex>,
}

/// RVO2's `leftOf(a, b, c) = det(a - c, b - a)`: positive when `c` is on the left of the line `a -> b`.
#[inline]
pub(crate) fn left_of(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    det(a - c, b - a)
}

/// RVO2's `distSqPointLineSegment(a, b, c)`: squared distance (m²) from `c` to the segment `a b`.
#[inline]
pub(crate) fn dist_sq_point_segment(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    let r = (c - a).dot(b - a) / (b - a).length_squared();
    if r < 0.0 {
        (c - a).length_squared()
    } else if r > 1.0 {
        (c - b).length_squared()
    } else {
        (c - (a + r * (b - a))).length_squared()
    }
}

/// The squared range (m²) within which RVO2 looks for obstacle neighbours:
/// `(time_horizon_obst * max_speed + radius)²` (s, m/s, m).
pub fn obstacle_range_sq(time_horizon_obst: f64, max_speed: f64, radius: f64) -> f64 {
    let range = time_horizon_obst * max_speed + radius;
    range * range
}

impl ObstacleSet {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// A set built from polygons, each as in [`ObstacleSet::add_polygon`].
    pub fn from_polygons<P: AsRef<[DVec2]>>(
        polygons: impl IntoIterator<Item = P>,
    ) -> Result<Self, VoError> {
        let mut set = Self::new();
        for polygon in polygons {
            set.add_polygon(polygon.as_ref())?;
        }
        Ok(set)
    }

    /// Adds a polygon (vertices in m, RVO2's order) exactly as RVO2's `addObstacle` does and returns
    /// the index of its first vertex. Errors (and leaves the set unchanged) for fewer than 2
    /// vertices, a non-finite coordinate, or two consecutive equal vertices (including last and first).
    pub fn add_polygon(&mut self, vertices: &[DVec2]) -> Result<usize, VoError> {
        let n = vertices.len();
        if n < 2 {
            return Err(VoError::TooFewVertices(n));
        }
        for &v in vertices {
            finite_vec("obstacle vertex", v)?;
        }
        for i in 0..n {
            let next = if i + 1 == n { 0 } else { i + 1 };
            if vertices[i] == vertices[next] {
                return Err(VoError::ZeroLengthEdge(i, next));
            }
        }
        let first = self.vertices.len();
        for i in 0..n {
            let next = if i + 1 == n { 0 } else { i + 1 };
            let prev = if i == 0 { n - 1 } else { i - 1 };
            let is_convex = n == 2 || left_of(vertices[prev], vertices[i], vertices[next]) >= 0.0;
            self.vertices.push(ObstacleVertex {
                point: vertices[i],
                unit_dir: normalize(vertices[next] - vertices[i]),
                is_convex,
                next: first + next,
                prev: first + prev,
            });
        }
        Ok(first)
    }

    /// All vertices, polygon after polygon.
    pub fn vertices(&self) -> &[ObstacleVertex] {
        &self.vertices
    }

    /// The number of vertices (= edges).
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// Whether the set has no obstacle.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// The obstacle neighbours of an agent at `position` (m), by brute force, in RVO2's order.
    ///
    /// An edge is a neighbour when the agent is strictly on its right (the outside of a
    /// counter-clockwise polygon, RVO2's visibility rule in `queryObstacleTreeRecursive`) and its
    /// squared distance to the segment is `< range_sq` (m²; see [`obstacle_range_sq`]). `out` is
    /// cleared and filled sorted by squared distance, nearest first, by RVO2's insertion (equal
    /// distances keep index order).
    pub fn query_neighbors(&self, position: DVec2, range_sq: f64, out: &mut Vec<ObstacleNeighbor>) {
        out.clear();
        for (index, vertex) in self.vertices.iter().enumerate() {
            let p1 = vertex.point;
            let p2 = self.vertices[vertex.next].point;
            let agent_left_of_line = left_of(p1, p2, position);
            let dist_sq_line = agent_left_of_line * agent_left_of_line / (p2 - p1).length_squared();
            if dist_sq_line < range_sq && agent_left_of_line < 0.0 {
                let dist_sq = dist_sq_point_segment(p1, p2, position);
                if dist_sq < range_sq {
                    out.push(ObstacleNeighbor {
                        dist_sq,
                        vertex: index,
                    });
                    let mut i = out.len() - 1;
                    while i != 0 && dist_sq < out[i - 1].dist_sq {
                        out[i] = out[i - 1];
                        i -= 1;
                    }
                    out[i] = ObstacleNeighbor {
                        dist_sq,
                        vertex: index,
                    };
                }
            }
        }
    }
}
