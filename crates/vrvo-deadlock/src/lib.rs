#![doc = include_str!("../README.md")]

mod error;
mod exec;
mod geometry;
mod input;
mod mode;
mod params;
mod plan;
mod resolver;
mod yielding;

pub use error::DeadlockError;
pub use geometry::{motion_in_union, segment_in_union, Capsule};
pub use input::{AgentInput, Directive, Environment, ObstacleInput};
pub use mode::{Cause, Counts, Mode, ModeChange};
pub use params::{DeadlockParams, Resolution, SpeedTest};
pub use plan::{PlanKind, SwapPlan};
pub use resolver::{Resolver, SwapView, GUARD_MARGIN, WAIT_RETRY_STEPS};
pub use vrvo_dynamics::DynamicsKind;
pub use yielding::{yield_goal, Progress, YieldAgent, YieldParams};

/// The numerical tolerance of this crate (m): clearances and containment are checked up to it
/// (the workspace's one tolerance, [`vrvo_geometry::EPSILON`]).
pub use vrvo_geometry::EPSILON;
