//! The differential drive: a unicycle that moves along its heading and turns, each step an exact
//! arc ([`StepMotion::Arc`]), and the two rules a planner needs to drive one inside a convex cell.

use glam::DVec2;
use serde::{Deserialize, Serialize};
use vrvo_geometry::ConvexPolygon;

use crate::arc::{wrap_angle, Arc};
use crate::model::check_inputs;
use crate::{Command, Dynamics, DynamicsError, KinematicState, Limits, StepMotion};

/// The default [`Turning::max_angular_speed`] (rad/s): half a turn a second.
pub const DEFAULT_MAX_ANGULAR_SPEED: f64 = std::f64::consts::PI;

/// How a differential drive may turn and reverse, beside its [`Limits`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Turning {
    /// Largest angular speed `|ω|` (rad/s), positive.
    pub max_angular_speed: f64,
    /// Largest reverse speed (m/s), from 0 (never reverses, the default) to `max_speed`.
    pub max_reverse_speed: f64,
    /// How fast its speeds may change, for a base with acceleration limits
    /// ([`crate::AcceleratedDrive`]); `None` (the default) for a kinematic base, whose speeds
    /// change at once.
    #[serde(default)]
    pub acceleration: Option<crate::DriveAcceleration>,
}

impl Default for Turning {
    fn default() -> Self {
        Self {
            max_angular_speed: DEFAULT_MAX_ANGULAR_SPEED,
            max_reverse_speed: 0.0,
            acceleration: None,
        }
    }
}

impl Turning {
    /// Checked turning limits: `max_angular_speed` finite and positive, `max_reverse_speed` finite
    /// and not negative.
    pub fn new(max_angular_speed: f64, max_reverse_speed: f64) -> Result<Self, DynamicsError> {
        if !(max_angular_speed.is_finite() && max_angular_speed > 0.0) {
            return Err(DynamicsError::BadParameter {
                what: "max_angular_speed",
                value: max_angular_speed,
            });
        }
        if !(max_reverse_speed.is_finite() && max_reverse_speed >= 0.0) {
            return Err(DynamicsError::BadParameter {
                what: "max_reverse_speed",
                value: max_reverse_speed,
            });
        }
        Ok(Self {
            max_angular_speed,
            max_reverse_speed,
            acceleration: None,
        })
    }

    /// These limits for a base whose speeds change within `acceleration`.
    pub fn with_acceleration(self, acceleration: crate::DriveAcceleration) -> Self {
        Self {
            acceleration: Some(acceleration),
            ..self
        }
    }
}

/// A unicycle: `p' = v u(θ)`, `θ' = ω`, with `(v, ω)` held over the step and integrated exactly
/// (an arc, a segment or a turn in place). It takes [`Command::Unicycle`] (`|v|` clamped to
/// `max_speed`) and [`Command::Brake`] (stop at once, keeping the heading: a kinematic base);
/// velocity and acceleration commands are refused, since it cannot move sideways.
#[derive(Debug, Clone, Copy, Default)]
pub struct DifferentialDrive;

impl Dynamics for DifferentialDrive {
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
        let (speed, angular_speed) = match *command {
            Command::Unicycle {
                speed,
                angular_speed,
            } => (
                speed.clamp(-limits.max_speed, limits.max_speed),
                angular_speed,
            ),
            Command::Brake => (0.0, 0.0),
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
            speed,
            angular_speed,
            duration: dt,
        })
    }
}

/// The angular speed (rad/s) that turns a differential drive by `error` (rad) over a step of `dt`
/// s, or towards it as far as `max_angular_speed` (rad/s) allows: the one turning rule of
/// [`follow`] and of a turn in place (`vrvo-deadlock`'s swaps).
pub fn turn_rate(error: f64, max_angular_speed: f64, dt: f64) -> f64 {
    let turn = max_angular_speed * dt;
    error.clamp(-turn, turn) / dt
}

