//! The randomised safety suites: seeded random dense scenes, run to the end with the paper's
//! guarantees measured on every agent-step.
//!
//! A scene ([`random_scene`]) has 2 to 100 V-RVO agents with radii in `[0.15, 0.4]` m at 0.3 to 1
//! agent per m², random starts and goals, static convex obstacles in half of the scenes and, in a
//! double-integrator suite, non-reactive moving obstacles at up to 1 m/s in three scenes of four.
//! [`run_scene`] steps the [`World`] and checks after every step:
//! - the continuous-time monitor's collisions ([`Metrics`]), split into at-fault ones and the rest;
//! - **the cell guarantee**: every agent's new position lies in the cell its planner reported for
//!   the step ([`crate::AgentView::report`]), up to [`CELL_TOLERANCE`].
//!
//! The tests `tests/safety_si.rs` and `tests/safety_di.rs` assert on these figures, and
//! `vrvo report` writes them into `docs/results.md` (section Safety).

use std::collections::BTreeMap;

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use vrvo_dynamics::Command;
use vrvo_geometry::{EmptyCellReason, GeometryError, StaticObstacle};
use vrvo_planner::{Fallback, SensingError};
use vrvo_scenario::{AgentSpec, DynamicsKind, Motion, MovingObstacleSpec, PlannerKind};

use crate::{Metrics, Other, SimError, SimEvent, World, WorldConfig};
use vrvo_deadlock::{DeadlockParams, Resolution};

mod short;
pub use short::{Blocker, ShortAgent, PROGRESS, REACH};

/// How far outside its reported cell a new position may be (m) before it counts as leaving it.
///
/// The planner clamps each step to the cell's exact half-planes, but the reported polygon is those
/// half-planes clipped with `vrvo_geometry::EPSILON` (1e-9 m) snapping: a vertex within 1e-9 m of a
/// line counts as on it, and vertices closer than 1e-9 m are merged, so the polygon can differ from
/// the exact intersection by about 1e-9 m. Integration adds rounding of about 1e-15 m. The monitor
/// uses the same 1e-9 m for collisions ([`crate::COLLISION_TOLERANCE`]).
pub const CELL_TOLERANCE: f64 = 1e-9;

/// Which suite a scene belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Suite {
    /// Single integrators, static obstacles in half of the scenes.
    SingleIntegrator,
    /// Double integrators in the default braking-segment cells, static obstacles in half of the
    /// scenes and moving obstacles at up to 1 m/s in three of four.
    DoubleIntegrator,
}

impl Suite {
    /// The dynamics of this suite's agents.
    pub fn dynamics(self) -> DynamicsKind {
        match self {
            Suite::SingleIntegrator => DynamicsKind::Single,
            Suite::DoubleIntegrator => DynamicsKind::Double,
        }
    }

    /// The steps a scene of this suite runs at most (0.1 s each).
    pub fn steps(self) -> u64 {
        match self {
            Suite::SingleIntegrator => 400,
            Suite::DoubleIntegrator => 400,
        }
    }
}

/// Who plans in a suite's scenes, whether they resolve deadlocks, and for how long: the suites'
/// scenes with another planner or deadlock flag, as `vrvo suite` runs them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuiteConfig {
    /// Every agent's planner.
    pub planner: PlannerKind,
    /// Every agent's deadlock-resolution flag (it only acts on V-RVO and BVC agents).
    pub deadlock: bool,
    /// Steps a scene runs at most (0.1 s each).
    pub steps: u64,
    /// How agents with the flag resolve deadlocks, for both dynamics; `None` for the defaults of
    /// [`DeadlockParams`] (yielding and swaps for single integrators, yielding for double
    /// integrators).
    pub resolution: Option<Resolution>,
    /// Errors in what each agent observes of the others ([`World::set_sensing`], drawn from the
    /// scene's seed); `None` for exact sensing.
    pub sensing: Option<SensingError>,
}

