//! The world and its step.

use std::collections::{BTreeMap, BTreeSet};
use std::time::Instant;

use glam::DVec2;
use rayon::prelude::*;
use vrvo_deadlock::{
    yield_goal, AgentInput, Cause, DeadlockParams, Directive, Environment, Mode, ObstacleInput,
    Progress, Resolution, Resolver, YieldAgent, YieldParams,
};
use vrvo_dynamics::{
    stopping_distance, Command, DoubleIntegrator, Dynamics, KinematicState, Limits,
    SingleIntegrator, StepMotion,
};
use vrvo_geometry::Aabb;
use vrvo_planner::{
    preferred_velocity, AgentState, Fallback, MovingObstacle, Neighbour, PlanReport, Planner,
    StaticObstacles,
};
use vrvo_scenario::{AgentSpec, DynamicsKind, MovingObstacleSpec, PlannerKind};
use vrvo_vo::{AgentKdTree, AgentNeighbors};

use crate::agent::{cooperates, deadlock_dynamics, make_planner};
use crate::error::positive;
use crate::grid::Grid;
use crate::monitor::{check_pair, obstacle_clearance, PairCheck, MONITOR_MARGIN};
use crate::moving::MovingObstacleState;
use crate::{Metrics, SimError};

mod guidance;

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
}

impl Default for WorldConfig {
    /// The paper's step (0.1 s), 0.05 m goal tolerance, no walls, one thread, guidance on.
    fn default() -> Self {
        Self {
            name: "world".into(),
            dt: 0.1,
            goal_tolerance: 0.05,
            bounds: None,
            threads: 1,
            guidance: true,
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
        /// Which fallback (see [`fallback_name`]).
        kind: &'static str,
    },
}

/// A short name for a fallback, as counted in [`Metrics::fallbacks_by_kind`].
pub fn fallback_name(f: &Fallback) -> &'static str {
    match f {
        Fallback::AllBlocked => "all_blocked",
        Fallback::DegenerateCell => "degenerate_cell",
        Fallback::NoCell(_) => "no_cell",
        Fallback::NoSafePlan => "no_safe_plan",
        Fallback::OrcaInfeasible => "orca_infeasible",
    }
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
}

/// An agent inside the world: description, state, planner, reused buffers and accumulators.
struct Agent {
    id: AgentId,
    spec: AgentSpec,
    position: DVec2,
    velocity: DVec2,
    planner: Option<Box<dyn Planner>>,
    nearest: AgentNeighbors,
    extra: Vec<(f64, usize)>,
    neighbours: Vec<Neighbour>,
    moving: Vec<MovingObstacle>,
    command: Command,
    report: PlanReport,
    plan_ns: u64,
    error: Option<SimError>,
    motion: StepMotion,
    checks: Checks,
    path_length: f64,
    arrived_at: Option<f64>,
    /// Global guidance, when the world has it on and static obstacles (see `guidance.rs`).
    guide: Option<vrvo_guidance::Guide>,
    /// Where guidance sent the agent in the last step: its goal, or the next waypoint (m).
    route: DVec2,
    /// What the planner was given as its goal in the last step (m): the route, or, when the
    /// agent yields, the route moved out of a stuck neighbour's corridor.
    target: DVec2,
    /// Progress along the route, for yielding (`vrvo_deadlock::Progress`).
    progress: Progress,
}

/// What the monitor found for one agent in one step (pairs with higher-index agents only).
#[derive(Default)]
struct Checks {
    min_clearance: Option<f64>,
    min_obstacle_clearance: Option<f64>,
    collisions: Vec<(Other, PairCheck, bool)>,
}

/// The frozen state of every agent at the start of a step: what every planner sees.
#[derive(Clone, Copy)]
struct Snap {
    position: DVec2,
    velocity: DVec2,
    radius: f64,
    max_accel: f64,
    planner: PlannerKind,
    /// How far the agent can get in this step, plus (double integrator) its braking distance after it (m).
    reach: f64,
    /// Upper bound on its travel within this step (m).
    travel: f64,
    /// What it planned towards in the last step (m): for a requester, the end of its corridor.
    goal: DVec2,
    /// Whether it resolves deadlocks by yielding.
    yields: bool,
    /// Whether it is asking for way (yielding agents only).
    requesting: bool,
}

