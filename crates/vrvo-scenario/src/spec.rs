//! The validated scenario: plain data, ready for a simulator.

use glam::DVec2;
use serde::Serialize;

use crate::{
    ConeHorizon, DiCell, DiControl, DynamicsKind, PlannerKind, ScenarioError, SpeedRuleKind,
    TargetRule,
};

/// Goal tolerance used when a file gives none (m).
pub const DEFAULT_GOAL_TOLERANCE: f64 = 0.05;

/// A validated scenario.
///
/// Every agent is fully resolved (no defaults left to apply), and the whole scene has passed the
/// checks of [`Scenario::from_toml_str`]: finite and positive parameters, no overlapping starts or
/// goals, no start or goal inside an obstacle or outside the bounds.
///
/// Agents are numbered from 0: first the `[[agents]]` entries in file order, then the agents of
/// each `[[generators]]` entry in file order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scenario {
    /// Name of the scenario, from the file.
    pub name: String,
    /// Free-text description, from the file.
    pub description: Option<String>,
    /// Time step (s), positive.
    pub dt: f64,
    /// Number of steps to run, at least 1 (from `max_steps`, or `ceil(duration / dt)`).
    pub max_steps: u64,
    /// An agent has arrived when its centre is within this distance of its goal (m), positive.
    pub goal_tolerance: f64,
    /// Seed of the random generators and of any randomness in a run (the file's `seed`, replaced
    /// by [`LoadOptions::seed`](crate::LoadOptions::seed) when that is given).
    pub seed: u64,
    /// Global guidance around the static obstacles (the file's `guidance`, default `true`): each
    /// planning agent heads for the next visible waypoint of a shortest path round the obstacles
    /// instead of straight for its goal. It changes nothing in a scene without static obstacles.
    pub guidance: bool,
    /// Bounded errors in what each agent observes of the others (the file's `[sensing]`; none
    /// without it).
    pub sensing: Sensing,
    /// Workspace walls (m), if any: every start and goal disc lies inside them.
    pub bounds: Option<Bounds>,
    /// The agents, at least one.
    pub agents: Vec<AgentSpec>,
    /// Static obstacles: convex polygons, vertices counter-clockwise (m), at least 3 each.
    pub obstacles: Vec<Vec<DVec2>>,
    /// Non-reactive moving obstacles (discs).
    pub moving_obstacles: Vec<MovingObstacleSpec>,
}

impl Scenario {
    /// Length of a full run: `max_steps * dt` (s).
    pub fn duration(&self) -> f64 {
        self.max_steps as f64 * self.dt
    }

    /// Makes every agent use `planner` (for example from a `--planner` option).
    pub fn set_planner(&mut self, planner: PlannerKind) {
        self.agents.iter_mut().for_each(|a| a.planner = planner);
    }

    /// Makes every agent use `dynamics`.
    pub fn set_dynamics(&mut self, dynamics: DynamicsKind) {
        self.agents.iter_mut().for_each(|a| a.dynamics = dynamics);
    }

    /// Turns deadlock resolution on or off for every agent.
    pub fn set_deadlock(&mut self, deadlock: bool) {
        self.agents.iter_mut().for_each(|a| a.deadlock = deadlock);
    }

    /// Sets the number of steps to run. Errors (and leaves the scenario as it was) for 0.
    pub fn set_max_steps(&mut self, max_steps: u64) -> Result<(), ScenarioError> {
        if max_steps == 0 {
            return Err(ScenarioError::Override {
                setting: "max_steps",
                message: "must be a positive integer, got 0".to_owned(),
            });
        }
        self.max_steps = max_steps;
        Ok(())
    }
}

/// Bounded errors in what each planning agent observes of the bodies around it (the file's
/// `[sensing]`; the paper's future work). At every step, each agent sees each body it plans
/// around off by an error drawn uniformly from the disc of radius `position_error` (m), and its
/// velocity off by one from the disc of radius `velocity_error` (m/s), independently per
/// observer, body and step, from the scenario's seed. With `margin` (the default), the planner's
/// inputs are grown so that its cell keeps its guarantee for every error within the bounds
/// (`vrvo_planner::SensingError`); without it, they are taken as observed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sensing {
    /// Bound on the position error (m), finite and non-negative; 0 by default.
    pub position_error: f64,
    /// Bound on the velocity error (m/s), finite and non-negative; 0 by default.
    pub velocity_error: f64,
    /// Whether the planners add the margin that keeps their guarantee; `true` by default.
    pub margin: bool,
}