impl SuiteConfig {
    /// The suites' own configuration: V-RVO, resolution off, [`Suite::steps`].
    pub fn of(suite: Suite) -> Self {
        SuiteConfig {
            planner: PlannerKind::Vrvo,
            deadlock: false,
            steps: suite.steps(),
            resolution: None,
            sensing: None,
        }
    }

    /// How an agent of `suite` with the flag on resolves deadlocks under this configuration.
    pub fn resolution_in(&self, suite: Suite) -> Resolution {
        self.deadlock_params()
            .unwrap_or_default()
            .resolution(suite.dynamics())
    }

    /// The deadlock parameters of the configuration (the world's defaults when `resolution` is
    /// `None`).
    pub fn deadlock_params(&self) -> Option<DeadlockParams> {
        self.resolution.map(|r| DeadlockParams {
            single_integrator_resolution: r,
            double_integrator_resolution: r,
            ..DeadlockParams::default()
        })
    }
}

/// A random scene: everything [`World`] needs.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The seed it was drawn from.
    pub seed: u64,
    /// The agents (V-RVO, the suite's dynamics, the paper's limits: 2 m/s, 1 m/s²).
    pub agents: Vec<AgentSpec>,
    /// Static convex obstacles, counter-clockwise (m).
    pub obstacles: Vec<Vec<DVec2>>,
    /// Non-reactive moving obstacles.
    pub moving_obstacles: Vec<MovingObstacleSpec>,
    /// Steps to run at most.
    pub steps: u64,
    /// Deadlock parameters other than the world's defaults, if any.
    pub deadlock_params: Option<DeadlockParams>,
    /// Observation errors, if any ([`SuiteConfig::sensing`]).
    pub sensing: Option<SensingError>,
}

/// A convex polygon of `sides` vertices on a circle of `radius` around `center`, at jittered
/// angles (points on a circle in angular order are always in convex position).
fn random_polygon(rng: &mut ChaCha8Rng, center: DVec2, radius: f64) -> Vec<DVec2> {
    let sides = rng.random_range(3..=6usize);
    let step = std::f64::consts::TAU / sides as f64;
    let turn = rng.random_range(0.0..std::f64::consts::TAU);
    (0..sides)
        .map(|k| {
            let a = turn + step * (k as f64 + rng.random_range(-0.3..0.3));
            center + radius * DVec2::from_angle(a)
        })
        .collect()
}

