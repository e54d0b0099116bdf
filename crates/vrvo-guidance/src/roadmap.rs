//! The visibility graph over the inflated obstacles of one agent radius.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use glam::DVec2;
use vrvo_geometry::{Aabb, StaticObstacle, EPSILON};

use crate::inflate::Hull;
use crate::GuidanceError;

/// Clearance kept beyond the agent's radius around every obstacle (m), when none is given.
pub const DEFAULT_MARGIN: f64 = 0.05;

/// The visibility graph of the free space of a disc of one radius among convex obstacles.
///
/// Every obstacle is grown by `radius + margin` (a polygon around the exact disc sum, see the
/// crate docs); the nodes are the corners of the grown obstacles that lie in free space (outside
/// every other grown obstacle, and inside the walls shrunk by `radius + margin`); two nodes are
/// joined when the segment between them passes through no grown obstacle. A shortest path of the
/// disc's centre between two free points runs along such segments, from corner to corner.
///
/// Built once per radius and shared by every agent of that radius ([`crate::Guide`] holds it in
/// an `Arc`); building costs `O(V² M)` segment tests for `V` corners and `M` obstacles.
#[derive(Debug, Clone)]
pub struct Roadmap {
    radius: f64,
    margin: f64,
    /// The obstacles grown by `radius + margin`.
    grown: Vec<Hull>,
    /// The obstacles grown by `radius` alone.
    tight: Vec<Hull>,
    /// The obstacles as given, for segments with an end inside a grown one.
    obstacles: Vec<StaticObstacle>,
    nodes: Vec<DVec2>,
    /// For each node, its visible nodes and the distances to them (m).
    edges: Vec<Vec<(usize, f64)>>,
}

