//! The world and its step. One module per stage of the step: planning (`plan`), deadlock
//! resolution (`deadlock`), the safety monitor (`monitor`), and the run's totals (`metrics`);
//! global guidance in `guidance`.

use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec2;
use vrvo_deadlock::{Cause, Mode, Progress, Resolver};
use vrvo_dynamics::{Command, KinematicState, Limits, StepMotion};
use vrvo_geometry::Aabb;
use vrvo_planner::{Cooperation, FallbackKind, PlanReport, Planner, SensingError, StaticObstacles};
use vrvo_scenario::{AgentSpec, MovingObstacleSpec};
use vrvo_vo::AgentNeighbors;

use crate::agent::make_planner;
use crate::error::positive;
use crate::grid::Grid;
use crate::moving::MovingObstacleState;
use crate::{Metrics, SimError};

mod deadlock;
pub use deadlock::resolution_of;
mod guidance;
mod metrics;
mod monitor;
mod plan;

/// Settings of a world.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldConfig {
    /// Name of the scenario (for the metrics).
    pub name: String,
    /// Time step (s).
    pub dt: f64,
    /// An agent has arrived when its centre is within this distance of its goal (m). Default 0.05.
    pub goal_tolerance: f64,
    /// Workspace walls (m): V-RVO and BVC cells are clipped by them. ORCA does not see them
    /// (RVO2 has no walls); give walls as obstacles for ORCA.
    pub bounds: Option<Aabb>,
    /// Planning threads (1 = in the calling thread). Results are bit-for-bit the same for any count.
    pub threads: usize,
    /// Global guidance around the static obstacles (`vrvo-guidance`): each planning agent plans
    /// towards the next visible waypoint of a shortest path to its goal instead of the goal itself
    /// (see [`World`]). Default on; it changes nothing in a world without static obstacles.
    pub guidance: bool,
    /// The continuous-time safety monitor (step 5 of [`World`]). Default on. Off, a step skips
    /// it, for a caller that checks safety itself: nothing else changes (the same plans, motions
    /// and trajectories), but nothing is checked, so the metrics count no collisions and no
    /// clearances, and no collision events are written.
    pub monitor: bool,
}

impl Default for WorldConfig {
    /// The paper's step (0.1 s), 0.05 m goal tolerance, no walls, one thread, guidance and the
    /// safety monitor on.
    fn default() -> Self {
        Self {
            name: "world".into(),
            dt: 0.1,
            goal_tolerance: 0.05,
            bounds: None,
            threads: 1,
            guidance: true,
            monitor: true,
        }
    }
}

/// A stable agent identifier: ids are given in order of addition and never reused.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
pub struct AgentId(pub u64);

/// What an agent collided with.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum Other {
    /// Another agent.
    Agent(AgentId),
    /// The static obstacle with this index.
    StaticObstacle(usize),
    /// The moving obstacle with this index.
    MovingObstacle(usize),
}

/// Something that happened in a step, for logs and tests.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum SimEvent {
    /// A collision found by the continuous-time monitor.
    Collision {
        /// Step number (the step during which it happened, counting from 0).
        step: u64,
        /// Time of the least clearance (s since the start of the run).
        time: f64,
        /// The agent.
        agent: AgentId,
        /// What it collided with.
        other: Other,
        /// Least clearance in the step (m, negative).
        clearance: f64,
        /// Where (m).
        point: DVec2,
        /// Whether a planning agent of the pair was moving towards the other at first contact.
        at_fault: bool,
    },
    /// Deadlock resolution changed an agent's mode (see `vrvo_deadlock::ModeChange`). A swap's
    /// start is also recorded for its initiator (`Deadlock → Deadlock`, with the partner), and an
    /// agent that gives up as `Default → Default` with cause `GaveUp`.
    Mode {
        /// Step number.
        step: u64,
        /// The agent.
        agent: AgentId,
        /// Mode before.
        from: Mode,
        /// Mode after.
        to: Mode,
        /// The other agent of the swap (for a held agent: the swap's initiator), if any.
        partner: Option<AgentId>,
        /// Why.
        cause: Cause,
    },
    /// A planner used a fallback.
    Fallback {
        /// Step number.
        step: u64,
        /// The agent.
        agent: AgentId,
        /// Which fallback.
        kind: FallbackKind,
    },
}

