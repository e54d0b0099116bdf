//! The scene-wide checks of a scenario, once every agent is placed: each agent's limits agree,
//! whether it was listed or generated; agents inside the bounds, clear of the static obstacles and
//! of one another, at their starts and at their goals; moving obstacles clear of all of them
//! ([`check_scene`]).

use glam::DVec2;
use vrvo_geometry::StaticObstacle;

use super::{Agents, End, Origin};
use crate::check::{num, pt};
use crate::error::Source;
use crate::raw::RawScenario;
use crate::spatial::{discs_overlap, first_overlap};
use crate::{Bounds, MovingObstacleSpec, ScenarioError, EPSILON};

/// The scene-wide checks, once every agent is placed: every agent's reverse speed within its
/// speed; the agents' starts, then their goals, inside `bounds`, clear of the static obstacles
/// `geometry` and of one another; then the moving obstacles against all of them.
pub(super) fn check_scene(
    src: &Source<'_>,
    raw: &RawScenario,
    agents: &Agents,
    geometry: &[StaticObstacle],
    moving_obstacles: &[MovingObstacleSpec],
    bounds: Option<&Bounds>,
) -> Result<(), ScenarioError> {
    check_reverse_speeds(src, raw, agents)?;
    for end in [End::Start, End::Goal] {
        if let Some(b) = bounds {
            check_bounds(src, agents, b, end)?;
        }
        check_obstacles(src, agents, geometry, end)?;
        check_overlaps(src, agents, end)?;
    }
    check_moving_obstacles(src, raw, moving_obstacles, agents, geometry, bounds)
}

/// A differential drive reverses no faster than it drives: its `max_reverse_speed` at most its
/// `max_speed`, whichever table set them (the agent's entry, `[defaults]` or a generator). The
/// message points at the agent's own `max_reverse_speed` when it has one, else at its start.
fn check_reverse_speeds(
    src: &Source<'_>,
    raw: &RawScenario,
    agents: &Agents,
) -> Result<(), ScenarioError> {
    for (i, a) in agents.specs.iter().enumerate() {
        if a.max_reverse_speed <= a.max_speed {
            continue;
        }
        let origin = &agents.origins[i];
        let key = match origin {
            Origin::Listed { .. } => raw
                .agents
                .get(i)
                .and_then(|r| r.get_ref().max_reverse_speed.as_ref())
                .map(|v| v.span()),
            Origin::Generated { .. } => None,
        };
        return Err(src.at(
            key.unwrap_or_else(|| origin.start_span()),
            format!(
                "max_reverse_speed of {} is {} m/s, more than its max_speed {} m/s",
                agents.name(i),
                num(a.max_reverse_speed),
                num(a.max_speed)
            ),
        ));
    }
    Ok(())
}

fn check_bounds(
    src: &Source<'_>,
    agents: &Agents,
    b: &Bounds,
    end: End,
) -> Result<(), ScenarioError> {
    for (i, a) in agents.specs.iter().enumerate() {
        let p = end.of(a);
        if !b.contains_disc(p, a.radius) {
            return Err(src.at(
                end.span(&agents.origins[i]),
                format!(
                    "{} of {} at {} with radius {} m is not inside the bounds from {} to {}",
                    end.word(),
                    agents.name(i),
                    pt(p),
                    num(a.radius),
                    pt(b.min),
                    pt(b.max)
                ),
            ));
        }
    }
    Ok(())
}

fn check_obstacles(
    src: &Source<'_>,
    agents: &Agents,
    obstacles: &[StaticObstacle],
    end: End,
) -> Result<(), ScenarioError> {
    for (i, a) in agents.specs.iter().enumerate() {
        let p = end.of(a);
        for (k, o) in obstacles.iter().enumerate() {
            let d = o.distance_to_point(p);
            if d < a.radius - EPSILON {
                let how = if d <= 0.0 {
                    format!("is inside obstacle {k}")
                } else {
                    format!(
                        "is {} m from obstacle {k}, less than its radius {} m",
                        num(d),
                        num(a.radius)
                    )
                };
                return Err(src.at(
                    end.span(&agents.origins[i]),
                    format!("{} of {} at {} {how}", end.word(), agents.name(i), pt(p)),
                ));
            }
        }
    }
    Ok(())
}

fn check_overlaps(src: &Source<'_>, agents: &Agents, end: End) -> Result<(), ScenarioError> {
    let discs: Vec<(DVec2, f64)> = agents.specs.iter().map(|a| (end.of(a), a.radius)).collect();
    let Some((i, j)) = first_overlap(&discs) else {
        return Ok(());
    };
    let (pi, pj) = (discs[i].0, discs[j].0);
    let d = pi.distance(pj);
    let sum = discs[i].1 + discs[j].1;
    Err(src.at(
        end.span(&agents.origins[j]),
        format!(
            "{end} of {} at {} overlaps the {end} of {} at {} by {} m \
             (centres {} m apart, radii sum {} m)",
            agents.name(j),
            pt(pj),
            agents.name(i),
            pt(pi),
            num(sum - d),
            num(d),
            num(sum),
            end = end.word(),
        ),
    ))
}

fn check_moving_obstacles(
    src: &Source<'_>,
    raw: &RawScenario,
    moving: &[MovingObstacleSpec],
    agents: &Agents,
    obstacles: &[StaticObstacle],
    bounds: Option<&Bounds>,
) -> Result<(), ScenarioError> {
    for (i, (m, r)) in moving.iter().zip(&raw.moving_obstacles).enumerate() {
        let at = r.get_ref().position.span();
        if let Some(b) = bounds {
            if !b.contains_disc(m.position, m.radius) {
                return Err(src.at(
                    at,
                    format!(
                        "moving obstacle {i} at {} with radius {} m is not inside the bounds \
                         from {} to {}",
                        pt(m.position),
                        num(m.radius),
                        pt(b.min),
                        pt(b.max)
                    ),
                ));
            }
        }
        if let Some(k) = obstacles
            .iter()
            .position(|o| o.distance_to_point(m.position) < m.radius - EPSILON)
        {
            return Err(src.at(
                at,
                format!(
                    "moving obstacle {i} at {} overlaps obstacle {k}",
                    pt(m.position)
                ),
            ));
        }
        if let Some(j) = agents
            .specs
            .iter()
            .position(|a| discs_overlap(a.position, a.radius, m.position, m.radius))
        {
            return Err(src.at(
                at,
                format!(
                    "moving obstacle {i} at {} overlaps the start of {}",
                    pt(m.position),
                    agents.name(j)
                ),
            ));
        }
    }
    Ok(())
}
