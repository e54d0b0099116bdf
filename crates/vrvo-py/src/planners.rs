//! `vrvo.VRvo`, `vrvo.Orca`, `vrvo.Bvc`: one agent's planner, for a simulator of your own.
//!
//! A call gives the bodies around the agent with what the neighbour rule needs of each (its state,
//! its own limits and dynamics, its planner); [`vrvo_planner::Surroundings::select`] chooses the
//! planner's neighbours and moving obstacles from them as the world does for its agents.

use std::sync::Mutex;

use glam::DVec2;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vrvo_planner::{
    AgentState, Body, Cooperation, DynamicsKind, Limits, MovingObstacle, Neighbour, PlanReport,
    Planner, Selection, StaticObstacles, Surroundings, Turning,
};
use vrvo_sim::{AgentSpec, PlannerKind, WorldConfig};

use crate::args::{selection, AgentArgs};
use crate::convert::{command_tuple, plan_error, positive, rows, vec2};

/// The keys of a neighbour's dict, in the order the docs give them.
const NEIGHBOUR_KEYS: &[&str] = &[
    "position",
    "velocity",
    "radius",
    "max_speed",
    "max_accel",
    "dynamics",
    "planner",
];

/// The keys of a moving obstacle's dict.
const MOVING_KEYS: &[&str] = &["position", "velocity", "radius", "max_accel"];

/// The rows of `obj` (`None`: none) as dicts with exactly the keys `keys`. A row that is not a
/// dict (the 5-column rows `[x, y, vx, vy, radius]` of old) or lacks keys is a `ValueError`
/// naming the row and what it lacks, with `why` saying what those are for.
fn dict_rows<'py>(
    obj: Option<&Bound<'py, PyAny>>,
    what: &str,
    keys: &[&str],
    why: &str,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for (k, row) in obj.try_iter()?.enumerate() {
        let row = row?;
        let Ok(dict) = row.cast_into::<PyDict>() else {
            return Err(PyValueError::new_err(format!(
                "{what} row {k} is not a dict: each row must give {} ({why}); a row of numbers \
                 such as [x, y, vx, vy, radius] lacks {}",
                keys.join(", "),
                keys.get(3..).unwrap_or_default().join(", ")
            )));
        };
        let mut missing = Vec::new();
        for key in keys {
            if !dict.contains(*key)? {
                missing.push(*key);
            }
        }
        if !missing.is_empty() {
            return Err(PyValueError::new_err(format!(
                "{what} row {k} lacks {} ({why})",
                missing.join(", ")
            )));
        }
        for key in dict.keys() {
            let name: String = key.str()?.extract()?;
            if !keys.contains(&name.as_str()) {
                return Err(PyValueError::new_err(format!(
                    "{what} row {k}: unknown key `{name}`, expected: {}",
                    keys.join(", ")
                )));
            }
        }
        out.push(dict);
    }
    Ok(out)
}

/// The value of `key` in a row of [`dict_rows`] (which checked that it is there).
fn item<'py>(row: &Bound<'py, PyDict>, key: &str) -> PyResult<Bound<'py, PyAny>> {
    row.get_item(key)?
        .ok_or_else(|| PyValueError::new_err(format!("no {key}")))
}

