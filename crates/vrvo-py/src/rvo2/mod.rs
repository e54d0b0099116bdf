//! `vrvo.rvo2.PyRVOSimulator`: Python-RVO2's simulator, method for method, over our planners.
//!
//! The engine is `vrvo_sim::rvo2::Simulator`, which the C and C++ API (crates/vrvo-c) shares:
//! one `doStep` is RVO2's (neighbours from the agent kd-tree, a new velocity for every agent
//! from the current state, then all move). With `planner="orca"` the velocity is RVO2's own
//! computation towards the preferred velocity; with `planner="vrvo"` or `"bvc"` each agent plans
//! with that planner towards `goal = position + prefVelocity * timeHorizon` at a speed of at most
//! `min(|prefVelocity|, maxSpeed)`. This file turns Python values into that simulator's and its
//! errors into Python's (`RuntimeError` for threads that cannot start, `ValueError` otherwise).

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::DVec2;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use vrvo_sim::rvo2::{AgentParams, Engine, Rvo2Error, Simulator};

use crate::convert::finite_vec2 as vec2;

/// Python-RVO2's `PyRVOSimulator`, with its method names and argument orders.
///
/// `PyRVOSimulator(timeStep, neighborDist, maxNeighbors, timeHorizon, timeHorizonObst, radius,
/// maxSpeed, velocity=(0, 0), *, planner=None, threads=1)`: the defaults of new agents, as in
/// RVO2; `planner` is `"orca"` (RVO2's velocities), `"vrvo"` or `"bvc"`, for every agent unless
/// `setAgentPlanner` says otherwise, and without it the module's default (`set_default_planner`,
/// `"orca"` until set); `threads` plans on that many threads (0: one per core), with
/// the same results for any count. Units: m, s, m/s.
#[pyclass(name = "PyRVOSimulator", module = "vrvo.rvo2")]
pub struct PyRVOSimulator {
    sim: Simulator,
}

/// The module's default planner: an index into `Engine::ALL` (0, ORCA, until set).
static DEFAULT_ENGINE: AtomicUsize = AtomicUsize::new(0);

fn default_engine() -> Engine {
    let i = DEFAULT_ENGINE.load(Ordering::Relaxed);
    Engine::ALL.get(i).copied().unwrap_or_default()
}

/// `vrvo.rvo2.set_default_planner(planner)`: the planner (`"orca"`, `"vrvo"` or `"bvc"`) of
/// simulators made from now on without `planner=`, so that a script that makes its simulators
/// with positional arguments only can switch without a change.
#[pyfunction]
pub fn set_default_planner(planner: &str) -> PyResult<()> {
    let engine = Engine::parse(planner).map_err(py_err)?;
    let i = Engine::ALL.iter().position(|e| *e == engine).unwrap_or(0);
    DEFAULT_ENGINE.store(i, Ordering::Relaxed);
    Ok(())
}

/// `vrvo.rvo2.default_planner()`: the planner of simulators made without `planner=`.
#[pyfunction]
pub fn default_planner() -> &'static str {
    default_engine().as_str()
}

