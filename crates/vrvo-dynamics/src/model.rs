//! Agent state, commands and the dynamics models.

use glam::DVec2;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::StepMotion;

/// Position (m), velocity (m/s) and heading (rad) of an agent.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct KinematicState {
    /// Position (m).
    pub position: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Heading (rad, counter-clockwise from +x, in `(-π, π]`). A differential drive's own state:
    /// it moves only along it. For the holonomic models it is the direction of the velocity (0 at
    /// rest), which nothing of theirs reads.
    #[serde(default)]
    pub heading: f64,
    /// Angular speed (rad/s, counter-clockwise positive) held over the last step: an
    /// acceleration-limited differential drive's own state ([`crate::AcceleratedDrive`]), from
    /// which its next angular speed may change by a bounded amount. 0 for every other model.
    #[serde(default)]
    pub angular_speed: f64,
}

impl KinematicState {
    /// A state at `position` (m) with `velocity` (m/s), heading along the velocity (0 at rest).
    pub fn new(position: DVec2, velocity: DVec2) -> Self {
        let heading = if velocity == DVec2::ZERO {
            0.0
        } else {
            // `atan2` gives -π for a velocity along -x with a negative zero (or tiny) y.
            crate::wrap_angle(velocity.y.atan2(velocity.x))
        };
        Self {
            position,
            velocity,
            heading,
            angular_speed: 0.0,
        }
    }

    /// A state at `position` (m) with `velocity` (m/s) and `heading` (rad), not turning.
    pub fn with_heading(position: DVec2, velocity: DVec2, heading: f64) -> Self {
        Self {
            position,
            velocity,
            heading,
            angular_speed: 0.0,
        }
    }

    /// This state turning at `angular_speed` (rad/s).
    pub fn with_angular_speed(self, angular_speed: f64) -> Self {
        Self {
            angular_speed,
            ..self
        }
    }
}

/// Speed and acceleration bounds of an agent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Largest speed (m/s), positive.
    pub max_speed: f64,
    /// Largest acceleration magnitude `|u|` (m/s²), positive. Braking uses it too.
    pub max_accel: f64,
}

impl Limits {
    /// Checked limits: both must be finite and positive.
    pub fn new(max_speed: f64, max_accel: f64) -> Result<Self, DynamicsError> {
        for (what, v) in [("max_speed", max_speed), ("max_accel", max_accel)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(DynamicsError::BadParameter { what, value: v });
            }
        }
        Ok(Self {
            max_speed,
            max_accel,
        })
    }
}

/// What a planner asks the agent to do for one step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Command {
    /// Move with this velocity (m/s). A single integrator applies it at once (clamped to
    /// `max_speed`); a double integrator tracks it, clamped to `max_speed` first, with bounded
    /// acceleration: `u = clamp((clamp(v_cmd, max_speed) - v)/dt, max_accel)`.
    Velocity(DVec2),
    /// Accelerate with this constant acceleration (m/s²) over the step; double integrators only.
    Acceleration(DVec2),
    /// Stop: a single integrator and a differential drive stop at once; a double integrator
    /// decelerates at `max_accel` against its velocity until it stops, then holds, within the step.
    Brake,
    /// Drive at `speed` (m/s, along the heading; negative reverses) while turning at
    /// `angular_speed` (rad/s, counter-clockwise positive) for the whole step: a differential
    /// drive's command. `|speed|` is clamped to `max_speed`; the turning limit is the planner's to
    /// keep ([`crate::Turning`]).
    Unicycle {
        /// Linear speed (m/s).
        speed: f64,
        /// Angular speed (rad/s).
        angular_speed: f64,
    },
}

impl Command {
    /// The command's kind, as errors name it: `velocity`, `acceleration`, `brake`, `unicycle`.
    pub fn kind(&self) -> &'static str {
        match self {
            Command::Velocity(_) => "velocity",
            Command::Acceleration(_) => "acceleration",
            Command::Brake => "brake",
            Command::Unicycle { .. } => "unicycle",
        }
    }
}

