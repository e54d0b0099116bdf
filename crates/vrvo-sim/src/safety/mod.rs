//! The randomised safety suites: seeded random dense scenes, run to the end with the paper's
//! guarantees measured on every agent-step.
//!
//! A scene ([`random_scene`]) has 2 to 100 V-RVO agents with radii in `[0.15, 0.4]` m at 0.3 to 1
//! agent per m², random starts and goals, static convex obstacles in half of the scenes and, in a
//! double-integrator suite, non-reactive moving obstacles at up to 1 m/s in three scenes of four.
//! [`run_scene`] steps the [`World`] and checks after every step:
//! - the continuous-time monitor's collisions ([`Metrics`](crate::Metrics)), split into at-fault
//!   ones and the rest;
//! - **the cell guarantee**: every agent's new position lies in the cell its planner reported for
//!   the step ([`crate::AgentView::report`]), up to [`CELL_TOLERANCE`].
//!
//! The tests `tests/safety_si.rs` and `tests/safety_di.rs` assert on these figures, and
//! `vrvo report` writes them into `docs/results.md` (section Safety).
//!
//! This module holds the suites, their configuration and the [`Scene`], and runs them; `scene`
//! generates the random scenes, `outcome` checks a run, `summary` sums a suite's outcomes, and
//! `short` explains the agents short of their goals.

use glam::DVec2;
use rayon::prelude::*;
use vrvo_planner::SensingError;
use vrvo_scenario::{AgentSpec, DynamicsKind, MovingObstacleSpec, PlannerKind};

use crate::{SimError, World, WorldConfig};
use vrvo_deadlock::{DeadlockParams, Resolution};

mod outcome;
mod scene;
mod short;
mod summary;
pub use outcome::{run_world, AtFault, CellViolation, SceneOutcome};
pub use scene::random_scene;
pub use short::{Blocker, ShortAgent, PROGRESS, REACH};
pub use summary::{summarise, SuiteSummary};

/// How far outside its reported cell a new position may be (m) before it counts as leaving it.
///
/// The planner clamps each step to the cell's exact half-planes, but the reported polygon is those
/// half-planes clipped with `vrvo_geometry::EPSILON` (1e-9 m) snapping: a vertex within 1e-9 m of a
/// line counts as on it, and vertices closer than 1e-9 m are merged, so the polygon can differ from
/// the exact intersection by about 1e-9 m. Integration adds rounding of about 1e-15 m. The monitor
/// uses the same 1e-9 m for collisions ([`crate::COLLISION_TOLERANCE`]).
pub const CELL_TOLERANCE: f64 = 1e-9;

vrvo_dynamics::spelled_enum! {
    /// Which suite a scene belongs to, spelled `single`, `double`, `differential-drive` and
    /// `accelerated-drive` (`vrvo suite`, the tables).
    Suite, "suite" {
        /// Single integrators, static obstacles in half of the scenes.
        SingleIntegrator => "single",
        /// Double integrators in the default braking-segment cells, static obstacles in half of
        /// the scenes and moving obstacles at up to 1 m/s in three of four.
        DoubleIntegrator => "double",
        /// Kinematic differential drives facing random headings, static obstacles in half of
        /// the scenes (the single integrators' scenes).
        DifferentialDrive => "differential-drive",
        /// The differential drives' scenes, each robot with acceleration limits: `max_accel`
        /// (1 m/s², the default) and [`ACCELERATED_DRIVE_ANGULAR_ACCEL`].
        AcceleratedDrive => "accelerated-drive",
    }
}

/// The angular acceleration limit (rad/s²) of the robots of [`Suite::AcceleratedDrive`]: from
/// rest to the default turning speed of π rad/s in half a second.
pub const ACCELERATED_DRIVE_ANGULAR_ACCEL: f64 = 2.0 * std::f64::consts::PI;

impl Suite {
    /// The dynamics of this suite's agents.
    pub fn dynamics(self) -> DynamicsKind {
        match self {
            Suite::SingleIntegrator => DynamicsKind::Single,
            Suite::DoubleIntegrator => DynamicsKind::Double,
            Suite::DifferentialDrive | Suite::AcceleratedDrive => DynamicsKind::DifferentialDrive,
        }
    }

    /// The steps a scene of this suite runs at most (0.1 s each).
    pub fn steps(self) -> u64 {
        match self {
            Suite::SingleIntegrator
            | Suite::DoubleIntegrator
            | Suite::DifferentialDrive
            | Suite::AcceleratedDrive => 400,
        }
    }
}

/// Who plans in a suite's scenes, whether they resolve deadlocks, and for how long: the suites'
/// scenes with another planner or deadlock flag, as `vrvo suite` runs them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuiteConfig {
    /// Every agent's planner.
    pub planner: PlannerKind,
    /// Every agent's deadlock-resolution flag (it only acts on V-RVO and BVC agents).
    pub deadlock: bool,
    /// Steps a scene runs at most (0.1 s each).
    pub steps: u64,
    /// How agents with the flag resolve deadlocks, for both dynamics; `None` for the defaults of
    /// [`DeadlockParams`] (yielding and swaps for single integrators, yielding for double
    /// integrators).
    pub resolution: Option<Resolution>,
    /// Errors in what each agent observes of the others ([`World::set_sensing`], drawn from the
    /// scene's seed); `None` for exact sensing.
    pub sensing: Option<SensingError>,
}

