//! The world and its step. One module per stage of the step: planning (`plan`), deadlock
//! resolution (`deadlock`), the safety monitor (`monitor`), and the run's totals (`metrics`);
//! global guidance in `guidance`.

use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec2;
use vrvo_deadlock::{Progress, Resolver};
use vrvo_dynamics::{Command, KinematicState, Limits, StepMotion};
use vrvo_planner::{Cooperation, PlanReport, Planner, SensingError, StaticObstacles};
use vrvo_scenario::{AgentSpec, MovingObstacleSpec, PlannerKind};
use vrvo_vo::AgentNeighbors;

use crate::agent::make_planner;
use crate::error::positive;
use crate::grid::Grid;
use crate::moving::MovingObstacleState;
use crate::{Metrics, SimError};

mod deadlock;
pub use deadlock::resolution_of;
mod checks;
mod guidance;
mod plan;
mod step;
mod tally;
mod types;

#[cfg(test)]
use step::path_length;
use step::{for_each_with, slots};
pub use types::{AgentId, AgentView, Other, SimEvent, WorldConfig};

/// An agent inside the world: description, state, planner, reused buffers and accumulators.
struct Agent {
    id: AgentId,
    spec: AgentSpec,
    position: DVec2,
    velocity: DVec2,
    /// Heading (rad): a differential drive's own; the others' direction of motion, kept at rest.
    heading: f64,
    /// Angular speed (rad/s) of the last step: a differential drive's; 0 for the others.
    angular_speed: f64,
    planner: Box<dyn Planner>,
    /// The planner's [`Planner::cooperation`], asked once.
    cooperation: Cooperation,
    /// Its neighbours by count (RVO2's rule), kept across steps for the next search.
    nearest: AgentNeighbors,
    /// The bodies its planner was given in the last step, as indices into the frozen state, when
    /// deadlock resolution reads them.
    chosen: Vec<usize>,
    command: Command,
    report: PlanReport,
    plan_ns: u64,
    error: Option<SimError>,
    motion: StepMotion,
    checks: checks::Checks,
    path_length: f64,
    arrived_at: Option<f64>,
    /// Global guidance, when the world has it on and static obstacles (see `guidance.rs`).
    guide: Option<Box<vrvo_guidance::Guide>>,
    /// Where guidance sent the agent in the last step: its goal, or the next waypoint (m).
    route: DVec2,
    /// What the planner was given as its goal in the last step (m): the route, or, when the
    /// agent yields, the route moved out of a stuck neighbour's corridor.
    target: DVec2,
    /// Progress along the route, for yielding (`vrvo_deadlock::Progress`).
    progress: Progress,
}

/// A simulated world: agents with their planners and dynamics, static and moving obstacles.
///
/// One [`World::step`]:
/// 1. Freeze every agent's state; build the neighbour index (RVO2's kd-tree, and a uniform grid).
/// 2. Every agent plans from the same frozen state, in parallel when `threads > 1` (no agent sees
///    another's new state): its neighbours are the `max_neighbors` nearest within `neighbor_dist`
///    (RVO2's rule and order); V-RVO and BVC agents also get every agent that could reach their
///    cell within the step (so the neighbour relation is symmetric where safety depends on it).
/// 3. Deadlock resolution, when some agent has `deadlock = true` (`vrvo-deadlock`): from the
///    planned commands, the resolver decides per agent to keep its command, hold (brake), or take
///    this step of a swap.
/// 4. Every agent and moving obstacle moves by its exact in-step motion (for ORCA with single
///    integrators this is RVO2's `velocity = new velocity; position += velocity dt`).
/// 5. The safety monitor checks every pair that could touch over the whole step, exactly.
///
/// With [`WorldConfig::guidance`] on and static obstacles, step 2 first asks each planning agent's
/// [`vrvo_guidance::Guide`] for its target (the goal when visible, else the next visible waypoint
/// round the obstacles, grown by the agent's radius plus [`vrvo_guidance::DEFAULT_MARGIN`], inside
/// the walls); the roadmap is built once per radius. Only the planner's goal changes: arrival and
/// the metrics use the real goal. Deadlock resolution is given the route (the goal or waypoint) as
/// the agent's goal, so that it judges and swaps towards where the agent is actually heading.
pub struct World {
    config: WorldConfig,
    agents: Vec<Agent>,
    next_id: u64,
    /// The static and scripted surroundings.
    scene: Scene,
    /// The planning threads, when more than one (shared so that a step can run inside it).
    pool: Option<std::sync::Arc<rayon::ThreadPool>>,
    /// The agents' state at the start of the step, and the neighbour indexes over it.
    frozen: plan::Frozen,
    index: plan::Index,
    /// The step's motions, for the monitor (buffers reused from step to step).
    motions: checks::Motions,
    step: u64,
    time: f64,
    /// Events since the last [`World::take_events`], and the run's totals.
    log: tally::Log,
    /// Deadlock resolution: created when the first agent with `deadlock = true` is added.
    deadlock: Option<Resolver>,
    /// Observation errors of the planning agents, with the seed they are drawn from.
    sensing: Option<(SensingError, u64)>,
}