/// Why a step could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DynamicsError {
    /// A parameter is not finite or not positive.
    #[error("{what} must be finite and positive, got {value}")]
    BadParameter {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A state or command is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// The model cannot apply this kind of command.
    #[error("{model} dynamics cannot apply a {command} command")]
    UnsupportedCommand {
        /// The model's name.
        model: &'static str,
        /// The command's kind.
        command: &'static str,
    },
}

/// A dynamics model: how a command moves an agent during one step.
///
/// Implement it to add a model (a unicycle, say); the simulator only calls [`Dynamics::motion`].
pub trait Dynamics: Send + Sync + std::fmt::Debug {
    /// The model's name (`"single"`, `"double"`).
    fn name(&self) -> &'static str;

    /// The exact motion over a step of `dt` seconds when `command` is applied from `state`.
    fn motion(
        &self,
        state: &KinematicState,
        command: &Command,
        limits: &Limits,
        dt: f64,
    ) -> Result<StepMotion, DynamicsError>;

    /// The state after the step.
    fn step(
        &self,
        state: &KinematicState,
        command: &Command,
        limits: &Limits,
        dt: f64,
    ) -> Result<KinematicState, DynamicsError> {
        Ok(self.motion(state, command, limits, dt)?.end_state())
    }
}

pub(crate) fn check_inputs(
    state: &KinematicState,
    command: &Command,
    limits: &Limits,
    dt: f64,
) -> Result<(), DynamicsError> {
    // `Limits` can be built as plain data, so its checks are repeated here.
    for (what, value) in [
        ("dt", dt),
        ("max_speed", limits.max_speed),
        ("max_accel", limits.max_accel),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(DynamicsError::BadParameter { what, value });
        }
    }
    if !state.position.is_finite() {
        return Err(DynamicsError::NonFinite { what: "position" });
    }
    if !state.velocity.is_finite() {
        return Err(DynamicsError::NonFinite { what: "velocity" });
    }
    if !state.heading.is_finite() {
        return Err(DynamicsError::NonFinite { what: "heading" });
    }
    match *command {
        Command::Velocity(v) | Command::Acceleration(v) if !v.is_finite() => {
            Err(DynamicsError::NonFinite { what: "command" })
        }
        Command::Unicycle {
            speed,
            angular_speed,
        } if !(speed.is_finite() && angular_speed.is_finite()) => {
            Err(DynamicsError::NonFinite { what: "command" })
        }
        _ => Ok(()),
    }
}

/// `p' = p + u dt` with `|u| <= max_speed`: the velocity changes at once.
#[derive(Debug, Clone, Copy, Default)]
pub struct SingleIntegrator;

impl Dynamics for SingleIntegrator {
    fn name(&self) -> &'static str {
        "single"
    }

    fn motion(
        &self,
        state: &KinematicState,
        command: &Command,
        limits: &Limits,
        dt: f64,
    ) -> Result<StepMotion, DynamicsError> {
        check_inputs(state, command, limits, dt)?;
        let velocity = match *command {
            Command::Velocity(u) => clamp_length(u, limits.max_speed),
            Command::Brake => DVec2::ZERO,
            Command::Acceleration(_) | Command::Unicycle { .. } => {
                return Err(DynamicsError::UnsupportedCommand {
                    model: self.name(),
                    command: command.kind(),
                })
            }
        };
        Ok(StepMotion::Linear {
            start: state.position,
            velocity,
            duration: dt,
        })
    }
}

/// `v` scaled down to length `max` if longer, without overflow: for a finite `v` whose squared
/// length overflows (components near `f64::MAX`), `glam`'s `clamp_length_max` returns zero.
pub(crate) fn clamp_length(v: DVec2, max: f64) -> DVec2 {
    if v.length_squared().is_finite() {
        return v.clamp_length_max(max);
    }
    let unit = v / v.abs().max_element();
    unit.normalize() * max
}