impl Roadmap {
    /// The roadmap of a disc of `radius` (m) among `obstacles`, kept `margin` (m) farther from
    /// them than touching, inside `walls` if given. Errors for a radius that is not positive and
    /// finite, or a margin that is negative or not finite.
    pub fn new(
        obstacles: &[StaticObstacle],
        radius: f64,
        margin: f64,
        walls: Option<Aabb>,
    ) -> Result<Self, GuidanceError> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(GuidanceError::BadLength {
                what: "radius",
                range: "above 0",
                value: radius,
            });
        }
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(GuidanceError::BadLength {
                what: "margin",
                range: "at least 0",
                value: margin,
            });
        }
        let grow = radius + margin;
        let grown: Vec<Hull> = obstacles
            .iter()
            .map(|o| Hull::inflated(o.polygon(), grow))
            .collect();
        let tight: Vec<Hull> = obstacles
            .iter()
            .map(|o| Hull::inflated(o.polygon(), radius))
            .collect();
        let room = walls.and_then(|w| w.shrunk(grow));
        let nodes: Vec<DVec2> = grown
            .iter()
            .flat_map(|h| h.vertices.iter().copied())
            .filter(|&p| {
                let in_room = match (walls, room) {
                    (None, _) => true,
                    (Some(_), Some(r)) => r.contains(p),
                    (Some(_), None) => false,
                };
                in_room && grown.iter().all(|h| !h.contains(p))
            })
            .collect();
        let mut map = Self {
            radius,
            margin,
            grown,
            tight,
            obstacles: obstacles.to_vec(),
            nodes,
            edges: Vec::new(),
        };
        let mut edges = vec![Vec::new(); map.nodes.len()];
        for i in 0..map.nodes.len() {
            for j in i + 1..map.nodes.len() {
                let (a, b) = (map.nodes[i], map.nodes[j]);
                if map.visible(a, b) {
                    let d = a.distance(b);
                    edges[i].push((j, d));
                    edges[j].push((i, d));
                }
            }
        }
        map.edges = edges;
        Ok(map)
    }

    /// The agent radius it was built for (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The clearance beyond the radius (m).
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// The nodes: corners of the grown obstacles in free space (m).
    pub fn nodes(&self) -> &[DVec2] {
        &self.nodes
    }

    /// The outlines of the obstacles grown by `radius + margin`, counter-clockwise (m).
    pub fn grown_obstacles(&self) -> impl ExactSizeIterator<Item = &[DVec2]> + '_ {
        self.grown.iter().map(|h| h.vertices.as_slice())
    }

    /// Whether a disc of the roadmap's radius can move straight from `a` to `b` (m), keeping the
    /// margin: the segment passes through no grown obstacle. For an obstacle whose grown polygon
    /// holds an end point (an agent or a goal closer to it than `radius + margin`, which local
    /// planners allow), the segment must instead come no closer to the obstacle than the nearer
    /// end point is: an agent pressed against a wall sees along it and away from it, not into
    /// it (a local planner could not move that way). Non-finite points see nothing.
    pub fn visible(&self, a: DVec2, b: DVec2) -> bool {
        self.clear(&self.grown, a, b)
    }

    /// [`Roadmap::visible`] without the margin: whether the disc can move straight from `a` to
    /// `b` (m) at all, the obstacles grown by the radius alone. A [`crate::Guide`] heads straight
    /// for the goal whenever it is passable, and keeps a waypoint while it stays passable but takes
    /// a new one only when it is visible, so that an agent pushed back and forth across the
    /// margin's edge does not flip between two waypoints.
    pub fn passable(&self, a: DVec2, b: DVec2) -> bool {
        self.clear(&self.tight, a, b)
    }

    /// Whether `[a, b]` passes through none of `hulls` (one per obstacle); for a hull that holds
    /// an end point, whether the segment keeps at least that end point's distance from the
    /// obstacle (the distance is convex along the segment, so it can only fall below both ends'
    /// in between).
    fn clear(&self, hulls: &[Hull], a: DVec2, b: DVec2) -> bool {
        if !(a.is_finite() && b.is_finite()) {
            return false;
        }
        hulls.iter().zip(&self.obstacles).all(|(h, o)| {
            if !h.cut_by(a, b) {
                return true;
            }
            if !(h.contains(a) || h.contains(b)) {
                return false;
            }
            let ends = o.distance_to_point(a).min(o.distance_to_point(b));
            let least = o
                .closest_to_segment(a, b)
                .map_or(0.0, |(p, q)| p.distance(q));
            ends > EPSILON && least >= ends - EPSILON
        })
    }

    /// The shortest path from `start` to `goal` (m) for a disc of the roadmap's radius: the corners
    /// to pass, then `goal`. `None` when no path exists (or a point is not finite). The path is
    /// `[goal]` alone when the goal is visible from the start.
    pub fn path(&self, start: DVec2, goal: DVec2) -> Option<Vec<DVec2>> {
        if !(start.is_finite() && goal.is_finite()) {
            return None;
        }
        if self.visible(start, goal) {
            return Some(vec![goal]);
        }
        let field = self.field(goal);
        let mut node = self.best_visible(start, &field)?;
        let mut out = vec![self.nodes[node]];
        while let Some(next) = field.next[node] {
            out.push(self.nodes[next]);
            node = next;
        }
        out.push(goal);
        Some(out)
    }

    /// Distances to `goal` along the graph (Dijkstra from the goal) and each node's next node on
    /// the way (`None`: the goal itself is next).
    pub(crate) fn field(&self, goal: DVec2) -> Field {
        let n = self.nodes.len();
        let mut cost = vec![f64::INFINITY; n];
        let mut next = vec![None; n];
        let mut heap = BinaryHeap::new();
        for (i, &p) in self.nodes.iter().enumerate() {
            if self.visible(p, goal) {
                cost[i] = p.distance(goal);
                heap.push(Open(cost[i], i));
            }
        }
        while let Some(Open(c, i)) = heap.pop() {
            if c > cost[i] {
                continue;
            }
            for &(j, d) in &self.edges[i] {
                if c + d < cost[j] {
                    cost[j] = c + d;
                    next[j] = Some(i);
                    heap.push(Open(cost[j], j));
                }
            }
        }
        Field { cost, next }
    }

    /// The node visible from `p` with the least `|p - node| + cost(node)`, if any has a path.
    pub(crate) fn best_visible(&self, p: DVec2, field: &Field) -> Option<usize> {
        // Least total first, so that only the nodes that could win are tested for visibility.
        let mut order: Vec<(f64, usize)> = self
            .nodes
            .iter()
            .enumerate()
            .map(|(i, &q)| (p.distance(q) + field.cost[i], i))
            .filter(|(total, _)| total.is_finite())
            .collect();
        order.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        order
            .into_iter()
            .find(|&(_, i)| self.visible(p, self.nodes[i]))
            .map(|(_, i)| i)
    }
}

/// The result of a Dijkstra run from one goal.
#[derive(Debug, Clone)]
pub(crate) struct Field {
    /// Path length from each node to the goal (m), infinite when there is none.
    pub(crate) cost: Vec<f64>,
    /// The node after each one on its shortest path, `None` for the goal.
    pub(crate) next: Vec<Option<usize>>,
}

/// A node on Dijkstra's open list, least cost first (ties: lower index first, so runs repeat).
struct Open(f64, usize);

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Open {}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}