/// One agent as seen from outside the world.
#[derive(Debug, Clone, Copy)]
pub struct AgentView<'a> {
    /// Its id.
    pub id: AgentId,
    /// Its description (start, goal, limits, planner).
    pub spec: &'a AgentSpec,
    /// Current position (m).
    pub position: DVec2,
    /// Current velocity (m/s).
    pub velocity: DVec2,
    /// Whether it is within the goal tolerance now.
    pub arrived: bool,
    /// What its planner reported in the last step (the cell it planned in, `p_rvo`, ...).
    pub report: &'a PlanReport,
    /// The command it applied in the last step.
    pub command: Command,
    /// The point its planner planned towards in the last step (m): its goal, or with guidance
    /// the waypoint it was given, moved aside when it yielded to a stuck neighbour (its goal
    /// before the first step).
    pub target: DVec2,
    /// Where guidance sent it in the last step (m): its goal, or the next waypoint round the
    /// static obstacles (its goal before the first step).
    pub route: DVec2,
    /// Whether it is asking its neighbours for way (yielding, `vrvo_deadlock::Progress`).
    pub requesting: bool,
}

/// An agent inside the world: description, state, planner, reused buffers and accumulators.
struct Agent {
    id: AgentId,
    spec: AgentSpec,
    position: DVec2,
    velocity: DVec2,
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
    checks: monitor::Checks,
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
    motions: monitor::Motions,
    step: u64,
    time: f64,
    /// Events since the last [`World::take_events`], and the run's totals.
    log: metrics::Log,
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
            motions: monitor::Motions::default(),
            step: 0,
            time: 0.0,
            log: metrics::Log::default(),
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
            checks: monitor::Checks::default(),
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

    /// Advances the world by one step of `dt` (see the type docs for the order).
    ///
    /// With more than one thread, the whole step runs inside the pool, so that its parallel
    /// stages hand the pool one job per step, not one per stage: rayon's queue allocates a block
    /// per 63 jobs handed to it, and this is the step's only allocation in the steady state.
    pub fn step(&mut self) -> Result<(), SimError> {
        match self.pool.clone() {
            Some(pool) => pool.install(|| self.step_stages()),
            None => self.step_stages(),
        }
    }

    /// [`World::step`], in the calling thread or a pool thread.
    fn step_stages(&mut self) -> Result<(), SimError> {
        self.ensure_guides()?;
        let dt = self.config.dt;
        let params = self.deadlock.as_ref().map(|r| *r.params());

        // Plan, every agent from the same frozen state.
        let frozen = &mut self.frozen;
        let shared_pool = self.pool.clone();
        let pool = shared_pool.as_deref();
        frozen.refill(
            pool,
            &mut self.agents,
            &self.scene.moving,
            dt,
            params.as_ref(),
        );
        let frozen = &self.frozen;
        self.index.build(frozen, pool);
        let frame = plan::Frame {
            frozen,
            index: &self.index,
            obstacles: &self.scene.obstacles,
            dt,
            keep_chosen: self.deadlock.is_some(),
            sensing: self.sensing.as_ref().map(|(e, seed)| (e, *seed, self.step)),
            deadlock: params.unwrap_or_default(),
        };
        // Without deadlock resolution nothing changes a command between planning and moving, so
        // each agent moves in the same pass as it plans (one visit of its memory, not two).
        let resolving = self.deadlock.is_some();
        let n = self.agents.len();
        let moved = self.motions.slots(n);
        let failed = AtomicBool::new(false);
        for_each_with(pool, &mut self.agents, moved, |i, a, m| {
            plan::plan_agent(i, a, &frame);
            if !resolving && a.error.is_none() {
                move_agent(a, dt, m);
            }
            note_error(a, &failed);
        });
        first_error(&mut self.agents, &failed)?;

        // Deadlock resolution: after planning, before moving. Held agents brake, swapping agents
        // take the swap's command; the monitor below checks every motion as before.
        let scene = &mut self.scene;
        scene.motions.clear();
        scene
            .motions
            .extend(scene.moving.iter().map(|m| m.motion(dt)));
        if resolving {
            self.resolve_deadlocks()?;
            let moved = self.motions.slots(n);
            for_each_with(pool, &mut self.agents, moved, |_, a, m| {
                move_agent(a, dt, m);
                note_error(a, &failed);
            });
            first_error(&mut self.agents, &failed)?;
        }

        // Check the whole step, and advance each agent once its own checks are done (the others
        // are checked against the frozen state and the step's motions, not against it).
        let end_time = self.time + dt;
        let tol = self.config.goal_tolerance;
        let frame = monitor::Frame {
            frozen: &self.frozen,
            index: &self.index,
            scene: &self.scene,
        };
        let then = |a: &mut Agent| advance(a, end_time, tol);
        self.motions.check_all(
            pool,
            &mut self.agents,
            self.config.monitor,
            frame,
            &mut self.log.step,
            then,
        );
        self.log.record(self.step, self.time, &mut self.agents);
        if let Some(p) = params {
            deadlock::observe_progress(&mut self.agents, &self.frozen, tol, &p);
        }
        for (m, motion) in self.scene.moving.iter_mut().zip(&self.scene.motions) {
            m.advance(motion, dt);
        }
        self.step += 1;
        self.time = self.step as f64 * dt;
        Ok(())
    }
}

