//! From the file as written ([`RawScenario`]) to a validated [`Scenario`].
//!
//! Values are checked where they are read, so each error points at its value; the scene-wide
//! checks (bounds, obstacles, overlaps) run once every agent is placed; they are in
//! `scene_checks`.

mod scene_checks;

use std::ops::Range;

use glam::DVec2;
use toml::Spanned;
use vrvo_geometry::{GeometryError, StaticObstacle};

use crate::check::{self, num, pt, Unit};
use crate::error::Source;
use crate::generate::{Job, Occupied};
use crate::raw::{RawAgent, RawBounds, RawMovingObstacle, RawObstacle, RawScenario, Xy};
use crate::{
    AgentSpec, Bounds, LoadOptions, Motion, MovingObstacleSpec, Scenario, ScenarioError, Sensing,
    DEFAULT_GOAL_TOLERANCE, EPSILON, MAX_AGENTS,
};
use scene_checks::check_scene;

/// Where an agent comes from, to name it and point at it in messages.
enum Origin {
    /// An `[[agents]]` entry: the spans of its `position` and `goal`.
    Listed {
        position: Range<usize>,
        goal: Range<usize>,
    },
    /// Member `member` of generator `generator`, whose `[[generators]]` header is at `header`.
    Generated {
        generator: usize,
        kind: &'static str,
        member: usize,
        header: Range<usize>,
    },
}

impl Origin {
    fn start_span(&self) -> Range<usize> {
        match self {
            Self::Listed { position, .. } => position.clone(),
            Self::Generated { header, .. } => header.clone(),
        }
    }

    fn goal_span(&self) -> Range<usize> {
        match self {
            Self::Listed { goal, .. } => goal.clone(),
            Self::Generated { header, .. } => header.clone(),
        }
    }
}

/// The agents placed so far, with their origins.
struct Agents {
    specs: Vec<AgentSpec>,
    origins: Vec<Origin>,
}

impl Agents {
    /// "agent 12" or "agent 12 (circle generator 1, member 2)".
    fn name(&self, i: usize) -> String {
        match &self.origins[i] {
            Origin::Listed { .. } => format!("agent {i}"),
            Origin::Generated {
                generator,
                kind,
                member,
                ..
            } => format!("agent {i} ({kind} generator {generator}, member {member})"),
        }
    }
}

/// Which end of an agent's journey a check is about.
#[derive(Clone, Copy)]
enum End {
    Start,
    Goal,
}

impl End {
    fn word(self) -> &'static str {
        match self {
            Self::Start => "start",
            Self::Goal => "goal",
        }
    }

    fn of(self, a: &AgentSpec) -> DVec2 {
        match self {
            Self::Start => a.position,
            Self::Goal => a.goal,
        }
    }

    fn span(self, o: &Origin) -> Range<usize> {
        match self {
            Self::Start => o.start_span(),
            Self::Goal => o.goal_span(),
        }
    }
}

pub(crate) fn build(
    src: &Source<'_>,
    raw: RawScenario,
    options: &LoadOptions,
) -> Result<Scenario, ScenarioError> {
    if raw.name.get_ref().trim().is_empty() {
        return Err(src.at(raw.name.span(), "`name` must not be empty"));
    }
    let dt = check::positive(src, "dt", &raw.dt, Unit::S)?;
    let max_steps = steps(src, &raw, dt)?;
    let goal_tolerance = match &raw.goal_tolerance {
        Some(v) => check::positive(src, "goal_tolerance", v, Unit::M)?,
        None => DEFAULT_GOAL_TOLERANCE,
    };
    let seed = options.seed.or(raw.seed).unwrap_or(0);
    let bounds = raw.bounds.as_ref().map(|b| bounds(src, b)).transpose()?;

    let mut template = AgentSpec::default();
    if let Some(defaults) = &raw.defaults {
        defaults.params().apply(src, &mut template)?;
    }

    let mut geometry = Vec::with_capacity(raw.obstacles.len());
    for (i, o) in raw.obstacles.iter().enumerate() {
        geometry.push(obstacle(src, i, o.get_ref())?);
    }
    let moving_obstacles = raw
        .moving_obstacles
        .iter()
        .enumerate()
        .map(|(i, m)| moving_obstacle(src, i, m))
        .collect::<Result<Vec<_>, _>>()?;

    let agents = place_agents(src, &raw, &template, seed, &geometry, &moving_obstacles)?;
    check_scene(
        src,
        &raw,
        &agents,
        &geometry,
        &moving_obstacles,
        bounds.as_ref(),
    )?;

    let sensing = sensing(src, &raw)?;
    Ok(Scenario {
        name: raw.name.into_inner(),
        description: raw.description,
        dt,
        max_steps,
        goal_tolerance,
        seed,
        guidance: raw.guidance.unwrap_or(true),
        sensing,
        bounds,
        agents: agents.specs,
        obstacles: geometry
            .iter()
            .map(|o| o.polygon().vertices().to_vec())
            .collect(),
        moving_obstacles,
    })
}