impl Default for Sensing {
    /// Exact sensing, with the margin on (it is zero then).
    fn default() -> Self {
        Self {
            position_error: 0.0,
            velocity_error: 0.0,
            margin: true,
        }
    }
}

impl Sensing {
    /// Whether any error is set.
    pub fn is_exact(&self) -> bool {
        self.position_error == 0.0 && self.velocity_error == 0.0
    }
}

/// Workspace walls: the axis-aligned box `[min, max]` (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bounds {
    /// Lower-left corner (m).
    pub min: DVec2,
    /// Upper-right corner (m), above `min` on both axes.
    pub max: DVec2,
}

impl Bounds {
    /// Whether the disc of centre `center` (m) and radius `radius` (m) lies inside the walls
    /// (touching counts as inside).
    pub fn contains_disc(&self, center: DVec2, radius: f64) -> bool {
        let lo = self.min + DVec2::splat(radius);
        let hi = self.max - DVec2::splat(radius);
        center.x >= lo.x && center.y >= lo.y && center.x <= hi.x && center.y <= hi.y
    }
}

/// One agent, fully resolved.
///
/// [`AgentSpec::default`] has the paper's parameters (radius 0.25 m, 2 m/s, 1 m/s², V-RVO, single
/// integrator) at the origin with its goal at the origin; the `[defaults]` table of a file starts
/// from it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AgentSpec {
    /// Start position (m).
    pub position: DVec2,
    /// Goal position (m).
    pub goal: DVec2,
    /// Initial velocity (m/s), at most `max_speed` long.
    pub velocity: DVec2,
    /// Disc radius (m), positive.
    pub radius: f64,
    /// Speed bound (m/s), positive.
    pub max_speed: f64,
    /// Acceleration bound (m/s²), positive; binds double integrators and the braking distances.
    pub max_accel: f64,
    /// Single or double integrator, or differential drive.
    pub dynamics: DynamicsKind,
    /// A differential drive's initial heading (rad, counter-clockwise from +x); `None`: along its
    /// initial velocity, else facing its goal ([`AgentSpec::initial_heading`]). The integrators
    /// ignore it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
    /// A differential drive's largest angular speed (rad/s), positive.
    pub max_angular_speed: f64,
    /// A differential drive's largest reverse speed (m/s), from 0 (never reverses) to
    /// `max_speed`.
    pub max_reverse_speed: f64,
    /// A differential drive's largest angular acceleration (rad/s²), positive; `None` (the
    /// default) for a kinematic base, whose speeds change at once. Given, the drive is
    /// acceleration-limited ([`AgentSpec::drive_acceleration`]): its angular speed changes by at
    /// most this times the step from one step to the next, its linear speed by at most
    /// `max_accel` times the step. The integrators ignore it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_angular_accel: Option<f64>,
    /// A differential drive's tracking error under ORCA (m), NH-ORCA's `E`: ORCA grows every
    /// radius by it (`vrvo_planner::OrcaConfig::tracking_error`).
    pub tracking_error: f64,
    /// An ORCA agent's share, in `(0, 1]`, of each pair's avoidance (RVO2's 1/2 by default;
    /// `vrvo_planner::OrcaConfig::avoidance_share`). V-RVO and BVC do not use it.
    pub avoidance_share: f64,
    /// Collision-avoidance method.
    pub planner: PlannerKind,
    /// Neighbours are the agents whose centres are within this distance (m), positive.
    pub neighbor_dist: f64,
    /// At most this many neighbours are taken into account, nearest first.
    pub max_neighbors: usize,
    /// Time horizon of the velocity obstacles against agents (s), positive.
    pub time_horizon: f64,
    /// Time horizon of the velocity obstacles against static obstacles (s), positive.
    pub time_horizon_obst: f64,
    /// Braking horizon `t_h` of the braking-aware cell (s), positive.
    pub braking_horizon: f64,
    /// Whether deadlock resolution is on (V-RVO and BVC agents; what it does per dynamics is
    /// `vrvo_deadlock::DeadlockParams`'s: yielding and swaps for single integrators, nothing for
    /// double integrators).
    pub deadlock: bool,
    /// Single-integrator speed rule of V-RVO.
    pub speed_rule: SpeedRuleKind,
    /// Angular penalty on boundary points left of the goal direction (rad), in `[0, π]`: a small,
    /// consistent preference for passing on the right that breaks mirror-symmetric ties.
    pub right_preference: f64,
    /// Cell of double-integrator V-RVO agents.
    pub di_cell: DiCell,
    /// How double-integrator V-RVO agents turn their target into an acceleration.
    pub di_control: DiControl,
    /// Which free boundary point V-RVO heads for.
    pub target_rule: TargetRule,
    /// How far ahead V-RVO's RVO cones look.
    pub cone_horizon: ConeHorizon,
    /// Its base's watchdog (s), in `(0, 3600]`: after this long without a new command the base
    /// brakes at its limits to a stop. A fleet's agents declare it in their states, and their
    /// neighbours bound a silent one by it (`vrvo-fleet`); the simulator does not use it. `None`:
    /// no watchdog.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub watchdog_s: Option<f64>,
}

