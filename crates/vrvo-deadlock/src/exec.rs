//! Carrying out a swap plan step by step: the commands of each phase, pausing and stopping.

use glam::DVec2;
use vrvo_dynamics::{turn_rate, wrap_angle, Command, KinematicState};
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

/// The phase under way: where it started, its profile, steps done, and whether this step a
/// differential drive of the pair turns in place to face its leg (the step then does not count).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Leg {
    pub from: [DVec2; 2],
    pub profile: Profile,
    pub done: u32,
    pub turning: bool,
}

/// A differential drive faces its leg when its heading is within this of the leg's direction
/// (rad): a turn in place ends exactly on the direction but for rounding.
pub(crate) const FACING: f64 = 1e-9;

/// The turn in place of a differential drive at `heading` (rad) towards the direction of `leg`
/// (m), at most `max_angular_speed` (rad/s) over `dt` (s); `None` when it faces it already (or
/// the leg is too short to have one).
pub(crate) fn facing_turn(
    heading: f64,
    leg: DVec2,
    max_angular_speed: f64,
    dt: f64,
) -> Option<Command> {
    if leg.length() <= MIN_LEG {
        return None;
    }
    let error = wrap_angle(leg.y.atan2(leg.x) - heading);
    (error.abs() > FACING).then(|| Command::Unicycle {
        speed: 0.0,
        angular_speed: turn_rate(error, max_angular_speed, dt),
    })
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
    let next = leg.done + 1;
    let target = if next >= leg.profile.steps {
        to
    } else {
        from + d * (f64::from(next) / f64::from(leg.profile.steps))
    };
    match mover.dynamics {
        DynamicsKind::Single => Command::Velocity((target - state.position) / dt),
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
        // Facing the leg (`facing_turn` turned it first): along the heading to the step's point.
        DynamicsKind::DifferentialDrive => Command::Unicycle {
            speed: (target - state.position).dot(DVec2::from_angle(state.heading)) / dt,
            angular_speed: 0.0,
        },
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
                        turning: false,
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_differential_drive_turns_in_place_to_face_its_leg_then_drives_along_it() {
        // Facing +x, the leg straight up: a quarter turn at π rad/s over 0.1 s steps is five
        // clamped steps; facing it, no turn.
        let up = DVec2::new(0.0, 2.0);
        let Some(Command::Unicycle {
            speed,
            angular_speed,
        }) = facing_turn(0.0, up, PI, 0.1)
        else {
            panic!("no turn");
        };
        assert_eq!(speed, 0.0);
        assert!((angular_speed - PI).abs() < 1e-12);
        // The last, partial step ends on the direction.
        let Some(Command::Unicycle { angular_speed, .. }) =
            facing_turn(0.5 * PI - 0.05, up, PI, 0.1)
        else {
            panic!("no turn");
        };
        assert!((angular_speed * 0.1 - 0.05).abs() < 1e-12);
        assert_eq!(facing_turn(0.5 * PI, up, PI, 0.1), None);
        assert_eq!(facing_turn(0.0, DVec2::ZERO, PI, 0.1), None);
        // Facing the leg, the step's command drives along the heading to the step's point.
        let mover = Mover {
            radius: 0.25,
            limits: vrvo_dynamics::Limits::new(1.0, 1.0).unwrap(),
            dynamics: DynamicsKind::DifferentialDrive,
            max_angular_speed: PI,
        };
        let leg = Leg {
            from: [DVec2::ZERO, DVec2::X],
            profile: Profile {
                steps: 20,
                half: 0,
                accel: 0.0,
                length: 2.0,
            },
            done: 0,
            turning: false,
        };
        let state = KinematicState::with_heading(DVec2::ZERO, DVec2::ZERO, 0.5 * PI);
        let Command::Unicycle {
            speed,
            angular_speed,
        } = leg_command(&mover, &state, &leg, up, 0.1, 0)
        else {
            panic!("not a unicycle command");
        };
        assert!(
            (speed - 1.0).abs() < 1e-12 && angular_speed == 0.0,
            "{speed} {angular_speed}"
        );
    }
}