/// Shared, read-only inputs of a step.
struct Frame<'a> {
    snaps: &'a [Snap],
    positions: &'a [DVec2],
    tree: &'a AgentKdTree,
    grid: &'a Grid,
    moving: &'a [MovingObstacle],
    obstacles: &'a StaticObstacles,
    dt: f64,
    max_radius: f64,
    max_reach: f64,
    /// [`World`]'s `moved`.
    moved: f64,
    /// Parameters of yielding.
    yielding: YieldParams,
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
    obstacle_polygons: Vec<Vec<DVec2>>,
    obstacles: StaticObstacles,
    moving: Vec<MovingObstacleState>,
    pool: Option<rayon::ThreadPool>,
    tree: AgentKdTree,
    grid: Grid,
    /// The farthest any agent moved in the last step (m); infinite before the first. It bounds how
    /// much farther an agent's neighbours can be now than when they were last found.
    moved: f64,
    step: u64,
    time: f64,
    events: Vec<SimEvent>,
    tally: Tally,
    /// Deadlock resolution: created when the first agent with `deadlock = true` is added.
    deadlock: Option<Resolver>,
    /// Guidance roadmaps, one per agent radius.
    roadmaps: guidance::Roadmaps,
}

/// Run totals.
#[derive(Default)]
struct Tally {
    collisions: u64,
    pairs: BTreeSet<(AgentId, AgentId)>,
    at_fault: u64,
    obstacle_collisions: u64,
    moving_obstacle_collisions: u64,
    min_clearance: Option<f64>,
    min_obstacle_clearance: Option<f64>,
    fallbacks: BTreeMap<String, u64>,
    plan_ns: u128,
    agent_steps: u64,
}