/// What the agents move among: static obstacles (with their guidance roadmaps) and scripted
/// moving obstacles.
#[derive(Default)]
struct Scene {
    obstacle_polygons: Vec<Vec<DVec2>>,
    obstacles: StaticObstacles,
    moving: Vec<MovingObstacleState>,
    /// The moving obstacles' motions in this step.
    motions: Vec<StepMotion>,
    /// Guidance roadmaps, one per agent radius.
    roadmaps: guidance::Roadmaps,
}

impl World {
    /// An empty world. Errors for a non-positive `dt` or goal tolerance, zero threads, or a thread
    /// pool that cannot start.
    pub fn new(config: WorldConfig) -> Result<Self, SimError> {
        positive("dt", config.dt)?;
        positive("goal_tolerance", config.goal_tolerance)?;
        if config.threads == 0 {
            return Err(SimError::BadParameter {
                what: "threads",
                value: 0.0,
            });
        }
        let pool = if config.threads > 1 {
            Some(std::sync::Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(config.threads)
                    .build()
                    .map_err(|e| SimError::Threads {
                        threads: config.threads,
                        message: e.to_string(),
                    })?,
            ))
        } else {
            None
        };
        Ok(Self {
            config,
            agents: Vec::new(),
            next_id: 0,
            scene: Scene::default(),
            pool,
            frozen: plan::Frozen::default(),
            index: plan::Index::default(),
            motions: checks::Motions::default(),
            step: 0,
            time: 0.0,
            log: tally::Log::default(),
            deadlock: None,
            sensing: None,
        })
    }

    /// Runs `f` once on each thread that steps plan on, and returns when every run has returned:
    /// on each thread of the world's pool when [`WorldConfig::threads`] is more than one, else on
    /// the calling thread (where the steps then run). For per-thread setup that a step's work
    /// should see, such as a profiler's or an allocation counter's thread-local state.
    pub fn on_each_thread(&self, f: impl Fn() + Sync) {
        match &self.pool {
            Some(pool) => {
                pool.broadcast(|_| f());
            }
            None => f(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// Turns the continuous-time safety monitor on or off from the next step on (see
    /// [`WorldConfig::monitor`]); the metrics count what it checked while it was on.
    pub fn set_monitor(&mut self, on: bool) {
        self.config.monitor = on;
    }

    /// Adds an agent with the planner its `spec` names. Errors for invalid values, or a start that
    /// overlaps an agent already in the world (touching is allowed).
    pub fn add_agent(&mut self, spec: AgentSpec) -> Result<AgentId, SimError> {
        let id = AgentId(self.next_id);
        let planner = make_planner(&spec, self.config.bounds).map_err(|source| SimError::Plan {
            agent: id.0,
            source,
        })?;
        self.insert(spec, planner)
    }

    /// Adds an agent driven by a planner of your own. The `planner` field of `spec` is then only a
    /// label for the metrics: the planner's [`Planner::cooperation`] decides how other agents treat
    /// this one, which bodies it is given, and whether it takes part in deadlock resolution.
    pub fn add_agent_with(
        &mut self,
        spec: AgentSpec,
        planner: Box<dyn Planner>,
    ) -> Result<AgentId, SimError> {
        self.insert(spec, planner)
    }

    /// Adds many agents at once, each with the planner its spec names, checking overlaps with a
    /// grid (O(N), where repeated [`World::add_agent`] calls are O(N²)). Either all are added or,
    /// on an error, none.
    pub fn add_agents(&mut self, specs: Vec<AgentSpec>) -> Result<Vec<AgentId>, SimError> {
        let first = self.agents.len();
        let positions: Vec<DVec2> = self
            .agents
            .iter()
            .map(|a| a.position)
            .chain(specs.iter().map(|s| s.position))
            .collect();
        let radii: Vec<f64> = self
            .agents
            .iter()
            .map(|a| a.spec.radius)
            .chain(specs.iter().map(|s| s.radius))
            .collect();
        let max_radius = radii.iter().copied().fold(0.0, f64::max);
        if positions.iter().all(|p| p.is_finite()) && max_radius.is_finite() {
            let mut grid = Grid::default();
            grid.build(&positions, (2.0 * max_radius).max(0.1));
            for k in first..positions.len() {
                let mut clash = None;
                grid.for_each_near(positions[k], radii[k] + max_radius, |j| {
                    let overlap = positions[j].distance(positions[k])
                        < radii[j] + radii[k] - vrvo_geometry::EPSILON;
                    if j < k && overlap && clash.is_none() {
                        clash = Some(j);
                    }
                });
                if let Some(j) = clash {
                    return Err(SimError::Overlap {
                        new: self.next_id + (k - first) as u64,
                        existing: if j < first {
                            self.agents[j].id.0
                        } else {
                            self.next_id + (j - first) as u64
                        },
                        position: positions[k].to_array(),
                    });
                }
            }
        }
        let mut planners = Vec::with_capacity(specs.len());
        for (k, spec) in specs.iter().enumerate() {
            let agent = self.next_id + k as u64;
            planners.push(
                make_planner(spec, self.config.bounds)
                    .map_err(|source| SimError::Plan { agent, source })?,
            );
            check_spec(spec)?;
            self.ensure_resolver(spec)?;
        }
        Ok(specs
            .into_iter()
            .zip(planners)
            .map(|(spec, planner)| self.push(spec, planner))
            .collect())
    }

    fn insert(&mut self, spec: AgentSpec, planner: Box<dyn Planner>) -> Result<AgentId, SimError> {
        let id = AgentId(self.next_id);
        check_spec(&spec)?;
        if let Some(other) = self.agents.iter().find(|a| {
            a.position.distance(spec.position)
                < a.spec.radius + spec.radius - vrvo_geometry::EPSILON
        }) {
            return Err(SimError::Overlap {
                new: id.0,
                existing: other.id.0,
                position: spec.position.to_array(),
            });
        }
        self.ensure_resolver(&spec)?;
        Ok(self.push(spec, planner))
    }

    fn push(&mut self, spec: AgentSpec, planner: Box<dyn Planner>) -> AgentId {
        let id = AgentId(self.next_id);
        self.next_id += 1;
        self.agents.push(Agent {
            id,
            position: spec.position,
            velocity: spec.velocity,
            heading: spec.initial_heading(),
            angular_speed: 0.0,
            nearest: AgentNeighbors::new(spec.max_neighbors),
            cooperation: planner.cooperation(),
            planner,
            chosen: Vec::new(),
            command: Command::Brake,
            report: PlanReport::default(),
            plan_ns: 0,
            error: None,
            motion: StepMotion::Linear {
                start: spec.position,
                velocity: DVec2::ZERO,
                duration: self.config.dt,
            },
            checks: checks::Checks::default(),
            path_length: 0.0,
            arrived_at: None,
            guide: None,
            route: spec.goal,
            target: spec.goal,
            progress: Progress::default(),
            spec,
        });
        id
    }

    /// Removes an agent. The per-agent metrics (arrivals, path lengths) then cover the agents
    /// present; its collisions so far stay counted.
    pub fn remove_agent(&mut self, id: AgentId) -> Result<(), SimError> {
        let k = self
            .agents
            .iter()
            .position(|a| a.id == id)
            .ok_or(SimError::UnknownAgent(id.0))?;
        self.agents.remove(k);
        Ok(())
    }

    /// Gives agent `id` the planner of `kind` from its next step on, with the parameters of its
    /// description; its state, goal, path length and records stay. [`PlannerKind::None`] declares
    /// it **non-cooperating**: it drives straight to its goal and avoids no one, and every other
    /// agent plans around it as a moving obstacle, V-RVO and BVC agents with the passive-safety
    /// rule (they keep clear of wherever it can be until they stand still); ORCA agents, as in
    /// RVO2, still take only their half ([`vrvo_planner::Cooperation::Reciprocal`]), so among
    /// ORCA agents a non-cooperating one is not safe to be near. It leaves deadlock resolution.
    /// Errors for an unknown id, or when the planner cannot be made from the description.
    pub fn set_planner(&mut self, id: AgentId, kind: PlannerKind) -> Result<(), SimError> {
        self.respec(id, |spec| spec.planner = kind)
    }

    /// Sets agent `id`'s share, in `(0, 1]`, of each pair's avoidance when it plans with ORCA
    /// (RVO2's 1/2 by default; the scenario key `avoidance_share`) from its next step on: its line
    /// against each neighbour passes through `v + share * u` instead of `v + u / 2`
    /// (`vrvo_planner::OrcaConfig::avoidance_share`). ORCA's guarantee for a pair holds when the
    /// two shares add up to at least 1: 0.2 against 0.8 makes the first give way less, a
    /// priority. V-RVO and BVC do not use it: their cells are split at the midpoint of each gap,
    /// which one side alone cannot move without losing the guarantee. Errors for an unknown id
    /// or a share outside `(0, 1]`; nothing changes then.
    pub fn set_avoidance_share(&mut self, id: AgentId, share: f64) -> Result<(), SimError> {
        vrvo_planner::check_share("avoidance_share", share).map_err(|source| SimError::Plan {
            agent: id.0,
            source,
        })?;
        self.respec(id, |spec| spec.avoidance_share = share)
    }

    /// Changes agent `id`'s description by `change` and gives it the planner made from it; on an
    /// error nothing changes.
    fn respec(&mut self, id: AgentId, change: impl FnOnce(&mut AgentSpec)) -> Result<(), SimError> {
        let k = self
            .agents
            .iter()
            .position(|a| a.id == id)
            .ok_or(SimError::UnknownAgent(id.0))?;
        let mut spec = self.agents[k].spec.clone();
        change(&mut spec);
        let planner = make_planner(&spec, self.config.bounds).map_err(|source| SimError::Plan {
            agent: id.0,
            source,
        })?;
        self.ensure_resolver(&spec)?;
        let a = &mut self.agents[k];
        a.cooperation = planner.cooperation();
        a.planner = planner;
        a.spec = spec;
        Ok(())
    }

    /// Gives agent `id` a new goal (m). Its route is planned anew (with guidance), and its
    /// arrival time and yielding's progress start afresh; nothing else of the run changes (its
    /// path length, the collisions so far, its deadlock record). Errors for an unknown id or a
    /// non-finite goal.
    pub fn set_goal(&mut self, id: AgentId, goal: DVec2) -> Result<(), SimError> {
        if !goal.is_finite() {
            return Err(SimError::NonFinite {
                what: "agent goal".into(),
            });
        }
        let a = self
            .agents
            .iter_mut()
            .find(|a| a.id == id)
            .ok_or(SimError::UnknownAgent(id.0))?;
        a.spec.goal = goal;
        a.route = goal;
        a.target = goal;
        a.guide = None;
        a.progress = Progress::default();
        a.arrived_at = None;
        Ok(())
    }

    /// Gives every planning agent bounded errors in what it observes of the bodies it plans around
    /// ([`vrvo_planner::Surroundings::observe`]): at each step, for each observer and each of its
    /// inputs, a position error uniform in the disc of radius `error.position` (m) and a velocity
    /// error uniform in the disc of radius `error.velocity` (m/s), drawn from `seed`, the step,
    /// the observer's id and the input's rank (so a run is the same for any thread count). With
    /// `error.margin`, the planners keep their cells' guarantee for every such error. Bounds of
    /// zero: exact sensing, as without this call. The safety monitor checks the true states.
    pub fn set_sensing(&mut self, error: SensingError, seed: u64) {
        let exact = error.position == 0.0 && error.velocity == 0.0;
        self.sensing = (!exact).then_some((error, seed));
    }

    /// Sets the static obstacles (convex polygons, either orientation, m).
    pub fn set_obstacles(&mut self, polygons: Vec<Vec<DVec2>>) -> Result<(), SimError> {
        self.scene.obstacles =
            StaticObstacles::from_polygons(&polygons).map_err(SimError::Obstacles)?;
        self.scene.obstacle_polygons = polygons;
        self.clear_guidance();
        Ok(())
    }

    /// Adds a scripted moving obstacle; returns its index.
    pub fn add_moving_obstacle(&mut self, spec: MovingObstacleSpec) -> Result<usize, SimError> {
        self.scene.moving.push(MovingObstacleState::new(spec)?);
        Ok(self.scene.moving.len() - 1)
    }

    /// The agents, in order of addition.
    pub fn agents(&self) -> impl ExactSizeIterator<Item = AgentView<'_>> + '_ {
        let tol = self.config.goal_tolerance;
        self.agents.iter().map(move |a| AgentView {
            id: a.id,
            spec: &a.spec,
            position: a.position,
            velocity: a.velocity,
            heading: a.heading,
            motion: a.motion,
            arrived: a.position.distance(a.spec.goal) <= tol,
            report: &a.report,
            command: a.command,
            target: a.target,
            route: a.route,
            requesting: a.progress.requesting(),
        })
    }

    /// The moving obstacles.
    pub fn moving_obstacles(&self) -> &[MovingObstacleState] {
        &self.scene.moving
    }

    /// The static obstacle polygons, as given.
    pub fn obstacle_polygons(&self) -> &[Vec<DVec2>] {
        &self.scene.obstacle_polygons
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Whether every agent is within the goal tolerance.
    pub fn all_arrived(&self) -> bool {
        self.agents().all(|a| a.arrived)
    }

    /// Takes the events recorded since the last call.
    pub fn take_events(&mut self) -> Vec<SimEvent> {
        self.log.take_events()
    }

    /// The events recorded since the last [`World::take_events`] or [`World::clear_events`].
    pub fn events(&self) -> &[SimEvent] {
        &self.log.events
    }

    /// Forgets the events recorded so far, keeping their buffer: a caller that reads
    /// [`World::events`] after every step and then clears them steps without allocating.
    pub fn clear_events(&mut self) {
        self.log.events.clear();
    }

    /// Steps until every agent has arrived (checked before each step, as RVO2's examples do) or
    /// `max_steps` steps have run; returns the metrics.
    pub fn run(&mut self, max_steps: u64) -> Result<Metrics, SimError> {
        while self.step < max_steps && !self.all_arrived() {
            self.step()?;
        }
        Ok(self.metrics())
    }
}

/// Checks the values of an agent's description.
fn check_spec(spec: &AgentSpec) -> Result<(), SimError> {
    for (what, v) in [
        ("agent position", spec.position),
        ("agent goal", spec.goal),
        ("agent velocity", spec.velocity),
    ] {
        if !v.is_finite() {
            return Err(SimError::NonFinite { what: what.into() });
        }
    }
    positive("agent radius", spec.radius)?;
    positive("agent max_speed", spec.max_speed)?;
    positive("agent max_accel", spec.max_accel)?;
    positive("agent neighbor_dist", spec.neighbor_dist)
}

#[cfg(test)]
mod tests;
