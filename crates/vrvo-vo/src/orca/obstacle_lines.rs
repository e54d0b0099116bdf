//! The ORCA lines of static obstacle edges exactly as RVO2 builds them (the obstacle part of
//! `Agent::computeNewVelocity`): [`obstacle_orca_lines`], one edge at a time.

use glam::DVec2;

use super::AgentState;
use crate::error::VoError;
use crate::obstacle::{ObstacleNeighbor, ObstacleSet, ObstacleVertex};
use crate::vecmath::{det, div, normalize_or};
use crate::{Line, RVO_EPSILON};

/// Appends the ORCA lines of the static obstacle edges `neighbors` (in order) for `agent`,
/// exactly as RVO2 builds them: the "already covered" test against the lines built so far, the
/// collision cases (left vertex, right vertex, segment), oblique views, legs of convex and
/// non-convex vertices, foreign legs (no line), and the projection on the cut-off circles, the
/// cut-off line or a leg at horizon `time_horizon_obst` (s).
///
/// Errors if a neighbour is not a vertex of `obstacles`. Departures from RVO2 only where RVO2
/// produces NaN: an agent centre exactly on a vertex (the collision line then runs along the edge),
/// a velocity exactly at a cut-off centre (projected straight towards the agent), and a square root
/// of a rounding-negative number (taken as zero).
pub fn obstacle_orca_lines(
    agent: &AgentState,
    time_horizon_obst: f64,
    obstacles: &ObstacleSet,
    neighbors: &[ObstacleNeighbor],
    lines: &mut Vec<Line>,
) -> Result<(), VoError> {
    let view = AgentView::new(agent, time_horizon_obst, obstacles);
    for neighbor in neighbors {
        if let Some(line) = view.edge_line(neighbor, lines)? {
            lines.push(line);
        }
    }
    Ok(())
}

/// The agent as every obstacle edge sees it, with the obstacle vertices and the values all edges
/// share.
struct AgentView<'a> {
    verts: &'a [ObstacleVertex],
    position: DVec2,
    velocity: DVec2,
    radius: f64,
    inv_time_horizon_obst: f64,
    radius_sq: f64,
}

/// One obstacle edge relative to the agent: its vertices' positions relative to the agent's centre
/// and their squared distances, the parameter `s` of the centre's projection on the edge (0 at the
/// first vertex, 1 at the second) and the squared distance from the centre to that projection.
struct EdgeView {
    relative_position1: DVec2,
    relative_position2: DVec2,
    dist_sq1: f64,
    dist_sq2: f64,
    s: f64,
    dist_sq_line: f64,
}

/// The two legs of an edge's velocity obstacle, and whether each is "foreign" (the cut-off line
/// of the neighbouring edge: no line when the velocity projects on it).
struct Legs {
    left: DVec2,
    right: DVec2,
    left_foreign: bool,
    right_foreign: bool,
}

impl<'a> AgentView<'a> {
    fn new(agent: &AgentState, time_horizon_obst: f64, obstacles: &'a ObstacleSet) -> Self {
        let verts = obstacles.vertices();
        let position = agent.position;
        let velocity = agent.velocity;
        let radius = agent.radius;
        let inv_time_horizon_obst = 1.0 / time_horizon_obst;
        let radius_sq = radius * radius;
        Self {
            verts,
            position,
            velocity,
            radius,
            inv_time_horizon_obst,
            radius_sq,
        }
    }

