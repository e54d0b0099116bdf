//! The acceleration-limited differential drive: a unicycle whose linear and angular speeds change
//! by bounded amounts from one step to the next, each step still an exact arc.

use glam::DVec2;
use serde::{Deserialize, Serialize};
use vrvo_geometry::ConvexPolygon;

use crate::model::check_inputs;
use crate::{Command, Dynamics, DynamicsError, KinematicState, Limits, StepMotion};

/// How fast a differential drive's speeds may change (the issue's `max_accel` and
/// `max_angular_accel`).
///
/// The speeds are held over each step, as for the kinematic [`crate::DifferentialDrive`], so each
/// step is still an exact arc; from one step to the next the linear speed changes by at most
/// `linear · dt` and the angular speed by at most `angular · dt`: the step's mean accelerations are
/// bounded (the dynamic window of a base whose controller updates its set points once a step).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DriveAcceleration {
    /// Largest change of the linear speed (m/s²), positive; also its braking deceleration.
    pub linear: f64,
    /// Largest change of the angular speed (rad/s²), positive.
    pub angular: f64,
}

impl DriveAcceleration {
    /// Checked limits: both finite and positive.
    pub fn new(linear: f64, angular: f64) -> Result<Self, DynamicsError> {
        for (what, v) in [("max_accel", linear), ("max_angular_accel", angular)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(DynamicsError::BadParameter { what, value: v });
            }
        }
        Ok(Self { linear, angular })
    }

    /// The speeds a step of `dt` s may hold when the last one held `speed` (m/s) and
    /// `angular_speed` (rad/s): `((lowest, highest) speed, (lowest, highest) angular speed)`.
    pub fn window(&self, speed: f64, angular_speed: f64, dt: f64) -> ((f64, f64), (f64, f64)) {
        let (dv, dw) = (self.linear * dt, self.angular * dt);
        (
            (speed - dv, speed + dv),
            (angular_speed - dw, angular_speed + dw),
        )
    }

    /// The command `(speed, angular_speed)` moved into the window of the last step's speeds:
    /// each clamped to at most its change per step.
    pub fn clamp(&self, last: (f64, f64), wanted: (f64, f64), dt: f64) -> (f64, f64) {
        let ((v_lo, v_hi), (w_lo, w_hi)) = self.window(last.0, last.1, dt);
        (wanted.0.clamp(v_lo, v_hi), wanted.1.clamp(w_lo, w_hi))
    }

    /// The braking step from the last step's speeds `last` (m/s, rad/s): each speed towards 0 by
    /// as much as its limit allows, to 0 when that is within reach.
    pub fn brake(&self, last: (f64, f64), dt: f64) -> (f64, f64) {
        self.clamp(last, (0.0, 0.0), dt)
    }

    /// How far (m) a drive at `speed` (m/s) may still move braking to rest: `speed² / (2 linear)`,
    /// whatever it turns meanwhile. It bounds the path of the braking steps of [`Self::brake`]
    /// (`dt Σ_{k ≥ 1} max(|speed| − k · linear · dt, 0)`, a lower sum of the same integral), and
    /// one braking step uses no more of it than it leaves: from `v`, the step at
    /// `u = |v| − linear · dt` covers `u dt`, and `u dt + u² / (2 linear) <= v² / (2 linear)`. So a
    /// robot whose disc of this radius is in its cell can brake inside it, step after step.
    pub fn stopping_distance(&self, speed: f64) -> f64 {
        crate::stopping_distance(speed.abs(), self.linear)
    }
}

/// A differential drive with [`DriveAcceleration`] limits: [`Command::Unicycle`] is moved into
/// the window of the speeds of the state (`state.velocity` along `state.heading`, and
/// `state.angular_speed`), `|speed|` then clamped to `max_speed`; [`Command::Brake`] slows both
/// speeds as fast as the limits allow ([`DriveAcceleration::brake`]); each step an exact arc
/// ([`StepMotion::Arc`]). `limits.max_accel` is not read: the linear limit is the drive's own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcceleratedDrive {
    /// The drive's limits.
    pub acceleration: DriveAcceleration,
}

