//! The passive-safe [`braking_cell`] of a double-integrator agent, built from braking segments.

use crate::{closest_points_segments, Bounds, EmptyCellReason, GeometryError, StaticObstacle};

use super::builder::Builder;
use super::{Cell, ConstraintSource, MovingDisc};

/// The passive-safe cell of a double-integrator agent, built from braking segments.
///
/// Each agent `k` brakes along the straight segment `S_k = [p_k, p_k + v_k |v_k| / (2 a_k)]`. For each
/// neighbour the separating line is the perpendicular bisector of the closest points `c_i`, `c_j` of
/// `S_i` and `S_j`, shifted by the radii (half of the gap `|c_j - c_i| - R_i - R_j` each).
///
/// A moving obstacle does not brake for anyone: it may keep going for as long as the agent needs to
/// stop. Over `obstacle_horizon` seconds `T` (the caller's bound on the time until the agent stands
/// still, for example a step plus its stopping time), an obstacle with velocity `v_o` and
/// acceleration bound `a_o` stays within `a_o T² / 2` of the segment `[p_o, p_o + v_o T]`; the agent's
/// braking segment is separated from that region with the whole gap on the agent's side (the
/// obstacle keeps no cell). A static obstacle likewise gets the whole gap.
///
/// Because the closest points are those of two convex sets, `S_i` lies entirely on the agent's
/// side, so **the agent's whole braking path is in its cell**; cells of two agents are `R_i + R_j`
/// apart. If every agent keeps its next step and its next braking segment inside this cell, the
/// next cells again contain the braking segments: full braking stays collision-free forever
/// (recursive feasibility), and an obstacle can only reach an agent once it stands still (passive
/// safety). With zero velocities and no moving obstacles this is exactly [`bvc`](crate::bvc).
///
/// Errors as [`bvc`](crate::bvc) (and for a negative or non-finite `obstacle_horizon`), and
/// [`GeometryError::EmptyCell`] when a braking path already comes closer than that allows (the
/// reason names the neighbour or obstacle): the guarantee was lost before this step, and the agent
/// should brake.
pub fn braking_cell(
    agent: &MovingDisc,
    neighbours: &[MovingDisc],
    obstacles: &[StaticObstacle],
    moving: &[MovingDisc],
    obstacle_horizon: f64,
    bounds: &Bounds,
) -> Result<Cell, GeometryError> {
    let mut cell = Cell::default();
    braking_cell_into(
        agent,
        neighbours,
        obstacles,
        moving,
        obstacle_horizon,
        bounds,
        &mut cell,
    )?;
    Ok(cell)
}

/// [`braking_cell`], written into `out` (see [`bvc_into`](crate::bvc_into)). On an error `out` holds no valid cell.
pub fn braking_cell_into(
    agent: &MovingDisc,
    neighbours: &[MovingDisc],
    obstacles: &[StaticObstacle],
    moving: &[MovingDisc],
    obstacle_horizon: f64,
    bounds: &Bounds,
    out: &mut Cell,
) -> Result<(), GeometryError> {
    agent.validate(|| "agent".into())?;
    if !(obstacle_horizon.is_finite() && obstacle_horizon >= 0.0) {
        return Err(GeometryError::NonFinite {
            what: format!(
                "obstacle horizon {obstacle_horizon} s (must be finite and non-negative)"
            ),
        });
    }
    let (pi, si) = (agent.center, agent.stopping_point());
    let mut b = Builder::start(out, pi, agent.radius, bounds)?;
    for (k, nb) in neighbours.iter().enumerate() {
        nb.validate(|| format!("neighbour {k}"))?;
        let (ci, cj) = closest_points_segments(pi, si, nb.center, nb.stopping_point());
        let reason = EmptyCellReason::BrakingPathsTooClose { neighbour: k };
        b.push_pair(
            ci,
            cj,
            agent.radius + nb.radius,
            0.5,
            ConstraintSource::Neighbour(k),
            |_| GeometryError::EmptyCell(reason),
        )?;
    }
    let t = obstacle_horizon;
    for (k, o) in moving.iter().enumerate() {
        o.validate(|| format!("moving obstacle {k}"))?;
        let (ci, co) = closest_points_segments(pi, si, o.center, o.center + o.velocity * t);
        let reach = agent.radius + o.radius + 0.5 * o.max_accel * t * t;
        let reason = EmptyCellReason::BrakingPathObstacleTooClose { obstacle: k };
        b.push_pair(
            ci,
            co,
            reach,
            1.0,
            ConstraintSource::MovingObstacle(k),
            |_| GeometryError::EmptyCell(reason),
        )?;
    }
    for (k, o) in obstacles.iter().enumerate() {
        let hit = GeometryError::EmptyCell(EmptyCellReason::BrakingPathHitsStaticObstacle {
            obstacle: k,
        });
        let (ci, co) = o.closest_to_segment(pi, si).ok_or(hit.clone())?;
        b.push_pair(
            ci,
            co,
            agent.radius,
            1.0,
            ConstraintSource::StaticObstacle(k),
            |_| hit,
        )?;
    }
    b.finish()
}