/// The scene of `seed` in `suite`. Deterministic: the same seed gives the same scene.
pub fn random_scene(seed: u64, suite: Suite) -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = rng.random_range(2..=100usize);
    let density = rng.random_range(0.3..1.0);
    let radii: Vec<f64> = (0..n).map(|_| rng.random_range(0.15..0.4)).collect();
    let with_obstacles = rng.random_bool(0.5);
    let sizes: Vec<f64> = if with_obstacles {
        (0..rng.random_range(1..=4usize))
            .map(|_| rng.random_range(0.3..1.2))
            .collect()
    } else {
        Vec::new()
    };
    // Room for the agents at the density, plus the obstacles' area.
    let obstacle_area: f64 = sizes.iter().map(|r| std::f64::consts::PI * r * r).sum();
    let half = 0.5 * (n as f64 / density + obstacle_area).sqrt();
    let shapes: Vec<(Vec<DVec2>, StaticObstacle)> = sizes
        .iter()
        .filter_map(|&r| {
            let c = DVec2::new(rng.random_range(-half..half), rng.random_range(-half..half));
            let poly = random_polygon(&mut rng, c, r);
            StaticObstacle::new(&poly).ok().map(|o| (poly, o))
        })
        .collect();
    let place = |rng: &mut ChaCha8Rng| -> Vec<Option<DVec2>> {
        let mut placed: Vec<(DVec2, f64)> = Vec::with_capacity(n);
        radii
            .iter()
            .map(|&r| {
                let spot = (0..10_000).find_map(|_| {
                    let p =
                        DVec2::new(rng.random_range(-half..half), rng.random_range(-half..half));
                    let clear = placed.iter().all(|&(q, rq)| q.distance(p) >= r + rq + 0.02)
                        && shapes
                            .iter()
                            .all(|(_, o)| o.distance_to_point(p) >= r + 0.02);
                    clear.then_some(p)
                });
                if let Some(p) = spot {
                    placed.push((p, r));
                }
                spot
            })
            .collect()
    };
    let starts = place(&mut rng);
    let goals = place(&mut rng);
    let dynamics = suite.dynamics();
    let agents: Vec<AgentSpec> = starts
        .iter()
        .zip(&goals)
        .zip(&radii)
        .filter_map(|((s, g), &radius)| {
            Some(AgentSpec {
                position: (*s)?,
                goal: (*g)?,
                radius,
                dynamics,
                planner: PlannerKind::Vrvo,
                ..AgentSpec::default()
            })
        })
        .collect();
    let mut moving_obstacles = Vec::new();
    if suite == Suite::DoubleIntegrator && rng.random_bool(0.75) {
        for _ in 0..rng.random_range(1..=4usize) {
            let radius = rng.random_range(0.2..0.4);
            let speed = rng.random_range(0.2..=1.0);
            let motion = if rng.random_bool(0.5) {
                // Crosses the scene from its edge, straight on, through whatever is there.
                let from = DVec2::from_angle(rng.random_range(0.0..std::f64::consts::TAU));
                let start = from * (half + 1.0);
                let aim = DVec2::new(
                    rng.random_range(-0.5 * half..0.5 * half),
                    rng.random_range(-0.5 * half..0.5 * half),
                );
                (
                    start,
                    Motion::Constant {
                        velocity: (aim - start).normalize_or_zero() * speed,
                    },
                )
            } else {
                // Patrols a loop of waypoints inside the scene, from rest.
                let points: Vec<DVec2> = (0..rng.random_range(2..=4usize))
                    .map(|_| {
                        DVec2::new(rng.random_range(-half..half), rng.random_range(-half..half))
                    })
                    .collect();
                (
                    points[0],
                    Motion::Waypoints {
                        points,
                        looped: true,
                    },
                )
            };
            let (position, motion) = motion;
            let clear = agents
                .iter()
                .all(|a| a.position.distance(position) >= a.radius + radius + 0.02);
            if clear {
                moving_obstacles.push(MovingObstacleSpec {
                    position,
                    radius,
                    max_speed: speed,
                    max_accel: 1.0,
                    motion,
                });
            }
        }
    }
    Scene {
        seed,
        agents,
        obstacles: shapes.into_iter().map(|(p, _)| p).collect(),
        moving_obstacles,
        steps: suite.steps(),
        deadlock_params: None,
        sensing: None,
    }
}

impl Scene {
    /// The same scene with every agent's planner and deadlock flag, the step limit and the
    /// sensing errors of `config`.
    pub fn configured(mut self, config: &SuiteConfig) -> Self {
        for a in &mut self.agents {
            a.planner = config.planner;
            a.deadlock = config.deadlock;
        }
        self.steps = config.steps;
        self.deadlock_params = config.deadlock_params();
        self.sensing = config.sensing;
        self
    }
}

/// An agent-step whose new position is outside the cell its planner reported.
#[derive(Debug, Clone, PartialEq)]
pub struct CellViolation {
    /// The step (from 0).
    pub step: u64,
    /// The agent's index in the scene.
    pub agent: usize,
    /// How far outside (m): the distance to the cell's boundary.
    pub excess: f64,
    /// The position before the step (m).
    pub from: DVec2,
    /// The position after the step (m).
    pub to: DVec2,
    /// The command the agent applied.
    pub command: Command,
    /// Whether the reported cell was degenerate (a point or a segment: the agent held still).
    pub degenerate: bool,
}

impl CellViolation {
    /// Whether the agent held still (it did not move) in a degenerate cell: then it is not the
    /// command that left the cell, but the polygon, snapped at `vrvo_geometry::EPSILON`, that lies
    /// beside the agent's own position.
    pub fn held_still_in_a_degenerate_cell(&self) -> bool {
        self.degenerate && self.from == self.to
    }
}