impl AgentSpec {
    /// A differential drive's acceleration limits: `max_accel` (m/s²) and
    /// [`AgentSpec::max_angular_accel`] (rad/s²) when the latter is given and the agent is a
    /// differential drive, else `None` (a kinematic base, or an integrator).
    pub fn drive_acceleration(&self) -> Option<vrvo_dynamics::DriveAcceleration> {
        let angular = self.max_angular_accel?;
        (self.dynamics == DynamicsKind::DifferentialDrive).then_some(
            vrvo_dynamics::DriveAcceleration {
                linear: self.max_accel,
                angular,
            },
        )
    }

    /// The heading the agent starts with (rad, in `(-π, π]`), as the world and the fleet start it:
    /// [`AgentSpec::heading`] when given, else along its initial velocity, else facing its goal,
    /// else +x (0) when it starts on its goal.
    pub fn initial_heading(&self) -> f64 {
        let towards = |d: DVec2| (d != DVec2::ZERO).then(|| d.y.atan2(d.x));
        self.heading
            .or_else(|| towards(self.velocity))
            .or_else(|| towards(self.goal - self.position))
            .map_or(0.0, vrvo_dynamics::wrap_angle)
    }
}

impl Default for AgentSpec {
    fn default() -> Self {
        Self {
            position: DVec2::ZERO,
            goal: DVec2::ZERO,
            velocity: DVec2::ZERO,
            radius: 0.25,
            max_speed: 2.0,
            max_accel: 1.0,
            dynamics: DynamicsKind::Single,
            heading: None,
            max_angular_speed: vrvo_dynamics::DEFAULT_MAX_ANGULAR_SPEED,
            max_reverse_speed: 0.0,
            max_angular_accel: None,
            tracking_error: vrvo_planner::DEFAULT_TRACKING_ERROR,
            avoidance_share: vrvo_planner::DEFAULT_AVOIDANCE_SHARE,
            planner: PlannerKind::Vrvo,
            neighbor_dist: 5.0,
            max_neighbors: 20,
            time_horizon: 2.0,
            time_horizon_obst: 2.0,
            braking_horizon: 1.0,
            deadlock: true,
            speed_rule: SpeedRuleKind::Fast,
            right_preference: 0.1,
            di_cell: DiCell::BrakingSegments,
            di_control: DiControl::Track,
            target_rule: TargetRule::NearestGoal,
            cone_horizon: ConeHorizon::ToGoal,
            watchdog_s: None,
        }
    }
}

/// A non-reactive moving obstacle: a disc that follows its own motion and avoids nothing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MovingObstacleSpec {
    /// Start position of the centre (m).
    pub position: DVec2,
    /// Disc radius (m), positive.
    pub radius: f64,
    /// Speed bound (m/s), positive.
    pub max_speed: f64,
    /// Acceleration bound (m/s²), positive; agents use it for the obstacle's stopping distance.
    pub max_accel: f64,
    /// How it moves.
    pub motion: Motion,
}

impl MovingObstacleSpec {
    /// Velocity at the start (m/s): the constant velocity, or zero for a waypoint follower, which
    /// starts at rest.
    pub fn initial_velocity(&self) -> DVec2 {
        match &self.motion {
            Motion::Constant { velocity } => *velocity,
            Motion::Waypoints { .. } => DVec2::ZERO,
        }
    }
}

/// The motion of a moving obstacle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Motion {
    /// A constant velocity (m/s), at most `max_speed` long.
    Constant {
        /// The velocity (m/s).
        velocity: DVec2,
    },
    /// Waypoints followed in order within the obstacle's own `max_speed` and `max_accel` (the
    /// simulator steers; the scenario only lists them).
    Waypoints {
        /// The waypoints (m), at least one.
        points: Vec<DVec2>,
        /// Whether to start again at the first waypoint after the last.
        looped: bool,
    },
}
