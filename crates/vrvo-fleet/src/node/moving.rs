//! Where a node learns of the moving obstacles around it.

use vrvo_planner::MovingObstacle;

/// The moving obstacles a node plans around: a scenario's script (`ScriptedObstacles`, with the
/// `launcher` feature) or a robot's own perception. Each obstacle's `max_accel` must bound what
/// it can do (m/s²): the planner keeps its distance by it.
pub trait MovingObstacleSource: Send {
    /// Writes the obstacles at the start of tick `tick` (fleet time `tick · dt`) into `out`,
    /// replacing what it held.
    fn at_tick(&mut self, tick: u64, out: &mut Vec<MovingObstacle>);
}