/// Step 4 for one agent: its exact motion over the step of `dt` (s) under its command, also
/// written to `moved` for the monitor.
fn move_agent(a: &mut Agent, dt: f64, moved: &mut monitor::Moved) {
    let state = KinematicState::new(a.position, a.velocity);
    let limits = Limits {
        max_speed: a.spec.max_speed,
        max_accel: a.spec.max_accel,
    };
    match a.spec.dynamics.motion(&state, &a.command, &limits, dt) {
        Ok(m) => {
            a.motion = m;
            *moved = monitor::Moved::new(m, a.spec.radius);
        }
        Err(source) => {
            a.error = Some(SimError::Dynamics {
                agent: a.id.0,
                source,
            })
        }
    }
}

/// Step 6 for one agent: it moves to the end of its motion (arriving at `end_time` s if that is
/// within `tol` m of its goal).
fn advance(a: &mut Agent, end_time: f64, tol: f64) {
    let end = a.motion.end_state();
    a.path_length += path_length(&a.motion);
    a.position = end.position;
    a.velocity = end.velocity;
    if a.arrived_at.is_none() && a.position.distance(a.spec.goal) <= tol {
        a.arrived_at = Some(end_time);
    }
}

/// Runs `f` on every agent with its index and its slot of `slots` (one per agent), on the pool's
/// threads when there is one: each parallel stage of a step is one such pass.
fn for_each_with<T: Send>(
    pool: Option<&rayon::ThreadPool>,
    agents: &mut [Agent],
    slots: &mut [T],
    f: impl Fn(usize, &mut Agent, &mut T) + Send + Sync,
) {
    use rayon::prelude::*;
    match pool {
        Some(pool) => pool.install(|| {
            (agents, slots)
                .into_par_iter()
                .enumerate()
                .for_each(|(i, (a, t))| f(i, a, t))
        }),
        None => agents
            .iter_mut()
            .zip(slots)
            .enumerate()
            .for_each(|(i, (a, t))| f(i, a, t)),
    }
}

/// `v` with one slot per agent (`n`), each to be overwritten by the next pass: the buffer keeps
/// its memory from step to step; `pad` fills the slots of agents added since the last step.
fn slots<T: Clone>(v: &mut Vec<T>, n: usize, pad: T) -> &mut [T] {
    v.resize(n, pad);
    v
}

/// Notes in `failed` whether agent `a` met an error in this pass, so that the serial search of
/// [`first_error`] runs only when one did (it would otherwise read every agent once more).
fn note_error(a: &Agent, failed: &AtomicBool) {
    if a.error.is_some() {
        failed.store(true, Ordering::Relaxed);
    }
}

