//! Carrying out a swap plan step by step: the commands of each phase, pausing and stopping.

use glam::DVec2;
use vrvo_dynamics::{Command, KinematicState};
use vrvo_geometry::MovingDisc;

use crate::plan::{phase_profile, Mover, Profile, SwapPlan, MIN_LEG};
use crate::{Cause, DynamicsKind};

/// Below this speed a double integrator counts as at rest (m/s): the rest-to-rest legs end with
/// rounding-level velocities.
pub(crate) const REST_SPEED: f64 = 1e-9;

/// Whether an agent is at rest for a swap: a single integrator always is (it stops at once).
pub(crate) fn at_rest(dynamics: DynamicsKind, velocity: DVec2) -> bool {
    dynamics != DynamicsKind::Double || velocity.length() <= REST_SPEED
}

/// Where an agent stops when it brakes now (m).
pub(crate) fn stopping_point(
    dynamics: DynamicsKind,
    state: &KinematicState,
    max_accel: f64,
) -> DVec2 {
    match dynamics {
        DynamicsKind::Single | DynamicsKind::DifferentialDrive => state.position,
        DynamicsKind::Double => MovingDisc {
            center: state.position,
            velocity: state.velocity,
            radius: 0.0,
            max_accel,
        }
        .stopping_point(),
    }
}

/// The phase under way: where it started, its profile, steps done.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Leg {
    pub from: [DVec2; 2],
    pub profile: Profile,
    pub done: u32,
}

/// Where a swap is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Stage {
    /// Both agents brake to rest before the first phase (double integrators).
    Settling,
    /// Phase `phase` is under way (`leg`), or starts from the current positions (`None`).
    Moving { phase: usize, leg: Option<Leg> },
    /// A body that is not held came too close: both brake (`Command::Brake`, straight back along
    /// their legs); the phase restarts from rest. Braking along the legs keeps the pair apart:
    /// in a rotation phase their distance is twice the distance from the midpoint to the mean of
    /// their two positions on the edge, at least the start distance; in a staged phase one of
    /// them stands still.
    Paused { phase: usize },
    /// Stopped for `cause`: both brake; when at rest everyone is released.
    Stopping { cause: Cause },
    /// The last phase is done.
    Finished,
}

/// The command of agent `who` for step `leg.done` of its phase, from `state`.
pub(crate) fn leg_command(
    mover: &Mover,
    state: &KinematicState,
    leg: &Leg,
    to: DVec2,
    dt: f64,
    who: usize,
) -> Command {
    let from = leg.from[who];
    let d = to - from;
    let len = d.length();
    if len <= MIN_LEG || leg.profile.steps == 0 {
        return Command::Brake;
    }
    match mover.dynamics {
        DynamicsKind::Single => {
            let next = leg.done + 1;
            let target = if next >= leg.profile.steps {
                to
            } else {
                from + d * (f64::from(next) / f64::from(leg.profile.steps))
            };
            Command::Velocity((target - state.position) / dt)
        }
        DynamicsKind::Double => {
            let accel = d / len * (leg.profile.accel * len / leg.profile.length.max(len));
            if leg.done < leg.profile.half {
                Command::Acceleration(accel)
            } else if leg.done + 1 == leg.profile.steps {
                // The last braking step also cancels the velocity left by rounding.
                Command::Acceleration(-state.velocity / dt)
            } else {
                Command::Acceleration(-accel)
            }
        }
        // Never swapped ([`crate::DeadlockParams::resolution`]): a leg needs sideways motion.
        DynamicsKind::DifferentialDrive => Command::Brake,
    }
}

/// Enters phase `phase` from `positions`, skipping phases with nothing to do: the stage to be in.
pub(crate) fn enter(
    plan: &SwapPlan,
    movers: &[Mover; 2],
    mut phase: usize,
    positions: [DVec2; 2],
    dt: f64,
) -> Stage {
    while let Some(to) = plan.waypoints.get(phase) {
        match phase_profile(movers, positions, *to, dt) {
            Some(profile) if profile.steps > 0 => {
                return Stage::Moving {
                    phase,
                    leg: Some(Leg {
                        from: positions,
                        profile,
                        done: 0,
                    }),
                }
            }
            Some(_) => phase += 1,
            None => {
                return Stage::Stopping {
                    cause: Cause::Aborted,
                }
            }
        }
    }
    Stage::Finished
}
