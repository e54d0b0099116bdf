//! Scripted moving obstacles: non-reactive discs that follow a constant velocity or waypoints.

use glam::DVec2;
use vrvo_dynamics::{Command, DoubleIntegrator, Dynamics, KinematicState, Limits, StepMotion};
use vrvo_scenario::{Motion, MovingObstacleSpec};

use crate::error::positive;
use crate::SimError;

/// A waypoint counts as reached within this distance (m), or within one step of travel.
pub const WAYPOINT_TOLERANCE: f64 = 0.05;

/// A moving obstacle in the world.
#[derive(Debug, Clone)]
pub struct MovingObstacleState {
    /// Its description.
    pub spec: MovingObstacleSpec,
    /// Current position (m).
    pub position: DVec2,
    /// Current velocity (m/s).
    pub velocity: DVec2,
    /// Index of the waypoint it is heading for.
    pub waypoint: usize,
}

impl MovingObstacleState {
    /// The obstacle at its start. Errors for non-finite or non-positive values or no waypoints.
    pub fn new(spec: MovingObstacleSpec) -> Result<Self, SimError> {
        positive("moving obstacle radius", spec.radius)?;
        positive("moving obstacle max_speed", spec.max_speed)?;
        positive("moving obstacle max_accel", spec.max_accel)?;
        let finite = |v: DVec2| v.is_finite();
        let ok = finite(spec.position)
            && match &spec.motion {
                Motion::Constant { velocity } => finite(*velocity),
                Motion::Waypoints { points, .. } => {
                    !points.is_empty() && points.iter().all(|p| finite(*p))
                }
            };
        if !ok {
            return Err(SimError::NonFinite {
                what: "moving obstacle position, velocity or waypoints (or no waypoints)".into(),
            });
        }
        Ok(Self {
            position: spec.position,
            velocity: spec.initial_velocity(),
            waypoint: 0,
            spec,
        })
    }

    /// Its motion over the next step of `dt` seconds.
    ///
    /// Constant velocity: straight on. Waypoints: steer towards the current waypoint at up to
    /// `max_speed`, slowing so that it can stop at the last one (unless looped), with the
    /// acceleration bounded by `max_accel`: a double integrator tracking
    /// `min(v_max, sqrt(2 a d)) · direction`.
    pub fn motion(&self, dt: f64) -> StepMotion {
        let (points, looped) = match &self.spec.motion {
            Motion::Constant { velocity } => {
                return StepMotion::Linear {
                    start: self.position,
                    velocity: *velocity,
                    duration: dt,
                }
            }
            Motion::Waypoints { points, looped } => (points, *looped),
        };
        let target = points[self.waypoint.min(points.len() - 1)];
        let last = !looped && self.waypoint + 1 >= points.len();
        let d = target - self.position;
        let dist = d.length();
        let speed = if last {
            self.spec
                .max_speed
                .min((2.0 * self.spec.max_accel * dist).sqrt())
                .min(dist / dt)
        } else {
            self.spec.max_speed
        };
        let desired = if dist > 0.0 {
            d * (speed / dist)
        } else {
            DVec2::ZERO
        };
        let limits = Limits {
            max_speed: self.spec.max_speed,
            max_accel: self.spec.max_accel,
        };
        let state = KinematicState::new(self.position, self.velocity);
        DoubleIntegrator
            .motion(&state, &Command::Velocity(desired), &limits, dt)
            .unwrap_or(StepMotion::Linear {
                start: self.position,
                velocity: DVec2::ZERO,
                duration: dt,
            })
    }

    /// Moves to the end of `motion` (its [`MovingObstacleState::motion`] over a step of `dt` s)
    /// and advances the waypoint when reached.
    pub fn advance(&mut self, motion: &StepMotion, dt: f64) {
        let end = motion.end_state();
        self.position = end.position;
        self.velocity = end.velocity;
        if let Motion::Waypoints { points, looped } = &self.spec.motion {
            let reach = WAYPOINT_TOLERANCE.max(self.velocity.length() * dt);
            if self.waypoint < points.len()
                && self.position.distance(points[self.waypoint]) <= reach
            {
                self.waypoint += 1;
                if *looped && self.waypoint >= points.len() {
                    self.waypoint = 0;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(motion: Motion) -> MovingObstacleSpec {
        MovingObstacleSpec {
            position: DVec2::ZERO,
            radius: 0.3,
            max_speed: 1.0,
            max_accel: 0.5,
            motion,
        }
    }

    #[test]
    fn waypoint_follower_visits_its_points_and_stops_at_the_last() {
        let mut o = MovingObstacleState::new(spec(Motion::Waypoints {
            points: vec![DVec2::new(3.0, 0.0), DVec2::new(3.0, 3.0)],
            looped: false,
        }))
        .unwrap();
        let mut visited_first = false;
        for _ in 0..400 {
            let m = o.motion(0.1);
            assert!(o.velocity.length() <= 1.0 + 1e-12);
            o.advance(&m, 0.1);
            visited_first |= o.position.distance(DVec2::new(3.0, 0.0)) < 0.2;
        }
        assert!(visited_first);
        assert!(o.position.distance(DVec2::new(3.0, 3.0)) < WAYPOINT_TOLERANCE);
        assert!(o.velocity.length() < 1e-6);
    }

    #[test]
    fn constant_velocity_goes_straight() {
        let mut o = MovingObstacleState::new(spec(Motion::Constant {
            velocity: DVec2::new(0.5, 0.0),
        }))
        .unwrap();
        for _ in 0..10 {
            let m = o.motion(0.1);
            o.advance(&m, 0.1);
        }
        assert!((o.position.x - 0.5).abs() < 1e-12);
    }

    #[test]
    fn invalid_obstacles_are_errors() {
        let mut s = spec(Motion::Waypoints {
            points: vec![],
            looped: false,
        });
        assert!(MovingObstacleState::new(s.clone()).is_err());
        s.motion = Motion::Constant {
            velocity: DVec2::new(f64::NAN, 0.0),
        };
        assert!(MovingObstacleState::new(s.clone()).is_err());
        s.motion = Motion::Constant {
            velocity: DVec2::ZERO,
        };
        s.radius = 0.0;
        assert!(MovingObstacleState::new(s).is_err());
    }
}
