#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]

mod agent;
mod crowd;
mod error;
mod grid;
mod metrics;
mod monitor;
mod moving;
pub mod rvo2;
#[cfg(feature = "safety")]
#[cfg_attr(docsrs, doc(cfg(feature = "safety")))]
pub mod safety;
mod scenario;
mod world;

pub use agent::{cooperation_of, make_planner, orca_config, vrvo_config};
pub use crowd::{crowd, crowd_world, CROWD_START_STEPS};
pub use error::SimError;
pub use metrics::{one_label, AgentFigures, Metrics, RunTotals};
pub use monitor::{
    check_pair, check_static, obstacle_clearance, PairCheck, COLLISION_TOLERANCE, FAULT_SPEED,
    MONITOR_MARGIN, OBSTACLE_SAMPLES,
};
pub use moving::{MovingObstacleState, WAYPOINT_TOLERANCE};
pub use world::{resolution_of, AgentId, AgentView, Other, SimEvent, World, WorldConfig};

/// Deadlock resolution's modes, causes and parameters, re-exported from `vrvo-deadlock`.
pub use vrvo_deadlock::{Cause, DeadlockParams, Mode, Resolution, YieldParams};
pub use vrvo_planner::Cooperation;
pub use vrvo_scenario::{AgentSpec, DynamicsKind, Motion, MovingObstacleSpec, PlannerKind};

/// `glam`'s double-precision vector, re-exported.
pub use glam::DVec2;