/// An at-fault collision, with what the agent's planner did in that step: the evidence for its
/// cause.
#[derive(Debug, Clone, PartialEq)]
pub struct AtFault {
    /// The step (from 0).
    pub step: u64,
    /// The agent's index in the scene.
    pub agent: usize,
    /// What it collided with.
    pub other: Other,
    /// Least clearance in the step (m).
    pub clearance: f64,
    /// The agent's velocity at the start of the step (m/s).
    pub velocity: DVec2,
    /// The command it applied.
    pub command: Command,
    /// Its planner's fallback in that step, if any.
    pub fallback: Option<Fallback>,
}

impl AtFault {
    /// Whether the agent was braking because its braking path came too close to a moving
    /// obstacle's (its braking-segment cell was empty): the cause analysed in `docs/results.md`.
    pub fn braking_for_a_moving_obstacle(&self) -> bool {
        self.command == Command::Brake
            && matches!(
                self.fallback,
                Some(Fallback::NoCell(GeometryError::EmptyCell(
                    EmptyCellReason::BrakingPathObstacleTooClose { .. }
                )))
            )
    }
}

/// What one scene measured.
#[derive(Debug, Clone)]
pub struct SceneOutcome {
    /// Its seed.
    pub seed: u64,
    /// The world's metrics at the end.
    pub metrics: Metrics,
    /// Agents, static and moving obstacles in the scene.
    pub counts: (usize, usize, usize),
    /// Agent-steps checked (agents times steps run).
    pub agent_steps: u64,
    /// At-fault collisions with another agent.
    pub at_fault_with_agents: u64,
    /// At-fault collisions with a moving obstacle.
    pub at_fault_with_moving: u64,
    /// Every collision event of the run.
    pub collisions: Vec<SimEvent>,
    /// The at-fault collisions, with the agent's command and fallback.
    pub at_fault: Vec<AtFault>,
    /// Agent-steps whose cell was checked (the planner reported a non-empty cell).
    pub cell_checks: u64,
    /// Agent-steps without a cell (no cell could be built; the agent braked).
    pub cell_less_steps: u64,
    /// Agent-steps that left their cell by more than [`CELL_TOLERANCE`].
    pub cell_violations: Vec<CellViolation>,
    /// The largest distance of a new position outside its cell, violations or not (m).
    pub worst_cell_excess: f64,
    /// Agents within the goal tolerance after each step: entry `k` after step `k + 1`.
    pub arrived_by_step: Vec<usize>,
    /// The agents short of their goals at the end, and why ([`ShortAgent`]).
    pub short: Vec<ShortAgent>,
}

impl Scene {
    /// The world of this scene with `config`: its obstacles, moving obstacles, agents and deadlock
    /// parameters.
    pub fn world(&self, config: WorldConfig) -> Result<World, SimError> {
        let mut world = World::new(config)?;
        world.set_obstacles(self.obstacles.clone())?;
        for m in &self.moving_obstacles {
            world.add_moving_obstacle(m.clone())?;
        }
        world.add_agents(self.agents.clone())?;
        if let Some(params) = self.deadlock_params {
            world.set_deadlock_params(DeadlockParams {
                eps_p: world.config().goal_tolerance,
                ..params
            })?;
        }
        if let Some(error) = self.sensing {
            world.set_sensing(error, self.seed);
        }
        Ok(world)
    }
}

/// Runs a scene to its end (all arrived, or its step limit), checking every agent-step.
pub fn run_scene(scene: &Scene) -> Result<SceneOutcome, SimError> {
    let mut world = scene.world(WorldConfig {
        name: format!("safety-{}", scene.seed),
        threads: 1,
        ..WorldConfig::default()
    })?;
    run_world(&mut world, scene.seed, scene.steps)
}

