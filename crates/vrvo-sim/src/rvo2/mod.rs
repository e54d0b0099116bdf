//! RVO2's simulator, operation for operation, over our planners: the one engine of the Python
//! drop-in (`vrvo.rvo2.PyRVOSimulator`) and of the C and C++ API (`vrvo-c`).
//!
//! One [`Simulator::do_step`] is RVO2's `doStep`: neighbours from the agent kd-tree
//! (`vrvo_vo::AgentKdTree`, RVO2's order and ties), a new velocity for every agent from the
//! current state, then for all agents `velocity = new velocity; position += velocity dt`. Each
//! agent has an [`Engine`] (the simulator's default when it is added, or its own by
//! [`Simulator::set_agent_planner`]). With [`Engine::Orca`] the velocity is RVO2's own computation
//! (`vrvo_vo::compute_new_velocity`, conformant to RVO2 within `vrvo_vo::CONFORMANCE_TOLERANCE`)
//! towards the preferred velocity as set, unchanged. With [`Engine::Vrvo`] or [`Engine::Bvc`] the
//! agent plans with that planner (the world's defaults for single integrators) towards
//! `goal = position + prefVelocity * timeHorizon` at a speed of at most
//! `min(|prefVelocity|, maxSpeed)`: the preferred velocity sets the direction and the speed of
//! the step, the horizon lets the cones look as far ahead as ORCA's do. The cells see ORCA agents
//! as reciprocal neighbours, and each other as cells. A mix of engines has no guarantee of
//! clearance: ORCA assumes its neighbours share the avoidance as ORCA does, and the cells assume
//! theirs keep to cells (the module's tests found an overlap of 7.8 mm in a 12-agent circle of
//! alternating ORCA and V-RVO agents, radius 0.25 m); one engine for all is safe as it is alone.
//!
//! Beyond RVO2's API: [`Simulator::set_agent_cooperating`] (an agent that avoids no one, which
//! the cells see as a moving obstacle and ORCA avoids with a share of 1),
//! [`Simulator::remove_agent`] (later numbers move down by one) and
//! [`Simulator::set_agent_avoidance_share`] (ORCA's share of each pair's avoidance; the cells do
//! not use it) and [`Simulator::set_agent_max_acceleration`] (V-RVO or BVC for a double
//! integrator: the bounded-acceleration planner, whose velocity changes by at most the bound
//! times the step).
//!
//! Units: m, s, m/s. Every operation checks its input and returns an [`Rvo2Error`] rather than
//! panicking; a refused operation changes nothing.
//!
//! ```
//! use vrvo_sim::rvo2::{AgentParams, Simulator};
//! use vrvo_sim::DVec2;
//!
//! let defaults = AgentParams {
//!     neighbor_dist: 15.0,
//!     max_neighbors: 10,
//!     time_horizon: 10.0,
//!     time_horizon_obst: 10.0,
//!     radius: 1.5,
//!     max_speed: 2.0,
//!     velocity: DVec2::ZERO,
//! };
//! let mut sim = Simulator::with_defaults(0.25, defaults)?;
//! let a = sim.add_agent(DVec2::new(-10.0, 0.0))?;
//! let b = sim.add_agent(DVec2::new(10.0, 0.0))?;
//! sim.set_agent_pref_velocity(a, DVec2::new(1.0, 0.0))?;
//! sim.set_agent_pref_velocity(b, DVec2::new(-1.0, 0.0))?;
//! for _ in 0..40 {
//!     sim.do_step()?;
//! }
//! let gap = sim.agent_position(a)?.distance(sim.agent_position(b)?);
//! assert!(gap >= 3.0 - 1e-9, "the discs never overlap: {gap}");
//! assert!(sim.agent_position(9).is_err());
//! # Ok::<(), vrvo_sim::rvo2::Rvo2Error>(())
//! ```

mod agent;
mod engine;
mod error;
mod obstacles;
mod params;
mod query;
mod roles;