/// Every agent of the scene with its origin: the `[[agents]]` entries (on `template`), then
/// each generator's members in turn, each generator placing its own around the agents placed
/// before it, the static obstacles `geometry` and the `moving_obstacles`. Errors beyond
/// [`MAX_AGENTS`] agents, and for a scene without any.
fn place_agents(
    src: &Source<'_>,
    raw: &RawScenario,
    template: &AgentSpec,
    seed: u64,
    geometry: &[StaticObstacle],
    moving_obstacles: &[MovingObstacleSpec],
) -> Result<Agents, ScenarioError> {
    let mut agents = Agents {
        specs: Vec::new(),
        origins: Vec::new(),
    };
    if raw.agents.len() > MAX_AGENTS {
        return Err(src.scene(format!(
            "the scene has {} agents, more than the limit of {MAX_AGENTS}",
            raw.agents.len()
        )));
    }
    for (i, a) in raw.agents.iter().enumerate() {
        let (spec, origin) = listed_agent(src, i, a.get_ref(), template)?;
        agents.specs.push(spec);
        agents.origins.push(origin);
    }
    for (index, g) in raw.generators.iter().enumerate() {
        let mut spec = template.clone();
        g.get_ref().params().apply(src, &mut spec)?;
        let job = Job {
            src,
            raw: g,
            index,
            template: &spec,
            scenario_seed: seed,
            room: MAX_AGENTS - agents.specs.len(),
        };
        let around = Occupied {
            agents: &agents.specs,
            obstacles: geometry,
            moving_obstacles,
        };
        let placed = job.run(&around)?;
        let kind = g.get_ref().kind.as_str();
        for (member, (position, goal)) in placed.into_iter().enumerate() {
            agents.specs.push(AgentSpec {
                position,
                goal,
                ..spec.clone()
            });
            agents.origins.push(Origin::Generated {
                generator: index,
                kind,
                member,
                header: g.span(),
            });
        }
    }
    if agents.specs.is_empty() {
        return Err(src.scene("the scene has no agents: add [[agents]] or [[generators]]"));
    }
    Ok(agents)
}

/// `[sensing]`: bounds that are finite and not negative; none (exact sensing) without the table.
fn sensing(src: &Source<'_>, raw: &RawScenario) -> Result<Sensing, ScenarioError> {
    let Some(t) = &raw.sensing else {
        return Ok(Sensing::default());
    };
    let bound = |key, v: &Option<Spanned<f64>>, unit| match v {
        Some(v) => check::non_negative(src, key, v, unit),
        None => Ok(0.0),
    };
    Ok(Sensing {
        position_error: bound("position_error", &t.position_error, Unit::M)?,
        velocity_error: bound("velocity_error", &t.velocity_error, Unit::MPerS)?,
        margin: t.margin.unwrap_or(true),
    })
}

/// `max_steps`, or `ceil(duration / dt)`; exactly one of the two must be given.
fn steps(src: &Source<'_>, raw: &RawScenario, dt: f64) -> Result<u64, ScenarioError> {
    match (&raw.max_steps, &raw.duration) {
        (Some(_), Some(d)) => {
            Err(src.at(d.span(), "give either `max_steps` or `duration`, not both"))
        }
        (None, None) => Err(src
            .scene("the length of the run is missing: give `max_steps` (steps) or `duration` (s)")),
        (Some(n), None) => {
            if *n.get_ref() < 1 {
                return Err(src.at(
                    n.span(),
                    format!("`max_steps` must be at least 1, got {}", n.get_ref()),
                ));
            }
            Ok(n.get_ref().unsigned_abs())
        }
        (None, Some(d)) => {
            let duration = check::positive(src, "duration", d, Unit::S)?;
            let q = duration / dt;
            // A quotient within rounding of an integer (10 s / 0.1 s) is that integer.
            let steps = if (q - q.round()).abs() <= EPSILON * q.max(1.0) {
                q.round()
            } else {
                q.ceil()
            };
            if steps > (1u64 << 53) as f64 {
                return Err(src.at(
                    d.span(),
                    format!(
                        "`duration` / `dt` gives {} steps, more than 2^53",
                        num(steps)
                    ),
                ));
            }
            Ok((steps as u64).max(1))
        }
    }
}

fn bounds(src: &Source<'_>, b: &RawBounds) -> Result<Bounds, ScenarioError> {
    let min = check::point(src, "min", &b.min)?;
    let max = check::point(src, "max", &b.max)?;
    if min.x < max.x && min.y < max.y {
        Ok(Bounds { min, max })
    } else {
        Err(src.at(
            b.max.span(),
            format!(
                "bounds are empty or inverted: `min` {} must be below `max` {} on both axes",
                pt(min),
                pt(max)
            ),
        ))
    }
}

