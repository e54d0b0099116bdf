//! `vrvo.VRvo`, `vrvo.Orca`, `vrvo.Bvc`: one agent's planner, for a simulator of your own.

use std::sync::Mutex;

use glam::DVec2;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use vrvo_planner::{
    AgentState, Command, MovingObstacle, Neighbour, PlanReport, Planner, StaticObstacles,
};
use vrvo_sim::{AgentSpec, PlannerKind};

use crate::convert::{plan_error, positive, rows, vec2};

/// A planner with its agent's limits, time step and static obstacles: what every call shares.
struct Core {
    /// `Mutex` only to make the classes `Sync` (planners are `Send`); `&mut self` calls use
    /// `get_mut` and never wait.
    planner: Mutex<Box<dyn Planner>>,
    spec: AgentSpec,
    dt: f64,
    obstacles: StaticObstacles,
    report: PlanReport,
    neighbours: Vec<Neighbour>,
    moving: Vec<MovingObstacle>,
}

impl Core {
    #[allow(clippy::too_many_arguments)]
    fn new(
        kind: PlannerKind,
        radius: f64,
        max_speed: f64,
        max_accel: f64,
        dt: f64,
        dynamics: &str,
        neighbor_dist: f64,
        time_horizon: f64,
        time_horizon_obst: f64,
        obstacles: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let spec = AgentSpec {
            radius: positive("radius", radius)?,
            max_speed: positive("max_speed", max_speed)?,
            max_accel: positive("max_accel", max_accel)?,
            dynamics: crate::convert::kind(dynamics)?,
            planner: kind,
            neighbor_dist: positive("neighbor_dist", neighbor_dist)?,
            time_horizon,
            time_horizon_obst,
            ..AgentSpec::default()
        };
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
            planner: Mutex::new(planner),
            spec,
            dt: positive("dt", dt)?,
            obstacles: StaticObstacles::from_polygons(&polygons).map_err(plan_error)?,
            report: PlanReport::default(),
            neighbours: Vec::new(),
            moving: Vec::new(),
        })
    }

    fn plan(
        &mut self,
        position: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        neighbours: Option<&Bound<'_, PyAny>>,
        moving_obstacles: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<(&'static str, (f64, f64))> {
        let agent = AgentState {
            position: vec2(position, "position")?,
            velocity: vec2(velocity, "velocity")?,
            radius: self.spec.radius,
            max_speed: self.spec.max_speed,
            max_accel: self.spec.max_accel,
            goal: vec2(goal, "goal")?,
        };
        let max_accel = self.spec.max_accel;
        self.neighbours.clear();
        self.neighbours
            .extend(rows::<5>(neighbours, "neighbours")?.into_iter().map(
                |[x, y, vx, vy, radius]| Neighbour {
                    position: DVec2::new(x, y),
                    velocity: DVec2::new(vx, vy),
                    radius,
                    max_accel,
                },
            ));
        self.moving.clear();
        self.moving.extend(
            rows::<5>(moving_obstacles, "moving_obstacles")?
                .into_iter()
                .map(|[x, y, vx, vy, radius]| MovingObstacle {
                    position: DVec2::new(x, y),
                    velocity: DVec2::new(vx, vy),
                    radius,
                    max_accel,
                }),
        );
        let planner = self
            .planner
            .get_mut()
            .map_err(|_| PyRuntimeError::new_err("the planner was left inconsistent by a panic"))?;
        let command = planner
            .plan_into(
                &agent,
                &self.neighbours,
                &self.obstacles,
                &self.moving,
                self.dt,
                &mut self.report,
            )
            .map_err(plan_error)?;
        Ok(match command {
            Command::Velocity(v) => ("velocity", (v.x, v.y)),
            Command::Acceleration(a) => ("acceleration", (a.x, a.y)),
            Command::Brake => ("brake", (0.0, 0.0)),
        })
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
        /// `plan(position, velocity, goal, neighbours=None, moving_obstacles=None)` returns the
        /// command for the next step of `dt` as `(kind, (x, y))`: `("velocity", v)` (m/s),
        /// `("acceleration", a)` (m/s², double integrators) or `("brake", (0, 0))`.
        /// `neighbours` and `moving_obstacles` are `(K, 5)` arrays of x, y, vx, vy, radius (m,
        /// m/s), nearest first; they are taken to brake at this agent's `max_accel`.
        #[pyclass(name = $python, module = "vrvo")]
        pub struct $rust {
            core: Core,
        }

        #[pymethods]
        impl $rust {
            /// A planner for an agent of `radius` (m), `max_speed` (m/s) and `max_accel`
            /// (m/s²), steps of `dt` (s), `dynamics` `"single"` or `"double"`; V-RVO and BVC
            /// cells are bounded by a square of half-side `neighbor_dist` (m); ORCA's horizons
            /// are `time_horizon` and `time_horizon_obst` (s), V-RVO's cones look
            /// `time_horizon` ahead. `obstacles`: convex polygons, each a list of `(x, y)`.
            #[new]
            #[pyo3(signature = (radius=0.25, max_speed=2.0, max_accel=1.0, dt=0.1,
                dynamics="single", neighbor_dist=5.0, time_horizon=2.0, time_horizon_obst=2.0,
                obstacles=None))]
            #[allow(clippy::too_many_arguments)]
            fn new(
                radius: f64,
                max_speed: f64,
                max_accel: f64,
                dt: f64,
                dynamics: &str,
                neighbor_dist: f64,
                time_horizon: f64,
                time_horizon_obst: f64,
                obstacles: Option<&Bound<'_, PyAny>>,
            ) -> PyResult<Self> {
                Ok(Self {
                    core: Core::new(
                        $kind,
                        radius,
                        max_speed,
                        max_accel,
                        dt,
                        dynamics,
                        neighbor_dist,
                        time_horizon,
                        time_horizon_obst,
                        obstacles,
                    )?,
                })
            }

            /// The command for the next step (see the class docs).
            #[pyo3(signature = (position, velocity, goal, neighbours=None, moving_obstacles=None))]
            fn plan(
                &mut self,
                position: &Bound<'_, PyAny>,
                velocity: &Bound<'_, PyAny>,
                goal: &Bound<'_, PyAny>,
                neighbours: Option<&Bound<'_, PyAny>>,
                moving_obstacles: Option<&Bound<'_, PyAny>>,
            ) -> PyResult<(&'static str, (f64, f64))> {
                self.core
                    .plan(position, velocity, goal, neighbours, moving_obstacles)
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
