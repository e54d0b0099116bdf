//! `vrvo.rvo2.PyRVOSimulator`: Python-RVO2's simulator, method for method, over our planners.
//!
//! One `doStep` is RVO2's: neighbours from the agent kd-tree (`vrvo_vo::AgentKdTree`, RVO2's
//! order and ties), a new velocity for every agent from the current state, then for all agents
//! `velocity = new velocity; position += velocity dt`. With `planner="orca"` the velocity is RVO2's
//! own computation (`vrvo_vo::compute_new_velocity`, conformant to RVO2 within
//! `vrvo_vo::CONFORMANCE_TOLERANCE`) towards the preferred velocity as set, unchanged. With
//! `planner="vrvo"` each agent plans with V-RVO (the world's defaults for single integrators)
//! towards `goal = position + prefVelocity * timeHorizon` at a speed of at most
//! `min(|prefVelocity|, maxSpeed)`: the preferred velocity sets the direction and the speed of the
//! step, the horizon lets the cones look as far ahead as ORCA's do.
//!
//! The module's parts: [`params`] (an agent's RVO2 parameters), [`agent`] (its state and
//! buffers), [`engine`] (ORCA or V-RVO, and one step's velocities), [`obstacles`] (the static
//! obstacles); this file is the Python class.

mod agent;
mod engine;
mod obstacles;
mod params;

use glam::DVec2;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use vrvo_vo::AgentKdTree;

use crate::convert::{finite_vec2 as vec2, positive};
use agent::Agent;
use engine::{compute_velocities, AgentError, Engine, Step};
use obstacles::Obstacles;
use params::Params;

/// Python-RVO2's `PyRVOSimulator`, with its method names and argument orders.
///
/// `PyRVOSimulator(timeStep, neighborDist, maxNeighbors, timeHorizon, timeHorizonObst, radius,
/// maxSpeed, velocity=(0, 0), *, planner="orca", threads=1)`: the defaults of new agents, as in
/// RVO2; `planner` is `"orca"` (RVO2's velocities) or `"vrvo"`; `threads` plans on that many
/// threads (0: one per core), with the same results for any count. Units: m, s, m/s.
#[pyclass(name = "PyRVOSimulator", module = "vrvo.rvo2")]
pub struct PyRVOSimulator {
    time_step: f64,
    global_time: f64,
    defaults: Params,
    engine: Engine,
    agents: Vec<Agent>,
    obstacles: Obstacles,
    tree: AgentKdTree,
    pool: Option<rayon::ThreadPool>,
}

impl PyRVOSimulator {
    fn agent(&self, agent_no: usize) -> PyResult<&Agent> {
        let n = self.agents.len();
        self.agents
            .get(agent_no)
            .ok_or_else(|| no_agent(agent_no, n))
    }

    fn agent_mut(&mut self, agent_no: usize) -> PyResult<&mut Agent> {
        let n = self.agents.len();
        self.agents
            .get_mut(agent_no)
            .ok_or_else(|| no_agent(agent_no, n))
    }

    fn set_param(&mut self, agent_no: usize, f: impl FnOnce(&mut Params)) -> PyResult<()> {
        let agent = self.agent_mut(agent_no)?;
        let mut params = agent.params;
        f(&mut params);
        agent.set_params(params.checked()?);
        Ok(())
    }

    /// The new velocity of every agent, from the current state (in parallel when asked).
    fn compute_velocities(&mut self) -> Result<(), AgentError> {
        let step = Step {
            engine: self.engine,
            dt: self.time_step,
            obstacles: &self.obstacles.processed,
            shapes: &self.obstacles.shapes,
            tree: &mut self.tree,
            pool: self.pool.as_ref(),
        };
        compute_velocities(&mut self.agents, step)
    }
}

fn no_agent(agent_no: usize, n: usize) -> PyErr {
    PyValueError::new_err(format!(
        "agent {agent_no} does not exist: the simulator has {n} agents"
    ))
}

