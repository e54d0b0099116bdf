//! A robot base's watchdog: after `watchdog_s` without a new command the base brakes at its
//! limits to a stop. What a silent neighbour may do is then bounded, and the monitor models a
//! killed robot's body the same way ([`WatchdogBody`]).
//!
//! The base checks its watchdog once a tick: a command given at fleet time `t` is followed until
//! the first tick at least `watchdog_s` later ([`watchdog_fires`]), and from that tick on the
//! base brakes (`Command::Brake`: a single integrator and a differential drive stop at once, a
//! double integrator decelerates at `max_accel` until it stops) and stays at rest.

use vrvo_dynamics::{Command, KinematicState, StepMotion};
use vrvo_planner::{DVec2, DynamicsKind, Limits};

/// The fleet time (s) at which a base whose last command came at `command_time` (s) starts to
/// brake: the first tick, on the grid of `dt`, at least `watchdog_s` after it (and at least one
/// step after it: the command is followed over its own step).
pub fn watchdog_fires(command_time: f64, watchdog_s: f64, dt: f64) -> f64 {
    command_time + watchdog_steps(watchdog_s, dt) as f64 * dt
}

/// The number of steps a command is followed for before the watchdog fires (at least 1).
pub fn watchdog_steps(watchdog_s: f64, dt: f64) -> u64 {
    // Rounding: 0.5 s of 0.1 s steps is 5 steps, not 6.
    ((watchdog_s / dt) - 1e-9).ceil().max(1.0) as u64
}

/// The command a base of `dynamics` keeps following after `motion`, which ended at `end`: the
/// velocity of a constant-velocity step, the acceleration of a constant-acceleration step,
/// braking after a braking step, the linear and angular speeds of an arc (`Command::Unicycle`).
/// When the motion is not known: a differential drive's speed along its heading at `end`, not
/// turning; a holonomic base's velocity at `end`.
pub fn last_command(
    dynamics: DynamicsKind,
    motion: Option<&StepMotion>,
    end: &KinematicState,
) -> Command {
    match motion {
        Some(StepMotion::Linear { velocity, .. }) => Command::Velocity(*velocity),
        Some(StepMotion::ConstantAcceleration { accel, .. }) => Command::Acceleration(*accel),
        Some(StepMotion::Braking { .. }) => Command::Brake,
        Some(&StepMotion::Arc {
            speed,
            angular_speed,
            ..
        }) => Command::Unicycle {
            speed,
            angular_speed,
        },
        _ if dynamics == DynamicsKind::DifferentialDrive => Command::Unicycle {
            speed: end.velocity.dot(DVec2::from_angle(end.heading)),
            angular_speed: 0.0,
        },
        _ => Command::Velocity(end.velocity),
    }
}

/// A body of `dynamics` held still at `state` over a step of `dt` s: a turn in place at no
/// angular speed for a differential drive (it keeps its heading), no velocity otherwise.
pub(crate) fn held_still(dynamics: DynamicsKind, state: &KinematicState, dt: f64) -> StepMotion {
    match dynamics {
        DynamicsKind::DifferentialDrive => StepMotion::Arc {
            start: state.position,
            heading: state.heading,
            speed: 0.0,
            angular_speed: 0.0,
            duration: dt,
        },
        _ => StepMotion::Linear {
            start: state.position,
            velocity: DVec2::ZERO,
            duration: dt,
        },
    }
}

/// The body of a robot whose node has gone (its process killed), driven by its base alone: it
/// follows its last command until its watchdog fires, then brakes to a stop and stays there.
#[derive(Debug, Clone, PartialEq)]
pub struct WatchdogBody {
    dynamics: DynamicsKind,
    limits: Limits,
    dt: f64,
    state: KinematicState,
    command: Command,
    /// The first step at which it brakes.
    brakes_from: u64,
}

impl WatchdogBody {
    /// The body after its last known step `step` (whose command came at `step · dt` and whose
    /// motion, if known, was `motion`; the step ends at `end`), with a watchdog of `watchdog_s`.
    pub fn new(
        dynamics: DynamicsKind,
        limits: Limits,
        dt: f64,
        step: u64,
        end: KinematicState,
        motion: Option<&StepMotion>,
        watchdog_s: f64,
    ) -> Self {
        Self {
            dynamics,
            limits,
            dt,
            state: end,
            command: last_command(dynamics, motion, &end),
            brakes_from: step + watchdog_steps(watchdog_s, dt),
        }
    }

    /// Its motion over step `step` (the next after the last one asked for), from where the
    /// previous ended; held still if its dynamics refuse the state.
    pub fn step(&mut self, step: u64) -> StepMotion {
        let command = if step < self.brakes_from {
            self.command
        } else {
            Command::Brake
        };
        let motion = self
            .dynamics
            .motion(&self.state, &command, &self.limits, self.dt)
            .unwrap_or_else(|_| held_still(self.dynamics, &self.state, self.dt));
        self.state = motion.end_state();
        motion
    }