/// `p'' = u` with `|u| <= max_accel` and `|v| <= max_speed`, integrated exactly over the step.
///
/// The acceleration is clamped to `max_accel`; then, if the velocity at the end of the step would
/// exceed `max_speed`, it is scaled back onto the speed disc and the acceleration recomputed. The
/// speed along a constant-acceleration step is convex in time, so the bound holds at every instant.
/// Braking decelerates at `max_accel` until the agent stops, then holds (no reversal).
#[derive(Debug, Clone, Copy, Default)]
pub struct DoubleIntegrator;

impl DoubleIntegrator {
    /// The acceleration actually applied for `u` over `dt` from velocity `v` (see the type docs).
    pub fn applied_accel(v: DVec2, u: DVec2, limits: &Limits, dt: f64) -> DVec2 {
        let u = clamp_length(u, limits.max_accel);
        let end = v + u * dt;
        if end.length() <= limits.max_speed {
            return u;
        }
        clamp_length(
            (clamp_length(end, limits.max_speed) - v) / dt,
            limits.max_accel,
        )
    }
}

impl Dynamics for DoubleIntegrator {
    fn name(&self) -> &'static str {
        "double"
    }

    fn motion(
        &self,
        state: &KinematicState,
        command: &Command,
        limits: &Limits,
        dt: f64,
    ) -> Result<StepMotion, DynamicsError> {
        check_inputs(state, command, limits, dt)?;
        let u = match *command {
            Command::Brake => {
                return Ok(StepMotion::Braking {
                    start: state.position,
                    velocity: state.velocity,
                    decel: limits.max_accel,
                    duration: dt,
                })
            }
            Command::Acceleration(u) => u,
            Command::Unicycle { .. } => {
                return Err(DynamicsError::UnsupportedCommand {
                    model: self.name(),
                    command: command.kind(),
                })
            }
            Command::Velocity(target) => {
                (clamp_length(target, limits.max_speed) - state.velocity) / dt
            }
        };
        Ok(StepMotion::ConstantAcceleration {
            start: state.position,
            velocity: state.velocity,
            accel: Self::applied_accel(state.velocity, u, limits, dt),
            duration: dt,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_moving_along_minus_x_heads_at_plus_pi() {
        for y in [-0.0, -1.4e-17, 0.0] {
            let s = KinematicState::new(DVec2::ZERO, DVec2::new(-0.4, y));
            assert_eq!(s.heading, std::f64::consts::PI, "vy = {y:e}");
        }
    }

    #[test]
    fn huge_finite_commands_are_clamped_along_their_direction() {
        let huge = DVec2::new(f64::MAX, f64::MAX / 2.0);
        let c = clamp_length(huge, 2.0);
        assert!((c.length() - 2.0).abs() < 1e-12);
        assert!((c.normalize() - DVec2::new(1.0, 0.5).normalize()).length() < 1e-12);
        let m = DoubleIntegrator
            .motion(
                &KinematicState::new(DVec2::ZERO, DVec2::ZERO),
                &Command::Velocity(DVec2::new(f64::MAX, 0.0)),
                &limits(),
                0.01,
            )
            .unwrap();
        let end = m.end_state();
        assert!(end.velocity.is_finite() && end.velocity.x > 0.0);
    }

    fn limits() -> Limits {
        Limits::new(2.0, 1.0).unwrap()
    }

    #[test]
    fn single_integrator_moves_by_clamped_velocity() {
        let s = KinematicState::new(DVec2::ZERO, DVec2::ZERO);
        let e = SingleIntegrator
            .step(&s, &Command::Velocity(DVec2::new(3.0, 4.0)), &limits(), 0.1)
            .unwrap();
        assert!(e.position.distance(DVec2::new(0.12, 0.16)) < 1e-15);
        assert!((e.velocity.length() - 2.0).abs() < 1e-15);
        let b = SingleIntegrator
            .step(&e, &Command::Brake, &limits(), 0.1)
            .unwrap();
        assert_eq!(b.position, e.position);
        assert_eq!(b.velocity, DVec2::ZERO);
    }

    #[test]
    fn single_integrator_rejects_acceleration() {
        let s = KinematicState::default();
        assert!(matches!(
            SingleIntegrator.step(&s, &Command::Acceleration(DVec2::X), &limits(), 0.1),
            Err(DynamicsError::UnsupportedCommand { .. })
        ));
    }

    #[test]
    fn double_integrator_integrates_constant_acceleration_exactly() {
        let s = KinematicState::new(DVec2::ZERO, DVec2::new(1.0, 0.0));
        let e = DoubleIntegrator
            .step(
                &s,
                &Command::Acceleration(DVec2::new(0.0, 0.5)),
                &limits(),
                0.2,
            )
            .unwrap();
        // p = v t + u t² / 2 = (0.2, 0.01); v = (1, 0.1).
        assert!(e.position.distance(DVec2::new(0.2, 0.01)) < 1e-15);
        assert!(e.velocity.distance(DVec2::new(1.0, 0.1)) < 1e-15);
    }

    #[test]
    fn double_integrator_clamps_acceleration_and_speed() {
        let s = KinematicState::new(DVec2::ZERO, DVec2::new(1.95, 0.0));
        let e = DoubleIntegrator
            .step(
                &s,
                &Command::Acceleration(DVec2::new(5.0, 0.0)),
                &limits(),
                0.1,
            )
            .unwrap();
        assert!(
            (e.velocity.length() - 2.0).abs() < 1e-12,
            "speed clamped to max_speed"
        );
        let s = KinematicState::default();
        let e = DoubleIntegrator
            .step(
                &s,
                &Command::Acceleration(DVec2::new(0.0, 5.0)),
                &limits(),
                0.1,
            )
            .unwrap();
        assert!(
            (e.velocity.y - 0.1).abs() < 1e-15,
            "acceleration clamped to max_accel"
        );
    }

    #[test]
    fn double_integrator_tracks_a_velocity_command_with_bounded_acceleration() {
        let s = KinematicState::default();
        let e = DoubleIntegrator
            .step(&s, &Command::Velocity(DVec2::new(2.0, 0.0)), &limits(), 0.1)
            .unwrap();
        assert!((e.velocity.x - 0.1).abs() < 1e-15);
        let e = DoubleIntegrator
            .step(
                &s,
                &Command::Velocity(DVec2::new(0.05, 0.0)),
                &limits(),
                0.1,
            )
            .unwrap();
        assert!((e.velocity.x - 0.05).abs() < 1e-15);
    }

    #[test]
    fn braking_below_a_dt_stops_without_reversing() {
        // 0.05 m/s at 1 m/s² stops after 0.05 s: at 1.25 mm, and holds.
        let s = KinematicState::new(DVec2::ZERO, DVec2::new(0.05, 0.0));
        let e = DoubleIntegrator
            .step(&s, &Command::Brake, &limits(), 0.1)
            .unwrap();
        assert_eq!(e.velocity, DVec2::ZERO);
        assert!((e.position.x - 0.00125).abs() < 1e-15);
        // Applying -a_max for the whole step would have ended at 0.05·0.1 − 0.005 = 0 with v = −0.05.
    }

    #[test]
    fn braking_longer_than_a_step_decelerates_at_max_accel() {
        let s = KinematicState::new(DVec2::ZERO, DVec2::new(0.0, -1.0));
        let e = DoubleIntegrator
            .step(&s, &Command::Brake, &limits(), 0.1)
            .unwrap();
        assert!((e.velocity.y + 0.9).abs() < 1e-15);
        assert!((e.position.y + 0.095).abs() < 1e-15);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let s = KinematicState::new(DVec2::new(f64::NAN, 0.0), DVec2::ZERO);
        assert!(matches!(
            SingleIntegrator.step(&s, &Command::Brake, &limits(), 0.1),
            Err(DynamicsError::NonFinite { what: "position" })
        ));
        let s = KinematicState::default();
        assert!(DoubleIntegrator
            .step(&s, &Command::Brake, &limits(), 0.0)
            .is_err());
        assert!(DoubleIntegrator
            .step(
                &s,
                &Command::Acceleration(DVec2::splat(f64::INFINITY)),
                &limits(),
                0.1
            )
            .is_err());
        assert!(Limits::new(0.0, 1.0).is_err());
        assert!(Limits::new(1.0, f64::NAN).is_err());
    }
}