fn pair(v: DVec2) -> (f64, f64) {
    (v.x, v.y)
}

#[pymethods]
impl PyRVOSimulator {
    #[new]
    #[pyo3(signature = (timeStep, neighborDist, maxNeighbors, timeHorizon, timeHorizonObst, radius,
        maxSpeed, velocity=None, *, planner="orca", threads=1))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn new(
        timeStep: f64,
        neighborDist: f64,
        maxNeighbors: usize,
        timeHorizon: f64,
        timeHorizonObst: f64,
        radius: f64,
        maxSpeed: f64,
        velocity: Option<&Bound<'_, PyAny>>,
        planner: &str,
        threads: usize,
    ) -> PyResult<Self> {
        let engine = Engine::parse(planner)?;
        let velocity = match velocity {
            Some(v) => vec2(v, "velocity")?,
            None => DVec2::ZERO,
        };
        let defaults = Params {
            neighbor_dist: neighborDist,
            max_neighbors: maxNeighbors,
            time_horizon: timeHorizon,
            time_horizon_obst: timeHorizonObst,
            radius,
            max_speed: maxSpeed,
            velocity,
        }
        .checked()?;
        let threads = crate::convert::threads(threads);
        let pool = if threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| {
                        PyRuntimeError::new_err(format!(
                            "cannot start {threads} planning threads: {e}"
                        ))
                    })?,
            )
        } else {
            None
        };
        Ok(Self {
            time_step: positive("timeStep", timeStep)?,
            global_time: 0.0,
            defaults,
            engine,
            agents: Vec::new(),
            obstacles: Obstacles::new(),
            tree: AgentKdTree::new(),
            pool,
        })
    }

    /// Adds an agent at `pos` with the defaults, or with every parameter given; returns its number.
    #[pyo3(signature = (pos, neighborDist=None, maxNeighbors=None, timeHorizon=None,
        timeHorizonObst=None, radius=None, maxSpeed=None, velocity=None))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn addAgent(
        &mut self,
        pos: &Bound<'_, PyAny>,
        neighborDist: Option<f64>,
        maxNeighbors: Option<usize>,
        timeHorizon: Option<f64>,
        timeHorizonObst: Option<f64>,
        radius: Option<f64>,
        maxSpeed: Option<f64>,
        velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<usize> {
        let position = vec2(pos, "pos")?;
        let params =
            match (
                neighborDist,
                maxNeighbors,
                timeHorizon,
                timeHorizonObst,
                radius,
                maxSpeed,
                velocity,
            ) {
                (None, None, None, None, None, None, None) => self.defaults,
                (Some(nd), Some(mn), Some(th), Some(tho), Some(r), Some(ms), Some(v)) => Params {
                    neighbor_dist: nd,
                    max_neighbors: mn,
                    time_horizon: th,
                    time_horizon_obst: tho,
                    radius: r,
                    max_speed: ms,
                    velocity: vec2(v, "velocity")?,
                }
                .checked()?,
                _ => return Err(PyTypeError::new_err(
                    "addAgent takes the position alone (the defaults are used) or the position \
                     and all of neighborDist, maxNeighbors, timeHorizon, timeHorizonObst, radius, \
                     maxSpeed and velocity",
                )),
            };
        self.agents.push(Agent::new(position, params));
        Ok(self.agents.len() - 1)
    }

    /// Adds a polygonal obstacle (vertices `(x, y)` in m, counter-clockwise; two vertices make a
    /// segment) and returns the number of its first vertex. Agents see it after
    /// `processObstacles()`.
    #[allow(non_snake_case)]
    fn addObstacle(&mut self, vertices: &Bound<'_, PyAny>) -> PyResult<usize> {
        let mut polygon = Vec::new();
        for v in vertices.try_iter()? {
            polygon.push(vec2(&v?, "obstacle vertex")?);
        }
        self.obstacles.add(polygon)
    }

    /// Makes the obstacles added so far visible to the agents.
    #[allow(non_snake_case)]
    fn processObstacles(&mut self) -> PyResult<()> {
        self.obstacles.process(self.engine)
    }

    /// One step of `timeStep` for every agent (the GIL is released); returns the time step.
    #[allow(non_snake_case)]
    fn doStep(&mut self, py: Python<'_>) -> PyResult<f64> {
        py.detach(|| self.compute_velocities())
            .map_err(|(i, e)| PyValueError::new_err(format!("agent {i}: {e}")))?;
        let dt = self.time_step;
        for a in &mut self.agents {
            a.velocity = a.new_velocity;
            a.position += a.velocity * dt;
        }
        self.global_time += dt;
        Ok(dt)
    }

    /// Sets the parameters of agents added from now on with the position alone.
    #[pyo3(signature = (neighborDist, maxNeighbors, timeHorizon, timeHorizonObst, radius, maxSpeed,
        velocity=None))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn setAgentDefaults(
        &mut self,
        neighborDist: f64,
        maxNeighbors: usize,
        timeHorizon: f64,
        timeHorizonObst: f64,
        radius: f64,
        maxSpeed: f64,
        velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        self.defaults = Params {
            neighbor_dist: neighborDist,
            max_neighbors: maxNeighbors,
            time_horizon: timeHorizon,
            time_horizon_obst: timeHorizonObst,
            radius,
            max_speed: maxSpeed,
            velocity: match velocity {
                Some(v) => vec2(v, "velocity")?,
                None => DVec2::ZERO,
            },
        }
        .checked()?;
        Ok(())
    }

    /// Whether the segment from `point1` to `point2` keeps at least `radius` (m) from every
    /// processed obstacle edge (for `radius = 0`: does not touch one).
    #[pyo3(signature = (point1, point2, radius=0.0))]
    #[allow(non_snake_case)]
    fn queryVisibility(
        &self,
        point1: &Bound<'_, PyAny>,
        point2: &Bound<'_, PyAny>,
        radius: f64,
    ) -> PyResult<bool> {
        let (a, b) = (vec2(point1, "point1")?, vec2(point2, "point2")?);
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "radius must be finite and not negative, got {radius}"
            )));
        }
        Ok(self.obstacles.visible(a, b, radius))
    }

    /// Sets the velocity (m/s) the agent would take without neighbours, for the next steps.
    #[allow(non_snake_case)]
    fn setAgentPrefVelocity(
        &mut self,
        agent_no: usize,
        velocity: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let v = vec2(velocity, "velocity")?;
        self.agent_mut(agent_no)?.pref_velocity = v;
        Ok(())
    }

    /// Moves the agent to `position` (m).
    #[allow(non_snake_case)]
    fn setAgentPosition(&mut self, agent_no: usize, position: &Bound<'_, PyAny>) -> PyResult<()> {
        let p = vec2(position, "position")?;
        self.agent_mut(agent_no)?.position = p;
        Ok(())
    }

    /// Sets the agent's current velocity (m/s).
    #[allow(non_snake_case)]
    fn setAgentVelocity(&mut self, agent_no: usize, velocity: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = vec2(velocity, "velocity")?;
        self.agent_mut(agent_no)?.velocity = v;
        Ok(())
    }

    /// Sets the agent's radius (m).
    #[allow(non_snake_case)]
    fn setAgentRadius(&mut self, agent_no: usize, radius: f64) -> PyResult<()> {
        self.set_param(agent_no, |p| p.radius = radius)
    }

    /// Sets the agent's largest speed (m/s).
    #[allow(non_snake_case)]
    fn setAgentMaxSpeed(&mut self, agent_no: usize, max_speed: f64) -> PyResult<()> {
        self.set_param(agent_no, |p| p.max_speed = max_speed)
    }

    /// Sets how many agent neighbours (nearest first) the agent takes into account.
    #[allow(non_snake_case)]
    fn setAgentMaxNeighbors(&mut self, agent_no: usize, max_neighbors: usize) -> PyResult<()> {
        self.set_param(agent_no, |p| p.max_neighbors = max_neighbors)
    }

    /// Sets the distance (m) within which agents are neighbours.
    #[allow(non_snake_case)]
    fn setAgentNeighborDist(&mut self, agent_no: usize, neighbor_dist: f64) -> PyResult<()> {
        self.set_param(agent_no, |p| p.neighbor_dist = neighbor_dist)
    }

    /// Sets the horizon (s) of the agent's velocity obstacles against agents.
    #[allow(non_snake_case)]
    fn setAgentTimeHorizon(&mut self, agent_no: usize, time_horizon: f64) -> PyResult<()> {
        self.set_param(agent_no, |p| p.time_horizon = time_horizon)
    }

    /// Sets the horizon (s) of the agent's velocity obstacles against obstacles.
    #[allow(non_snake_case)]
    fn setAgentTimeHorizonObst(&mut self, agent_no: usize, time_horizon_obst: f64) -> PyResult<()> {
        self.set_param(agent_no, |p| p.time_horizon_obst = time_horizon_obst)
    }

    /// Sets the time step (s) of the next steps.
    #[allow(non_snake_case)]
    fn setTimeStep(&mut self, time_step: f64) -> PyResult<()> {
        self.time_step = positive("timeStep", time_step)?;
        Ok(())
    }

    /// The agent's position `(x, y)` (m).
    #[allow(non_snake_case)]
    fn getAgentPosition(&self, agent_no: usize) -> PyResult<(f64, f64)> {
        Ok(pair(self.agent(agent_no)?.position))
    }

    /// The agent's velocity `(x, y)` (m/s): the one applied in the last step.
    #[allow(non_snake_case)]
    fn getAgentVelocity(&self, agent_no: usize) -> PyResult<(f64, f64)> {
        Ok(pair(self.agent(agent_no)?.velocity))
    }

    /// The agent's preferred velocity `(x, y)` (m/s).
    #[allow(non_snake_case)]
    fn getAgentPrefVelocity(&self, agent_no: usize) -> PyResult<(f64, f64)> {
        Ok(pair(self.agent(agent_no)?.pref_velocity))
    }

    /// The agent's radius (m).
    #[allow(non_snake_case)]
    fn getAgentRadius(&self, agent_no: usize) -> PyResult<f64> {
        Ok(self.agent(agent_no)?.params.radius)
    }

    /// The agent's largest speed (m/s).
    #[allow(non_snake_case)]
    fn getAgentMaxSpeed(&self, agent_no: usize) -> PyResult<f64> {
        Ok(self.agent(agent_no)?.params.max_speed)
    }

    /// How many agent neighbours the agent takes into account.
    #[allow(non_snake_case)]
    fn getAgentMaxNeighbors(&self, agent_no: usize) -> PyResult<usize> {
        Ok(self.agent(agent_no)?.params.max_neighbors)
    }

    /// The distance (m) within which agents are the agent's neighbours.
    #[allow(non_snake_case)]
    fn getAgentNeighborDist(&self, agent_no: usize) -> PyResult<f64> {
        Ok(self.agent(agent_no)?.params.neighbor_dist)
    }

    /// The horizon (s) against agents.
    #[allow(non_snake_case)]
    fn getAgentTimeHorizon(&self, agent_no: usize) -> PyResult<f64> {
        Ok(self.agent(agent_no)?.params.time_horizon)
    }

    /// The horizon (s) against obstacles.
    #[allow(non_snake_case)]
    fn getAgentTimeHorizonObst(&self, agent_no: usize) -> PyResult<f64> {
        Ok(self.agent(agent_no)?.params.time_horizon_obst)
    }

    /// How many agent neighbours the agent had in the last step (RVO2's list, nearest first).
    #[allow(non_snake_case)]
    fn getAgentNumAgentNeighbors(&self, agent_no: usize) -> PyResult<usize> {
        Ok(self.agent(agent_no)?.nearest.len())
    }

    /// The number of the agent's `neighbor_no`-th agent neighbour in the last step.
    #[allow(non_snake_case)]
    fn getAgentAgentNeighbor(&self, agent_no: usize, neighbor_no: usize) -> PyResult<usize> {
        let agent = self.agent(agent_no)?;
        agent.nearest.indices().nth(neighbor_no).ok_or_else(|| {
            PyValueError::new_err(format!(
                "agent {agent_no} had {} agent neighbours, not {}",
                agent.nearest.len(),
                neighbor_no + 1
            ))
        })
    }

    /// How many obstacle edges the agent considered in the last step (ORCA).
    #[allow(non_snake_case)]
    fn getAgentNumObstacleNeighbors(&self, agent_no: usize) -> PyResult<usize> {
        Ok(self.agent(agent_no)?.obstacle_neighbors.len())
    }

    /// The first vertex of the agent's `neighbor_no`-th obstacle edge in the last step (ORCA).
    #[allow(non_snake_case)]
    fn getAgentObstacleNeighbor(&self, agent_no: usize, neighbor_no: usize) -> PyResult<usize> {
        let agent = self.agent(agent_no)?;
        agent
            .obstacle_neighbors
            .get(neighbor_no)
            .map(|o| o.vertex)
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "agent {agent_no} had {} obstacle neighbours, not {}",
                    agent.obstacle_neighbors.len(),
                    neighbor_no + 1
                ))
            })
    }

    /// How many ORCA lines the agent's last velocity was computed with (ORCA).
    #[allow(non_snake_case)]
    fn getAgentNumORCALines(&self, agent_no: usize) -> PyResult<usize> {
        Ok(self.agent(agent_no)?.lines.len())
    }

    /// An ORCA line of the last step as `(point.x, point.y, direction.x, direction.y)` (m/s).
    #[allow(non_snake_case)]
    fn getAgentORCALine(&self, agent_no: usize, line_no: usize) -> PyResult<(f64, f64, f64, f64)> {
        let agent = self.agent(agent_no)?;
        let line = agent.lines.get(line_no).ok_or_else(|| {
            PyValueError::new_err(format!(
                "agent {agent_no} had {} ORCA lines, not {}",
                agent.lines.len(),
                line_no + 1
            ))
        })?;
        Ok((
            line.point.x,
            line.point.y,
            line.direction.x,
            line.direction.y,
        ))
    }

    /// Simulated time (s).
    #[allow(non_snake_case)]
    fn getGlobalTime(&self) -> f64 {
        self.global_time
    }

    /// The time step (s).
    #[allow(non_snake_case)]
    fn getTimeStep(&self) -> f64 {
        self.time_step
    }

    /// Number of agents.
    #[allow(non_snake_case)]
    fn getNumAgents(&self) -> usize {
        self.agents.len()
    }

    /// Number of obstacle vertices added.
    #[allow(non_snake_case)]
    fn getNumObstacleVertices(&self) -> usize {
        self.obstacles.len()
    }

    /// An obstacle vertex `(x, y)` (m).
    #[allow(non_snake_case)]
    fn getObstacleVertex(&self, vertex_no: usize) -> PyResult<(f64, f64)> {
        Ok(pair(self.obstacles.vertex(vertex_no)?.point))
    }

    /// The next vertex of the same obstacle.
    #[allow(non_snake_case)]
    fn getNextObstacleVertexNo(&self, vertex_no: usize) -> PyResult<usize> {
        Ok(self.obstacles.vertex(vertex_no)?.next)
    }

    /// The previous vertex of the same obstacle.
    #[allow(non_snake_case)]
    fn getPrevObstacleVertexNo(&self, vertex_no: usize) -> PyResult<usize> {
        Ok(self.obstacles.vertex(vertex_no)?.prev)
    }

    /// The planner the agents use: `"orca"` or `"vrvo"`.
    #[getter]
    fn planner(&self) -> &'static str {
        self.engine.as_str()
    }
}