/// The simulator's error as Python's: `RuntimeError` for threads, `ValueError` for the rest.
fn py_err(e: Rvo2Error) -> PyErr {
    match e {
        Rvo2Error::Threads { .. } => PyRuntimeError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// An optional `(x, y)`; `(0, 0)` when not given.
fn optional_vec2(v: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<DVec2> {
    v.map_or(Ok(DVec2::ZERO), |v| vec2(v, what))
}

fn pair(v: DVec2) -> (f64, f64) {
    (v.x, v.y)
}

impl PyRVOSimulator {
    fn params(&self, agent_no: usize) -> PyResult<AgentParams> {
        self.sim.agent_params(agent_no).map_err(py_err)
    }

    fn set_param(&mut self, agent_no: usize, f: impl FnOnce(&mut AgentParams)) -> PyResult<()> {
        self.sim.update_agent_params(agent_no, f).map_err(py_err)
    }
}

#[pymethods]
impl PyRVOSimulator {
    #[new]
    #[pyo3(signature = (timeStep, neighborDist, maxNeighbors, timeHorizon, timeHorizonObst, radius,
        maxSpeed, velocity=None, *, planner=None, threads=1))]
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
        planner: Option<&str>,
        threads: usize,
    ) -> PyResult<Self> {
        let engine = match planner {
            Some(word) => Engine::parse(word).map_err(py_err)?,
            None => default_engine(),
        };
        let defaults = AgentParams {
            neighbor_dist: neighborDist,
            max_neighbors: maxNeighbors,
            time_horizon: timeHorizon,
            time_horizon_obst: timeHorizonObst,
            radius,
            max_speed: maxSpeed,
            velocity: optional_vec2(velocity, "velocity")?,
        };
        let mut sim = Simulator::with_defaults(timeStep, defaults).map_err(py_err)?;
        sim.set_default_planner(engine);
        sim.set_threads(crate::convert::threads(threads))
            .map_err(py_err)?;
        Ok(Self { sim })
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
        let given = (
            neighborDist,
            maxNeighbors,
            timeHorizon,
            timeHorizonObst,
            radius,
            maxSpeed,
            velocity,
        );
        let added =
            match given {
                (None, None, None, None, None, None, None) => self.sim.add_agent(position),
                (Some(nd), Some(mn), Some(th), Some(tho), Some(r), Some(ms), Some(v)) => {
                    let params = AgentParams {
                        neighbor_dist: nd,
                        max_neighbors: mn,
                        time_horizon: th,
                        time_horizon_obst: tho,
                        radius: r,
                        max_speed: ms,
                        velocity: vec2(v, "velocity")?,
                    };
                    self.sim.add_agent_with(position, params)
                }
                _ => return Err(PyTypeError::new_err(
                    "addAgent takes the position alone (the defaults are used) or the position \
                     and all of neighborDist, maxNeighbors, timeHorizon, timeHorizonObst, radius, \
                     maxSpeed and velocity",
                )),
            };
        added.map_err(py_err)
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
        self.sim.add_obstacle(&polygon).map_err(py_err)
    }

    /// Makes the obstacles added so far visible to the agents.
    #[allow(non_snake_case)]
    fn processObstacles(&mut self) -> PyResult<()> {
        self.sim.process_obstacles().map_err(py_err)
    }

    /// One step of `timeStep` for every agent (the GIL is released); returns the time step.
    #[allow(non_snake_case)]
    fn doStep(&mut self, py: Python<'_>) -> PyResult<f64> {
        py.detach(|| self.sim.do_step()).map_err(py_err)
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
        let defaults = AgentParams {
            neighbor_dist: neighborDist,
            max_neighbors: maxNeighbors,
            time_horizon: timeHorizon,
            time_horizon_obst: timeHorizonObst,
            radius,
            max_speed: maxSpeed,
            velocity: optional_vec2(velocity, "velocity")?,
        };
        self.sim.set_agent_defaults(defaults).map_err(py_err)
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
        self.sim.query_visibility(a, b, radius).map_err(py_err)
    }

    /// Sets the velocity (m/s) the agent would take without neighbours, for the next steps.
    #[allow(non_snake_case)]
    fn setAgentPrefVelocity(
        &mut self,
        agent_no: usize,
        velocity: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let v = vec2(velocity, "velocity")?;
        self.sim
            .set_agent_pref_velocity(agent_no, v)
            .map_err(py_err)
    }

    /// Moves the agent to `position` (m).
    #[allow(non_snake_case)]
    fn setAgentPosition(&mut self, agent_no: usize, position: &Bound<'_, PyAny>) -> PyResult<()> {
        let p = vec2(position, "position")?;
        self.sim.set_agent_position(agent_no, p).map_err(py_err)
    }

    /// Sets the agent's current velocity (m/s).
    #[allow(non_snake_case)]
    fn setAgentVelocity(&mut self, agent_no: usize, velocity: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = vec2(velocity, "velocity")?;
        self.sim.set_agent_velocity(agent_no, v).map_err(py_err)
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

    /// Sets the agent's planner: `"orca"`, `"vrvo"` or `"bvc"` (V-RVO and BVC need convex
    /// obstacles).
    #[allow(non_snake_case)]
    fn setAgentPlanner(&mut self, agent_no: usize, planner: &str) -> PyResult<()> {
        let engine = Engine::parse(planner).map_err(py_err)?;
        self.sim.set_agent_planner(agent_no, engine).map_err(py_err)
    }

    /// The agent's planner: `"orca"`, `"vrvo"` or `"bvc"`.
    #[allow(non_snake_case)]
    fn getAgentPlanner(&self, agent_no: usize) -> PyResult<&'static str> {
        Ok(self.sim.agent_planner(agent_no).map_err(py_err)?.as_str())
    }

    /// Removes the agent: the agents after it move down by one (their order is kept), those
    /// before keep their numbers; every agent's agent-neighbour list of the last step is empty
    /// until the next step. `ValueError` for a number that names no agent.
    #[allow(non_snake_case)]
    fn removeAgent(&mut self, agent_no: usize) -> PyResult<()> {
        self.sim.remove_agent(agent_no).map_err(py_err)
    }

    /// Declares whether the agent avoids collisions (agents are added cooperating). `False`: it
    /// moves at its preferred velocity (at most `maxSpeed`) and avoids no one; V-RVO and BVC
    /// agents plan around it as around a moving obstacle at its current velocity, ORCA agents
    /// take the whole velocity change against it (a share of 1 instead of 1/2).
    #[allow(non_snake_case)]
    fn setAgentCooperating(&mut self, agent_no: usize, cooperating: bool) -> PyResult<()> {
        self.sim
            .set_agent_cooperating(agent_no, cooperating)
            .map_err(py_err)
    }

    /// Whether the agent avoids collisions.
    #[allow(non_snake_case)]
    fn isAgentCooperating(&self, agent_no: usize) -> PyResult<bool> {
        self.sim.agent_cooperating(agent_no).map_err(py_err)
    }

    /// Sets the agent's share, in (0, 1], of each pair's avoidance with ORCA (RVO2's 0.5 by
    /// default); ORCA's guarantee for a pair holds when the two shares add up to at least 1.
    /// V-RVO and BVC do not use it.
    #[allow(non_snake_case)]
    fn setAgentAvoidanceShare(&mut self, agent_no: usize, share: f64) -> PyResult<()> {
        self.sim
            .set_agent_avoidance_share(agent_no, share)
            .map_err(py_err)
    }

    /// The agent's share of each pair's avoidance with ORCA.
    #[allow(non_snake_case)]
    fn getAgentAvoidanceShare(&self, agent_no: usize) -> PyResult<f64> {
        self.sim.agent_avoidance_share(agent_no).map_err(py_err)
    }

    /// Bounds the agent's acceleration (m/s², positive; `math.inf`, as agents are added, for no
    /// bound). With a bound a V-RVO or BVC agent plans as a double integrator with the
    /// braking-aware cell: its velocity changes by at most `maxAcceleration * timeStep` a step.
    /// ORCA and non-cooperating agents do not use it. `ValueError` for zero, a negative or NaN.
    #[allow(non_snake_case)]
    fn setAgentMaxAcceleration(&mut self, agent_no: usize, max_acceleration: f64) -> PyResult<()> {
        let bound = (max_acceleration != f64::INFINITY).then_some(max_acceleration);
        self.sim
            .set_agent_max_acceleration(agent_no, bound)
            .map_err(py_err)
    }

    /// The agent's acceleration bound (m/s²; `math.inf` for none).
    #[allow(non_snake_case)]
    fn getAgentMaxAcceleration(&self, agent_no: usize) -> PyResult<f64> {
        let bound = self.sim.agent_max_acceleration(agent_no).map_err(py_err)?;
        Ok(bound.unwrap_or(f64::INFINITY))
    }

    /// Sets the time step (s) of the next steps.
    #[allow(non_snake_case)]
    fn setTimeStep(&mut self, time_step: f64) -> PyResult<()> {
        self.sim.set_time_step(time_step).map_err(py_err)
    }

    /// The agent's position `(x, y)` (m).
    #[allow(non_snake_case)]
    fn getAgentPosition(&self, agent_no: usize) -> PyResult<(f64, f64)> {
        self.sim.agent_position(agent_no).map(pair).map_err(py_err)
    }

    /// The agent's velocity `(x, y)` (m/s): the one applied in the last step.
    #[allow(non_snake_case)]
    fn getAgentVelocity(&self, agent_no: usize) -> PyResult<(f64, f64)> {
        self.sim.agent_velocity(agent_no).map(pair).map_err(py_err)
    }

    /// The agent's preferred velocity `(x, y)` (m/s).
    #[allow(non_snake_case)]
    fn getAgentPrefVelocity(&self, agent_no: usize) -> PyResult<(f64, f64)> {
        self.sim
            .agent_pref_velocity(agent_no)
            .map(pair)
            .map_err(py_err)
    }

    /// The agent's radius (m).
    #[allow(non_snake_case)]
    fn getAgentRadius(&self, agent_no: usize) -> PyResult<f64> {
        Ok(self.params(agent_no)?.radius)
    }

    /// The agent's largest speed (m/s).
    #[allow(non_snake_case)]
    fn getAgentMaxSpeed(&self, agent_no: usize) -> PyResult<f64> {
        Ok(self.params(agent_no)?.max_speed)
    }

    /// How many agent neighbours the agent takes into account.
    #[allow(non_snake_case)]
    fn getAgentMaxNeighbors(&self, agent_no: usize) -> PyResult<usize> {
        Ok(self.params(agent_no)?.max_neighbors)
    }

    /// The distance (m) within which agents are the agent's neighbours.
    #[allow(non_snake_case)]
    fn getAgentNeighborDist(&self, agent_no: usize) -> PyResult<f64> {
        Ok(self.params(agent_no)?.neighbor_dist)
    }

    /// The horizon (s) against agents.
    #[allow(non_snake_case)]
    fn getAgentTimeHorizon(&self, agent_no: usize) -> PyResult<f64> {
        Ok(self.params(agent_no)?.time_horizon)
    }

    /// The horizon (s) against obstacles.
    #[allow(non_snake_case)]
    fn getAgentTimeHorizonObst(&self, agent_no: usize) -> PyResult<f64> {
        Ok(self.params(agent_no)?.time_horizon_obst)
    }

    /// How many agent neighbours the agent had in the last step (RVO2's list, nearest first).
    #[allow(non_snake_case)]
    fn getAgentNumAgentNeighbors(&self, agent_no: usize) -> PyResult<usize> {
        self.sim.agent_num_agent_neighbors(agent_no).map_err(py_err)
    }

    /// The number of the agent's `neighbor_no`-th agent neighbour in the last step.
    #[allow(non_snake_case)]
    fn getAgentAgentNeighbor(&self, agent_no: usize, neighbor_no: usize) -> PyResult<usize> {
        self.sim
            .agent_agent_neighbor(agent_no, neighbor_no)
            .map_err(py_err)
    }

    /// How many obstacle edges the agent considered in the last step (ORCA).
    #[allow(non_snake_case)]
    fn getAgentNumObstacleNeighbors(&self, agent_no: usize) -> PyResult<usize> {
        self.sim
            .agent_num_obstacle_neighbors(agent_no)
            .map_err(py_err)
    }

    /// The first vertex of the agent's `neighbor_no`-th obstacle edge in the last step (ORCA).
    #[allow(non_snake_case)]
    fn getAgentObstacleNeighbor(&self, agent_no: usize, neighbor_no: usize) -> PyResult<usize> {
        self.sim
            .agent_obstacle_neighbor(agent_no, neighbor_no)
            .map_err(py_err)
    }

    /// How many ORCA lines the agent's last velocity was computed with (ORCA).
    #[allow(non_snake_case)]
    fn getAgentNumORCALines(&self, agent_no: usize) -> PyResult<usize> {
        self.sim.agent_num_orca_lines(agent_no).map_err(py_err)
    }

    /// An ORCA line of the last step as `(point.x, point.y, direction.x, direction.y)` (m/s).
    #[allow(non_snake_case)]
    fn getAgentORCALine(&self, agent_no: usize, line_no: usize) -> PyResult<(f64, f64, f64, f64)> {
        let line = self
            .sim
            .agent_orca_line(agent_no, line_no)
            .map_err(py_err)?;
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
        self.sim.global_time()
    }

    /// The time step (s).
    #[allow(non_snake_case)]
    fn getTimeStep(&self) -> f64 {
        self.sim.time_step()
    }

    /// Number of agents.
    #[allow(non_snake_case)]
    fn getNumAgents(&self) -> usize {
        self.sim.num_agents()
    }

    /// Number of obstacle vertices added.
    #[allow(non_snake_case)]
    fn getNumObstacleVertices(&self) -> usize {
        self.sim.num_obstacle_vertices()
    }

    /// An obstacle vertex `(x, y)` (m).
    #[allow(non_snake_case)]
    fn getObstacleVertex(&self, vertex_no: usize) -> PyResult<(f64, f64)> {
        self.sim
            .obstacle_vertex(vertex_no)
            .map(pair)
            .map_err(py_err)
    }

    /// The next vertex of the same obstacle.
    #[allow(non_snake_case)]
    fn getNextObstacleVertexNo(&self, vertex_no: usize) -> PyResult<usize> {
        self.sim.next_obstacle_vertex_no(vertex_no).map_err(py_err)
    }

    /// The previous vertex of the same obstacle.
    #[allow(non_snake_case)]
    fn getPrevObstacleVertexNo(&self, vertex_no: usize) -> PyResult<usize> {
        self.sim.prev_obstacle_vertex_no(vertex_no).map_err(py_err)
    }

    /// The planner of agents added from now on: `"orca"`, `"vrvo"` or `"bvc"`.
    #[getter]
    fn planner(&self) -> &'static str {
        self.sim.default_planner().as_str()
    }
}
