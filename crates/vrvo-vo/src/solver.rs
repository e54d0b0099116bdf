//! The velocity solver interface shared by [`crate::IncrementalLp`] and [`crate::ClarabelSolver`].

use glam::DVec2;

use crate::error::{finite_vec, non_negative, VoError};
use crate::Line;

/// The result of one velocity optimisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    /// The new velocity (m/s).
    pub velocity: DVec2,
    /// Whether the 2-D program (all lines and the speed disc) was feasible. When it was not, the
    /// velocity comes from the fallback, which minimises the largest violation of the agent lines
    /// with the obstacle lines and the speed disc kept hard (RVO2's `linearProgram3`).
    pub feasible: bool,
}

impl Solution {
    /// Whether the fallback for infeasible programs produced the velocity (`!feasible`).
    pub fn used_fallback(&self) -> bool {
        !self.feasible
    }
}

/// A solver for RVO2's velocity program: the velocity closest to `pref_velocity` with
/// `|v| <= max_speed` that satisfies every [`Line`] (permitted side: left of its direction).
///
/// The first `num_obstacle_lines` lines come from static obstacles and stay hard in the fallback.
/// Lines must be finite with unit directions.
pub trait VelocitySolver {
    /// Solves the program. `max_speed` in m/s (finite, >= 0), `pref_velocity` in m/s (finite).
    /// Errors for invalid arguments, `num_obstacle_lines > lines.len()`, or a failure of the
    /// underlying solver.
    fn solve(
        &mut self,
        lines: &[Line],
        num_obstacle_lines: usize,
        max_speed: f64,
        pref_velocity: DVec2,
    ) -> Result<Solution, VoError>;
}

/// Checks the arguments common to every [`VelocitySolver::solve`].
pub(crate) fn check_solve_args(
    lines: &[Line],
    num_obstacle_lines: usize,
    max_speed: f64,
    pref_velocity: DVec2,
) -> Result<(), VoError> {
    non_negative("max_speed", max_speed)?;
    finite_vec("pref_velocity", pref_velocity)?;
    if num_obstacle_lines > lines.len() {
        return Err(VoError::TooManyObstacleLines {
            num_obstacle_lines,
            num_lines: lines.len(),
        });
    }
    Ok(())
}
