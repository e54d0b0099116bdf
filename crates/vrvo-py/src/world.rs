//! `vrvo.World`: a `vrvo_sim::World` with numpy arrays in and out.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

use glam::DVec2;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use vrvo_geometry::Aabb;
use vrvo_scenario::Scenario;
use vrvo_sim::{AgentId, AgentSpec, Metrics, Other, PlannerKind, SimEvent, World, WorldConfig};

use crate::args::AgentArgs;
use crate::convert::{command_tuple, points_array, rows, scenario_error, sim_error, vec2};

/// A simulated world: agents with their planners and dynamics, and static obstacles.
///
/// Agents are numbered 0, 1, ... in order of addition; every array has one row per agent in
/// that order. Lengths in m, times in s, velocities in m/s.
///
/// Parameters left out (`None`) take the Rust defaults, never a copy: the world's are
/// `vrvo_sim::WorldConfig::default()`'s, an agent's `vrvo_sim::AgentSpec::default()`'s.
#[pyclass(name = "World", module = "vrvo")]
pub struct PyWorld {
    /// The world. `&mut self` methods reach it without locking (`Mutex::get_mut`); the mutex
    /// only makes the class `Sync`, as PyO3 requires, since planners are `Send` but not `Sync`.
    world: Mutex<World>,
    /// The world's id of each agent, in Python's numbering.
    ids: Vec<AgentId>,
    /// The static obstacles given so far (the world takes them all at once).
    obstacles: Vec<Vec<DVec2>>,
    /// Wall time of the last `World::step` call, measured around it in Rust (s).
    last_step_s: f64,
}

impl PyWorld {
    fn wrap(world: World) -> Self {
        let ids = world.agents().map(|a| a.id).collect();
        let obstacles = world.obstacle_polygons().to_vec();
        Self {
            world: Mutex::new(world),
            ids,
            obstacles,
            last_step_s: f64::NAN,
        }
    }

    /// One step of the world without the GIL, timed in Rust.
    fn step_once(&mut self, py: Python<'_>) -> PyResult<()> {
        let world = self.world()?;
        let (result, seconds) = py.detach(|| {
            let start = Instant::now();
            let result = world.step();
            (result, start.elapsed().as_secs_f64())
        });
        self.last_step_s = seconds;
        result.map_err(sim_error)?;
        py.check_signals()
    }

    fn world(&mut self) -> PyResult<&mut World> {
        self.world
            .get_mut()
            .map_err(|_| PyRuntimeError::new_err("the world was left inconsistent by a panic"))
    }

    fn world_ref(&self) -> PyResult<std::sync::MutexGuard<'_, World>> {
        self.world
            .lock()
            .map_err(|_| PyRuntimeError::new_err("the world was left inconsistent by a panic"))
    }

    /// The world's id of agent number `agent`.
    fn id_of(&self, agent: usize) -> PyResult<AgentId> {
        self.ids.get(agent).copied().ok_or_else(|| {
            PyIndexError::new_err(format!(
                "agent {agent} out of range: the world has {} agents",
                self.ids.len()
            ))
        })
    }

    fn add_specs(&mut self, specs: Vec<AgentSpec>) -> PyResult<Vec<usize>> {
        let first = self.ids.len();
        let ids = self.world()?.add_agents(specs).map_err(sim_error)?;
        self.ids.extend(ids);
        Ok((first..self.ids.len()).collect())
    }
}

/// JSON text as Python values (dicts, lists, numbers, `None`).
fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// The metrics as the dict `metrics.json` holds.
fn metrics_dict<'py>(py: Python<'py>, m: &Metrics) -> PyResult<Bound<'py, PyAny>> {
    let text =
        serde_json::to_string(m).map_err(|e| PyRuntimeError::new_err(format!("metrics: {e}")))?;
    from_json(py, &text)
}

