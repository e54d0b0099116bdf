//! The check of the motion a state carries ([`StateMessage::validate`]).

use vrvo_dynamics::{wrap_angle, StepMotion};
use vrvo_planner::{DynamicsKind, MAX_MAGNITUDE};

use super::{field, within, StateMessage, WireError, WIRE_TOLERANCE};

impl StateMessage {
    /// The motion: finite, of positive duration (at most 1e6 s; the receiver checks it against
    /// its step), an arc exactly when the sender is a differential drive, starting at this state
    /// (its position; its velocity for a double integrator; its heading for an arc), within the
    /// speed and acceleration bounds (an arc's speed within `max_speed`, its angular speed finite
    /// and at most 1e6 rad/s: a kinematic base's turning limit is its planner's, not on the
    /// wire), and ending finite within those bounds.
    pub(super) fn validate_motion(&self, m: &StepMotion) -> Result<(), WireError> {
        let id = self.id;
        let bad = |why| field(id, "motion", why);
        let d = m.duration();
        if !(d.is_finite() && d > 0.0 && d <= MAX_MAGNITUDE) {
            return Err(bad(
                "of a duration that is not a positive number of seconds",
            ));
        }
        let arc = matches!(m, StepMotion::Arc { .. });
        match (arc, self.dynamics == DynamicsKind::DifferentialDrive) {
            (true, false) => {
                return Err(bad("an arc, which only a differential drive moves along"))
            }
            (false, true) => return Err(bad("not an arc, as a differential drive's step is")),
            _ => {}
        }
        let (p0, v0, accel) = match *m {
            StepMotion::Linear {
                start, velocity, ..
            } => (start, velocity, 0.0),
            StepMotion::ConstantAcceleration {
                start,
                velocity,
                accel,
                ..
            } => {
                if !accel.is_finite() {
                    return Err(bad("not finite"));
                }
                (start, velocity, accel.length())
            }
            StepMotion::Braking {
                start,
                velocity,
                decel,
                ..
            } => {
                if !(decel.is_finite() && decel > 0.0) {
                    return Err(bad("braking at a deceleration that is not positive"));
                }
                (start, velocity, decel)
            }
            StepMotion::Arc {
                start,
                heading,
                speed,
                angular_speed,
                ..
            } => {
                self.validate_arc(heading, speed, angular_speed)?;
                // A kinematic base: its speeds change at once, so no acceleration bound applies.
                (start, m.velocity_at(0.0), 0.0)
            }
            // A kind this build does not know cannot come from the wire (serde refuses it).
            _ => return Err(bad("of an unknown kind")),
        };
        if !(p0.is_finite() && v0.is_finite()) {
            return Err(bad("not finite"));
        }
        let scale = self.position.length().max(1.0);
        if p0.distance(self.position) > WIRE_TOLERANCE * scale {
            return Err(bad("not starting at the state's position"));
        }
        // A single integrator's velocity is its command, which changes at once, as a differential
        // drive's speeds do; a double integrator's is continuous.
        if self.dynamics == DynamicsKind::Double && !within(v0.distance(self.velocity), 0.0) {
            return Err(bad("not starting at the state's velocity"));
        }
        if !within(v0.length(), self.max_speed) {
            return Err(bad("faster than its max_speed"));
        }
        if !within(accel, self.max_accel) {
            return Err(bad("accelerating beyond its max_accel"));
        }
        let end = m.end_state();
        if !(end.position.is_finite() && end.velocity.is_finite() && end.heading.is_finite()) {
            return Err(bad("not finite"));
        }
        if !within(end.velocity.length(), self.max_speed) {
            return Err(bad("ending faster than its max_speed"));
        }
        if end.position.length() > MAX_MAGNITUDE {
            return Err(bad("ending beyond 1e6 m"));
        }
        Ok(())
    }

    /// An arc's own numbers: its heading finite and the state's (up to [`WIRE_TOLERANCE`], modulo
    /// a turn), its speed and angular speed finite, the angular speed at most 1e6 rad/s.
    fn validate_arc(&self, heading: f64, speed: f64, angular_speed: f64) -> Result<(), WireError> {
        let bad = |why| field(self.id, "motion", why);
        if !(heading.is_finite() && speed.is_finite() && angular_speed.is_finite()) {
            return Err(bad("not finite"));
        }
        if angular_speed.abs() > MAX_MAGNITUDE {
            return Err(bad("turning faster than 1e6 rad/s"));
        }
        // Both within 1e6 rad (the state's by `validate`, the arc's here), so the difference is
        // exact enough to wrap.
        let off = heading.abs() > MAX_MAGNITUDE || {
            let scale = self.heading.abs().max(1.0);
            wrap_angle(heading - self.heading).abs() > WIRE_TOLERANCE * scale
        };
        if off {
            return Err(bad("not starting at the state's heading"));
        }
        Ok(())
    }
}