/// The first error an agent met in the last stage (when `failed` says one did), taken out of it.
fn first_error(agents: &mut [Agent], failed: &AtomicBool) -> Result<(), SimError> {
    if !failed.load(Ordering::Relaxed) {
        return Ok(());
    }
    match agents.iter_mut().find_map(|a| a.error.take()) {
        Some(e) => Err(e),
        None => Ok(()),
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

/// The length of the path of a motion (m): exact for the straight motions (constant velocity, and
/// braking, which never turns back), from 16 chords for constant acceleration.
fn path_length(m: &StepMotion) -> f64 {
    match *m {
        StepMotion::Linear {
            velocity, duration, ..
        } => return velocity.length() * duration,
        StepMotion::Braking { start, .. } => return m.end_state().position.distance(start),
        _ => {}
    }
    let mut prev = m.position_at(0.0);
    m.sample_positions(16).skip(1).fold(0.0, |sum, p| {
        let d = p.distance(prev);
        prev = p;
        sum + d
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use vrvo_scenario::PlannerKind;

    /// After every step of `w`, each agent's neighbours are those of a search of the world's tree
    /// over the whole range, from the positions the step planned from.
    fn assert_neighbours_are_rvo2s(w: &mut World, steps: usize) {
        for step in 0..steps {
            let positions: Vec<DVec2> = w.agents.iter().map(|a| a.position).collect();
            w.step().unwrap();
            for (i, a) in w.agents.iter().enumerate() {
                let mut full = AgentNeighbors::new(a.spec.max_neighbors);
                let range_sq = a.spec.neighbor_dist * a.spec.neighbor_dist;
                w.index.tree().query(&positions, i, range_sq, &mut full);
                assert_eq!(a.nearest, full, "agent {i} at step {step}");
            }
        }
    }

    #[test]
    fn neighbours_searched_near_last_steps_are_rvo2s_over_the_whole_range() {
        // A random crowd (no ties), and a square lattice at rest with every distance repeated
        // (the ties RVO2's tree order decides), with ORCA and V-RVO.
        for planner in [PlannerKind::Orca, PlannerKind::Vrvo] {
            let mut w = crate::crowd_world(400, planner, 1).unwrap();
            assert_neighbours_are_rvo2s(&mut w, 10);
            let mut w = World::new(WorldConfig::default()).unwrap();
            w.add_agents(
                (0..100)
                    .map(|k| AgentSpec {
                        position: DVec2::new((k % 10) as f64, (k / 10) as f64),
                        goal: DVec2::new((k % 10) as f64, (k / 10) as f64),
                        planner,
                        ..AgentSpec::default()
                    })
                    .collect(),
            )
            .unwrap();
            assert_neighbours_are_rvo2s(&mut w, 3);
        }
    }

    #[test]
    fn path_length_is_exact_for_straight_motions_and_close_for_curved_ones() {
        let start = DVec2::new(1.0, 2.0);
        let linear = StepMotion::Linear {
            start,
            velocity: DVec2::new(3.0, 4.0),
            duration: 0.1,
        };
        assert!((path_length(&linear) - 0.5).abs() < 1e-15);
        // 2 m/s braking at 4 m/s² stops after 0.5 m, within the 1 s step.
        let braking = StepMotion::Braking {
            start,
            velocity: DVec2::new(0.0, -2.0),
            decel: 4.0,
            duration: 1.0,
        };
        assert!((path_length(&braking) - 0.5).abs() < 1e-15);
        // Accelerating across the velocity: 16 chords fall short of the arc length (Simpson's
        // rule on 10,000 pieces) by less than 1e-3 m.
        let curved = StepMotion::ConstantAcceleration {
            start,
            velocity: DVec2::new(1.0, 0.0),
            accel: DVec2::new(0.0, 2.0),
            duration: 1.0,
        };
        let n = 10_000;
        let exact: f64 = (0..n)
            .map(|k| {
                let speed = |t: f64| DVec2::new(1.0, 2.0 * t).length();
                let (t0, t1) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
                (t1 - t0) / 6.0 * (speed(t0) + 4.0 * speed(0.5 * (t0 + t1)) + speed(t1))
            })
            .sum();
        let got = path_length(&curved);
        assert!(got <= exact && exact - got < 1e-3, "{got} against {exact}");
    }
}
