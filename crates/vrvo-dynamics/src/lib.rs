#![doc = include_str!("../README.md")]

mod accelerated;
mod approach;
mod arc;
mod braking;
mod kind;
mod model;
mod motion;
mod region;
mod unicycle;

pub use accelerated::{braking_room, AcceleratedDrive, DriveAcceleration};
pub use approach::{minimise_by_bounds, APPROACH_TOLERANCE};
pub use arc::wrap_angle;
pub use braking::{
    intermediate_velocity, plan_stop_at, plan_stop_in, plan_with_rollout, step_then_brake,
    step_then_brake_stays_in, stopping_distance, stopping_point, track_velocity, BrakingPlan,
    PlanAxes, HORIZON_SCHEDULE, TRACK_DIRECTIONS, TRACK_MAGNITUDES,
};
pub use kind::{DynamicsKind, ParseKindError};
pub use model::{
    Command, DoubleIntegrator, Dynamics, DynamicsError, KinematicState, Limits, SingleIntegrator,
};
pub use motion::StepMotion;
pub use region::ConvexRegion;
pub use unicycle::{
    arc_scale_within, follow, turn_rate, DifferentialDrive, Turning, DEFAULT_MAX_ANGULAR_SPEED,
};

/// The longest watchdog a base may have (s): an hour. A base whose watchdog fires (no command for
/// that long) brakes to a stop; scenario files and fleet messages declaring a longer one are
/// refused.
pub const MAX_WATCHDOG_S: f64 = 3600.0;

/// Numerical tolerance of this crate (m, or m/s where a speed is compared): the workspace's one
/// tolerance, [`vrvo_geometry::EPSILON`].
pub use vrvo_geometry::EPSILON;