/// A finite pair `(x, y)` of a row, or a `ValueError` naming the row.
fn row_vec2(row: &Bound<'_, PyDict>, key: &str, at: &str) -> PyResult<DVec2> {
    let v = vec2(&item(row, key)?, &format!("{at}: {key}"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(PyValueError::new_err(format!("{at}: {key} is not finite")))
    }
}

/// A finite positive number of a row, or a `ValueError` naming the row.
fn row_positive(row: &Bound<'_, PyDict>, key: &str, at: &str) -> PyResult<f64> {
    let value: f64 = item(row, key)?
        .extract()
        .map_err(|_| PyValueError::new_err(format!("{at}: {key} must be a number")))?;
    positive(&format!("{at}: {key}"), value)
}

/// A named choice of a row (`"single"`, `"vrvo"`, ...), or a `ValueError` naming the row.
fn row_kind<T: std::str::FromStr<Err = vrvo_planner::ParseKindError>>(
    row: &Bound<'_, PyDict>,
    key: &str,
    at: &str,
) -> PyResult<T> {
    let word: String = item(row, key)?
        .extract()
        .map_err(|_| PyValueError::new_err(format!("{at}: {key} must be a string")))?;
    word.parse()
        .map_err(|e: vrvo_planner::ParseKindError| PyValueError::new_err(format!("{at}: {e}")))
}

/// A planner with its agent's limits, time step and static obstacles: what every call shares.
struct Core {
    /// `Mutex` only to make the classes `Sync` (planners are `Send`); `&mut self` calls use
    /// `get_mut` and never wait.
    planner: Mutex<Box<dyn Planner>>,
    spec: AgentSpec,
    selection: Selection,
    /// The planner's own [`Planner::cooperation`], asked once.
    cooperation: Cooperation,
    dt: f64,
    obstacles: StaticObstacles,
    report: PlanReport,
    bodies: Vec<Body>,
    moving: Vec<MovingObstacle>,
    inputs: Surroundings,
}

impl Core {
    /// A `kind` planner for an agent of `args`, steps of `dt` (s; `None`: the world's default)
    /// and static `obstacles` (convex polygons, each a list of `(x, y)`, m).
    fn new(
        kind: PlannerKind,
        args: &AgentArgs<'_>,
        dt: Option<f64>,
        obstacles: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut spec = args.spec()?;
        spec.planner = kind;
        positive("radius", spec.radius)?;
        positive("max_speed", spec.max_speed)?;
        positive("max_accel", spec.max_accel)?;
        positive("neighbor_dist", spec.neighbor_dist)?;
        if spec.dynamics == DynamicsKind::DifferentialDrive {
            Turning::new(spec.max_angular_speed, spec.max_reverse_speed)
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            if spec.max_reverse_speed > spec.max_speed {
                return Err(PyValueError::new_err(format!(
                    "max_reverse_speed {} m/s is more than max_speed {} m/s",
                    spec.max_reverse_speed, spec.max_speed
                )));
            }
        }
        let planner = vrvo_sim::make_planner(&spec, None).map_err(plan_error)?;
        let mut polygons = Vec::new();
        if let Some(list) = obstacles.filter(|o| !o.is_none()) {
            for (k, poly) in list.try_iter()?.enumerate() {
                let poly = poly?;
                polygons.push(
                    rows::<2>(Some(&poly), &format!("obstacle {k}"))?
                        .into_iter()
                        .map(DVec2::from)
                        .collect::<Vec<_>>(),
                );
            }
        }
        Ok(Self {
            cooperation: planner.cooperation(),
            planner: Mutex::new(planner),
            selection: selection(&spec),
            spec,
            dt: positive("dt", dt.unwrap_or(WorldConfig::default().dt))?,
            obstacles: StaticObstacles::from_polygons(&polygons).map_err(plan_error)?,
            report: PlanReport::default(),
            bodies: Vec::new(),
            moving: Vec::new(),
            inputs: Surroundings::new(),
        })
    }

    /// The bodies of `neighbours` ([`dict_rows`] with [`NEIGHBOUR_KEYS`]), with their reaches over
    /// this planner's step, into `self.bodies`.
    fn read_neighbours(&mut self, neighbours: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let why = "a neighbour's own limits and dynamics give how far it can get within the \
                   step, and its planner whether it cooperates";
        self.bodies.clear();
        for (k, row) in dict_rows(neighbours, "neighbours", NEIGHBOUR_KEYS, why)?
            .iter()
            .enumerate()
        {
            let at = format!("neighbours row {k}");
            let limits = Limits {
                max_speed: row_positive(row, "max_speed", &at)?,
                max_accel: row_positive(row, "max_accel", &at)?,
            };
            let dynamics: DynamicsKind = row_kind(row, "dynamics", &at)?;
            let planner: PlannerKind = row_kind(row, "planner", &at)?;
            self.bodies.push(Body::new(
                row_vec2(row, "position", &at)?,
                row_vec2(row, "velocity", &at)?,
                row_positive(row, "radius", &at)?,
                dynamics,
                limits,
                vrvo_sim::cooperation_of(planner),
                self.dt,
            ));
        }
        Ok(())
    }

    /// The moving obstacles of `moving` ([`dict_rows`] with [`MOVING_KEYS`]) into `self.moving`.
    fn read_moving(&mut self, moving: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let why = "the planner keeps a moving obstacle's stopping distance at its own max_accel \
                   free";
        self.moving.clear();
        for (k, row) in dict_rows(moving, "moving_obstacles", MOVING_KEYS, why)?
            .iter()
            .enumerate()
        {
            let at = format!("moving_obstacles row {k}");
            self.moving.push(MovingObstacle {
                position: row_vec2(row, "position", &at)?,
                velocity: row_vec2(row, "velocity", &at)?,
                radius: row_positive(row, "radius", &at)?,
                max_accel: row_positive(row, "max_accel", &at)?,
            });
        }
        Ok(())
    }

    /// The agent's heading (rad): `heading`, which a differential drive must give and the
    /// integrators may leave out (they ignore it).
    fn heading(&self, heading: Option<f64>) -> PyResult<f64> {
        match heading {
            Some(h) => Ok(h),
            None if self.spec.dynamics == DynamicsKind::DifferentialDrive => Err(
                PyValueError::new_err("a differential drive's plan needs its heading (rad)"),
            ),
            None => Ok(0.0),
        }
    }

    fn plan(
        &mut self,
        position: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        heading: Option<f64>,
        neighbours: Option<&Bound<'_, PyAny>>,
        moving_obstacles: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<(&'static str, (f64, f64))> {
        let agent = AgentState {
            heading: self.heading(heading)?,
            angular_speed: 0.0,
            position: vec2(position, "position")?,
            velocity: vec2(velocity, "velocity")?,
            radius: self.spec.radius,
            max_speed: self.spec.max_speed,
            max_accel: self.spec.max_accel,
            goal: vec2(goal, "goal")?,
        };
        agent.validate().map_err(plan_error)?;
        self.read_neighbours(neighbours)?;
        self.read_moving(moving_obstacles)?;
        // As the world plans an agent (`vrvo_sim`'s planning step): the neighbour rule, then the
        // planner with what it chose.
        let me = Body::of_agent(&agent, self.spec.dynamics, self.cooperation, self.dt);
        let (neighbours, moving): (&[Neighbour], &[MovingObstacle]) =
            if self.cooperation.is_reactive() {
                self.inputs
                    .select(&me, &self.selection, &self.bodies, &self.moving)
                    .map_err(plan_error)?;
                (self.inputs.neighbours(), self.inputs.moving())
            } else {
                (&[], &[])
            };
        let planner = self
            .planner
            .get_mut()
            .map_err(|_| PyRuntimeError::new_err("the planner was left inconsistent by a panic"))?;
        let command = planner
            .plan_into(
                &agent,
                neighbours,
                &self.obstacles,
                moving,
                self.dt,
                &mut self.report,
            )
            .map_err(plan_error)?;
        Ok(command_tuple(command))
    }

    /// The fallback the last plan used, by the name `metrics()` counts it under, or `None`.
    fn fallback(&self) -> Option<&'static str> {
        self.report.fallback.as_ref().map(|f| f.kind().as_str())
    }
}

macro_rules! planner_class {
    ($rust:ident, $python:literal, $kind:expr, $doc:literal) => {
        #[doc = $doc]
        ///
        /// `plan(position, velocity, goal, neighbours=None, moving_obstacles=None, heading=None)`
        /// returns the command for the next step of `dt` as `(kind, (x, y))`: `("velocity", v)`
        /// (m/s), `("acceleration", a)` (m/s², double integrators), `("unicycle", (speed,
        /// angular_speed))` (m/s, rad/s counter-clockwise; differential drives) or `("brake",
        /// (0, 0))`. `heading` (rad, counter-clockwise from +x) is the agent's own, which a
        /// differential drive must give; the integrators ignore it.
        ///
        /// `neighbours`: every other agent around this one, each a dict with `position` (m),
        /// `velocity` (m/s), `radius` (m), its own `max_speed` (m/s) and `max_accel` (m/s²),
        /// its `dynamics` (`"single"`, `"double"`, `"differential-drive"`) and its `planner`
        /// (`"vrvo"`, `"orca"`, `"bvc"`, `"none"`); `moving_obstacles`: bodies that avoid no one,
        /// each a dict with `position`, `velocity`, `radius` and its own `max_accel`. A row that
        /// lacks one (the old `[x, y, vx, vy, radius]` rows) is a `ValueError` naming it. The planner's inputs
        /// are chosen from them by the world's rule (`vrvo_planner::Surroundings`): the
        /// `max_neighbors` nearest within `neighbor_dist`, and for V-RVO and BVC every body that
        /// could reach the agent's cell within the step, whatever the count; a body whose
        /// planner this one does not cooperate with is a moving obstacle.
        ///
        /// The guarantee (two V-RVO or BVC agents planned so never collide within the step)
        /// holds when the caller gives every body within `r + reach + max_j (r_j + reach_j)` of
        /// the agent (radii plus how far each can get in the step, and for a double integrator
        /// its braking distance), each body's true limits and dynamics, every state from the
        /// same instant, and the other agents plan by the same rule. Given fewer, it is gone.
        ///
        /// `__init__(radius, max_speed, max_accel, dt, dynamics, neighbor_dist, max_neighbors,
        /// time_horizon, time_horizon_obst, obstacles, max_angular_speed, max_reverse_speed)`:
        /// m, m/s, m/s², s, rad/s, m/s; every parameter left
        /// out (`None`) is `vrvo_sim::AgentSpec::default()`'s, `dt` is
        /// `vrvo_sim::WorldConfig::default()`'s, as for the world's agents.
        #[pyclass(name = $python, module = "vrvo")]
        pub struct $rust {
            core: Core,
        }

        #[pymethods]
        impl $rust {
            /// A planner for an agent of `radius` (m), `max_speed` (m/s) and `max_accel`
            /// (m/s²), steps of `dt` (s), `dynamics` `"single"`, `"double"` or
            /// `"differential-drive"` (turning at most `max_angular_speed`, rad/s, and reversing
            /// at most `max_reverse_speed`, m/s, at most `max_speed`); it selects its
            /// neighbours as the world does, by `neighbor_dist` (m) and `max_neighbors`; V-RVO
            /// and BVC cells are bounded by a square of half-side `neighbor_dist`; ORCA's
            /// horizons are `time_horizon` and `time_horizon_obst` (s), V-RVO's cones look
            /// `time_horizon` ahead. `obstacles`: convex polygons, each a list of `(x, y)`.
            /// Every parameter left out (`None`) is `vrvo_sim::AgentSpec::default()`'s, `dt`
            /// `vrvo_sim::WorldConfig::default()`'s.
            #[new]
            #[pyo3(signature = (radius=None, max_speed=None, max_accel=None, dt=None,
                        dynamics=None, neighbor_dist=None, max_neighbors=None, time_horizon=None,
                        time_horizon_obst=None, obstacles=None, max_angular_speed=None,
                        max_reverse_speed=None))]
            #[allow(clippy::too_many_arguments)] // Python's keywords; `AgentArgs` carries them.
            fn new(
                radius: Option<f64>,
                max_speed: Option<f64>,
                max_accel: Option<f64>,
                dt: Option<f64>,
                dynamics: Option<&str>,
                neighbor_dist: Option<f64>,
                max_neighbors: Option<usize>,
                time_horizon: Option<f64>,
                time_horizon_obst: Option<f64>,
                obstacles: Option<&Bound<'_, PyAny>>,
                max_angular_speed: Option<f64>,
                max_reverse_speed: Option<f64>,
            ) -> PyResult<Self> {
                let args = AgentArgs {
                    radius,
                    max_speed,
                    max_accel,
                    dynamics,
                    max_angular_speed,
                    max_reverse_speed,
                    neighbor_dist,
                    max_neighbors,
                    time_horizon,
                    time_horizon_obst,
                    ..AgentArgs::default()
                };
                Ok(Self {
                    core: Core::new($kind, &args, dt, obstacles)?,
                })
            }

            /// The command for the next step (see the class docs).
            #[pyo3(signature = (position, velocity, goal, neighbours=None, moving_obstacles=None,
                        heading=None))]
            fn plan(
                &mut self,
                position: &Bound<'_, PyAny>,
                velocity: &Bound<'_, PyAny>,
                goal: &Bound<'_, PyAny>,
                neighbours: Option<&Bound<'_, PyAny>>,
                moving_obstacles: Option<&Bound<'_, PyAny>>,
                heading: Option<f64>,
            ) -> PyResult<(&'static str, (f64, f64))> {
                self.core
                    .plan(position, velocity, goal, heading, neighbours, moving_obstacles)
            }

            /// The fallback the last `plan` used (`"all_blocked"`, `"degenerate_cell"`,
            /// `"no_cell"`, `"no_safe_plan"`, `"orca_infeasible"`), or `None`.
            #[getter]
            fn fallback(&self) -> Option<&'static str> {
                self.core.fallback()
            }
        }
    };
}

planner_class!(
    PyVRvo,
    "VRvo",
    PlannerKind::Vrvo,
    "V-RVO: the buffered Voronoi cell and the RVO cones (the world's defaults)."
);
planner_class!(
    PyOrca,
    "Orca",
    PlannerKind::Orca,
    "ORCA exactly as RVO2 computes it, towards the goal at RVO2's example preferred velocity."
);
planner_class!(
    PyBvc,
    "Bvc",
    PlannerKind::Bvc,
    "The pure buffered Voronoi cell: the point of the cell closest to the goal."
);
