#![doc = include_str!("../README.md")]

mod arcs;
mod bvc;
mod config;
mod drive;
mod orca;
mod select;
mod sensing;
mod straight;
mod types;
mod vrvo;
mod work;

pub use arcs::{
    angular_cost, free_arcs, free_arcs_by_direction, nearest_free_point, select_p_rvo, ANGLE_TIE,
    MIN_TARGET_DISTANCE,
};
pub use bvc::{Bvc, BVC_MARGIN};
pub use config::{
    BlockedFallback, ConeHorizon, ConeSpeed, DiCell, DiControl, SpeedRuleKind, TargetRule,
    VRvoConfig, GOAL_HORIZON_FACTOR, MIN_CONE_HORIZON,
};
pub use drive::drive_in_cell;
pub use orca::{
    preferred_velocity, Orca, OrcaConfig, OrcaSolverKind, DEFAULT_AVOIDANCE_SHARE,
    DEFAULT_TRACKING_ERROR,
};
pub use select::{just_beyond, Body, Cooperation, Indexed, Nearby, Selection, Surroundings};
pub use sensing::{uncertain_growth, SensingError};
pub use straight::Straight;
pub use types::{
    check_share, AgentState, Fallback, FallbackKind, FreeArc, FreeArcs, MovingObstacle, Neighbour,
    PlanError, PlanReport, StaticObstacles,
};
pub use vrvo::{VRvo, AIM_INSIDE};
pub use vrvo_dynamics::{wrap_angle, Command, DynamicsKind, Limits, ParseKindError, Turning};

/// `glam`'s double-precision vector, re-exported so that a robot need not depend on the same
/// glam.
pub use glam::DVec2;

/// The numerical tolerance of this crate (m): the workspace's one tolerance,
/// [`vrvo_geometry::EPSILON`].
pub use vrvo_geometry::EPSILON;

/// The largest magnitude the planners accept for any number they are given: coordinates and radii
/// (m), velocities (m/s), accelerations (m/s²), time steps and horizons (s). Larger finite values
/// are refused with [`PlanError::OutOfRange`]: their squares and products overflow to infinity and
/// NaN, and near 1e7 m the spacing of `f64` already exceeds [`EPSILON`]. Robots that work in a
/// global frame such as UTM (northings up to 1e7 m) plan in a local one: subtract a site origin
/// first.
pub const MAX_MAGNITUDE: f64 = 1e6;

/// The smallest value the planners accept for a quantity that must be positive (radius, speed and
/// acceleration limits, time step, horizons): `1 / MAX_MAGNITUDE`. Smaller ones are refused with
/// [`PlanError::OutOfRange`]: ORCA divides by the time step and squares radii, and below this the
/// quotients overflow and the squares vanish.
pub const MIN_POSITIVE: f64 = 1.0 / MAX_MAGNITUDE;

/// A per-agent planner: from the agent's state, what it senses, and the time step `dt` (s), the
/// command for the next step, and a report of how it was chosen.
///
/// Pure: the same inputs give the same output, and nothing of one agent's call leaks into
/// another's (the built-in planners compute in buffers of the calling thread, which every call
/// overwrites). A robot can call it on board; the simulator
/// only composes these calls.
///
/// Errors are for invalid input (NaN, non-positive radius, ...). Situations of a valid run in which
/// the main rule cannot be used (overlaps, a blocked boundary) return a safe command (stop or
/// brake) with [`PlanReport::fallback`] set.
///
/// Implement [`Planner::plan_into`] and [`Planner::cooperation`]; [`Planner::plan`] comes with
/// them. The neighbours and moving obstacles a planner is given decide whether its guarantee
/// holds: choose them with [`Surroundings`], whose docs state the rule and what it needs.
/// A caller that plans every step keeps one [`PlanReport`] per agent and calls `plan_into`, which
/// overwrites it in place: a report holds the cell inline (688 bytes) and keeps the capacity of
/// its free arcs, and `plan` makes a new one on every call.
pub trait Planner: Send {
    /// Plans one step and writes how into `report`, which is [reset](PlanReport::reset) first.
    /// On an error `report` holds nothing meaningful.
    fn plan_into(
        &mut self,
        agent: &AgentState,
        neighbours: &[Neighbour],
        static_obstacles: &StaticObstacles,
        moving_obstacles: &[MovingObstacle],
        dt: f64,
        report: &mut PlanReport,
    ) -> Result<Command, PlanError>;

    /// How this planner takes part in collision avoidance: what other agents' planners may assume
    /// of its agent, and which bodies it must be given ([`Surroundings`]).
    fn cooperation(&self) -> Cooperation;

    /// Plans one step: [`Planner::plan_into`] with a new report, returned beside the command.
    fn plan(
        &mut self,
        agent: &AgentState,
        neighbours: &[Neighbour],
        static_obstacles: &StaticObstacles,
        moving_obstacles: &[MovingObstacle],
        dt: f64,
    ) -> Result<(Command, PlanReport), PlanError> {
        let mut report = PlanReport::default();
        let command = self.plan_into(
            agent,
            neighbours,
            static_obstacles,
            moving_obstacles,
            dt,
            &mut report,
        )?;
        Ok((command, report))
    }
}