/// Runs `world` until all have arrived or it has taken `steps` steps, checking every agent-step
/// as [`run_scene`] does. `seed` only labels the outcome. The world's agents must not be removed
/// during the run (their ids are their indices).
pub fn run_world(world: &mut World, seed: u64, steps: u64) -> Result<SceneOutcome, SimError> {
    let mut outcome = SceneOutcome {
        seed,
        metrics: world.metrics(),
        counts: (
            world.agents().len(),
            world.obstacle_polygons().len(),
            world.moving_obstacles().len(),
        ),
        agent_steps: 0,
        at_fault_with_agents: 0,
        at_fault_with_moving: 0,
        collisions: Vec::new(),
        at_fault: Vec::new(),
        cell_checks: 0,
        cell_less_steps: 0,
        cell_violations: Vec::new(),
        worst_cell_excess: 0.0,
        arrived_by_step: Vec::new(),
        short: Vec::new(),
    };
    let mut best: Vec<short::Best> = world
        .agents()
        .map(|a| short::Best::new(a.position.distance(a.spec.goal)))
        .collect();
    let mut before: Vec<(DVec2, DVec2)> = Vec::with_capacity(world.agents().len());
    while world.step_count() < steps && !world.all_arrived() {
        let step = world.step_count();
        before.clear();
        before.extend(world.agents().map(|a| (a.position, a.velocity)));
        world.step()?;
        outcome
            .arrived_by_step
            .push(world.agents().filter(|a| a.arrived).count());
        for (b, a) in best.iter_mut().zip(world.agents()) {
            b.observe(a.position.distance(a.spec.goal), world.step_count());
        }
        for (k, (a, &(from, _))) in world.agents().zip(&before).enumerate() {
            outcome.agent_steps += 1;
            let cell = &a.report.cell;
            if cell.is_empty() {
                outcome.cell_less_steps += 1;
                continue;
            }
            outcome.cell_checks += 1;
            let excess = if cell.contains(a.position, 0.0) {
                0.0
            } else {
                cell.boundary_distance(a.position)
            };
            outcome.worst_cell_excess = outcome.worst_cell_excess.max(excess);
            if !cell.contains(a.position, CELL_TOLERANCE) {
                outcome.cell_violations.push(CellViolation {
                    step,
                    agent: k,
                    excess,
                    from,
                    to: a.position,
                    command: a.command,
                    degenerate: cell.is_degenerate(),
                });
            }
        }
        for e in world.take_events() {
            if let SimEvent::Collision {
                agent,
                other,
                at_fault,
                clearance,
                ..
            } = &e
            {
                match (other, at_fault) {
                    (Other::Agent(_), true) => outcome.at_fault_with_agents += 1,
                    (Other::MovingObstacle(_), true) => outcome.at_fault_with_moving += 1,
                    _ => {}
                }
                // Ids are given in order of addition and no agent is removed: the id is the index.
                let k = agent.0 as usize;
                if let (true, Some(a), Some(&(_, velocity))) =
                    (*at_fault, world.agents().nth(k), before.get(k))
                {
                    outcome.at_fault.push(AtFault {
                        step,
                        agent: k,
                        other: *other,
                        clearance: *clearance,
                        velocity,
                        command: a.command,
                        fallback: a.report.fallback.clone(),
                    });
                }
                outcome.collisions.push(e);
            }
        }
    }
    outcome.metrics = world.metrics();
    let obstacles: Vec<StaticObstacle> = world
        .obstacle_polygons()
        .iter()
        .filter_map(|p| StaticObstacle::new(p).ok())
        .collect();
    outcome.short = short::short_agents(world, seed, &best, &obstacles);
    Ok(outcome)
}

