//! ORCA half-planes exactly as RVO2 builds them (`Agent::computeNewVelocity`), and the per-agent
//! velocity computation.

use glam::DVec2;

use crate::error::{finite_vec, non_negative, positive, VoError};
use crate::obstacle::{ObstacleNeighbor, ObstacleSet};
use crate::solver::{Solution, VelocitySolver};
use crate::vecmath::{det, div, normalize_or};
use crate::{Line, RVO_EPSILON};

/// Share of the avoidance effort that each agent of a pair takes (RVO2: always 1/2).
pub const RESPONSIBILITY: f64 = 0.5;

/// The state of a disc agent as its neighbours see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentState {
    /// Position of the centre (m).
    pub position: DVec2,
    /// Current velocity (m/s).
    pub velocity: DVec2,
    /// Radius (m).
    pub radius: f64,
}

/// The agent that computes a new velocity with ORCA.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrcaAgent {
    /// Position of the centre (m).
    pub position: DVec2,
    /// Current velocity (m/s).
    pub velocity: DVec2,
    /// Radius (m).
    pub radius: f64,
    /// Maximum speed (m/s).
    pub max_speed: f64,
    /// Preferred velocity (m/s).
    pub pref_velocity: DVec2,
}

impl OrcaAgent {
    /// The agent's state as a neighbour sees it.
    pub fn state(&self) -> AgentState {
        AgentState {
            position: self.position,
            velocity: self.velocity,
            radius: self.radius,
        }
    }
}

/// RVO2's time parameters of one agent's ORCA computation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrcaParams {
    /// Time horizon against other agents (s, > 0): RVO2's `timeHorizon`.
    pub time_horizon: f64,
    /// Time horizon against static obstacles (s, > 0): RVO2's `timeHorizonObst`.
    pub time_horizon_obst: f64,
    /// Simulation time step (s, > 0): the horizon for agents that already overlap.
    pub time_step: f64,
}

impl OrcaParams {
    fn validate(&self) -> Result<(), VoError> {
        positive("time_horizon", self.time_horizon)?;
        positive("time_horizon_obst", self.time_horizon_obst)?;
        positive("time_step", self.time_step)?;
        Ok(())
    }
}