fn min_opt(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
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
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(config.threads)
                    .build()
                    .map_err(|e| SimError::Threads {
                        threads: config.threads,
                        message: e.to_string(),
                    })?,
            )
        } else {
            None
        };
        Ok(Self {
            config,
            agents: Vec::new(),
            next_id: 0,
            obstacle_polygons: Vec::new(),
            obstacles: StaticObstacles::new(),
            moving: Vec::new(),
            pool,
            tree: AgentKdTree::new(),
            grid: Grid::default(),
            moved: f64::INFINITY,
            step: 0,
            time: 0.0,
            events: Vec::new(),
            tally: Tally::default(),
            deadlock: None,
            roadmaps: guidance::Roadmaps::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.config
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

    /// Adds an agent driven by a planner of your own (the `planner` field of `spec` is then only a
    /// label; it decides how other agents treat this one).
    pub fn add_agent_with(
        &mut self,
        spec: AgentSpec,
        planner: Box<dyn Planner>,
    ) -> Result<AgentId, SimError> {
        self.insert(spec, Some(planner))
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

    fn insert(
        &mut self,
        spec: AgentSpec,
        planner: Option<Box<dyn Planner>>,
    ) -> Result<AgentId, SimError> {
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

    /// Creates the deadlock resolver the first time an agent asks for resolution.
    fn ensure_resolver(&mut self, spec: &AgentSpec) -> Result<(), SimError> {
        if spec.deadlock && self.deadlock.is_none() {
            self.deadlock = Some(Resolver::new(DeadlockParams {
                eps_p: self.config.goal_tolerance,
                ..DeadlockParams::default()
            })?);
        }
        Ok(())
    }

    fn push(&mut self, spec: AgentSpec, planner: Option<Box<dyn Planner>>) -> AgentId {
        let id = AgentId(self.next_id);
        self.next_id += 1;
        self.agents.push(Agent {
            id,
            position: spec.position,
            velocity: spec.velocity,
            nearest: AgentNeighbors::new(spec.max_neighbors),
            planner,
            extra: Vec::new(),
            neighbours: Vec::new(),
            moving: Vec::new(),
            command: Command::Brake,
            report: PlanReport::default(),
            plan_ns: 0,
            error: None,
            motion: StepMotion::Linear {
                start: spec.position,
                velocity: DVec2::ZERO,
                duration: self.config.dt,
            },
            checks: Checks::default(),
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

    /// Sets the static obstacles (convex polygons, either orientation, m).
    pub fn set_obstacles(&mut self, polygons: Vec<Vec<DVec2>>) -> Result<(), SimError> {
        self.obstacles =
            StaticObstacles::from_polygons(&polygons).map_err(|source| SimError::Plan {
                agent: u64::MAX,
                source,
            })?;
        self.obstacle_polygons = polygons;
        self.clear_guidance();
        Ok(())
    }

    /// Adds a scripted moving obstacle; returns its index.
    pub fn add_moving_obstacle(&mut self, spec: MovingObstacleSpec) -> Result<usize, SimError> {
        self.moving.push(MovingObstacleState::new(spec)?);
        Ok(self.moving.len() - 1)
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
        })
    }

    /// The moving obstacles.
    pub fn moving_obstacles(&self) -> &[MovingObstacleState] {
        &self.moving
    }

    /// The static obstacle polygons, as given.
    pub fn obstacle_polygons(&self) -> &[Vec<DVec2>] {
        &self.obstacle_polygons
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
        std::mem::take(&mut self.events)
    }

    /// Steps until every agent has arrived (checked before each step, as RVO2's examples do) or
    /// `max_steps` steps have run; returns the metrics.
    pub fn run(&mut self, max_steps: u64) -> Result<Metrics, SimError> {
        while self.step < max_steps && !self.all_arrived() {
            self.step()?;
        }
        Ok(self.metrics())
    }

    fn for_each_agent(&mut self, f: impl Fn(usize, &mut Agent) + Send + Sync) {
        match &self.pool {
            Some(pool) => {
                let agents = &mut self.agents;
                pool.install(|| agents.par_iter_mut().enumerate().for_each(|(i, a)| f(i, a)));
            }
            None => self
                .agents
                .iter_mut()
                .enumerate()
                .for_each(|(i, a)| f(i, a)),
        }
    }

    /// Advances the world by one step of `dt` (see the type docs for the order).
    pub fn step(&mut self) -> Result<(), SimError> {
        self.ensure_guides()?;
        let dt = self.config.dt;
        let params = self.deadlock.as_ref().map(|r| *r.params());
        let snaps: Vec<Snap> = self
            .agents
            .iter()
            .map(|a| snap(a, dt, resolves_by(&a.spec, params.as_ref()).yields()))
            .collect();
        let positions: Vec<DVec2> = snaps.iter().map(|s| s.position).collect();
        let max_radius = snaps.iter().map(|s| s.radius).fold(0.0, f64::max);
        let max_reach = snaps
            .iter()
            .map(|s| s.reach.max(s.travel))
            .fold(0.0, f64::max);
        // The two indexes are independent: built at once on two threads when there are two.
        let cell = (2.0 * (max_radius + max_reach)).max(0.1);
        let (tree, grid) = (&mut self.tree, &mut self.grid);
        let mut build_tree = || tree.build(&positions);
        let mut build_grid = || grid.build(&positions, cell);
        match &self.pool {
            Some(pool) => {
                pool.install(|| rayon::join(build_tree, build_grid));
            }
            None => {
                build_tree();
                build_grid();
            }
        }
        let moving: Vec<MovingObstacle> = self
            .moving
            .iter()
            .map(|m| MovingObstacle {
                position: m.position,
                velocity: m.velocity,
                radius: m.spec.radius,
                max_accel: m.spec.max_accel,
            })
            .collect();

        // Plan, every agent from the same frozen state.
        let (tree, grid, obstacles) = (
            std::mem::take(&mut self.tree),
            std::mem::take(&mut self.grid),
            std::mem::take(&mut self.obstacles),
        );
        {
            let frame = Frame {
                snaps: &snaps,
                positions: &positions,
                tree: &tree,
                grid: &grid,
                moving: &moving,
                obstacles: &obstacles,
                dt,
                max_radius,
                max_reach,
                moved: self.moved,
                yielding: params.map(|p| p.yielding).unwrap_or_default(),
            };
            self.for_each_agent(|i, a| plan_agent(i, a, &frame));
        }
        (self.tree, self.grid, self.obstacles) = (tree, grid, obstacles);
        if let Some(k) = self.agents.iter().position(|a| a.error.is_some()) {
            return Err(self.agents[k]
                .error
                .take()
                .unwrap_or(SimError::UnknownAgent(self.agents[k].id.0)));
        }

        let obstacle_motions: Vec<StepMotion> = self.moving.iter().map(|m| m.motion(dt)).collect();

        // Deadlock resolution: after planning, before moving. Held agents brake, swapping agents
        // take the swap's command; the monitor below checks every motion as before.
        self.resolve_deadlocks(&obstacle_motions)?;

        // Move.
        self.for_each_agent(|_, a| {
            let state = KinematicState::new(a.position, a.velocity);
            let limits = Limits {
                max_speed: a.spec.max_speed,
                max_accel: a.spec.max_accel,
            };
            let motion = match a.spec.dynamics {
                DynamicsKind::Single => SingleIntegrator.motion(&state, &a.command, &limits, dt),
                DynamicsKind::Double => DoubleIntegrator.motion(&state, &a.command, &limits, dt),
            };
            match motion {
                Ok(m) => a.motion = m,
                Err(source) => {
                    a.error = Some(SimError::Dynamics {
                        agent: a.id.0,
                        source,
                    })
                }
            }
        });
        if let Some(k) = self.agents.iter().position(|a| a.error.is_some()) {
            return Err(self.agents[k]
                .error
                .take()
                .unwrap_or(SimError::UnknownAgent(self.agents[k].id.0)));
        }

        // Check the whole step.
        let motions: Vec<Moved> = self
            .agents
            .iter()
            .map(|a| Moved {
                motion: a.motion,
                radius: a.spec.radius,
                travel: travel(&a.motion),
            })
            .collect();
        let ids: Vec<AgentId> = self.agents.iter().map(|a| a.id).collect();
        let max_travel = motions.iter().map(|m| m.travel).fold(0.0, f64::max);
        let (grid, obstacles) = (
            std::mem::take(&mut self.grid),
            std::mem::take(&mut self.obstacles),
        );
        {
            let frame = CheckFrame {
                motions: &motions,
                snaps: &snaps,
                ids: &ids,
                obstacle_motions: &obstacle_motions,
                moving: &self.moving,
                grid: &grid,
                obstacles: &obstacles,
                max_radius,
                max_travel,
            };
            let (pool, agents) = (&self.pool, &mut self.agents);
            let check = |(i, a): (usize, &mut Agent)| monitor_agent(i, a, &frame);
            match pool {
                Some(pool) => pool.install(|| agents.par_iter_mut().enumerate().for_each(check)),
                None => agents.iter_mut().enumerate().for_each(check),
            }
        }
        (self.grid, self.obstacles) = (grid, obstacles);
        self.record();

        // Advance.
        let end_time = self.time + dt;
        let tol = self.config.goal_tolerance;
        self.for_each_agent(|_, a| {
            let end = a.motion.end_state();
            a.path_length += path_length(&a.motion);
            a.position = end.position;
            a.velocity = end.velocity;
            if a.arrived_at.is_none() && a.position.distance(a.spec.goal) <= tol {
                a.arrived_at = Some(end_time);
            }
        });
        if let Some(p) = params {
            for (a, s) in self.agents.iter_mut().zip(&snaps) {
                if s.yields {
                    // Progress along the route: towards the goal, or the waypoint guidance gave.
                    let arrived = a.position.distance(a.spec.goal) <= tol;
                    a.progress
                        .observe(a.position.distance(a.route), a.route, arrived, &p.yielding);
                }
            }
        }
        for (m, motion) in self.moving.iter_mut().zip(&obstacle_motions) {
            m.advance(motion, dt);
        }
        self.moved = max_travel;
        self.step += 1;
        self.time = self.step as f64 * dt;
        Ok(())
    }

    // ---- Deadlock resolution (vrvo-deadlock) ----

    /// The deadlock resolver, when some agent has `deadlock = true`: modes, swaps under way and
    /// counts.
    pub fn deadlock(&self) -> Option<&Resolver> {
        self.deadlock.as_ref()
    }

    /// Replaces the deadlock resolver by a new one with `params` (checked), whether or not an
    /// agent asked for it; call it before the first step (modes and counts start afresh).
    pub fn set_deadlock_params(&mut self, params: DeadlockParams) -> Result<(), SimError> {
        self.deadlock = Some(Resolver::new(params)?);
        Ok(())
    }

    /// Runs the resolver on the planned commands and applies its directives. Agents take part
    /// when their `deadlock` flag is on and they plan with V-RVO or BVC.
    fn resolve_deadlocks(&mut self, obstacle_motions: &[StepMotion]) -> Result<(), SimError> {
        let Some(resolver) = self.deadlock.as_mut() else {
            return Ok(());
        };
        let params = *resolver.params();
        let mut neighbours: Vec<usize> = Vec::new();
        let mut spans = Vec::with_capacity(self.agents.len());
        for a in &self.agents {
            let start = neighbours.len();
            if a.planner.is_some() {
                neighbours.extend(a.nearest.indices().chain(a.extra.iter().map(|&(_, j)| j)));
            }
            spans.push(start..neighbours.len());
        }
        let inputs: Vec<AgentInput<'_>> = self
            .agents
            .iter()
            .zip(&spans)
            .map(|(a, span)| AgentInput {
                id: a.id.0,
                position: a.position,
                velocity: a.velocity,
                goal: a.route,
                radius: a.spec.radius,
                limits: Limits {
                    max_speed: a.spec.max_speed,
                    max_accel: a.spec.max_accel,
                },
                dynamics: deadlock_dynamics(a.spec.dynamics),
                takes_part: resolves_by(&a.spec, Some(&params)).swaps(),
                cell: &a.report.cell,
                neighbours: &neighbours[span.clone()],
                command: a.command,
            })
            .collect();
        let obstacles: Vec<ObstacleInput> = self
            .moving
            .iter()
            .zip(obstacle_motions)
            .map(|(m, &motion)| ObstacleInput {
                position: m.position,
                velocity: m.velocity,
                radius: m.spec.radius,
                max_accel: m.spec.max_accel,
                motion,
            })
            .collect();
        let env = Environment {
            static_obstacles: self.obstacles.shapes(),
            walls: self.config.bounds,
            dt: self.config.dt,
        };
        let directives: Vec<Directive> = resolver
            .step(self.step, &inputs, &obstacles, &env)?
            .to_vec();
        drop(inputs);
        for (a, d) in self.agents.iter_mut().zip(directives) {
            a.command = d.apply(a.command);
        }
        for e in resolver.take_events() {
            self.events.push(SimEvent::Mode {
                step: e.step,
                agent: AgentId(e.agent),
                from: e.from,
                to: e.to,
                partner: e.partner.map(AgentId),
                cause: e.cause,
            });
        }
        Ok(())
    }

    /// Adds this step's checks, fallbacks and timings to the run totals and the event log.
    fn record(&mut self) {
        let step = self.step;
        for a in &mut self.agents {
            self.tally.plan_ns += u128::from(a.plan_ns);
            if a.spec.planner != PlannerKind::None {
                self.tally.agent_steps += 1;
            }
            if let Some(f) = &a.report.fallback {
                let kind = fallback_name(f);
                *self.tally.fallbacks.entry(kind.to_owned()).or_default() += 1;
                self.events.push(SimEvent::Fallback {
                    step,
                    agent: a.id,
                    kind,
                });
            }
            let c = std::mem::take(&mut a.checks);
            self.tally.min_clearance = min_opt(self.tally.min_clearance, c.min_clearance);
            self.tally.min_obstacle_clearance =
                min_opt(self.tally.min_obstacle_clearance, c.min_obstacle_clearance);
            for (other, check, at_fault) in c.collisions {
                match other {
                    Other::Agent(b) => {
                        self.tally.collisions += 1;
                        self.tally.pairs.insert((a.id.min(b), a.id.max(b)));
                    }
                    Other::StaticObstacle(_) => self.tally.obstacle_collisions += 1,
                    Other::MovingObstacle(_) => self.tally.moving_obstacle_collisions += 1,
                }
                self.tally.at_fault += u64::from(at_fault);
                self.events.push(SimEvent::Collision {
                    step,
                    time: self.time + check.time,
                    agent: a.id,
                    other,
                    clearance: check.clearance,
                    point: check.point,
                    at_fault,
                });
            }
        }
    }

    /// The run's figures so far.
    pub fn metrics(&self) -> Metrics {
        let n = self.agents.len();
        let label = |f: &dyn Fn(&AgentSpec) -> String| {
            let mut names: Vec<String> = self.agents.iter().map(|a| f(&a.spec)).collect();
            names.dedup();
            match names.as_slice() {
                [one] => one.clone(),
                [] => "none".into(),
                _ => "mixed".into(),
            }
        };
        let arrived = self.agents().filter(|a| a.arrived).count();
        let all_arrived = arrived == n;
        // An agent that started at its goal arrived at time 0.
        let makespan = all_arrived.then(|| {
            self.agents
                .iter()
                .map(|a| a.arrived_at.unwrap_or(0.0))
                .fold(0.0, f64::max)
        });
        let total_path: f64 = self.agents.iter().map(|a| a.path_length).sum();
        let deadlock = self
            .deadlock
            .as_ref()
            .map(Resolver::counts)
            .unwrap_or_default();
        let ratios: Vec<f64> = self
            .agents
            .iter()
            .filter(|a| a.spec.position.distance(a.spec.goal) > self.config.goal_tolerance)
            .map(|a| a.path_length / a.spec.position.distance(a.spec.goal))
            .collect();
        Metrics {
            scenario: self.config.name.clone(),
            planner: label(&|s| s.planner.to_string()),
            dynamics: label(&|s| s.dynamics.to_string()),
            agents: n,
            steps: self.step,
            sim_time_s: self.time,
            all_arrived,
            arrived,
            makespan_s: makespan,
            collisions: self.tally.collisions,
            colliding_pairs: self.tally.pairs.len(),
            at_fault_collisions: self.tally.at_fault,
            obstacle_collisions: self.tally.obstacle_collisions,
            moving_obstacle_collisions: self.tally.moving_obstacle_collisions,
            min_clearance_m: self.tally.min_clearance,
            min_obstacle_clearance_m: self.tally.min_obstacle_clearance,
            deadlocks_detected: deadlock.detected,
            deadlocks_resolved: deadlock.resolved,
            deadlocks_cleared: deadlock.cleared,
            deadlocks_unresolved: deadlock.unresolved,
            swaps_started: deadlock.swaps_started,
            swaps_completed: deadlock.swaps_completed,
            fallbacks: self.tally.fallbacks.values().sum(),
            fallbacks_by_kind: self.tally.fallbacks.clone(),
            mean_path_length_m: if n > 0 { total_path / n as f64 } else { 0.0 },
            mean_speed_mps: if n > 0 && self.time > 0.0 {
                total_path / (n as f64 * self.time)
            } else {
                0.0
            },
            path_length_ratio: (!ratios.is_empty())
                .then(|| ratios.iter().sum::<f64>() / ratios.len() as f64),
            us_per_agent_step: if self.tally.agent_steps > 0 {
                self.tally.plan_ns as f64 / 1e3 / self.tally.agent_steps as f64
            } else {
                0.0
            },
            threads: self.config.threads,
            interrupted: false,
        }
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

fn snap(a: &Agent, dt: f64, yields: bool) -> Snap {
    let speed = a.velocity.length();
    let (reach, travel) = match a.spec.dynamics {
        DynamicsKind::Single => (a.spec.max_speed * dt, a.spec.max_speed * dt),
        DynamicsKind::Double => {
            let top = (speed + a.spec.max_accel * dt).min(a.spec.max_speed.max(speed));
            let travel = top * dt;
            (travel + stopping_distance(top, a.spec.max_accel), travel)
        }
    };
    Snap {
        position: a.position,
        velocity: a.velocity,
        radius: a.spec.radius,
        max_accel: a.spec.max_accel,
        planner: a.spec.planner,
        reach,
        travel,
        goal: a.target,
        yields,
        requesting: yields && a.progress.requesting(),
    }
}

/// An upper bound on the distance travelled during a motion (m): its largest speed times its
/// duration (the speed along a constant-acceleration step is convex in time).
fn travel(m: &StepMotion) -> f64 {
    let d = m.duration();
    m.velocity_at(0.0).length().max(m.velocity_at(d).length()) * d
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

/// Step 2 for one agent: its neighbours from the frozen frame, then its planner.
fn plan_agent(i: usize, a: &mut Agent, f: &Frame<'_>) {
    let me = f.snaps[i];
    a.plan_ns = 0;
    let Some(planner) = a.planner.as_mut() else {
        // Non-reactive: straight to the goal at the preferred velocity. Its report is never
        // written and stays empty; a planner's is reset by `plan_into`.
        a.command = Command::Velocity(preferred_velocity(
            a.position,
            a.spec.goal,
            a.spec.max_speed,
            f.dt,
        ));
        return;
    };
    let range_sq = a.spec.neighbor_dist * a.spec.neighbor_dist;
    // RVO2's neighbours, searched first within a range just beyond last step's farthest one (it
    // and this agent each moved at most `moved`), and again within the whole range if that finds
    // fewer than `max_neighbors`. A search that fills the list within the smaller range gives
    // RVO2's list exactly, ties included: it visits the tree in the same order, skipping only
    // boxes beyond that range, whose agents are farther than the whole list.
    let k = a.nearest.max_neighbors();
    let guess_sq = match a.nearest.as_slice().last() {
        Some(&(d2, _)) if a.nearest.len() == k => {
            let r = d2.sqrt() + 2.0 * f.moved;
            let r = r + 1e-9 * (1.0 + r);
            (r * r).min(range_sq)
        }
        _ => range_sq,
    };
    f.tree.query(f.positions, i, guess_sq, &mut a.nearest);
    if guess_sq < range_sq && a.nearest.len() < k {
        f.tree.query(f.positions, i, range_sq, &mut a.nearest);
    }
    a.extra.clear();
    if matches!(a.spec.planner, PlannerKind::Vrvo | PlannerKind::Bvc) {
        // Every agent that could reach this one's cell in the step must cut it, whatever the cap.
        let nearest = a.nearest.as_slice();
        let reach = me.radius + f.max_radius + me.reach + f.max_reach;
        f.grid.for_each_near(me.position, reach, |j| {
            let o = &f.snaps[j];
            let d2 = me.position.distance_squared(o.position);
            let critical = me.radius + o.radius + me.reach + o.reach;
            if j != i && d2 < critical * critical && !nearest.iter().any(|&(_, k)| k == j) {
                a.extra.push((d2, j));
            }
        });
        a.extra
            .sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    }
    a.neighbours.clear();
    a.moving.clear();
    for j in a.nearest.indices().chain(a.extra.iter().map(|&(_, j)| j)) {
        let o = &f.snaps[j];
        if cooperates(a.spec.planner, o.planner) {
            a.neighbours.push(Neighbour {
                position: o.position,
                velocity: o.velocity,
                radius: o.radius,
                max_accel: o.max_accel,
            });
        } else {
            a.moving.push(MovingObstacle {
                position: o.position,
                velocity: o.velocity,
                radius: o.radius,
                max_accel: o.max_accel,
            });
        }
    }
    a.moving.extend(
        f.moving
            .iter()
            .filter(|m| {
                m.position.distance(me.position) < a.spec.neighbor_dist + m.radius + me.reach
            })
            .copied(),
    );
    a.route = match a.guide.as_mut() {
        Some(guide) => guide.target(a.position),
        None => a.spec.goal,
    };
    a.target = if me.yields {
        // A requester's corridor runs to where it plans to go: its target, which for a requester
        // is its route (a requester never yields).
        let you = |s: &Snap| YieldAgent {
            position: s.position,
            radius: s.radius,
            goal: s.goal,
            requesting: s.requesting,
        };
        let others = a
            .nearest
            .indices()
            .map(|j| &f.snaps[j])
            .filter(|s| s.yields);
        let me = YieldAgent {
            goal: a.route,
            ..you(&me)
        };
        yield_goal(&me, others.map(you), &f.yielding)
    } else {
        a.route
    };
    let state = AgentState {
        position: a.position,
        velocity: a.velocity,
        radius: a.spec.radius,
        max_speed: a.spec.max_speed,
        max_accel: a.spec.max_accel,
        goal: a.target,
    };
    let start = Instant::now();
    let result = planner.plan_into(
        &state,
        &a.neighbours,
        f.obstacles,
        &a.moving,
        f.dt,
        &mut a.report,
    );
    a.plan_ns = start.elapsed().as_nanos() as u64;
    match result {
        Ok(command) => a.command = command,
        Err(source) => {
            a.report.reset();
            a.command = Command::Brake;
            a.error = Some(SimError::Plan {
                agent: a.id.0,
                source,
            });
        }
    }
}

/// How an agent resolves deadlocks: its `deadlock` flag, its planner (V-RVO and BVC only) and the
/// resolution the parameters give its dynamics.
fn resolves_by(spec: &AgentSpec, params: Option<&DeadlockParams>) -> Resolution {
    match params {
        Some(p)
            if spec.deadlock && matches!(spec.planner, PlannerKind::Vrvo | PlannerKind::Bvc) =>
        {
            p.resolution(deadlock_dynamics(spec.dynamics))
        }
        _ => Resolution::Off,
    }
}

/// An agent's motion in this step, as the monitor sees it.
struct Moved {
    motion: StepMotion,
    radius: f64,
    /// Upper bound of the distance travelled (m).
    travel: f64,
}

/// Shared, read-only inputs of the monitor.
struct CheckFrame<'a> {
    motions: &'a [Moved],
    snaps: &'a [Snap],
    ids: &'a [AgentId],
    obstacle_motions: &'a [StepMotion],
    moving: &'a [MovingObstacleState],
    grid: &'a Grid,
    obstacles: &'a StaticObstacles,
    max_radius: f64,
    max_travel: f64,
}

/// Step 4 for one agent: its pairs with higher-index agents, moving and static obstacles.
fn monitor_agent(i: usize, a: &mut Agent, f: &CheckFrame<'_>) {
    let Moved {
        motion: m,
        radius: r,
        travel,
    } = f.motions[i];
    let snaps = f.snaps;
    let mut checks = Checks::default();
    let reactive = |k: usize| snaps[k].planner != PlannerKind::None;
    let p = snaps[i].position;
    f.grid.for_each_near(
        p,
        r + f.max_radius + travel + f.max_travel + MONITOR_MARGIN,
        |j| {
            if j <= i {
                return;
            }
            let o = &f.motions[j];
            if p.distance(snaps[j].position) > r + o.radius + travel + o.travel + MONITOR_MARGIN {
                return;
            }
            let (mj, rj) = (o.motion, o.radius);
            let c = check_pair(&m, r, &mj, rj);
            checks.min_clearance = min_opt(checks.min_clearance, Some(c.clearance));
            if c.is_collision() {
                let at_fault = (c.towards[0] && reactive(i)) || (c.towards[1] && reactive(j));
                checks
                    .collisions
                    .push((Other::Agent(f.ids[j]), c, at_fault));
            }
        },
    );
    for (k, (o, om)) in f.moving.iter().zip(f.obstacle_motions).enumerate() {
        if p.distance(o.position) > r + o.spec.radius + travel + self::travel(om) + MONITOR_MARGIN {
            continue;
        }
        let c = check_pair(&m, r, om, o.spec.radius);
        checks.min_obstacle_clearance = min_opt(checks.min_obstacle_clearance, Some(c.clearance));
        if c.is_collision() {
            checks
                .collisions
                .push((Other::MovingObstacle(k), c, c.towards[0] && reactive(i)));
        }
    }
    for (k, o) in f.obstacles.shapes().iter().enumerate() {
        if o.distance_to_point(p) > r + travel + MONITOR_MARGIN {
            continue;
        }
        let (clearance, point) = obstacle_clearance(&m, r, o);
        checks.min_obstacle_clearance = min_opt(checks.min_obstacle_clearance, Some(clearance));
        if clearance < -crate::COLLISION_TOLERANCE {
            let c = PairCheck {
                clearance,
                time: 0.0,
                point,
                towards: [true, false],
            };
            checks
                .collisions
                .push((Other::StaticObstacle(k), c, reactive(i)));
        }
    }
    a.checks = checks;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// After every step of `w`, each agent's neighbours are those of a search of the world's tree
    /// over the whole range, from the positions the step planned from.
    fn assert_neighbours_are_rvo2s(w: &mut World, steps: usize) {
        for step in 0..steps {
            let positions: Vec<DVec2> = w.agents.iter().map(|a| a.position).collect();
            w.step().unwrap();
            for (i, a) in w.agents.iter().enumerate() {
                let mut full = AgentNeighbors::new(a.spec.max_neighbors);
                let range_sq = a.spec.neighbor_dist * a.spec.neighbor_dist;
                w.tree.query(&positions, i, range_sq, &mut full);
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