use glam::DVec2;
use vrvo_vo::AgentKdTree;

pub use engine::Engine;
pub use error::Rvo2Error;
pub use params::AgentParams;
pub use vrvo_vo::Line;

use agent::Agent;
use engine::{compute_velocities, Step};
use error::{finite, positive};
use obstacles::Obstacles;

/// RVO2's `RVOSimulator`: agents with RVO2's parameters, polygonal obstacles, and a step.
pub struct Simulator {
    /// The time step (s); 0 until set, as in RVO2's simulator made without parameters.
    time_step: f64,
    /// Simulated time (s).
    global_time: f64,
    /// The parameters of agents added with their position alone; none until set.
    defaults: Option<AgentParams>,
    /// The engine of agents added from now on.
    default_engine: Engine,
    agents: Vec<Agent>,
    obstacles: Obstacles,
    tree: AgentKdTree,
    pool: Option<rayon::ThreadPool>,
}

impl Default for Simulator {
    fn default() -> Self {
        Self::new()
    }
}

impl Simulator {
    /// RVO2's `RVOSimulator()`: no agents, no defaults, a time step of 0 (set it before
    /// stepping), ORCA for new agents, one thread.
    pub fn new() -> Self {
        Self {
            time_step: 0.0,
            global_time: 0.0,
            defaults: None,
            default_engine: Engine::Orca,
            agents: Vec::new(),
            obstacles: Obstacles::new(),
            tree: AgentKdTree::new(),
            pool: None,
        }
    }

    /// RVO2's `RVOSimulator(timeStep, ...)`: the time step (s) and the defaults of new agents.
    pub fn with_defaults(time_step: f64, defaults: AgentParams) -> Result<Self, Rvo2Error> {
        let mut sim = Self::new();
        sim.set_agent_defaults(defaults)?;
        sim.set_time_step(time_step)?;
        Ok(sim)
    }

