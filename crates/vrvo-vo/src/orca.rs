//! ORCA half-planes exactly as RVO2 builds them (`Agent::computeNewVelocity`), and the per-agent
//! velocity computation.
//!
//! This module holds the agents' states and parameters, the line of one agent neighbour and the
//! velocity computation; the lines of obstacle edges are in `obstacle_lines`.

mod obstacle_lines;

use glam::DVec2;

use crate::error::{finite_vec, non_negative, positive, VoError};
use crate::obstacle::{ObstacleNeighbor, ObstacleSet};
use crate::solver::{Solution, VelocitySolver};
use crate::vecmath::{det, div, normalize_or};
use crate::Line;

pub use obstacle_lines::obstacle_orca_lines;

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
    agent_orca_line_shared(agent, other, time_horizon, time_step, RESPONSIBILITY)
}

/// [`agent_orca_line`] with `agent` taking the share `responsibility` of the velocity change `u`
/// (RVO2: 1/2): the line passes through `v_i + responsibility * u`. A share of 1 is the whole
/// change, for a neighbour that does not avoid (the other agent then has none to take); ORCA's
/// guarantee for a pair holds when the two shares add up to at least 1. The share is used as
/// given ([`compute_new_velocity_shared`] checks it is in (0, 1]).
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::{agent_orca_line, agent_orca_line_shared, AgentState, RESPONSIBILITY};
/// let me = AgentState { position: DVec2::ZERO, velocity: DVec2::new(1.0, 0.0), radius: 0.25 };
/// let other = AgentState { position: DVec2::new(2.0, 0.0), velocity: DVec2::new(-1.0, 0.0), radius: 0.25 };
/// let half = agent_orca_line_shared(&me, &other, 2.0, 0.1, RESPONSIBILITY);
/// assert_eq!(half, agent_orca_line(&me, &other, 2.0, 0.1));
/// let whole = agent_orca_line_shared(&me, &other, 2.0, 0.1, 1.0);
/// // The same direction, twice as far from the current velocity.
/// assert_eq!(whole.direction, half.direction);
/// assert!(((whole.point - me.velocity) - 2.0 * (half.point - me.velocity)).length() < 1e-12);
/// ```
pub fn agent_orca_line_shared(
    agent: &AgentState,
    other: &AgentState,
    time_horizon: f64,
    time_step: f64,
    responsibility: f64,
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
        point: agent.velocity + responsibility * u,
        direction,
    }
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
    let shared = neighbors.into_iter().map(|n| (n, RESPONSIBILITY));
    compute_new_velocity_shared(
        agent,
        shared,
        obstacles,
        obstacle_neighbors,
        params,
        lines,
        solver,
    )
}

/// [`compute_new_velocity`] with each agent neighbour given with the share of the avoidance this
/// agent takes against it (RVO2: [`RESPONSIBILITY`] for all; 1 against a neighbour that does not
/// avoid): the line of a neighbour is [`agent_orca_line_shared`]'s. Errors as
/// [`compute_new_velocity`], and on a share that is not in (0, 1].
pub fn compute_new_velocity_shared<I, S>(
    agent: &OrcaAgent,
    neighbors: I,
    obstacles: &ObstacleSet,
    obstacle_neighbors: &[ObstacleNeighbor],
    params: &OrcaParams,
    lines: &mut Vec<Line>,
    solver: &mut S,
) -> Result<Solution, VoError>
where
    I: IntoIterator<Item = (AgentState, f64)>,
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

    for (other, share) in neighbors {
        finite_vec("neighbour position", other.position)?;
        finite_vec("neighbour velocity", other.velocity)?;
        non_negative("neighbour radius", other.radius)?;
        crate::error::share("responsibility", share)?;
        lines.push(agent_orca_line_shared(
            &me,
            &other,
            params.time_horizon,
            params.time_step,
            share,
        ));
    }

    solver.solve(
        lines,
        num_obstacle_lines,
        agent.max_speed,
        agent.pref_velocity,
    )
}
