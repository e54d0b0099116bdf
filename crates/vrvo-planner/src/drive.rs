//! Differential drives: how the planners turn the holonomic velocity of their rule into a
//! unicycle's command, inside the cell for V-RVO and BVC, within a tracking error for ORCA.

use glam::DVec2;
use vrvo_dynamics::{arc_scale_within, follow, Command, StepMotion, Turning};
use vrvo_geometry::ConvexPolygon;

use crate::AgentState;

/// The unicycle command that follows `desired` (m/s) from the agent's heading
/// ([`vrvo_dynamics::follow`], its speed capped so that its tightest turn meets its goal) with its
/// speed scaled down until the whole arc of the step stays in
/// `cell` ([`vrvo_dynamics::arc_scale_within`], exact): the cell's guarantee, on the true arc.
/// The turn is kept: a turn in place never leaves the cell.
pub fn drive_in_cell(
    agent: &AgentState,
    desired: DVec2,
    turning: &Turning,
    dt: f64,
    cell: &ConvexPolygon,
) -> Command {
    let (speed, angular_speed) = follow_to_goal(agent, desired, turning, dt);
    let s = arc_scale_within(
        agent.position,
        agent.heading,
        speed,
        angular_speed,
        dt,
        cell,
    );
    Command::Unicycle {
        speed: speed * s,
        angular_speed,
    }
}

/// [`vrvo_dynamics::follow`] of `desired` (m/s) from the agent's heading, its speed capped so that
/// its tightest turn meets the agent's goal: `(speed, angular_speed)` (m/s, rad/s). The goal, not
/// the step's target: a target on a small cell's boundary is near, and capping by it slowed
/// robots in crowds (96.1 % home on the suite's seeds 0..50 at 1500 steps, 98.2 % by the goal).
pub(crate) fn follow_to_goal(
    agent: &AgentState,
    desired: DVec2,
    turning: &Turning,
    dt: f64,
) -> (f64, f64) {
    let reach = agent.goal.distance(agent.position);
    follow(agent.heading, desired, reach, turning, dt)
}

/// The largest distance (m) over the step between the holonomic motion `p + desired t` and the
/// arc of `(speed, angular_speed)` from the agent's pose, at 8 instants (NH-ORCA's tracking error,
/// for one step).
pub(crate) fn tracking_error(
    agent: &AgentState,
    desired: DVec2,
    speed: f64,
    angular_speed: f64,
    dt: f64,
) -> f64 {
    let arc = StepMotion::Arc {
        start: agent.position,
        heading: agent.heading,
        speed,
        angular_speed,
        duration: dt,
    };
    (1..=8)
        .map(|k| {
            let t = dt * f64::from(k) / 8.0;
            arc.position_at(t).distance(agent.position + desired * t)
        })
        .fold(0.0, f64::max)
}
