#![doc = include_str!("../README.md")]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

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

pub use clarabel_solver::ClarabelSolver;
pub use cone::{merge_intervals, IntervalBuf, RvoCone, SpeedRule};
pub use error::VoError;
pub use line::Line;
pub use lp::IncrementalLp;
pub use neighbors::{AgentKdTree, AgentNeighbors, MAX_LEAF_SIZE};
pub use obstacle::{obstacle_range_sq, ObstacleNeighbor, ObstacleSet, ObstacleVertex};
pub use orca::{
    agent_orca_line, compute_new_velocity, obstacle_orca_lines, AgentState, OrcaAgent, OrcaParams,
    RESPONSIBILITY,
};
pub use solver::{Solution, VelocitySolver};

/// RVO2's `RVO_EPSILON` (`1e-5`), used exactly where RVO2 uses it: the parallel-line tests of
/// `linearProgram1/3` and the "already covered" test of obstacle lines. It is part of the ported
/// algorithm, not a tolerance of this crate.
pub const RVO_EPSILON: f64 = 1e-5;
