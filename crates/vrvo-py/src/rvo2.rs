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

use glam::DVec2;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::cell::RefCell;

use vrvo_planner::{
    AgentState, Body, Command, Cooperation, DynamicsKind, Indexed, Limits, Nearby, PlanReport,
    Planner, StaticObstacles, Surroundings, VRvo,
};
use vrvo_sim::{AgentSpec, PlannerKind};
use vrvo_vo::{
    compute_new_velocity, obstacle_range_sq, AgentKdTree, AgentNeighbors, IncrementalLp, Line,
    ObstacleNeighbor, ObstacleSet, OrcaAgent, OrcaParams,
};

use crate::convert::{finite_vec2 as vec2, positive};

/// An agent's RVO2 parameters (the defaults of new agents have the same fields).
#[derive(Debug, Clone, Copy)]
struct Params {
    neighbor_dist: f64,
    max_neighbors: usize,
    time_horizon: f64,
    time_horizon_obst: f64,
    radius: f64,
    max_speed: f64,
    velocity: DVec2,
}

impl Params {
    fn checked(self) -> PyResult<Self> {
        positive("neighborDist", self.neighbor_dist)?;
        positive("timeHorizon", self.time_horizon)?;
        positive("timeHorizonObst", self.time_horizon_obst)?;
        positive("radius", self.radius)?;
        positive("maxSpeed", self.max_speed)?;
        if !self.velocity.is_finite() {
            return Err(PyValueError::new_err("velocity is not finite"));
        }
        Ok(self)
    }
}

/// The acceleration bound given to V-RVO agents and their neighbours (m/s²): RVO2 has none, and a
/// single integrator uses it only for the stopping distances it keeps from non-reactive obstacles.
const VRVO_MAX_ACCEL: f64 = 1.0;

/// One agent: its state, parameters, and the reused buffers of its velocity computation.
struct Agent {
    position: DVec2,
    velocity: DVec2,
    pref_velocity: DVec2,
    params: Params,
    new_velocity: DVec2,
    /// RVO2's neighbour list of the last step (indices, nearest first).
    nearest: AgentNeighbors,
    /// V-RVO: every agent that could reach this one's cell within the step.
    reach: AgentNeighbors,
    lines: Vec<Line>,
    lp: IncrementalLp,
    obstacle_neighbors: Vec<ObstacleNeighbor>,
    /// V-RVO's planner, made when first needed and again after a parameter changes.
    planner: Option<VRvo>,
    inputs: Surroundings,
    report: PlanReport,
}

impl Agent {
    fn new(position: DVec2, params: Params) -> Self {
        Self {
            position,
            velocity: params.velocity,
            pref_velocity: DVec2::ZERO,
            params,
            new_velocity: DVec2::ZERO,
            nearest: AgentNeighbors::new(params.max_neighbors),
            reach: AgentNeighbors::new(16),
            lines: Vec::new(),
            lp: IncrementalLp::new(),
            obstacle_neighbors: Vec::new(),
            planner: None,
            inputs: Surroundings::new(),
            report: PlanReport::default(),
        }
    }

    /// Parameters changed: the neighbour list and the planner are made again.
    fn set_params(&mut self, params: Params) {
        if params.max_neighbors != self.params.max_neighbors {
            self.nearest = AgentNeighbors::new(params.max_neighbors);
        }
        self.params = params;
        self.planner = None;
    }

    /// The speed limit of this step (m/s): V-RVO goes no faster than it is asked to.
    fn step_speed(&self, planner: PlannerKind) -> f64 {
        let pref = self.pref_velocity.length();
        match planner {
            PlannerKind::Vrvo if pref > vrvo_planner::MIN_POSITIVE => {
                pref.min(self.params.max_speed)
            }
            _ => self.params.max_speed,
        }
    }
}

/// Everything a velocity computation reads: the frozen state of the step.
struct Frame<'a> {
    positions: &'a [DVec2],
    velocities: &'a [DVec2],
    radii: &'a [f64],
    /// Every agent as V-RVO's neighbour rule sees it (its reach: how far it can go in this step).
    bodies: &'a [Body],
    /// The largest radius plus reach (m).
    max_radius_reach: f64,
    tree: &'a AgentKdTree,
    obstacles: &'a ObstacleSet,
    shapes: &'a StaticObstacles,
    dt: f64,
}

/// Why an agent's velocity could not be computed: its index and the message.
type AgentError = (usize, String);

/// The agent kd-tree as the index of [`Surroundings::complete`]: every agent within a range, by
/// RVO2's query into a list that doubles until it holds them all.
struct TreeNear<'a> {
    tree: &'a AgentKdTree,
    positions: &'a [DVec2],
    me: usize,
    found: RefCell<AgentNeighbors>,
}