    /// Where it is now (m, m/s).
    pub fn state(&self) -> KinematicState {
        self.state
    }
}

/// Where the base of a neighbour last heard at state `m` (of a roster entry with `dynamics` and
/// `limits`, and a watchdog of `watchdog_s`) takes it over step `tick`, if its node died right
/// after `m`: the command of `m` (its published motion, else its velocity) until the watchdog
/// fires, then braking to a stop. Simulated from `m` at most until it is at rest, so the work is
/// bounded by the watchdog and the braking time, not by how long ago `m` was.
pub fn watchdog_projection(
    m: &crate::wire::StateMessage,
    dynamics: DynamicsKind,
    limits: Limits,
    watchdog_s: f64,
    tick: u64,
    dt: f64,
) -> StepMotion {
    let start = KinematicState::with_heading(m.position, m.velocity, m.heading);
    // A state with its motion is known to the end of its step; one without, at its start.
    let (end, first) = match &m.motion {
        Some(mo) => (mo.end_state(), m.step.saturating_add(1)),
        None => (start, m.step),
    };
    let mut ghost = WatchdogBody::new(
        dynamics,
        limits,
        dt,
        m.step,
        end,
        m.motion.as_ref(),
        watchdog_s,
    );
    let mut s = first;
    while s < tick {
        if s >= ghost.brakes_from && ghost.state.velocity == DVec2::ZERO {
            break;
        }
        ghost.step(s);
        s += 1;
    }
    ghost.step(tick.max(first))
}

/// A neighbour the fleet said is gone, last heard at `m`, as a node plans around it at step `tick`:
/// a non-reactive body where its base's watchdog takes it ([`watchdog_projection`]), with its
/// radius grown by how far its motion over the step strays from constant velocity (braking, or
/// an arc).
/// Once its watchdog has fired and it stands still it stays there: a static disc, whose
/// acceleration bound is then the least the planner accepts ([`vrvo_planner::MIN_POSITIVE`],
/// 1e-6 m/s²: it needs a positive one) rather than its base's: with its base's, a double
/// integrator's braking-segment cell keeps `a T² / 2` from it (the obstacle might start again),
/// and an agent that stopped nearer than that never moves again.
pub(crate) fn watchdog_body(
    m: &crate::wire::StateMessage,
    entry: &crate::gate::RosterEntry,
    watchdog_s: f64,
    tick: u64,
    dt: f64,
) -> vrvo_planner::Body {
    let mo = watchdog_projection(m, entry.dynamics, entry.limits, watchdog_s, tick, dt);
    let (p, v) = (mo.position_at(0.0), mo.velocity_at(0.0));
    let stray = stray(&mo);
    let mut body = vrvo_planner::Body::new(
        p,
        v,
        entry.radius + stray,
        entry.dynamics,
        entry.limits,
        vrvo_planner::Cooperation::None,
        dt,
    );
    let fired = tick >= m.step.saturating_add(watchdog_steps(watchdog_s, dt));
    if fired && v == DVec2::ZERO && mo.end_state().velocity == DVec2::ZERO {
        body.max_accel = vrvo_planner::MIN_POSITIVE;
    }
    body
}