/// The unicycle command that follows the holonomic velocity `desired` (m/s) from `heading` (rad)
/// over a step of `dt` s, towards a point `reach` m away along it (the target; `f64::INFINITY`
/// for none): turn towards it (backwards when reversing is allowed and it is behind), as fast as
/// `turning` allows but no further than its direction, and drive at `|desired|` times the cosine
/// of the heading error left at the end of the step, not below 0 (a robot whose desired direction
/// is behind it turns in place first), and at most `ω_max reach / (2 |sin α|)` for a start error
/// `α`: the speed whose tightest turn still meets the target (the circle through it tangent to
/// the heading has radius `reach / (2 |sin α|)`), so that a robot does not orbit its goal.
/// `(speed, angular_speed)` (m/s, rad/s); the speed is at most `|desired|`, so within whatever
/// bounds `desired`.
pub fn follow(heading: f64, desired: DVec2, reach: f64, turning: &Turning, dt: f64) -> (f64, f64) {
    let want = desired.length();
    if want == 0.0 {
        return (0.0, 0.0);
    }
    let ahead = wrap_angle(desired.y.atan2(desired.x) - heading);
    let reverse = turning.max_reverse_speed > 0.0 && ahead.abs() > 0.5 * std::f64::consts::PI;
    let (error, sign, top) = if reverse {
        (
            wrap_angle(ahead - std::f64::consts::PI),
            -1.0,
            turning.max_reverse_speed,
        )
    } else {
        (ahead, 1.0, f64::INFINITY)
    };
    let omega = turn_rate(error, turning.max_angular_speed, dt);
    let left = error - omega * dt;
    let sin = error.sin().abs();
    let meets = if sin > 0.0 {
        turning.max_angular_speed * reach / (2.0 * sin)
    } else {
        f64::INFINITY
    };
    (
        sign * (want * left.cos().max(0.0)).min(top).min(meets),
        omega,
    )
}