    /// Obstacle vertex `index`, or the error that names it.
    fn vertex(&self, index: usize) -> Result<&'a ObstacleVertex, VoError> {
        self.verts.get(index).ok_or(VoError::NoSuchObstacleVertex {
            index,
            len: self.verts.len(),
        })
    }

    /// The ORCA line of the edge of `neighbor`, or none: when `lines` already cover its velocity
    /// obstacle, when RVO2 ignores a non-convex vertex, or when the velocity projects on a foreign
    /// leg. Errors if a vertex it needs is not in the set.
    fn edge_line(
        &self,
        neighbor: &ObstacleNeighbor,
        lines: &[Line],
    ) -> Result<Option<Line>, VoError> {
        let radius_sq = self.radius_sq;
        let mut i1 = neighbor.vertex;
        let mut obstacle1 = self.vertex(i1)?;
        let mut i2 = obstacle1.next;
        let mut obstacle2 = self.vertex(i2)?;

        let relative_position1 = obstacle1.point - self.position;
        let relative_position2 = obstacle2.point - self.position;

        if self.already_covered(relative_position1, relative_position2, lines) {
            return Ok(None);
        }

        // Not yet covered. Check for collisions.
        let edge = EdgeView::new(obstacle1, obstacle2, relative_position1, relative_position2);
        if let Some(line) = self.collision_line(obstacle1, obstacle2, &edge) {
            return Ok(line);
        }
        let EdgeView {
            dist_sq1,
            dist_sq2,
            s,
            dist_sq_line,
            ..
        } = edge;

        // No collision. Compute legs. When obliquely viewed, both legs can come from a single
        // vertex. Legs extend the cut-off line when the vertex is non-convex.
        let left_leg_direction;
        let right_leg_direction;

        if s < 0.0 && dist_sq_line <= radius_sq {
            // Obstacle viewed obliquely so that the left vertex defines the velocity obstacle.
            if !obstacle1.is_convex {
                return Ok(None);
            }
            i2 = i1;
            obstacle2 = obstacle1;
            let leg1 = (dist_sq1 - radius_sq).max(0.0).sqrt();
            (left_leg_direction, right_leg_direction) =
                vertex_legs(relative_position1, leg1, self.radius, dist_sq1);
        } else if s > 1.0 && dist_sq_line <= radius_sq {
            // Obstacle viewed obliquely so that the right vertex defines the velocity obstacle.
            if !obstacle2.is_convex {
                return Ok(None);
            }
            i1 = i2;
            obstacle1 = obstacle2;
            let leg2 = (dist_sq2 - radius_sq).max(0.0).sqrt();
            (left_leg_direction, right_leg_direction) =
                vertex_legs(relative_position2, leg2, self.radius, dist_sq2);
        } else {
            // Usual situation.
            (left_leg_direction, right_leg_direction) =
                self.usual_legs(obstacle1, obstacle2, &edge);
        }

        // Legs can never point into the neighbouring edge when the vertex is convex: take the
        // cut-off line of the neighbouring edge instead. If the velocity is projected on a
        // "foreign" leg, no constraint is added.
        let left_neighbor = self.vertex(obstacle1.prev)?;
        let legs = foreign_legs(
            obstacle1,
            obstacle2,
            left_neighbor,
            left_leg_direction,
            right_leg_direction,
        );

        Ok(self.projected_line(obstacle1, obstacle2, i1 == i2, &legs))
    }

    /// Whether the velocity obstacle of the edge with vertices at `relative_position1` and
    /// `relative_position2` (relative to the agent) is already covered by earlier obstacle lines.
    fn already_covered(
        &self,
        relative_position1: DVec2,
        relative_position2: DVec2,
        lines: &[Line],
    ) -> bool {
        let inv_time_horizon_obst = self.inv_time_horizon_obst;
        let radius = self.radius;
        lines.iter().any(|l| {
            det(
                inv_time_horizon_obst * relative_position1 - l.point,
                l.direction,
            ) - inv_time_horizon_obst * radius
                >= -RVO_EPSILON
                && det(
                    inv_time_horizon_obst * relative_position2 - l.point,
                    l.direction,
                ) - inv_time_horizon_obst * radius
                    >= -RVO_EPSILON
        })
    }

    /// RVO2's collision cases, when the agent's disc already overlaps the edge: `Some` with the
    /// line through the origin (or `Some(None)` for a vertex RVO2 ignores: non-convex, or left to
    /// the neighbouring edge), `None` when the agent does not collide with the edge.
    fn collision_line(
        &self,
        obstacle1: &ObstacleVertex,
        obstacle2: &ObstacleVertex,
        edge: &EdgeView,
    ) -> Option<Option<Line>> {
        let radius_sq = self.radius_sq;
        let EdgeView {
            relative_position1,
            relative_position2,
            dist_sq1,
            dist_sq2,
            s,
            dist_sq_line,
        } = *edge;
        if s < 0.0 && dist_sq1 <= radius_sq {
            // Collision with left vertex. Ignore if non-convex.
            return Some(obstacle1.is_convex.then(|| Line {
                point: DVec2::ZERO,
                direction: normalize_or(
                    DVec2::new(-relative_position1.y, relative_position1.x),
                    -obstacle1.unit_dir,
                ),
            }));
        }
        if s > 1.0 && dist_sq2 <= radius_sq {
            // Collision with right vertex. Ignore if non-convex or if it will be taken care of by
            // the neighbouring obstacle edge.
            return Some(
                (obstacle2.is_convex && det(relative_position2, obstacle2.unit_dir) >= 0.0).then(
                    || Line {
                        point: DVec2::ZERO,
                        direction: normalize_or(
                            DVec2::new(-relative_position2.y, relative_position2.x),
                            -obstacle1.unit_dir,
                        ),
                    },
                ),
            );
        }
        if (0.0..=1.0).contains(&s) && dist_sq_line <= radius_sq {
            // Collision with obstacle segment.
            return Some(Some(Line {
                point: DVec2::ZERO,
                direction: -obstacle1.unit_dir,
            }));
        }
        None
    }

    /// The legs of an edge seen in the usual way (not obliquely): each from its own vertex, or
    /// along the cut-off line where that vertex is non-convex.
    fn usual_legs(
        &self,
        obstacle1: &ObstacleVertex,
        obstacle2: &ObstacleVertex,
        edge: &EdgeView,
    ) -> (DVec2, DVec2) {
        let radius_sq = self.radius_sq;
        let left_leg_direction = if obstacle1.is_convex {
            let leg1 = (edge.dist_sq1 - radius_sq).max(0.0).sqrt();
            vertex_legs(edge.relative_position1, leg1, self.radius, edge.dist_sq1).0
        } else {
            // Left vertex non-convex; left leg extends cut-off line.
            -obstacle1.unit_dir
        };
        let right_leg_direction = if obstacle2.is_convex {
            let leg2 = (edge.dist_sq2 - radius_sq).max(0.0).sqrt();
            vertex_legs(edge.relative_position2, leg2, self.radius, edge.dist_sq2).1
        } else {
            // Right vertex non-convex; right leg extends cut-off line.
            obstacle1.unit_dir
        };
        (left_leg_direction, right_leg_direction)
    }

    /// The line of the velocity obstacle with cut-off centres at `obstacle1` and `obstacle2`
    /// (`same_vertex` when both legs come from one vertex) and `legs`: the current velocity is
    /// projected on the nearest of the cut-off circles, the cut-off line and the legs. None when
    /// that is a foreign leg.
    fn projected_line(
        &self,
        obstacle1: &ObstacleVertex,
        obstacle2: &ObstacleVertex,
        same_vertex: bool,
        legs: &Legs,
    ) -> Option<Line> {
        let (position, velocity, radius) = (self.position, self.velocity, self.radius);
        let inv_time_horizon_obst = self.inv_time_horizon_obst;
        let left_leg_direction = legs.left;
        let right_leg_direction = legs.right;

        // Cut-off centres.
        let left_cutoff = inv_time_horizon_obst * (obstacle1.point - position);
        let right_cutoff = inv_time_horizon_obst * (obstacle2.point - position);
        let cutoff_vec = right_cutoff - left_cutoff;

        // Project the current velocity on the velocity obstacle: on the cut-off circles?
        let t = if same_vertex {
            0.5
        } else {
            (velocity - left_cutoff).dot(cutoff_vec) / cutoff_vec.dot(cutoff_vec)
        };
        let t_left = (velocity - left_cutoff).dot(left_leg_direction);
        let t_right = (velocity - right_cutoff).dot(right_leg_direction);

        if (t < 0.0 && t_left < 0.0) || (same_vertex && t_left < 0.0 && t_right < 0.0) {
            // Project on left cut-off circle.
            let unit_w = normalize_or(velocity - left_cutoff, normalize_or(-left_cutoff, DVec2::X));
            return Some(Line {
                direction: DVec2::new(unit_w.y, -unit_w.x),
                point: left_cutoff + radius * inv_time_horizon_obst * unit_w,
            });
        }
        if t > 1.0 && t_right < 0.0 {
            // Project on right cut-off circle.
            let unit_w = normalize_or(
                velocity - right_cutoff,
                normalize_or(-right_cutoff, DVec2::X),
            );
            return Some(Line {
                direction: DVec2::new(unit_w.y, -unit_w.x),
                point: right_cutoff + radius * inv_time_horizon_obst * unit_w,
            });
        }

        // Project on left leg, right leg, or cut-off line, whichever is closest to the velocity.
        let dist_sq_cutoff = if !(0.0..=1.0).contains(&t) || same_vertex {
            f64::INFINITY
        } else {
            (velocity - (left_cutoff + t * cutoff_vec)).length_squared()
        };
        let dist_sq_left = if t_left < 0.0 {
            f64::INFINITY
        } else {
            (velocity - (left_cutoff + t_left * left_leg_direction)).length_squared()
        };
        let dist_sq_right = if t_right < 0.0 {
            f64::INFINITY
        } else {
            (velocity - (right_cutoff + t_right * right_leg_direction)).length_squared()
        };

        if dist_sq_cutoff <= dist_sq_left && dist_sq_cutoff <= dist_sq_right {
            // Project on cut-off line.
            let direction = -obstacle1.unit_dir;
            return Some(Line {
                direction,
                point: left_cutoff
                    + radius * inv_time_horizon_obst * DVec2::new(-direction.y, direction.x),
            });
        }
        if dist_sq_left <= dist_sq_right {
            // Project on left leg.
            if legs.left_foreign {
                return None;
            }
            let direction = left_leg_direction;
            return Some(Line {
                direction,
                point: left_cutoff
                    + radius * inv_time_horizon_obst * DVec2::new(-direction.y, direction.x),
            });
        }
        // Project on right leg.
        if legs.right_foreign {
            return None;
        }
        let direction = -right_leg_direction;
        Some(Line {
            direction,
            point: right_cutoff
                + radius * inv_time_horizon_obst * DVec2::new(-direction.y, direction.x),
        })
    }
}