#[pymethods]
impl PyWorld {
    /// An empty world with time step `dt` (s), planning on `threads` threads (0: one per core;
    /// results are bit-for-bit the same for any count), agents arrived within `goal_tolerance`
    /// (m) of their goals, global guidance round the static obstacles (`guidance`), and optional
    /// workspace walls `bounds = ((x_min, y_min), (x_max, y_max))` (m) that clip V-RVO and BVC
    /// cells (ORCA does not see walls; give them as obstacles for ORCA).
    ///
    /// `dt`, `goal_tolerance`, `guidance` and `name` left out (`None`) are
    /// `vrvo_sim::WorldConfig::default()`'s.
    #[new]
    #[pyo3(signature = (dt=None, threads=0, goal_tolerance=None, guidance=None, bounds=None,
        name=None))]
    fn new(
        dt: Option<f64>,
        threads: usize,
        goal_tolerance: Option<f64>,
        guidance: Option<bool>,
        bounds: Option<(Bound<'_, PyAny>, Bound<'_, PyAny>)>,
        name: Option<String>,
    ) -> PyResult<Self> {
        let bounds = match bounds {
            Some((min, max)) => Some(
                Aabb::new(vec2(&min, "bounds min")?, vec2(&max, "bounds max")?)
                    .map_err(|e| PyValueError::new_err(format!("bounds: {e}")))?,
            ),
            None => None,
        };
        let d = WorldConfig::default();
        let world = World::new(WorldConfig {
            name: name.unwrap_or(d.name),
            dt: dt.unwrap_or(d.dt),
            goal_tolerance: goal_tolerance.unwrap_or(d.goal_tolerance),
            bounds,
            threads: crate::convert::threads(threads),
            guidance: guidance.unwrap_or(d.guidance),
            monitor: true,
        })
        .map_err(sim_error)?;
        Ok(Self::wrap(world))
    }

    /// The world of a scenario file (the format of `vrvo run`), planning on `threads` threads
    /// (0: one per core). Errors are the CLI's, `file:line:col: message`.
    #[staticmethod]
    #[pyo3(signature = (path, threads=0))]
    fn from_scenario(py: Python<'_>, path: PathBuf, threads: usize) -> PyResult<Self> {
        let threads = crate::convert::threads(threads);
        let world = py.detach(|| {
            let scenario = Scenario::load(&path).map_err(scenario_error_send)?;
            World::from_scenario(&scenario, threads).map_err(SendError::Sim)
        });
        Ok(Self::wrap(world.map_err(SendError::into_py)?))
    }

    /// The crowd of the Rust step benchmarks (`vrvo_sim::crowd_world`): `n` agents at one per
    /// 1.5 m², each going to a goal at most 8 m away, with `planner` and deadlock resolution off,
    /// planning on `threads` threads (0: one per core), already 5 steps in.
    #[staticmethod]
    /// `planner` left out (`None`) is `vrvo_sim::PlannerKind::default()`.
    #[pyo3(signature = (n, planner=None, threads=0))]
    fn crowd(py: Python<'_>, n: usize, planner: Option<&str>, threads: usize) -> PyResult<Self> {
        let planner: PlannerKind = match planner {
            Some(word) => crate::convert::kind(word)?,
            None => PlannerKind::default(),
        };
        let threads = crate::convert::threads(threads);
        let world = py
            .detach(|| vrvo_sim::crowd_world(n, planner, threads))
            .map_err(sim_error)?;
        Ok(Self::wrap(world))
    }

    /// Adds an agent; returns its number. `position`, `goal` and `velocity` are pairs (m, m/s);
    /// `planner` is `"vrvo"`, `"orca"`, `"bvc"` or `"none"`, `dynamics` `"single"`, `"double"` or
    /// `"differential-drive"` (facing its goal, with the default turning limits);
    /// radius (m), `max_speed` (m/s), `max_accel` (m/s²), `neighbor_dist` (m), `max_neighbors`,
    /// the horizons (s) and `deadlock` left out (`None`) are `vrvo_sim::AgentSpec::default()`'s
    /// (velocity: at rest).
    #[pyo3(signature = (position, goal, radius=None, max_speed=None, max_accel=None, planner=None,
        dynamics=None, velocity=None, neighbor_dist=None, max_neighbors=None, time_horizon=None,
        time_horizon_obst=None, deadlock=None))]
    #[allow(clippy::too_many_arguments)] // Python's keyword arguments; `AgentArgs` carries them.
    fn add_agent(
        &mut self,
        position: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        radius: Option<f64>,
        max_speed: Option<f64>,
        max_accel: Option<f64>,
        planner: Option<&str>,
        dynamics: Option<&str>,
        velocity: Option<&Bound<'_, PyAny>>,
        neighbor_dist: Option<f64>,
        max_neighbors: Option<usize>,
        time_horizon: Option<f64>,
        time_horizon_obst: Option<f64>,
        deadlock: Option<bool>,
    ) -> PyResult<usize> {
        let args = AgentArgs {
            radius,
            max_speed,
            max_accel,
            planner,
            dynamics,
            neighbor_dist,
            max_neighbors,
            time_horizon,
            time_horizon_obst,
            deadlock,
            ..AgentArgs::default()
        };
        let template = args.spec()?;
        let spec = AgentSpec {
            velocity: match velocity {
                Some(v) => vec2(v, "velocity")?,
                None => DVec2::ZERO,
            },
            position: vec2(position, "position")?,
            goal: vec2(goal, "goal")?,
            ..template
        };
        let id = self.world()?.add_agent(spec).map_err(sim_error)?;
        self.ids.push(id);
        Ok(self.ids.len() - 1)
    }

    /// Adds many agents with the same parameters (those of `add_agent`, the same defaults), at
    /// rest: `positions` and `goals` are `(N, 2)` arrays (m). Overlaps are checked in O(N);
    /// either all are added or none. Returns their numbers.
    #[pyo3(signature = (positions, goals, radius=None, max_speed=None, max_accel=None,
        planner=None, dynamics=None, neighbor_dist=None, max_neighbors=None, time_horizon=None,
        time_horizon_obst=None, deadlock=None))]
    #[allow(clippy::too_many_arguments)] // Python's keyword arguments; `AgentArgs` carries them.
    fn add_agents(
        &mut self,
        positions: &Bound<'_, PyAny>,
        goals: &Bound<'_, PyAny>,
        radius: Option<f64>,
        max_speed: Option<f64>,
        max_accel: Option<f64>,
        planner: Option<&str>,
        dynamics: Option<&str>,
        neighbor_dist: Option<f64>,
        max_neighbors: Option<usize>,
        time_horizon: Option<f64>,
        time_horizon_obst: Option<f64>,
        deadlock: Option<bool>,
    ) -> PyResult<Vec<usize>> {
        let args = AgentArgs {
            radius,
            max_speed,
            max_accel,
            planner,
            dynamics,
            neighbor_dist,
            max_neighbors,
            time_horizon,
            time_horizon_obst,
            deadlock,
            ..AgentArgs::default()
        };
        let template = args.spec()?;
        let positions = rows::<2>(Some(positions), "positions")?;
        let goals = rows::<2>(Some(goals), "goals")?;
        if positions.len() != goals.len() {
            return Err(PyValueError::new_err(format!(
                "positions and goals must have the same number of rows, got {} and {}",
                positions.len(),
                goals.len()
            )));
        }
        let specs = positions
            .iter()
            .zip(&goals)
            .map(|(p, g)| AgentSpec {
                position: DVec2::from(*p),
                goal: DVec2::from(*g),
                ..template.clone()
            })
            .collect();
        self.add_specs(specs)
    }

    /// Adds a static obstacle: a convex polygon, its vertices `(x, y)` (m) in either orientation.
    /// Returns its number.
    fn add_obstacle(&mut self, vertices: &Bound<'_, PyAny>) -> PyResult<usize> {
        let polygon: Vec<DVec2> = rows::<2>(Some(vertices), "obstacle vertices")?
            .into_iter()
            .map(DVec2::from)
            .collect();
        let mut all = self.obstacles.clone();
        all.push(polygon);
        // Checked here first, so that the error is the planners' message for the polygon as the
        // CLI prints it, without the world's `simulation:` prefix.
        vrvo_planner::StaticObstacles::from_polygons(&all)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        self.world()?
            .set_obstacles(all.clone())
            .map_err(sim_error)?;
        self.obstacles = all;
        Ok(self.obstacles.len() - 1)
    }

    /// Advances the world by `n` steps of `dt`, with the GIL released during each step (Ctrl-C
    /// stops it between steps).
    #[pyo3(signature = (n=1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        (0..n).try_for_each(|_| self.step_once(py))
    }

    /// Steps until every agent has arrived (checked before each step) or the world has run
    /// `max_steps` steps in all, as `World::run` and `vrvo run --max-steps`; returns
    /// `metrics()`. The GIL is released during each step (Ctrl-C stops it between steps).
    fn run<'py>(&mut self, py: Python<'py>, max_steps: u64) -> PyResult<Bound<'py, PyAny>> {
        loop {
            let world = self.world()?;
            if world.step_count() >= max_steps || world.all_arrived() {
                break;
            }
            self.step_once(py)?;
        }
        metrics_dict(py, &self.world()?.metrics())
    }

    /// Number of agents.
    fn __len__(&self) -> PyResult<usize> {
        Ok(self.world_ref()?.agents().len())
    }

    /// Steps taken.
    #[getter]
    fn step_count(&self) -> PyResult<u64> {
        Ok(self.world_ref()?.step_count())
    }

    /// Simulated time (s).
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(self.world_ref()?.time())
    }

    /// Wall time of the last step (s), measured in Rust around `vrvo_sim::World::step` alone:
    /// a call of `step()` from Python takes this plus the binding's overhead. NaN before the
    /// first step.
    #[getter]
    fn last_step_s(&self) -> f64 {
        self.last_step_s
    }

    /// The time step (s).
    #[getter]
    fn dt(&self) -> PyResult<f64> {
        Ok(self.world_ref()?.config().dt)
    }

    /// Positions (m), an `(N, 2)` float64 array.
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(points_array(
            py,
            self.world_ref()?.agents().map(|a| a.position),
        ))
    }

    /// Velocities (m/s), an `(N, 2)` float64 array.
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(points_array(
            py,
            self.world_ref()?.agents().map(|a| a.velocity),
        ))
    }

    /// Headings (rad, in `(-π, π]`, counter-clockwise from +x), an `(N,)` float64 array: a
    /// differential drive's own, for the integrators the direction they last moved in.
    fn headings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let headings: Vec<f64> = self.world_ref()?.agents().map(|a| a.heading).collect();
        Ok(PyArray1::from_vec(py, headings))
    }

    /// Goals (m), an `(N, 2)` float64 array.
    fn goals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(points_array(
            py,
            self.world_ref()?.agents().map(|a| a.spec.goal),
        ))
    }

    /// The command each agent's planner gave in the last step, as the planners' `plan` returns
    /// it: `("velocity", v)` (m/s), `("acceleration", a)` (m/s²) or `("brake", (0, 0))`; every
    /// agent's is `("brake", (0, 0))` before the first step, and an agent whose planner refused
    /// its input brakes.
    fn commands(&self) -> PyResult<Vec<(&'static str, (f64, f64))>> {
        Ok(self
            .world_ref()?
            .agents()
            .map(|a| command_tuple(a.command))
            .collect())
    }

    /// Whether each agent is within the goal tolerance of its goal, an `(N,)` bool array.
    fn arrived<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let arrived: Vec<bool> = self.world_ref()?.agents().map(|a| a.arrived).collect();
        Ok(PyArray1::from_vec(py, arrived))
    }

    /// Gives every agent a new goal: `goals` is an `(N, 2)` array (m).
    ///
    /// The agents keep their positions, velocities, parameters, path lengths and deadlock
    /// records; each one's route (with guidance) and arrival time start afresh
    /// (`vrvo_sim::World::set_goal`). Refused, with nothing changed, when a goal is not finite.
    fn set_goals(&mut self, goals: &Bound<'_, PyAny>) -> PyResult<()> {
        let goals = rows::<2>(Some(goals), "goals")?;
        let world = self.world()?;
        let n = world.agents().len();
        if goals.len() != n {
            return Err(PyValueError::new_err(format!(
                "goals must have shape ({n}, 2), got ({}, 2)",
                goals.len()
            )));
        }
        if let Some(k) = goals.iter().position(|g| !DVec2::from(*g).is_finite()) {
            return Err(PyValueError::new_err(format!("goal {k} is not finite")));
        }
        let ids: Vec<AgentId> = world.agents().map(|a| a.id).collect();
        for (id, g) in ids.into_iter().zip(&goals) {
            world.set_goal(id, DVec2::from(*g)).map_err(sim_error)?;
        }
        Ok(())
    }

    /// Removes agent number `agent`: every later agent's number goes down by one, so the arrays
    /// keep one row per agent in order (`vrvo_sim::World::remove_agent`: the per-agent figures
    /// then cover the agents present; collisions so far stay counted). `IndexError` for a number
    /// out of range.
    fn remove_agent(&mut self, agent: usize) -> PyResult<()> {
        let id = self.id_of(agent)?;
        self.world()?.remove_agent(id).map_err(sim_error)?;
        self.ids.remove(agent);
        Ok(())
    }

    /// Gives agent number `agent` the planner `planner` (`"vrvo"`, `"orca"`, `"bvc"` or
    /// `"none"`) from the next step on, with its other parameters (`vrvo_sim::World::set_planner`).
    /// `"none"` declares it non-cooperating: it drives straight to its goal and avoids no one,
    /// and V-RVO and BVC agents plan around it as a moving obstacle, keeping clear of wherever it
    /// can be until they stand still, so they are never at fault if it runs into them. ORCA
    /// agents, as in RVO2, still take only half of the avoidance. `IndexError` for a number out
    /// of range, `ValueError` for an unknown planner.
    fn set_planner(&mut self, agent: usize, planner: &str) -> PyResult<()> {
        let id = self.id_of(agent)?;
        let kind = crate::convert::kind(planner)?;
        self.world()?.set_planner(id, kind).map_err(sim_error)
    }

    /// Sets agent `agent`'s share, in (0, 1], of each pair's avoidance when it plans with ORCA
    /// (RVO2's 0.5 by default; the scenario key `avoidance_share`): 0.2 against 0.8 makes it give
    /// way less, and ORCA's guarantee for a pair holds while the two add up to at least 1. V-RVO
    /// and BVC do not use it. `IndexError` for a number out of range, `ValueError` for a share
    /// outside (0, 1].
    fn set_avoidance_share(&mut self, agent: usize, share: f64) -> PyResult<()> {
        let id = self.id_of(agent)?;
        self.world()?
            .set_avoidance_share(id, share)
            .map_err(sim_error)
    }

    /// The figures of the run so far, as a dict with the keys of `metrics.json`.
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let metrics = self.world_ref()?.metrics();
        metrics_dict(py, &metrics)
    }

    /// The events recorded since the last call, as dicts with a `"kind"` of `"collision"`,
    /// `"mode"` or `"fallback"`, the `"step"` and the `"agent"` (its number), and the event's
    /// own fields (see the stubs).
    fn events<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let index: HashMap<AgentId, usize> = self
            .ids
            .iter()
            .enumerate()
            .map(|(k, id)| (*id, k))
            .collect();
        // Every agent keeps its number (the order of addition) for the life of the world: none is
        // ever removed, `set_goals` included.
        let num = |id: AgentId| index.get(&id).copied();
        let events = self.world()?.take_events();
        let list = PyList::empty(py);
        for e in events {
            let d = PyDict::new(py);
            match e {
                SimEvent::Collision {
                    step,
                    time,
                    agent,
                    other,
                    clearance,
                    point,
                    at_fault,
                } => {
                    d.set_item("kind", "collision")?;
                    d.set_item("step", step)?;
                    d.set_item("time", time)?;
                    d.set_item("agent", num(agent))?;
                    let other = match other {
                        Other::Agent(id) => ("agent", num(id)),
                        Other::StaticObstacle(k) => ("static_obstacle", Some(k)),
                        Other::MovingObstacle(k) => ("moving_obstacle", Some(k)),
                    };
                    d.set_item("other", other)?;
                    d.set_item("clearance", clearance)?;
                    d.set_item("point", (point.x, point.y))?;
                    d.set_item("at_fault", at_fault)?;
                }
                SimEvent::Mode {
                    step,
                    agent,
                    from,
                    to,
                    partner,
                    cause,
                } => {
                    d.set_item("kind", "mode")?;
                    d.set_item("step", step)?;
                    d.set_item("agent", num(agent))?;
                    d.set_item("from", from.as_str())?;
                    d.set_item("to", to.as_str())?;
                    d.set_item("partner", partner.and_then(num))?;
                    d.set_item("cause", cause.as_str())?;
                }
                SimEvent::Fallback { step, agent, kind } => {
                    d.set_item("kind", "fallback")?;
                    d.set_item("step", step)?;
                    d.set_item("agent", num(agent))?;
                    d.set_item("fallback", kind.as_str())?;
                }
            }
            list.append(d)?;
        }
        Ok(list)
    }

    fn __repr__(&self) -> PyResult<String> {
        let w = self.world_ref()?;
        Ok(format!(
            "World(agents={}, obstacles={}, dt={}, step={})",
            w.agents().len(),
            w.obstacle_polygons().len(),
            w.config().dt,
            w.step_count()
        ))
    }
}

/// An error made without the GIL, turned into a Python exception once it is held again.
enum SendError {
    Scenario(vrvo_scenario::ScenarioError),
    Sim(vrvo_sim::SimError),
}

impl SendError {
    fn into_py(self) -> PyErr {
        match self {
            SendError::Scenario(e) => scenario_error(e),
            SendError::Sim(e) => sim_error(e),
        }
    }
}

fn scenario_error_send(e: vrvo_scenario::ScenarioError) -> SendError {
    SendError::Scenario(e)
}

/// The starts and goals of the benchmark crowd (`vrvo_sim::crowd`): two `(n, 2)` arrays (m),
/// the same for the same `seed`.
#[pyfunction]
#[pyo3(signature = (n, seed=1))]
pub fn crowd<'py>(
    py: Python<'py>,
    n: usize,
    seed: u64,
) -> (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>) {
    let pairs = vrvo_sim::crowd(n, seed);
    (
        points_array(py, pairs.iter().map(|p| p.0)),
        points_array(py, pairs.iter().map(|p| p.1)),
    )
}