impl SuiteConfig {
    /// The suites' own configuration: V-RVO, resolution off, [`Suite::steps`].
    pub fn of(suite: Suite) -> Self {
        SuiteConfig {
            planner: PlannerKind::Vrvo,
            deadlock: false,
            steps: suite.steps(),
            resolution: None,
            sensing: None,
        }
    }

    /// How an agent of `suite` with the flag on resolves deadlocks under this configuration.
    pub fn resolution_in(&self, suite: Suite) -> Resolution {
        let r = self
            .deadlock_params()
            .unwrap_or_default()
            .resolution(suite.dynamics());
        if suite == Suite::AcceleratedDrive {
            r.without_swaps()
        } else {
            r
        }
    }

    /// The deadlock parameters of the configuration (the world's defaults when `resolution` is
    /// `None`).
    pub fn deadlock_params(&self) -> Option<DeadlockParams> {
        self.resolution.map(|r| DeadlockParams {
            single_integrator_resolution: r,
            double_integrator_resolution: r,
            ..DeadlockParams::default()
        })
    }
}

/// A random scene: everything [`World`] needs.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The seed it was drawn from.
    pub seed: u64,
    /// The agents (V-RVO, the suite's dynamics, the paper's limits: 2 m/s, 1 m/s²).
    pub agents: Vec<AgentSpec>,
    /// Static convex obstacles, counter-clockwise (m).
    pub obstacles: Vec<Vec<DVec2>>,
    /// Non-reactive moving obstacles.
    pub moving_obstacles: Vec<MovingObstacleSpec>,
    /// Steps to run at most.
    pub steps: u64,
    /// Deadlock parameters other than the world's defaults, if any.
    pub deadlock_params: Option<DeadlockParams>,
    /// Observation errors, if any ([`SuiteConfig::sensing`]).
    pub sensing: Option<SensingError>,
}

impl Scene {
    /// The same scene with every agent's planner and deadlock flag, the step limit and the
    /// sensing errors of `config`.
    pub fn configured(mut self, config: &SuiteConfig) -> Self {
        for a in &mut self.agents {
            a.planner = config.planner;
            a.deadlock = config.deadlock;
        }
        self.steps = config.steps;
        self.deadlock_params = config.deadlock_params();
        self.sensing = config.sensing;
        self
    }
}

impl Scene {
    /// The world of this scene with `config`: its obstacles, moving obstacles, agents and deadlock
    /// parameters.
    pub fn world(&self, config: WorldConfig) -> Result<World, SimError> {
        let mut world = World::new(config)?;
        world.set_obstacles(self.obstacles.clone())?;
        for m in &self.moving_obstacles {
            world.add_moving_obstacle(m.clone())?;
        }
        world.add_agents(self.agents.clone())?;
        if let Some(params) = self.deadlock_params {
            world.set_deadlock_params(DeadlockParams {
                eps_p: world.config().goal_tolerance,
                ..params
            })?;
        }
        if let Some(error) = self.sensing {
            world.set_sensing(error, self.seed);
        }
        Ok(world)
    }
}

/// Runs a scene to its end (all arrived, or its step limit), checking every agent-step.
pub fn run_scene(scene: &Scene) -> Result<SceneOutcome, SimError> {
    let mut world = scene.world(WorldConfig {
        name: format!("safety-{}", scene.seed),
        threads: 1,
        ..WorldConfig::default()
    })?;
    run_world(&mut world, scene.seed, scene.steps)
}

/// Runs the scenes of `seeds` in `suite` on `threads` threads (one scene per thread at a time;
/// the outcomes do not depend on the thread count) and returns them in seed order.
pub fn run_suite(
    suite: Suite,
    seeds: impl IntoIterator<Item = u64>,
    threads: usize,
) -> Result<Vec<SceneOutcome>, SimError> {
    run_suite_with(suite, &SuiteConfig::of(suite), seeds, threads)
}

/// [`run_suite`] with the scenes [`Scene::configured`] by `config`.
pub fn run_suite_with(
    suite: Suite,
    config: &SuiteConfig,
    seeds: impl IntoIterator<Item = u64>,
    threads: usize,
) -> Result<Vec<SceneOutcome>, SimError> {
    let seeds: Vec<u64> = seeds.into_iter().collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| SimError::Threads {
            threads,
            message: e.to_string(),
        })?;
    pool.install(|| {
        seeds
            .par_iter()
            .map(|&seed| run_scene(&random_scene(seed, suite).configured(config)))
            .collect()
    })
}

#[cfg(test)]
mod tests;