/// The figures of a suite, summed over its scenes.
#[derive(Debug, Clone, Default)]
pub struct SuiteSummary {
    /// Scenes run.
    pub scenes: usize,
    /// Scenes in which every agent arrived.
    pub all_arrived: usize,
    /// Agents over all scenes.
    pub agents: usize,
    /// Agents within the goal tolerance at the end of their scene.
    pub arrived: usize,
    /// Scenes with static obstacles, and with moving obstacles.
    pub scenes_with_obstacles: (usize, usize),
    /// Agent-steps checked.
    pub agent_steps: u64,
    /// Agent–agent collision pair-steps.
    pub collisions: u64,
    /// At-fault collisions (agents and moving obstacles).
    pub at_fault: u64,
    /// Agent–static-obstacle collision pair-steps.
    pub obstacle_collisions: u64,
    /// Agent–moving-obstacle collision pair-steps, of which at fault: `at_fault_with_moving`.
    pub moving_obstacle_collisions: u64,
    /// At-fault collisions with moving obstacles.
    pub at_fault_with_moving: u64,
    /// At-fault collisions with other agents.
    pub at_fault_with_agents: u64,
    /// Least agent–agent clearance over all scenes (m).
    pub min_clearance: Option<f64>,
    /// Least agent–obstacle clearance (static or moving) over all scenes (m).
    pub min_obstacle_clearance: Option<f64>,
    /// Agent-steps whose cell was checked, and those without a cell.
    pub cell_checks: u64,
    /// Agent-steps without a cell.
    pub cell_less_steps: u64,
    /// Agent-steps that left their cell.
    pub cell_violations: u64,
    /// Of those, the ones in which the agent held still in a degenerate cell
    /// ([`CellViolation::held_still_in_a_degenerate_cell`]).
    pub cell_violations_holding_still: u64,
    /// The largest excess of a new position outside its cell (m).
    pub worst_cell_excess: f64,
    /// Fallbacks by kind over all scenes.
    pub fallbacks: BTreeMap<vrvo_planner::FallbackKind, u64>,
    /// At-fault collisions in which the agent was braking because its braking path came too close
    /// to a moving obstacle's ([`AtFault::braking_for_a_moving_obstacle`]).
    pub at_fault_braking_for_moving: u64,
    /// Seeds of the scenes with an at-fault collision.
    pub at_fault_seeds: Vec<u64>,
    /// Seeds of the scenes with any collision (agents or obstacles).
    pub collision_seeds: Vec<u64>,
    /// Seeds of the scenes with a cell violation.
    pub cell_violation_seeds: Vec<u64>,
}

fn min_opt(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

impl SuiteSummary {
    /// Adds a scene's outcome.
    pub fn add(&mut self, o: &SceneOutcome) {
        let m = &o.metrics;
        self.scenes += 1;
        self.all_arrived += usize::from(m.all_arrived);
        self.agents += o.counts.0;
        self.arrived += m.arrived;
        self.scenes_with_obstacles.0 += usize::from(o.counts.1 > 0);
        self.scenes_with_obstacles.1 += usize::from(o.counts.2 > 0);
        self.agent_steps += o.agent_steps;
        self.collisions += m.collisions;
        self.at_fault += m.at_fault_collisions;
        self.obstacle_collisions += m.obstacle_collisions;
        self.moving_obstacle_collisions += m.moving_obstacle_collisions;
        self.at_fault_with_moving += o.at_fault_with_moving;
        self.at_fault_with_agents += o.at_fault_with_agents;
        self.min_clearance = min_opt(self.min_clearance, m.min_clearance_m);
        self.min_obstacle_clearance =
            min_opt(self.min_obstacle_clearance, m.min_obstacle_clearance_m);
        self.cell_checks += o.cell_checks;
        self.cell_less_steps += o.cell_less_steps;
        self.cell_violations += o.cell_violations.len() as u64;
        self.cell_violations_holding_still += o
            .cell_violations
            .iter()
            .filter(|v| v.held_still_in_a_degenerate_cell())
            .count() as u64;
        self.worst_cell_excess = self.worst_cell_excess.max(o.worst_cell_excess);
        for (k, v) in &m.fallbacks_by_kind {
            *self.fallbacks.entry(*k).or_default() += v;
        }
        self.at_fault_braking_for_moving += o
            .at_fault
            .iter()
            .filter(|a| a.braking_for_a_moving_obstacle())
            .count() as u64;
        if m.at_fault_collisions > 0 {
            self.at_fault_seeds.push(o.seed);
        }
        if m.collisions + m.obstacle_collisions + m.moving_obstacle_collisions > 0 {
            self.collision_seeds.push(o.seed);
        }
        if !o.cell_violations.is_empty() {
            self.cell_violation_seeds.push(o.seed);
        }
    }
}

/// Runs the scenes of `seeds` in `suite` on `threads` threads (one scene per thread at a time;
/// the outcomes do not depend on the thread count) and returns them in seed order.
pub fn run_suite(
    suite: Suite,
    seeds: impl IntoIterator<Item = u64>,
    threads: usize,
) -> Result<Vec<SceneOutcome>, SimError> {
    run_suite_with(suite, &SuiteConfig::of(suite), seeds, threads)
}

/// [`run_suite`] with the scenes [`Scene::configured`] by `config`.
pub fn run_suite_with(
    suite: Suite,
    config: &SuiteConfig,
    seeds: impl IntoIterator<Item = u64>,
    threads: usize,
) -> Result<Vec<SceneOutcome>, SimError> {
    let seeds: Vec<u64> = seeds.into_iter().collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| SimError::Threads {
            threads,
            message: e.to_string(),
        })?;
    pool.install(|| {
        seeds
            .par_iter()
            .map(|&seed| run_scene(&random_scene(seed, suite).configured(config)))
            .collect()
    })
}