/// The largest factor `s` in `[0, 1]` such that the arc of `(s · speed, angular_speed)` from
/// `position` and `heading` over `dt` s stays in the convex `cell` (its outward half-planes, each
/// checked over the whole arc: `x(t)` is linear in the speed, so each edge bounds `s` exactly).
/// 0 when the cell is empty, or when the position itself is outside an edge and the arc would go
/// further out or the position is more than [`EPSILON`](vrvo_geometry::EPSILON) outside it; 1 when
/// `speed` is 0. A position outside an edge by rounding (a robot stopped on its cell's boundary,
/// which the next step's cell puts a few 1e-16 m beyond it) may leave along an arc that never
/// goes further out: it gets no closer to what the edge keeps it from.
pub fn arc_scale_within(
    position: DVec2,
    heading: f64,
    speed: f64,
    angular_speed: f64,
    dt: f64,
    cell: &ConvexPolygon,
) -> f64 {
    if speed == 0.0 {
        return 1.0;
    }
    if cell.is_empty() || cell.is_degenerate() {
        return 0.0;
    }
    let arc = Arc {
        start: DVec2::ZERO,
        heading,
        speed,
        angular_speed,
        duration: dt,
    };
    let mut s: f64 = 1.0;
    for e in cell.edges() {
        let n = e.outward_normal();
        if n == DVec2::ZERO {
            continue;
        }
        let slack = n.dot(e.start - position);
        let reach = arc.max_along(n);
        if reach > 0.0 {
            if slack <= 0.0 {
                return 0.0;
            }
            s = s.min(slack / reach);
        } else if slack < -vrvo_geometry::EPSILON {
            return 0.0;
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;
    use vrvo_geometry::Aabb;

    fn limits() -> Limits {
        Limits::new(1.0, 1.0).unwrap()
    }

    #[test]
    fn a_differential_drive_drives_an_exact_arc_and_keeps_its_heading_when_braking() {
        let s = KinematicState::with_heading(DVec2::ZERO, DVec2::ZERO, 0.0);
        let m = DifferentialDrive
            .motion(
                &s,
                &Command::Unicycle {
                    speed: 2.0,
                    angular_speed: PI,
                },
                &limits(),
                1.0,
            )
            .unwrap();
        // Half a circle of radius 1/π at 1 m/s (clamped): ends 2/π up, facing back.
        let e = m.end_state();
        assert!(e.position.distance(DVec2::new(0.0, 2.0 / PI)) < 1e-12);
        assert!((e.heading - PI).abs() < 1e-12);
        assert!((e.velocity - DVec2::new(-1.0, 0.0)).length() < 1e-12);
        let b = DifferentialDrive
            .motion(&e, &Command::Brake, &limits(), 0.1)
            .unwrap()
            .end_state();
        assert_eq!((b.position, b.velocity), (e.position, DVec2::ZERO));
        assert!((b.heading - e.heading).abs() < 1e-15);
        assert!(matches!(
            DifferentialDrive.motion(&e, &Command::Velocity(DVec2::X), &limits(), 0.1),
            Err(DynamicsError::UnsupportedCommand { .. })
        ));
    }

    #[test]
    fn a_robot_whose_goal_is_behind_it_turns_in_place_first() {
        let t = Turning::default();
        let (v, w) = follow(0.0, DVec2::new(-1.0, 0.01), f64::INFINITY, &t, 0.1);
        assert_eq!(v, 0.0);
        assert!((w - PI).abs() < 1e-12);
        let (v, w) = follow(0.0, DVec2::new(1.0, 0.0), f64::INFINITY, &t, 0.1);
        assert_eq!((v, w), (1.0, 0.0));
        let back = Turning::new(PI, 0.3).unwrap();
        let (v, w) = follow(0.0, DVec2::new(-1.0, 0.0), f64::INFINITY, &back, 0.1);
        assert_eq!((v, w), (-0.3, 0.0));
    }

    #[test]
    fn a_robot_beside_its_goal_slows_to_a_turn_that_meets_it_instead_of_orbiting() {
        // The goal 0.1 m to the left: the tightest turn at speed v has radius v / π, and the
        // circle through the goal tangent to the heading has radius 0.05 m.
        let t = Turning::default();
        let (v, _) = follow(0.0, DVec2::new(0.0, 1.0), 0.1, &t, 0.1);
        assert!(v <= PI * 0.05 + 1e-12, "{v}");
        // Driving at that speed and turning at most π rad/s, the robot reaches the goal.
        let mut s = KinematicState::with_heading(DVec2::ZERO, DVec2::ZERO, 0.0);
        let goal = DVec2::new(0.0, 0.1);
        for _ in 0..100 {
            let d = goal - s.position;
            let (v, w) = follow(s.heading, d / 0.1, d.length(), &t, 0.1);
            let c = Command::Unicycle {
                speed: v,
                angular_speed: w,
            };
            s = DifferentialDrive
                .motion(&s, &c, &limits(), 0.1)
                .unwrap()
                .end_state();
        }
        assert!(s.position.distance(goal) < 1e-3, "{:?}", s.position);
    }

    #[test]
    fn a_robot_outside_an_edge_by_rounding_may_leave_inwards_only() {
        // The box [-1, 1]²; the robot 2e-16 m beyond its right edge (by rounding).
        let cell = ConvexPolygon::from_aabb(&Aabb::around(DVec2::ZERO, 1.0).unwrap());
        let p = DVec2::new(1.0 + 2e-16, 0.0);
        // Heading back in, straight or along an arc that never goes further out: the full step.
        assert_eq!(arc_scale_within(p, PI, 0.5, 0.0, 0.1, &cell), 1.0);
        assert_eq!(arc_scale_within(p, 0.75 * PI, 0.5, 1.0, 0.1, &cell), 1.0);
        // Along the edge or outwards, even a little: nothing.
        assert_eq!(arc_scale_within(p, 0.5 * PI, 0.5, -1.0, 0.1, &cell), 0.0);
        assert_eq!(arc_scale_within(p, 0.0, 0.5, 0.0, 0.1, &cell), 0.0);
        // Beyond rounding (1e-6 m out): nothing, whichever way.
        let out = DVec2::new(1.0 + 1e-6, 0.0);
        assert_eq!(arc_scale_within(out, PI, 0.5, 0.0, 0.1, &cell), 0.0);
    }

    #[test]
    fn the_scaled_arc_touches_the_cell_and_stays_inside_it() {
        let cell = ConvexPolygon::from_aabb(&Aabb::around(DVec2::ZERO, 1.0).unwrap());
        for (heading, w) in [(0.0, 0.0), (0.3, 2.0), (2.0, -3.0), (-1.0, 0.5)] {
            let s = arc_scale_within(DVec2::new(0.2, 0.1), heading, 5.0, w, 1.0, &cell);
            assert!(s > 0.0 && s < 1.0);
            let arc = StepMotion::Arc {
                start: DVec2::new(0.2, 0.1),
                heading,
                speed: 5.0 * s,
                angular_speed: w,
                duration: 1.0,
            };
            assert!(arc.stays_in(&cell, 1e-12));
            let wider = StepMotion::Arc {
                start: DVec2::new(0.2, 0.1),
                heading,
                speed: 5.0 * s * (1.0 + 1e-6),
                angular_speed: w,
                duration: 1.0,
            };
            assert!(
                !wider.stays_in(&cell, 0.0),
                "{heading} {w}: the bound is tight"
            );
        }
    }
}