    /// Plans on `threads` threads (1: on the caller's), with the same results for any count.
    pub fn set_threads(&mut self, threads: usize) -> Result<(), Rvo2Error> {
        self.pool = if threads > 1 {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| Rvo2Error::Threads {
                    threads,
                    message: e.to_string(),
                })?;
            Some(pool)
        } else {
            None
        };
        Ok(())
    }

    /// Sets the engine of agents added from now on (those added already keep theirs).
    pub fn set_default_planner(&mut self, engine: Engine) {
        self.default_engine = engine;
    }

    /// The engine of agents added from now on.
    pub fn default_planner(&self) -> Engine {
        self.default_engine
    }

    /// Sets the engine of one agent. A cell planner (V-RVO, BVC) is refused while the processed
    /// obstacles are not convex polygons.
    pub fn set_agent_planner(&mut self, agent_no: usize, engine: Engine) -> Result<(), Rvo2Error> {
        if engine.uses_cells() {
            if let Err(e) = self.obstacles.cell_shapes() {
                return Err(Rvo2Error::CellObstacle(e.to_owned()));
            }
        }
        self.agent_mut(agent_no)?.set_engine(engine);
        Ok(())
    }

    /// The engine of one agent.
    pub fn agent_planner(&self, agent_no: usize) -> Result<Engine, Rvo2Error> {
        Ok(self.agent(agent_no)?.engine)
    }

    /// Adds an agent at `position` (m) with the defaults; returns its number.
    pub fn add_agent(&mut self, position: DVec2) -> Result<usize, Rvo2Error> {
        let params = self.defaults.ok_or(Rvo2Error::NoDefaults)?;
        self.add_agent_with(position, params)
    }

    /// Adds an agent at `position` (m) with its own parameters; returns its number.
    pub fn add_agent_with(
        &mut self,
        position: DVec2,
        params: AgentParams,
    ) -> Result<usize, Rvo2Error> {
        let position = finite("position", position)?;
        let params = params.checked()?;
        self.agents
            .push(Agent::new(position, params, self.default_engine));
        Ok(self.agents.len() - 1)
    }

    /// Sets the parameters of agents added from now on with their position alone.
    pub fn set_agent_defaults(&mut self, defaults: AgentParams) -> Result<(), Rvo2Error> {
        self.defaults = Some(defaults.checked()?);
        Ok(())
    }

    /// The parameters of agents added with their position alone, if set.
    pub fn agent_defaults(&self) -> Option<AgentParams> {
        self.defaults
    }

    /// Adds a polygonal obstacle (vertices in m, counter-clockwise; two vertices make a segment)
    /// and returns the number of its first vertex. Agents see it after
    /// [`process_obstacles`](Self::process_obstacles).
    pub fn add_obstacle(&mut self, vertices: &[DVec2]) -> Result<usize, Rvo2Error> {
        self.obstacles.add(vertices)
    }

    /// Makes the obstacles added so far visible to the agents. Refused (and nothing changes) when
    /// they are not convex polygons and an agent, or the default engine, plans in cells.
    pub fn process_obstacles(&mut self) -> Result<(), Rvo2Error> {
        let cells =
            self.default_engine.uses_cells() || self.agents.iter().any(|a| a.engine.uses_cells());
        self.obstacles.process(cells)
    }

    /// One step of the time step for every agent; returns the time step (s). On an error no agent
    /// moves and the time does not advance.
    pub fn do_step(&mut self) -> Result<f64, Rvo2Error> {
        let dt = positive("timeStep", self.time_step)?;
        let step = Step {
            dt,
            obstacles: &self.obstacles.processed,
            shapes: self.obstacles.cell_shapes(),
            tree: &mut self.tree,
            pool: self.pool.as_ref(),
        };
        compute_velocities(&mut self.agents, step)
            .map_err(|(agent, message)| Rvo2Error::Agent { agent, message })?;
        for a in &mut self.agents {
            match a.new_motion {
                Some(motion) => {
                    let end = motion.end_state();
                    (a.position, a.velocity) = (end.position, end.velocity);
                }
                None => {
                    a.velocity = a.new_velocity;
                    a.position += a.velocity * dt;
                }
            }
        }
        self.global_time += dt;
        Ok(dt)
    }

    /// Sets the time step (s) of the next steps.
    pub fn set_time_step(&mut self, time_step: f64) -> Result<(), Rvo2Error> {
        self.time_step = positive("timeStep", time_step)?;
        Ok(())
    }

    /// The time step (s).
    pub fn time_step(&self) -> f64 {
        self.time_step
    }

    /// Simulated time (s).
    pub fn global_time(&self) -> f64 {
        self.global_time
    }

    /// Number of agents.
    pub fn num_agents(&self) -> usize {
        self.agents.len()
    }

    /// Whether the segment from `a` to `b` (m) keeps at least `radius` (m, finite, not negative)
    /// from every processed obstacle edge (for `radius = 0`: does not touch one).
    pub fn query_visibility(&self, a: DVec2, b: DVec2, radius: f64) -> Result<bool, Rvo2Error> {
        let a = finite("point1", a)?;
        let b = finite("point2", b)?;
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(Rvo2Error::Negative {
                what: "radius",
                value: radius,
            });
        }
        Ok(self.obstacles.visible(a, b, radius))
    }

    fn agent(&self, agent_no: usize) -> Result<&Agent, Rvo2Error> {
        let count = self.agents.len();
        self.agents.get(agent_no).ok_or(Rvo2Error::NoAgent {
            agent: agent_no,
            count,
        })
    }

    fn agent_mut(&mut self, agent_no: usize) -> Result<&mut Agent, Rvo2Error> {
        let count = self.agents.len();
        self.agents.get_mut(agent_no).ok_or(Rvo2Error::NoAgent {
            agent: agent_no,
            count,
        })
    }
}

#[cfg(test)]
mod tests;
