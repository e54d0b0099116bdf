//! The buffered Voronoi cell [`bvc`] (Eq. 1) and its braking-aware reading [`babvc`] (Eq. 8).

use crate::{Bounds, EmptyCellReason, GeometryError, StaticObstacle, EPSILON};

use super::builder::{push_neighbours, push_static, Builder};
use super::{Cell, ConstraintSource, Disc, MovingDisc};

/// The buffered Voronoi cell of `agent` (Eq. 1, read with `p_ij = p_j - p_i`).
///
/// One half-plane per neighbour, one per static obstacle, clipped by `bounds`:
/// - **Neighbour `j`**: normal `n = (p_j - p_i)/|p_j - p_i|`, boundary at
///   `n · (p - p_i) <= (|p_j - p_i| - R_i - R_j) / 2`: each agent gets half of the free gap between
///   the two discs. With equal radii this is Zhou et al.'s `(p - (p_i+p_j)/2) · n + R |p_ij| <= 0`;
///   with unequal radii it keeps both agents' own positions in their cells whenever the discs do not
///   overlap, and the line between the two cells is the same for both agents, so discs anywhere in
///   their own cells never overlap. Both agents must use this rule.
/// - **Static obstacle**: through the obstacle point `c` closest to `p_i`, normal `(c - p_i)/|c - p_i|`,
///   shifted by `R_i` towards the agent (the whole gap is the agent's).
///
/// The result always contains `p_i`. Errors: non-finite or non-positive inputs, coincident agents,
/// overlapping discs (centre distance below `R_i + R_j - EPSILON`), an agent overlapping an obstacle,
/// an agent whose disc is not inside workspace bounds.
pub fn bvc(
    agent: &Disc,
    neighbours: &[Disc],
    obstacles: &[StaticObstacle],
    bounds: &Bounds,
) -> Result<Cell, GeometryError> {
    let mut cell = Cell::default();
    bvc_into(agent, neighbours, obstacles, bounds, &mut cell)?;
    Ok(cell)
}

/// [`bvc`], written into `out`: a caller that keeps one [`Cell`] and rebuilds it each step copies
/// no cell (its inline buffers take about 1.8 kB). On an error `out` holds no valid cell.
pub fn bvc_into(
    agent: &Disc,
    neighbours: &[Disc],
    obstacles: &[StaticObstacle],
    bounds: &Bounds,
    out: &mut Cell,
) -> Result<(), GeometryError> {
    agent.validate(|| "agent".into())?;
    let mut b = Builder::start(out, agent.center, agent.radius, bounds)?;
    push_neighbours(&mut b, agent, neighbours)?;
    push_static(&mut b, agent, obstacles)?;
    b.finish()
}

/// The braking-aware buffered Voronoi cell (baBVC) of the paper's reading (Eq. 8).
///
/// The [`bvc`] of `agent`, where each moving obstacle first counts as a neighbour (its half of the
/// gap) and then has its half-plane moved towards the agent by the obstacle's stopping distance
/// `|v_o|² / (2 a_o)`, so that an obstacle that brakes now stops before it reaches the agent's region.
/// The paper uses the obstacle's maximum speed; we use its current speed, which is what it has to
/// brake from now.
///
/// When that shift removes `p_i` from the cell (the paper assumes it does not), or the agent
/// overlaps the obstacle, the cell is empty and the error says which obstacle:
/// [`GeometryError::EmptyCell`] with [`EmptyCellReason::MovingObstacleTooClose`]. The agent should
/// brake. Other errors as for [`bvc`].
pub fn babvc(
    agent: &Disc,
    neighbours: &[Disc],
    obstacles: &[StaticObstacle],
    moving: &[MovingDisc],
    bounds: &Bounds,
) -> Result<Cell, GeometryError> {
    let mut cell = Cell::default();
    babvc_into(agent, neighbours, obstacles, moving, bounds, &mut cell)?;
    Ok(cell)
}

/// [`babvc`], written into `out` (see [`bvc_into`]). On an error `out` holds no valid cell.
pub fn babvc_into(
    agent: &Disc,
    neighbours: &[Disc],
    obstacles: &[StaticObstacle],
    moving: &[MovingDisc],
    bounds: &Bounds,
    out: &mut Cell,
) -> Result<(), GeometryError> {
    agent.validate(|| "agent".into())?;
    let mut b = Builder::start(out, agent.center, agent.radius, bounds)?;
    push_neighbours(&mut b, agent, neighbours)?;
    push_static(&mut b, agent, obstacles)?;
    push_moving(&mut b, agent, moving)?;
    b.finish()
}