/// The ORCA half-plane of `agent` induced by `other`, exactly as RVO2 builds it.
///
/// Without overlap, the relative velocity is projected on the velocity obstacle truncated at
/// `time_horizon` (s): on the cut-off circle `D((p_j - p_i)/tau, R/tau)` or on the nearer leg (left
/// when `det(p_ji, w) > 0`, ties go right); with overlap (`|p_ji| <= R_i + R_j`) on the cut-off
/// circle of horizon `time_step` (s). The line passes through `v_i + u / 2` ([`RESPONSIBILITY`]).
///
/// The one departure from RVO2 is where RVO2 divides by zero: overlapping agents whose relative
/// velocity is exactly `p_ji / time_step` (RVO2 yields NaN). The line then pushes `agent` straight
/// away from `other` (or along +x when the centres coincide).
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::{agent_orca_line, AgentState};
/// let me = AgentState { position: DVec2::ZERO, velocity: DVec2::new(1.0, 0.0), radius: 0.25 };
/// let other = AgentState { position: DVec2::new(2.0, 0.0), velocity: DVec2::new(-1.0, 0.0), radius: 0.25 };
/// let line = agent_orca_line(&me, &other, 2.0, 0.1);
/// assert!(!line.is_satisfied(me.velocity)); // head-on: the current velocity is not permitted
/// ```
pub fn agent_orca_line(
    agent: &AgentState,
    other: &AgentState,
    time_horizon: f64,
    time_step: f64,
) -> Line {
    let inv_time_horizon = 1.0 / time_horizon;
    let relative_position = other.position - agent.position;
    let relative_velocity = agent.velocity - other.velocity;
    let dist_sq = relative_position.dot(relative_position);
    let combined_radius = agent.radius + other.radius;
    let combined_radius_sq = combined_radius * combined_radius;

    let direction;
    let u;

    if dist_sq > combined_radius_sq {
        // No collision. Vector from cut-off centre to relative velocity.
        let w = relative_velocity - inv_time_horizon * relative_position;
        let w_length_sq = w.dot(w);
        let dot_product1 = w.dot(relative_position);

        if dot_product1 < 0.0 && dot_product1 * dot_product1 > combined_radius_sq * w_length_sq {
            // Project on cut-off circle.
            let w_length = w_length_sq.sqrt();
            let unit_w = div(w, w_length);
            direction = DVec2::new(unit_w.y, -unit_w.x);
            u = (combined_radius * inv_time_horizon - w_length) * unit_w;
        } else {
            // Project on legs.
            let leg = (dist_sq - combined_radius_sq).sqrt();
            let p = relative_position;
            direction = if det(relative_position, w) > 0.0 {
                // Left leg.
                div(
                    DVec2::new(
                        p.x * leg - p.y * combined_radius,
                        p.x * combined_radius + p.y * leg,
                    ),
                    dist_sq,
                )
            } else {
                // Right leg.
                -div(
                    DVec2::new(
                        p.x * leg + p.y * combined_radius,
                        -p.x * combined_radius + p.y * leg,
                    ),
                    dist_sq,
                )
            };
            let dot_product2 = relative_velocity.dot(direction);
            u = dot_product2 * direction - relative_velocity;
        }
    } else {
        // Collision. Project on cut-off circle of time time_step.
        let inv_time_step = 1.0 / time_step;
        let w = relative_velocity - inv_time_step * relative_position;
        let w_length = w.dot(w).sqrt();
        let unit_w = if w_length > 0.0 {
            div(w, w_length)
        } else {
            normalize_or(-relative_position, DVec2::X)
        };
        direction = DVec2::new(unit_w.y, -unit_w.x);
        u = (combined_radius * inv_time_step - w_length) * unit_w;
    }

    Line {
        point: agent.velocity + RESPONSIBILITY * u,
        direction,
    }
}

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
    let verts = obstacles.vertices();
    let position = agent.position;
    let velocity = agent.velocity;
    let radius = agent.radius;
    let inv_time_horizon_obst = 1.0 / time_horizon_obst;
    let radius_sq = radius * radius;
    let vertex = |index: usize| {
        verts.get(index).ok_or(VoError::NoSuchObstacleVertex {
            index,
            len: verts.len(),
        })
    };

    for neighbor in neighbors {
        let mut i1 = neighbor.vertex;
        let mut obstacle1 = vertex(i1)?;
        let mut i2 = obstacle1.next;
        let mut obstacle2 = vertex(i2)?;

        let relative_position1 = obstacle1.point - position;
        let relative_position2 = obstacle2.point - position;

        // Is the velocity obstacle of this edge already covered by earlier obstacle lines?
        let already_covered = lines.iter().any(|l| {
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
        });
        if already_covered {
            continue;
        }

        // Not yet covered. Check for collisions.
        let dist_sq1 = relative_position1.dot(relative_position1);
        let dist_sq2 = relative_position2.dot(relative_position2);

        let obstacle_vector = obstacle2.point - obstacle1.point;
        let s = (-relative_position1).dot(obstacle_vector) / obstacle_vector.dot(obstacle_vector);
        let dist_sq_line = (-relative_position1 - s * obstacle_vector).length_squared();

        if s < 0.0 && dist_sq1 <= radius_sq {
            // Collision with left vertex. Ignore if non-convex.
            if obstacle1.is_convex {
                lines.push(Line {
                    point: DVec2::ZERO,
                    direction: normalize_or(
                        DVec2::new(-relative_position1.y, relative_position1.x),
                        -obstacle1.unit_dir,
                    ),
                });
            }
            continue;
        }
        if s > 1.0 && dist_sq2 <= radius_sq {
            // Collision with right vertex. Ignore if non-convex or if it will be taken care of by
            // the neighbouring obstacle edge.
            if obstacle2.is_convex && det(relative_position2, obstacle2.unit_dir) >= 0.0 {
                lines.push(Line {
                    point: DVec2::ZERO,
                    direction: normalize_or(
                        DVec2::new(-relative_position2.y, relative_position2.x),
                        -obstacle1.unit_dir,
                    ),
                });
            }
            continue;
        }
        if (0.0..=1.0).contains(&s) && dist_sq_line <= radius_sq {
            // Collision with obstacle segment.
            lines.push(Line {
                point: DVec2::ZERO,
                direction: -obstacle1.unit_dir,
            });
            continue;
        }

        // No collision. Compute legs. When obliquely viewed, both legs can come from a single
        // vertex. Legs extend the cut-off line when the vertex is non-convex.
        let mut left_leg_direction;
        let mut right_leg_direction;

        if s < 0.0 && dist_sq_line <= radius_sq {
            // Obstacle viewed obliquely so that the left vertex defines the velocity obstacle.
            if !obstacle1.is_convex {
                continue;
            }
            i2 = i1;
            obstacle2 = obstacle1;
            let leg1 = (dist_sq1 - radius_sq).max(0.0).sqrt();
            (left_leg_direction, right_leg_direction) =
                vertex_legs(relative_position1, leg1, radius, dist_sq1);
        } else if s > 1.0 && dist_sq_line <= radius_sq {
            // Obstacle viewed obliquely so that the right vertex defines the velocity obstacle.
            if !obstacle2.is_convex {
                continue;
            }
            i1 = i2;
            obstacle1 = obstacle2;
            let leg2 = (dist_sq2 - radius_sq).max(0.0).sqrt();
            (left_leg_direction, right_leg_direction) =
                vertex_legs(relative_position2, leg2, radius, dist_sq2);
        } else {
            // Usual situation.
            left_leg_direction = if obstacle1.is_convex {
                let leg1 = (dist_sq1 - radius_sq).max(0.0).sqrt();
                vertex_legs(relative_position1, leg1, radius, dist_sq1).0
            } else {
                // Left vertex non-convex; left leg extends cut-off line.
                -obstacle1.unit_dir
            };
            right_leg_direction = if obstacle2.is_convex {
                let leg2 = (dist_sq2 - radius_sq).max(0.0).sqrt();
                vertex_legs(relative_position2, leg2, radius, dist_sq2).1
            } else {
                // Right vertex non-convex; right leg extends cut-off line.
                obstacle1.unit_dir
            };
        }

        // Legs can never point into the neighbouring edge when the vertex is convex: take the
        // cut-off line of the neighbouring edge instead. If the velocity is projected on a
        // "foreign" leg, no constraint is added.
        let left_neighbor = vertex(obstacle1.prev)?;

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

        // Cut-off centres.
        let left_cutoff = inv_time_horizon_obst * (obstacle1.point - position);
        let right_cutoff = inv_time_horizon_obst * (obstacle2.point - position);
        let cutoff_vec = right_cutoff - left_cutoff;
        let same_vertex = i1 == i2;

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
            lines.push(Line {
                direction: DVec2::new(unit_w.y, -unit_w.x),
                point: left_cutoff + radius * inv_time_horizon_obst * unit_w,
            });
            continue;
        }
        if t > 1.0 && t_right < 0.0 {
            // Project on right cut-off circle.
            let unit_w = normalize_or(
                velocity - right_cutoff,
                normalize_or(-right_cutoff, DVec2::X),
            );
            lines.push(Line {
                direction: DVec2::new(unit_w.y, -unit_w.x),
                point: right_cutoff + radius * inv_time_horizon_obst * unit_w,
            });
            continue;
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
            lines.push(Line {
                direction,
                point: left_cutoff
                    + radius * inv_time_horizon_obst * DVec2::new(-direction.y, direction.x),
            });
            continue;
        }
        if dist_sq_left <= dist_sq_right {
            // Project on left leg.
            if is_left_leg_foreign {
                continue;
            }
            let direction = left_leg_direction;
            lines.push(Line {
                direction,
                point: left_cutoff
                    + radius * inv_time_horizon_obst * DVec2::new(-direction.y, direction.x),
            });
            continue;
        }
        // Project on right leg.
        if is_right_leg_foreign {
            continue;
        }
        let direction = -right_leg_direction;
        lines.push(Line {
            direction,
            point: right_cutoff
                + radius * inv_time_horizon_obst * DVec2::new(-direction.y, direction.x),
        });
    }
    Ok(())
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