impl Nearby for TreeNear<'_> {
    fn for_each_near(&self, _: DVec2, range: f64, f: impl FnMut(usize)) {
        let mut found = self.found.borrow_mut();
        loop {
            self.tree
                .query(self.positions, self.me, range * range, &mut found);
            if found.len() < found.max_neighbors() {
                break;
            }
            *found = AgentNeighbors::new(2 * found.max_neighbors().max(8));
        }
        found.indices().for_each(f);
    }
}

fn orca_velocity(i: usize, a: &mut Agent, f: &Frame<'_>) -> Result<DVec2, AgentError> {
    let p = &a.params;
    f.tree.query(
        f.positions,
        i,
        p.neighbor_dist * p.neighbor_dist,
        &mut a.nearest,
    );
    let range = obstacle_range_sq(p.time_horizon_obst, p.max_speed, p.radius);
    f.obstacles
        .query_neighbors(a.position, range, &mut a.obstacle_neighbors);
    let me = OrcaAgent {
        position: a.position,
        velocity: a.velocity,
        radius: p.radius,
        max_speed: p.max_speed,
        pref_velocity: a.pref_velocity,
    };
    let params = OrcaParams {
        time_horizon: p.time_horizon,
        time_horizon_obst: p.time_horizon_obst,
        time_step: f.dt,
    };
    let others = a.nearest.indices().map(|j| vrvo_vo::AgentState {
        position: f.positions[j],
        velocity: f.velocities[j],
        radius: f.radii[j],
    });
    compute_new_velocity(
        &me,
        others,
        f.obstacles,
        &a.obstacle_neighbors,
        &params,
        &mut a.lines,
        &mut a.lp,
    )
    .map(|s| s.velocity)
    .map_err(|e| (i, e.to_string()))
}