impl EdgeView {
    /// The edge from `obstacle1` to `obstacle2`, whose vertices are at `relative_position1` and
    /// `relative_position2` from the agent's centre.
    fn new(
        obstacle1: &ObstacleVertex,
        obstacle2: &ObstacleVertex,
        relative_position1: DVec2,
        relative_position2: DVec2,
    ) -> Self {
        let dist_sq1 = relative_position1.dot(relative_position1);
        let dist_sq2 = relative_position2.dot(relative_position2);

        let obstacle_vector = obstacle2.point - obstacle1.point;
        let s = (-relative_position1).dot(obstacle_vector) / obstacle_vector.dot(obstacle_vector);
        let dist_sq_line = (-relative_position1 - s * obstacle_vector).length_squared();
        Self {
            relative_position1,
            relative_position2,
            dist_sq1,
            dist_sq2,
            s,
            dist_sq_line,
        }
    }
}

/// The legs `left_leg_direction` and `right_leg_direction` of the edge from `obstacle1` to
/// `obstacle2` after RVO2's foreign-leg test: the leg of a convex vertex that points into the
/// neighbouring edge (of `left_neighbor` on the left, of `obstacle2` on the right) is replaced by
/// that edge's cut-off direction and marked foreign.
fn foreign_legs(
    obstacle1: &ObstacleVertex,
    obstacle2: &ObstacleVertex,
    left_neighbor: &ObstacleVertex,
    mut left_leg_direction: DVec2,
    mut right_leg_direction: DVec2,
) -> Legs {
    let mut is_left_leg_foreign = false;
    let mut is_right_leg_foreign = false;

    if obstacle1.is_convex && det(left_leg_direction, -left_neighbor.unit_dir) >= 0.0 {
        // Left leg points into obstacle.
        left_leg_direction = -left_neighbor.unit_dir;
        is_left_leg_foreign = true;
    }
    if obstacle2.is_convex && det(right_leg_direction, obstacle2.unit_dir) <= 0.0 {
        // Right leg points into obstacle.
        right_leg_direction = obstacle2.unit_dir;
        is_right_leg_foreign = true;
    }
    Legs {
        left: left_leg_direction,
        right: right_leg_direction,
        left_foreign: is_left_leg_foreign,
        right_foreign: is_right_leg_foreign,
    }
}

/// The left and right leg directions from the agent past a vertex at `rel` (RVO2's formulas).
#[inline]
fn vertex_legs(rel: DVec2, leg: f64, radius: f64, dist_sq: f64) -> (DVec2, DVec2) {
    (
        div(
            DVec2::new(rel.x * leg - rel.y * radius, rel.x * radius + rel.y * leg),
            dist_sq,
        ),
        div(
            DVec2::new(rel.x * leg + rel.y * radius, -rel.x * radius + rel.y * leg),
            dist_sq,
        ),
    )
}
