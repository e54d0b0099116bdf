#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

#[cfg(feature = "clarabel")]
mod clarabel_solver;
mod cone;
mod error;
mod line;
mod lp;
mod neighbors;
mod obstacle;
mod orca;
mod solver;
mod vecmath;

#[cfg(feature = "clarabel")]
#[cfg_attr(docsrs, doc(cfg(feature = "clarabel")))]
pub use clarabel_solver::ClarabelSolver;
pub use cone::{
    blocked_sectors_union, diamond_angle, diamond_direction, merge_intervals, wrap_diamond,
    IntervalBuf, RvoCone, SpeedRule,
};
pub use error::VoError;
pub use line::Line;
pub use lp::IncrementalLp;
pub use neighbors::{AgentKdTree, AgentNeighbors, MAX_LEAF_SIZE};
pub use obstacle::{obstacle_range_sq, ObstacleNeighbor, ObstacleSet, ObstacleVertex};
pub use orca::{
    agent_orca_line, agent_orca_line_shared, compute_new_velocity, compute_new_velocity_shared,
    obstacle_orca_lines, AgentState, OrcaAgent, OrcaParams, RESPONSIBILITY,
};
pub use solver::{Solution, VelocitySolver};

/// RVO2's `RVO_EPSILON` (`1e-5`), used exactly where RVO2 uses it: the parallel-line tests of
/// `linearProgram1/3` and the "already covered" test of obstacle lines. It is part of the ported
/// algorithm, not a tolerance of this crate.
pub const RVO_EPSILON: f64 = 1e-5;

/// The tolerance (m) of this crate's conformance with RVO2: on the antipodal circles that
/// deadlock (N = 4 and 10, 2000 steps each), every position of the f64 port stays within this
/// distance of RVO2's f32 trajectory, and from any recorded RVO2 state one step of the port lands
/// within it of RVO2's next position. The measured worst cases are about 1e-6 m; the bound leaves a
/// factor 10 for f32 rounding of RVO2 (its positions of 2-3 m have a resolution of 2.4e-7 m).
pub const CONFORMANCE_TOLERANCE: f64 = 1e-5;