fn vrvo_velocity(i: usize, a: &mut Agent, f: &Frame<'_>) -> Result<DVec2, AgentError> {
    let p = a.params;
    let err = |e: vrvo_planner::PlanError| (i, e.to_string());
    if a.planner.is_none() {
        let spec = AgentSpec {
            radius: p.radius,
            max_speed: p.max_speed,
            max_accel: VRVO_MAX_ACCEL,
            planner: PlannerKind::Vrvo,
            neighbor_dist: p.neighbor_dist,
            max_neighbors: p.max_neighbors,
            time_horizon: p.time_horizon,
            time_horizon_obst: p.time_horizon_obst,
            ..AgentSpec::default()
        };
        a.planner = Some(VRvo::new(vrvo_sim::vrvo_config(&spec, None)).map_err(err)?);
    }
    f.tree.query(
        f.positions,
        i,
        p.neighbor_dist * p.neighbor_dist,
        &mut a.nearest,
    );
    // The world's neighbour rule (`vrvo_planner::Surroundings`): the nearest by count, and every
    // agent that could reach this one's cell within the step, whatever `maxNeighbors` says.
    let near = TreeNear {
        tree: f.tree,
        positions: f.positions,
        me: i,
        found: RefCell::new(std::mem::take(&mut a.reach)),
    };
    let around = Indexed {
        bodies: f.bodies,
        me: Some(i),
        nearest: &a.nearest,
        nearby: &near,
        max_radius_reach: f.max_radius_reach,
    };
    a.inputs
        .complete(&f.bodies[i], p.neighbor_dist, around, &[]);
    a.reach = near.found.into_inner();
    let speed = a.step_speed(PlannerKind::Vrvo);
    let goal = if a.pref_velocity.length() > vrvo_planner::MIN_POSITIVE {
        a.position + a.pref_velocity * p.time_horizon
    } else {
        a.position
    };
    let state = AgentState {
        position: a.position,
        velocity: a.velocity,
        radius: p.radius,
        max_speed: speed,
        max_accel: VRVO_MAX_ACCEL,
        goal,
    };
    let Some(planner) = a.planner.as_mut() else {
        return Ok(DVec2::ZERO);
    };
    let command = planner
        .plan_into(
            &state,
            a.inputs.neighbours(),
            f.shapes,
            a.inputs.moving(),
            f.dt,
            &mut a.report,
        )
        .map_err(err)?;
    Ok(match command {
        Command::Velocity(v) => v.clamp_length_max(speed),
        Command::Acceleration(u) => (a.velocity + u * f.dt).clamp_length_max(speed),
        Command::Brake => DVec2::ZERO,
    })
}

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
    planner: PlannerKind,
    agents: Vec<Agent>,
    /// Every obstacle added, as RVO2 stores them (vertex numbers, links).
    added: ObstacleSet,
    /// The polygons added, as given.
    polygons: Vec<Vec<DVec2>>,
    /// The obstacles agents see: those added before the last `processObstacles`, as in RVO2.
    processed: ObstacleSet,
    /// The same as convex shapes, for V-RVO's cells.
    shapes: StaticObstacles,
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

    fn vertex(&self, vertex_no: usize) -> PyResult<&vrvo_vo::ObstacleVertex> {
        let n = self.added.len();
        self.added.vertices().get(vertex_no).ok_or_else(|| {
            PyValueError::new_err(format!(
                "obstacle vertex {vertex_no} does not exist: the simulator has {n} vertices"
            ))
        })
    }

    /// The new velocity of every agent, from the current state (in parallel when asked).
    fn compute_velocities(&mut self) -> Result<(), AgentError> {
        let dt = self.time_step;
        let planner = self.planner;
        let positions: Vec<DVec2> = self.agents.iter().map(|a| a.position).collect();
        let velocities: Vec<DVec2> = self.agents.iter().map(|a| a.velocity).collect();
        let radii: Vec<f64> = self.agents.iter().map(|a| a.params.radius).collect();
        // V-RVO's bodies: single integrators at the speed of their step, all keeping to cells.
        let bodies: Vec<Body> = self
            .agents
            .iter()
            .map(|a| {
                let limits = Limits {
                    max_speed: a.step_speed(planner),
                    max_accel: VRVO_MAX_ACCEL,
                };
                let (p, v, r) = (a.position, a.velocity, a.params.radius);
                Body::new(p, v, r, DynamicsKind::Single, limits, Cooperation::Cell, dt)
            })
            .collect();
        self.tree.build(&positions);
        let frame = Frame {
            positions: &positions,
            velocities: &velocities,
            radii: &radii,
            bodies: &bodies,
            max_radius_reach: bodies
                .iter()
                .map(|b| b.radius + b.reach)
                .fold(0.0, f64::max),
            tree: &self.tree,
            obstacles: &self.processed,
            shapes: &self.shapes,
            dt,
        };
        let one = |(i, a): (usize, &mut Agent)| -> Result<(), AgentError> {
            let v = match planner {
                PlannerKind::Vrvo => vrvo_velocity(i, a, &frame)?,
                _ => orca_velocity(i, a, &frame)?,
            };
            // ORCA checks that its input is finite, not that its arithmetic stays so: with
            // coordinates near f64's range its products overflow.
            if !v.is_finite() {
                return Err((
                    i,
                    "the new velocity is not finite (coordinates too large?)".into(),
                ));
            }
            a.new_velocity = v;
            Ok(())
        };
        let agents = &mut self.agents;
        match &self.pool {
            Some(pool) => pool.install(|| agents.par_iter_mut().enumerate().try_for_each(one)),
            None => agents.iter_mut().enumerate().try_for_each(one),
        }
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
        let planner = match planner {
            "orca" => PlannerKind::Orca,
            "vrvo" => PlannerKind::Vrvo,
            other => {
                return Err(PyValueError::new_err(format!(
                    "unknown planner `{other}`, expected one of: orca, vrvo"
                )))
            }
        };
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
            planner,
            agents: Vec::new(),
            added: ObstacleSet::new(),
            polygons: Vec::new(),
            processed: ObstacleSet::new(),
            shapes: StaticObstacles::new(),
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
        let first = self
            .added
            .add_polygon(&polygon)
            .map_err(|e| PyValueError::new_err(format!("obstacle: {e}")))?;
        self.polygons.push(polygon);
        Ok(first)
    }

    /// Makes the obstacles added so far visible to the agents.
    #[allow(non_snake_case)]
    fn processObstacles(&mut self) -> PyResult<()> {
        if self.planner == PlannerKind::Vrvo {
            // V-RVO's cells take convex polygons; RVO2's segments and concave shapes are refused.
            self.shapes = StaticObstacles::from_polygons(&self.polygons)
                .map_err(|e| PyValueError::new_err(format!("obstacle for V-RVO: {e}")))?;
        }
        self.processed = self.added.clone();
        Ok(())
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
        let vertices = self.processed.vertices();
        let limit = radius.max(vrvo_geometry::EPSILON);
        Ok(vertices.iter().all(|v| {
            let next = vertices[v.next].point;
            let (p, q) = vrvo_geometry::closest_points_segments(a, b, v.point, next);
            p.distance(q) >= limit
        }))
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
        self.added.len()
    }

    /// An obstacle vertex `(x, y)` (m).
    #[allow(non_snake_case)]
    fn getObstacleVertex(&self, vertex_no: usize) -> PyResult<(f64, f64)> {
        Ok(pair(self.vertex(vertex_no)?.point))
    }

    /// The next vertex of the same obstacle.
    #[allow(non_snake_case)]
    fn getNextObstacleVertexNo(&self, vertex_no: usize) -> PyResult<usize> {
        Ok(self.vertex(vertex_no)?.next)
    }

    /// The previous vertex of the same obstacle.
    #[allow(non_snake_case)]
    fn getPrevObstacleVertexNo(&self, vertex_no: usize) -> PyResult<usize> {
        Ok(self.vertex(vertex_no)?.prev)
    }

    /// The planner the agents use: `"orca"` or `"vrvo"`.
    #[getter]
    fn planner(&self) -> &'static str {
        match self.planner {
            PlannerKind::Vrvo => "vrvo",
            _ => "orca",
        }
    }
}
