//! Differential drives: how the planners turn the holonomic velocity of their rule into a
//! unicycle's command, inside the cell for V-RVO and BVC, within a tracking error for ORCA.

use glam::DVec2;
use vrvo_dynamics::{
    arc_scale_within, braking_room, follow, Command, DriveAcceleration, StepMotion, Turning,
};
use vrvo_geometry::{ConvexPolygon, MovingDisc};

use crate::AgentState;

/// The unicycle command that follows `desired` (m/s) from the agent's heading
/// ([`vrvo_dynamics::follow`], its speed capped so that its tightest turn meets its goal) with its
/// speed scaled down until the whole arc of the step stays in
/// `cell` ([`vrvo_dynamics::arc_scale_within`], exact): the cell's guarantee, on the true arc.
/// The turn is kept: a turn in place never leaves the cell.
///
/// With acceleration limits (`turning.acceleration`), the speed is first capped at the one from
/// which the robot can still stop at its goal, then both speeds are moved into the window
/// the last step's speeds allow (`agent.velocity` along `agent.heading`, `agent.angular_speed`;
/// [`DriveAcceleration::clamp`]), and the speed must also leave room to brake: the largest speed
/// from 0 towards it at which the arc stays in the cell and the disc of the braking distance
/// ([`DriveAcceleration::stopping_distance`]) around the arc's end does too
/// ([`vrvo_dynamics::braking_room`]). `None` when that speed is outside the window (the base
/// cannot slow down enough within the step): the caller brakes. In the cell of
/// [`vrvo_geometry::braking_disc_cell_into`] (V-RVO's and BVC's for such drives) that does not
/// happen but by rounding: the slowest speed of the window always fits (its recursive
/// feasibility).
pub fn drive_in_cell(
    agent: &AgentState,
    desired: DVec2,
    turning: &Turning,
    dt: f64,
    cell: &ConvexPolygon,
) -> Option<Command> {
    let (speed, angular_speed) = follow_to_goal(agent, desired, turning, dt);
    let Some(acceleration) = turning.acceleration else {
        let s = arc_scale_within(
            agent.position,
            agent.heading,
            speed,
            angular_speed,
            dt,
            cell,
        );
        return Some(Command::Unicycle {
            speed: speed * s,
            angular_speed,
        });
    };
    let last = (
        agent.velocity.dot(DVec2::from_angle(agent.heading)),
        agent.angular_speed,
    );
    // No faster than lets it stop at its goal: this step at `v`, then braking, covers at most
    // `v dt + v² / (2a)`; else it overshoots and circles the goal, its turns too slow to meet it.
    let a = acceleration.linear;
    let goal = agent.goal.distance(agent.position);
    let stoppable = a * ((dt * dt + 2.0 * goal / a).sqrt() - dt);
    let speed = speed.clamp(-stoppable, stoppable);
    let (wanted, angular_speed) = acceleration.clamp(last, (speed, angular_speed), dt);
    let arc = |v: f64| StepMotion::Arc {
        start: agent.position,
        heading: agent.heading,
        speed: v,
        angular_speed,
        duration: dt,
    };
    // Standing still (turning in place) never leaves the cell; any other speed must keep the arc
    // and the braking after it in the cell. The speeds that do form an interval around 0: the arc's
    // reach along each edge is linear in the speed and the braking distance convex in it.
    let fits = |v: f64| {
        v == 0.0
            || (arc_scale_within(agent.position, agent.heading, v, angular_speed, dt, cell) >= 1.0
                && braking_room(
                    arc(v).end_state().position,
                    acceleration.stopping_distance(v),
                    cell,
                ))
    };
    let speed = if fits(wanted) {
        wanted
    } else {
        // The largest speed in [0, wanted] (or [wanted, 0]) that fits, by bisection.
        let (mut inside, mut outside) = (0.0, wanted);
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (inside + outside);
            if fits(mid) {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        inside
    };
    let ((low, high), _) = acceleration.window(last.0, last.1, dt);
    (low..=high).contains(&speed).then_some(Command::Unicycle {
        speed,
        angular_speed,
    })
}

/// The agent at `radius` (m) as the braking disc of a drive with `acceleration` (its linear limit
/// the braking deceleration), for [`vrvo_geometry::braking_disc_cell_into`].
pub(crate) fn braking_disc(
    agent: &AgentState,
    radius: f64,
    acceleration: DriveAcceleration,
) -> MovingDisc {
    MovingDisc {
        center: agent.position,
        velocity: agent.velocity,
        radius,
        max_accel: acceleration.linear,
    }
}

/// Bisection steps of [`drive_in_cell`]'s braking-aware speed: the speed to within 2⁻⁴⁸ of the
/// step's wanted speed.
const BISECTIONS: usize = 48;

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