/// One ORCA velocity computation, exactly RVO2's `Agent::computeNewVelocity`.
///
/// `lines` is cleared and filled with the obstacle lines of `obstacle_neighbors` (in order,
/// nearest first as [`ObstacleSet::query_neighbors`] gives them), then one line per agent neighbour
/// (in the order given; RVO2 uses nearest first, see [`crate::AgentNeighbors`]); then `solver`
/// solves the program with the obstacle lines hard. Reuse `lines` and `solver` between calls to
/// avoid allocation.
///
/// Errors on non-finite or negative input, non-positive times, or an unknown obstacle vertex.
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::{compute_new_velocity, AgentState, IncrementalLp, ObstacleSet, OrcaAgent, OrcaParams};
/// let agent = OrcaAgent {
///     position: DVec2::ZERO,
///     velocity: DVec2::new(1.0, 0.0),
///     radius: 0.25,
///     max_speed: 2.0,
///     pref_velocity: DVec2::new(1.0, 0.0),
/// };
/// let other = AgentState { position: DVec2::new(2.0, 0.0), velocity: DVec2::new(-1.0, 0.0), radius: 0.25 };
/// let params = OrcaParams { time_horizon: 2.0, time_horizon_obst: 2.0, time_step: 0.1 };
/// let (mut lines, mut lp) = (Vec::new(), IncrementalLp::new());
/// let sol = compute_new_velocity(&agent, [other], &ObstacleSet::new(), &[], &params, &mut lines, &mut lp)?;
/// assert!(sol.feasible);
/// assert!(sol.velocity.y < 0.0); // head-on: each agent swerves to its right
/// # Ok::<(), vrvo_vo::VoError>(())
/// ```
pub fn compute_new_velocity<I, S>(
    agent: &OrcaAgent,
    neighbors: I,
    obstacles: &ObstacleSet,
    obstacle_neighbors: &[ObstacleNeighbor],
    params: &OrcaParams,
    lines: &mut Vec<Line>,
    solver: &mut S,
) -> Result<Solution, VoError>
where
    I: IntoIterator<Item = AgentState>,
    S: VelocitySolver + ?Sized,
{
    params.validate()?;
    finite_vec("agent position", agent.position)?;
    finite_vec("agent velocity", agent.velocity)?;
    finite_vec("pref_velocity", agent.pref_velocity)?;
    non_negative("agent radius", agent.radius)?;
    non_negative("max_speed", agent.max_speed)?;

    lines.clear();
    let me = agent.state();
    obstacle_orca_lines(
        &me,
        params.time_horizon_obst,
        obstacles,
        obstacle_neighbors,
        lines,
    )?;
    let num_obstacle_lines = lines.len();

    for other in neighbors {
        finite_vec("neighbour position", other.position)?;
        finite_vec("neighbour velocity", other.velocity)?;
        non_negative("neighbour radius", other.radius)?;
        lines.push(agent_orca_line(
            &me,
            &other,
            params.time_horizon,
            params.time_step,
        ));
    }

    solver.solve(
        lines,
        num_obstacle_lines,
        agent.max_speed,
        agent.pref_velocity,
    )
}