fn listed_agent(
    src: &Source<'_>,
    i: usize,
    a: &RawAgent,
    template: &AgentSpec,
) -> Result<(AgentSpec, Origin), ScenarioError> {
    let mut spec = template.clone();
    a.params().apply(src, &mut spec)?;
    spec.position = check::point(src, "position", &a.position)?;
    spec.goal = check::point(src, "goal", &a.goal)?;
    if let Some(v) = &a.velocity {
        spec.velocity = check::point(src, "velocity", v)?;
        let speed = spec.velocity.length();
        if speed > spec.max_speed + EPSILON {
            return Err(src.at(
                v.span(),
                format!(
                    "initial speed of agent {i} is {} m/s, more than its max_speed {} m/s",
                    num(speed),
                    num(spec.max_speed)
                ),
            ));
        }
    }
    if let Some(h) = &a.heading {
        spec.heading = Some(check::finite(src, "heading", h)?);
    }
    let origin = Origin::Listed {
        position: a.position.span(),
        goal: a.goal.span(),
    };
    Ok((spec, origin))
}

/// A convex polygon, in either orientation, as a geometry obstacle.
fn obstacle(src: &Source<'_>, i: usize, o: &RawObstacle) -> Result<StaticObstacle, ScenarioError> {
    let written = o.vertices.get_ref();
    let mut points = Vec::with_capacity(written.len());
    for v in written {
        points.push((check::point(src, "vertices", v)?, v.span()));
    }
    // Counter-clockwise, without repeated vertices, so that a vertex index from the geometry
    // crate maps back to a vertex as written.
    let twice_area: f64 = (0..points.len())
        .map(|k| points[k].0.perp_dot(points[(k + 1) % points.len()].0))
        .sum();
    if twice_area < 0.0 {
        points.reverse();
    }
    points.dedup_by(|b, a| a.0.distance(b.0) <= vrvo_geometry::EPSILON);
    while points.len() > 1
        && points[0].0.distance(points[points.len() - 1].0) <= vrvo_geometry::EPSILON
    {
        points.pop();
    }
    let ccw: Vec<DVec2> = points.iter().map(|p| p.0).collect();
    StaticObstacle::new(&ccw).map_err(|e| match e {
        GeometryError::NotConvex { vertex } => {
            let (p, span) = points
                .get(vertex)
                .map_or((DVec2::NAN, o.vertices.span()), |(p, s)| (*p, s.clone()));
            src.at(
                span,
                format!(
                    "obstacle {i} is not convex: its outline turns the other way at vertex {} \
                     (decompose it into convex polygons)",
                    pt(p)
                ),
            )
        }
        GeometryError::TooFewVertices { count } if count < 3 => src.at(
            o.vertices.span(),
            format!("obstacle {i} needs at least 3 distinct vertices, got {count}"),
        ),
        GeometryError::TooFewVertices { .. } => src.at(
            o.vertices.span(),
            format!("obstacle {i} has zero area (its vertices are collinear)"),
        ),
        other => src.at(o.vertices.span(), format!("obstacle {i}: {other}")),
    })
}

fn moving_obstacle(
    src: &Source<'_>,
    i: usize,
    m: &Spanned<RawMovingObstacle>,
) -> Result<MovingObstacleSpec, ScenarioError> {
    let r = m.get_ref();
    let position = check::point(src, "position", &r.position)?;
    let radius = check::positive(src, "radius", &r.radius, Unit::M)?;
    let max_speed = check::positive(src, "max_speed", &r.max_speed, Unit::MPerS)?;
    let max_accel = check::positive(src, "max_accel", &r.max_accel, Unit::MPerS2)?;
    let motion = match (&r.velocity, &r.waypoints) {
        (Some(_), Some(w)) => {
            return Err(src.at(
                w.span(),
                format!("moving obstacle {i} takes `velocity` or `waypoints`, not both"),
            ))
        }
        (None, None) => {
            return Err(src.at(
                m.span(),
                format!("moving obstacle {i} needs `velocity` (constant) or `waypoints`"),
            ))
        }
        (Some(v), None) => {
            if let Some(l) = &r.looped {
                return Err(src.at(
                    l.span(),
                    format!("`loop` of moving obstacle {i} needs `waypoints`, not `velocity`"),
                ));
            }
            let velocity = check::point(src, "velocity", v)?;
            if velocity.length() > max_speed + EPSILON {
                return Err(src.at(
                    v.span(),
                    format!(
                        "speed of moving obstacle {i} is {} m/s, more than its max_speed {} m/s",
                        num(velocity.length()),
                        num(max_speed)
                    ),
                ));
            }
            Motion::Constant { velocity }
        }
        (None, Some(w)) => {
            if w.get_ref().is_empty() {
                return Err(src.at(
                    w.span(),
                    format!("`waypoints` of moving obstacle {i} must not be empty"),
                ));
            }
            let points = w
                .get_ref()
                .iter()
                .map(|p: &Spanned<Xy>| check::point(src, "waypoints", p))
                .collect::<Result<Vec<_>, _>>()?;
            Motion::Waypoints {
                points,
                looped: r.looped.as_ref().is_some_and(|l| *l.get_ref()),
            }
        }
    };
    Ok(MovingObstacleSpec {
        position,
        radius,
        max_speed,
        max_accel,
        motion,
    })
}