/// How far `mo` strays from constant velocity from its start (m), at most, over its step. A
/// braking or constant-acceleration step strays the most at its end (it only ever moves away
/// from the line). An arc at speed `s` and angular speed `ω` strays by
/// `|s ∫₀ᵗ (u(θ + ω τ) − u(θ)) dτ| ≤ |s| ∫₀ᵗ min(2, |ω| τ) dτ`, at most
/// `|s| min(2 t, |ω| t² / 2)` at `t`: increasing in `t`, so its value at the end bounds the step.
fn stray(mo: &StepMotion) -> f64 {
    let d = mo.duration();
    match *mo {
        StepMotion::Arc {
            speed,
            angular_speed,
            ..
        } => speed.abs() * (2.0 * d).min(0.5 * angular_speed.abs() * d * d),
        _ => {
            let (p, v) = (mo.position_at(0.0), mo.velocity_at(0.0));
            mo.end_state().position.distance(p + v * d)
        }
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::FRAC_PI_2;

    use super::*;

    #[test]
    fn half_a_second_of_tenth_second_steps_is_five_steps() {
        assert_eq!(watchdog_steps(0.5, 0.1), 5);
        assert_eq!(watchdog_steps(0.05, 0.1), 1);
        assert_eq!(watchdog_steps(0.55, 0.1), 6);
        assert!((watchdog_fires(2.0, 0.5, 0.1) - 2.5).abs() < 1e-12);
    }

    #[test]
    fn a_killed_single_integrator_keeps_its_velocity_until_the_watchdog_then_stops() {
        let limits = Limits::new(2.0, 1.0).unwrap();
        let v = DVec2::new(1.0, 0.0);
        let motion = StepMotion::Linear {
            start: DVec2::ZERO,
            velocity: v,
            duration: 0.1,
        };
        let end = motion.end_state();
        let mut body = WatchdogBody::new(
            DynamicsKind::Single,
            limits,
            0.1,
            20,
            end,
            Some(&motion),
            0.5,
        );
        // Steps 21-24 follow the command; from step 25 it is at rest.
        for s in 21..25 {
            body.step(s);
        }
        assert!((body.state().position.x - 0.5).abs() < 1e-12);
        for s in 25..40 {
            body.step(s);
        }
        assert!((body.state().position.x - 0.5).abs() < 1e-12);
        assert_eq!(body.state().velocity, DVec2::ZERO);
    }

    #[test]
    fn a_killed_double_integrator_brakes_to_a_stop_within_its_reach() {
        let limits = Limits::new(2.0, 1.0).unwrap();
        let start = KinematicState::new(DVec2::ZERO, DVec2::new(1.0, 0.0));
        let motion = DynamicsKind::Double
            .motion(
                &start,
                &Command::Acceleration(DVec2::new(1.0, 0.0)),
                &limits,
                0.1,
            )
            .unwrap();
        let end = motion.end_state();
        let mut body = WatchdogBody::new(
            DynamicsKind::Double,
            limits,
            0.1,
            0,
            end,
            Some(&motion),
            0.5,
        );
        for s in 1..200 {
            body.step(s);
        }
        let rest = body.state();
        assert_eq!(rest.velocity, DVec2::ZERO);
        // Within the reach a neighbour allows it from the end of its last step to the watchdog.
        let (reach, _) = DynamicsKind::Double.reach(end.velocity.length(), &limits, 0.4);
        assert!(rest.position.distance(end.position) <= reach + 1e-9);
    }

    #[test]
    fn a_killed_differential_drive_keeps_its_arc_until_the_watchdog_then_stops_facing_its_last_heading(
    ) {
        let limits = Limits::new(2.0, 1.0).unwrap();
        let start = KinematicState::with_heading(DVec2::ZERO, DVec2::ZERO, 0.0);
        let turn = Command::Unicycle {
            speed: 1.0,
            angular_speed: 1.0,
        };
        let dd = DynamicsKind::DifferentialDrive;
        let motion = dd.motion(&start, &turn, &limits, 0.1).unwrap();
        let mut body =
            WatchdogBody::new(dd, limits, 0.1, 0, motion.end_state(), Some(&motion), 0.5);
        // Steps 1-4 keep the arc: 0.5 s in all on the unit circle about (0, 1).
        for s in 1..5 {
            body.step(s);
        }
        let on = body.state();
        assert!((on.heading - 0.5).abs() < 1e-9, "{on:?}");
        assert!(
            on.position
                .distance(DVec2::new(0.5f64.sin(), 1.0 - 0.5f64.cos()))
                < 1e-9
        );
        for s in 5..20 {
            body.step(s);
        }
        let rest = body.state();
        assert_eq!(rest.velocity, DVec2::ZERO);
        assert_eq!((rest.position, rest.heading), (on.position, on.heading));
    }

    #[test]
    fn a_differential_drive_whose_motion_is_unknown_keeps_its_speed_along_its_heading() {
        let end = KinematicState::with_heading(DVec2::ZERO, DVec2::new(0.0, -0.5), -FRAC_PI_2);
        let kept = last_command(DynamicsKind::DifferentialDrive, None, &end);
        let Command::Unicycle {
            speed,
            angular_speed,
        } = kept
        else {
            panic!("{kept:?}");
        };
        assert!(
            (speed - 0.5).abs() < 1e-12 && angular_speed == 0.0,
            "{kept:?}"
        );
        assert_eq!(
            last_command(DynamicsKind::Single, None, &end),
            Command::Velocity(end.velocity)
        );
    }

    #[test]
    fn an_arc_strays_from_constant_velocity_by_at_most_its_bound() {
        for (speed, angular_speed) in [(1.0, 0.5), (-2.0, 3.0), (1.5, -40.0), (0.7, 1e6)] {
            let arc = StepMotion::Arc {
                start: DVec2::new(1.0, -2.0),
                heading: 0.3,
                speed,
                angular_speed,
                duration: 0.1,
            };
            let (p, v) = (arc.position_at(0.0), arc.velocity_at(0.0));
            let bound = stray(&arc);
            for k in 0..=1000 {
                let t = 1e-4 * f64::from(k);
                let off = arc.position_at(t).distance(p + v * t);
                assert!(
                    off <= bound + 1e-12,
                    "{speed} {angular_speed} at {t}: {off} > {bound}"
                );
            }
        }
    }
}