impl Dynamics for AcceleratedDrive {
    fn name(&self) -> &'static str {
        "differential-drive"
    }

    fn motion(
        &self,
        state: &KinematicState,
        command: &Command,
        limits: &Limits,
        dt: f64,
    ) -> Result<StepMotion, DynamicsError> {
        check_inputs(state, command, limits, dt)?;
        if !state.angular_speed.is_finite() {
            return Err(DynamicsError::NonFinite {
                what: "angular speed",
            });
        }
        let last = (
            state.velocity.dot(DVec2::from_angle(state.heading)),
            state.angular_speed,
        );
        let (speed, angular_speed) = match *command {
            Command::Unicycle {
                speed,
                angular_speed,
            } => self.acceleration.clamp(last, (speed, angular_speed), dt),
            Command::Brake => self.acceleration.brake(last, dt),
            Command::Velocity(_) | Command::Acceleration(_) => {
                return Err(DynamicsError::UnsupportedCommand {
                    model: self.name(),
                    command: command.kind(),
                })
            }
        };
        Ok(StepMotion::Arc {
            start: state.position,
            heading: state.heading,
            speed: speed.clamp(-limits.max_speed, limits.max_speed),
            angular_speed,
            duration: dt,
        })
    }
}

/// Whether a drive that ends its step at `end` (m) and then needs `stopping` m to brake to rest
/// stays in the convex `cell` (already shrunk by its radius) whatever it turns meanwhile: the
/// disc of radius `stopping` around `end` is inside every edge's half-plane. False for an empty
/// or degenerate cell.
pub fn braking_room(end: DVec2, stopping: f64, cell: &ConvexPolygon) -> bool {
    if cell.is_empty() || cell.is_degenerate() {
        return false;
    }
    cell.edges().all(|e| {
        let n = e.outward_normal();
        n == DVec2::ZERO || n.dot(e.start - end) >= stopping
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use vrvo_geometry::Aabb;

    fn acc() -> DriveAcceleration {
        DriveAcceleration::new(1.0, 2.0).unwrap()
    }

    #[test]
    fn the_speeds_change_by_at_most_their_limits_per_step() {
        let drive = AcceleratedDrive {
            acceleration: acc(),
        };
        let limits = Limits::new(1.0, 1.0).unwrap();
        let state = KinematicState::with_heading(
            DVec2::ZERO,
            DVec2::new(0.0, 0.5),
            0.5 * std::f64::consts::PI,
        )
        .with_angular_speed(0.3);
        let m = drive
            .motion(
                &state,
                &Command::Unicycle {
                    speed: 1.0,
                    angular_speed: -3.0,
                },
                &limits,
                0.1,
            )
            .unwrap();
        let StepMotion::Arc {
            speed,
            angular_speed,
            ..
        } = m
        else {
            panic!("{m:?}")
        };
        assert!((speed - 0.6).abs() < 1e-12, "{speed}");
        assert!((angular_speed - 0.1).abs() < 1e-12, "{angular_speed}");
        // The end state carries the angular speed the next step starts from.
        assert!((m.end_state().angular_speed - 0.1).abs() < 1e-12);
        // Braking from there: 0.1 m/s less, and the turn stops within the step (0.2 rad/s).
        let braked = drive
            .motion(&m.end_state(), &Command::Brake, &limits, 0.1)
            .unwrap();
        let StepMotion::Arc {
            speed,
            angular_speed,
            ..
        } = braked
        else {
            panic!()
        };
        assert!((speed - 0.5).abs() < 1e-12 && angular_speed == 0.0);
    }

    #[test]
    fn the_stopping_distance_bounds_the_braking_steps_and_each_step_keeps_within_it() {
        let a = acc();
        for (v, dt) in [
            (0.0, 0.1),
            (0.05, 0.1),
            (0.1, 0.1),
            (0.35, 0.1),
            (1.0, 0.1),
            (-0.7, 0.05),
        ] {
            // Brake step by step: what is left to cover never exceeds the bound from there.
            let (mut speed, mut path) = (f64::abs(v), 0.0);
            while speed > 0.0 {
                let next = a.brake((speed, 0.0), dt).0;
                assert!(
                    next * dt + a.stopping_distance(next) <= a.stopping_distance(speed) + 1e-15
                );
                speed = next;
                path += speed * dt;
            }
            assert!(path <= a.stopping_distance(v) + 1e-15, "{v}: {path}");
            assert!((a.stopping_distance(v) - v * v / 2.0).abs() < 1e-15);
        }
    }

    #[test]
    fn braking_room_asks_for_the_whole_stopping_disc() {
        let cell = ConvexPolygon::from_aabb(&Aabb::around(DVec2::ZERO, 1.0).unwrap());
        assert!(braking_room(DVec2::new(0.5, 0.0), 0.5, &cell));
        assert!(!braking_room(DVec2::new(0.5, 0.0), 0.5 + 1e-9, &cell));
        assert!(!braking_room(DVec2::ZERO, 0.0, &ConvexPolygon::default()));
    }
}