/// Adds one half-plane per moving obstacle: the agent's half of the gap, less the obstacle's
/// stopping distance ([`babvc`]).
fn push_moving(
    b: &mut Builder<'_>,
    agent: &Disc,
    moving: &[MovingDisc],
) -> Result<(), GeometryError> {
    for (k, o) in moving.iter().enumerate() {
        o.validate(|| format!("moving obstacle {k}"))?;
        let too_close =
            GeometryError::EmptyCell(EmptyCellReason::MovingObstacleTooClose { obstacle: k });
        let d = o.center - agent.center;
        let dist = d.length();
        let slack = 0.5 * (dist - agent.radius - o.radius) - o.stopping_distance();
        if dist == 0.0 || slack < -EPSILON {
            return Err(too_close);
        }
        b.push(
            d / dist,
            agent.center,
            slack,
            ConstraintSource::MovingObstacle(k),
        );
    }
    Ok(())
}

/// The buffered Voronoi cell of an agent whose braking region is a disc: each body `k` may still
/// cover up to its stopping distance `L_k = |v_k|² / (2 a_k)` ([`MovingDisc::stopping_distance`])
/// in any direction before it stands still (an acceleration-limited differential drive, which
/// turns while it brakes). Into `out`.
///
/// Per neighbour `j`, with normal `n` from `p_i` to `p_j` and the gap
/// `g = |p_j - p_i| - R_i - R_j - L_i - L_j` between the two grown discs, the boundary is at
/// `n · (p - p_i) <= L_i + g / 2`: each agent gets half the gap beyond both braking discs, so the
/// agent's own braking disc (radius `L_i` around `p_i`) is in its cell and the cells of two agents
/// are `R_i + R_j` apart. An agent that keeps its step and its next braking disc in this cell keeps
/// that true at the next step (recursive feasibility), so braking stays collision-free. Static
/// obstacles and moving obstacles as in [`babvc`] (the whole gap to a static obstacle is the
/// agent's; a moving obstacle's half-plane moved by its stopping distance). With zero velocities
/// this is exactly [`bvc`] (and [`babvc`] with moving obstacles).
///
/// Errors as [`babvc`], and [`GeometryError::EmptyCell`] with
/// [`EmptyCellReason::BrakingPathsTooClose`] when two braking discs already come closer than the
/// radii (`g < -EPSILON`): the guarantee was lost before this step, and the agent should brake.
pub fn braking_disc_cell_into(
    agent: &MovingDisc,
    neighbours: &[MovingDisc],
    obstacles: &[StaticObstacle],
    moving: &[MovingDisc],
    bounds: &Bounds,
    out: &mut Cell,
) -> Result<(), GeometryError> {
    agent.validate(|| "agent".into())?;
    let me = Disc::new(agent.center, agent.radius);
    let reach = agent.stopping_distance();
    let mut b = Builder::start(out, agent.center, agent.radius, bounds)?;
    for (k, nb) in neighbours.iter().enumerate() {
        nb.validate(|| format!("neighbour {k}"))?;
        let d = nb.center - agent.center;
        let dist = d.length();
        if dist == 0.0 {
            return Err(GeometryError::CoincidentAgents { neighbour: k });
        }
        if dist < agent.radius + nb.radius - EPSILON {
            return Err(GeometryError::Overlap {
                neighbour: k,
                distance: dist,
                min_distance: agent.radius + nb.radius,
            });
        }
        let gap = dist - agent.radius - nb.radius - reach - nb.stopping_distance();
        if gap < -EPSILON {
            return Err(GeometryError::EmptyCell(
                EmptyCellReason::BrakingPathsTooClose { neighbour: k },
            ));
        }
        b.push(
            d / dist,
            agent.center,
            reach + 0.5 * gap.max(0.0),
            ConstraintSource::Neighbour(k),
        );
    }
    push_static(&mut b, &me, obstacles)?;
    push_moving(&mut b, &me, moving)?;
    b.finish()
}