/// The summary of outcomes.
pub fn summarise(outcomes: &[SceneOutcome]) -> SuiteSummary {
    let mut s = SuiteSummary::default();
    for o in outcomes {
        s.add(o);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use vrvo_planner::{
        AgentState, Cooperation, MovingObstacle, Neighbour, PlanError, PlanReport, Planner,
        StaticObstacles,
    };

    /// A planner that reports a cell around its agent but commands a velocity that leaves it.
    struct Cheat;

    impl Planner for Cheat {
        fn plan_into(
            &mut self,
            agent: &AgentState,
            _: &[Neighbour],
            _: &StaticObstacles,
            _: &[MovingObstacle],
            _: f64,
            report: &mut PlanReport,
        ) -> Result<Command, PlanError> {
            let box_ = vrvo_geometry::Aabb::around(agent.position, 0.01)?;
            report.reset();
            report.cell = vrvo_geometry::ConvexPolygon::from_aabb(&box_);
            Ok(Command::Velocity(DVec2::new(1.0, 0.0)))
        }

        fn cooperation(&self) -> Cooperation {
            Cooperation::Cell
        }
    }

    #[test]
    fn a_step_out_of_the_reported_cell_is_counted_as_a_violation() {
        let mut world = World::new(WorldConfig::default()).unwrap_or_else(|e| panic!("{e}"));
        let spec = AgentSpec {
            goal: DVec2::new(5.0, 0.0),
            ..AgentSpec::default()
        };
        world
            .add_agent_with(spec, Box::new(Cheat))
            .unwrap_or_else(|e| panic!("{e}"));
        let outcome = run_world(&mut world, 7, 3).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(outcome.cell_checks, 3);
        assert_eq!(outcome.cell_violations.len(), 3);
        // 0.1 m per step out of a box of half-side 0.01 m.
        assert!((outcome.worst_cell_excess - 0.09).abs() < 1e-12);
        assert_eq!(outcome.cell_violations[0].to, DVec2::new(0.1, 0.0));
        assert!(!outcome.cell_violations[0].held_still_in_a_degenerate_cell());
    }

    #[test]
    fn scenes_are_deterministic_and_valid_for_the_world() {
        for seed in 0..20 {
            for suite in [Suite::SingleIntegrator, Suite::DoubleIntegrator] {
                let a = random_scene(seed, suite);
                let b = random_scene(seed, suite);
                assert_eq!(a.agents, b.agents);
                assert_eq!(a.obstacles, b.obstacles);
                assert_eq!(a.moving_obstacles, b.moving_obstacles);
                assert!(
                    a.agents.len() >= 2,
                    "seed {seed}: {} agents",
                    a.agents.len()
                );
                let mut world =
                    World::new(WorldConfig::default()).unwrap_or_else(|e| panic!("{e}"));
                world
                    .set_obstacles(a.obstacles.clone())
                    .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
                world
                    .add_agents(a.agents.clone())
                    .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            }
        }
    }
}
