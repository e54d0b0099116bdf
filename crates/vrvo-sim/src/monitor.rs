//! The continuous-time safety monitor: closest approaches over the whole step, not only at the
//! sample instants.

use glam::DVec2;
use vrvo_dynamics::StepMotion;
use vrvo_geometry::StaticObstacle;

/// A pair-step counts as a collision when the clearance `|p_i - p_j| - R_i - R_j` falls below
/// minus this (m) at any instant of the step.
pub const COLLISION_TOLERANCE: f64 = 1e-9;

/// An agent is *at fault* in a collision when, at the first instant of contact, it moves towards
/// the other disc faster than this (m/s).
pub const FAULT_SPEED: f64 = 1e-6;

/// Pairs are checked exactly when they could come within this clearance (m) during the step, not
/// only when they could touch: the least clearance of the run ([`crate::Metrics::min_clearance_m`])
/// is exact whenever it is below this margin, and `None` when no pair ever came that close.
pub const MONITOR_MARGIN: f64 = 0.25;

/// Samples per step for the distance of a constant-acceleration motion to a static obstacle
/// (linear and braking motions are checked exactly).
pub const OBSTACLE_SAMPLES: usize = 32;

/// The outcome of checking two moving discs over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairCheck {
    /// Least clearance over the step (m); negative when the discs overlap.
    pub clearance: f64,
    /// When the least clearance happens (s from the start of the step).
    pub time: f64,
    /// Where: the midpoint of the two centres then (m).
    pub point: DVec2,
    /// For a collision: whether each disc moved towards the other at the first instant of contact.
    pub towards: [bool; 2],
}

impl PairCheck {
    /// Whether this is a collision (clearance below `-COLLISION_TOLERANCE`).
    pub fn is_collision(&self) -> bool {
        self.clearance < -COLLISION_TOLERANCE
    }
}

/// Checks two discs moving over the same step: exact closest approach (see
/// [`StepMotion::closest_approach`]) and, for a collision, the first instant of contact (found by
/// bisection on the clearance before the closest approach) and who was moving towards whom then.
pub fn check_pair(a: &StepMotion, ra: f64, b: &StepMotion, rb: f64) -> PairCheck {
    let (d, t) = a.closest_approach(b);
    let radii = ra + rb;
    let clearance = d - radii;
    let point = 0.5 * (a.position_at(t) + b.position_at(t));
    let mut towards = [false; 2];
    if clearance < -COLLISION_TOLERANCE {
        let gap = |s: f64| a.position_at(s).distance(b.position_at(s)) - radii;
        let contact = if gap(0.0) <= 0.0 {
            0.0
        } else {
            let (mut lo, mut hi) = (0.0, t);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if gap(mid) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            hi
        };
        let n = (b.position_at(contact) - a.position_at(contact)).normalize_or_zero();
        towards = [
            a.velocity_at(contact).dot(n) > FAULT_SPEED,
            b.velocity_at(contact).dot(-n) > FAULT_SPEED,
        ];
    }
    PairCheck {
        clearance,
        time: t,
        point,
        towards,
    }
}

/// The least clearance (m) of a disc of radius `r` moving along `m` from a static obstacle, and
/// the position of the disc then. Exact for straight motions (linear and braking: a segment against
/// a convex polygon); sampled at [`OBSTACLE_SAMPLES`] instants for constant acceleration. For an
/// arc, within [`vrvo_dynamics::APPROACH_TOLERANCE`] and never above the true clearance: a branch
/// and bound over the step, each interval bounded below by its chord's distance to the polygon
/// less the most the arc strays from that chord (its sagitta, `|v| |ω| h² / 8` over `h` s), and
/// above by the distance at its ends.
pub fn obstacle_clearance(m: &StepMotion, r: f64, o: &StaticObstacle) -> (f64, DVec2) {
    if let StepMotion::Arc {
        speed,
        angular_speed,
        duration,
        ..
    } = *m
    {
        return arc_obstacle_clearance(m, speed.abs() * angular_speed.abs(), duration, r, o);
    }
    match m {
        StepMotion::ConstantAcceleration { .. } => m
            .sample_positions(OBSTACLE_SAMPLES)
            .map(|p| (o.distance_to_point(p) - r, p))
            .fold((f64::INFINITY, DVec2::ZERO), |best, x| {
                if x.0 < best.0 {
                    x
                } else {
                    best
                }
            }),
        _ => {
            let (a, b) = (m.position_at(0.0), m.end_state().position);
            match o.closest_to_segment(a, b) {
                Some((p, c)) => (p.distance(c) - r, p),
                // Touching or crossing: the disc's centre reaches the obstacle.
                None => (-r, o.closest_point(b).0),
            }
        }
    }
}

/// [`obstacle_clearance`] of an arc whose curvature-speed product `|v| |ω|` is `bend` (m/s²).
fn arc_obstacle_clearance(
    m: &StepMotion,
    bend: f64,
    duration: f64,
    r: f64,
    o: &StaticObstacle,
) -> (f64, DVec2) {
    let n = OBSTACLE_SAMPLES;
    let cuts: Vec<f64> = (0..=n).map(|k| duration * k as f64 / n as f64).collect();
    let (d, p) = vrvo_dynamics::minimise_by_bounds(&cuts, |t0, t1| {
        let (a, b) = (m.position_at(t0), m.position_at(t1));
        let chord = o
            .closest_to_segment(a, b)
            .map_or(0.0, |(p, c)| p.distance(c));
        let h = t1 - t0;
        let (da, db) = (o.distance_to_point(a), o.distance_to_point(b));
        let (value, at) = if db < da { (db, b) } else { (da, a) };
        (chord - bend * h * h / 8.0, value, at)
    });
    (d.max(0.0) - r, p)
}

/// Checks a disc of radius `r` moving along `m` against a static obstacle, as the world's monitor
/// does: the least clearance and where ([`obstacle_clearance`]), the obstacle never moving
/// towards the disc and the disc counted as moving towards it (a reactive agent that touches a
/// wall is at fault).
pub fn check_static(m: &StepMotion, r: f64, o: &StaticObstacle) -> PairCheck {
    let (clearance, point) = obstacle_clearance(m, r, o);
    PairCheck {
        clearance,
        time: 0.0,
        point,
        towards: [true, false],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(x: f64, y: f64, vx: f64, vy: f64) -> StepMotion {
        StepMotion::Linear {
            start: DVec2::new(x, y),
            velocity: DVec2::new(vx, vy),
            duration: 0.1,
        }
    }

    #[test]
    fn discs_that_pass_through_each_other_between_samples_collide() {
        // 2 m apart at both ends of the step, crossing in the middle.
        let c = check_pair(
            &linear(-1.0, 0.0, 20.0, 0.0),
            0.25,
            &linear(1.0, 0.0, -20.0, 0.0),
            0.25,
        );
        assert!(c.is_collision());
        assert!((c.clearance + 0.5).abs() < 1e-9);
        assert_eq!(c.towards, [true, true]);
    }

    #[test]
    fn a_disc_hit_while_standing_is_not_moving_towards() {
        let c = check_pair(
            &linear(0.0, 0.0, 0.0, 0.0),
            0.25,
            &linear(0.8, 0.0, -5.0, 0.0),
            0.25,
        );
        assert!(c.is_collision());
        assert_eq!(c.towards, [false, true]);
    }

    #[test]
    fn touching_is_not_a_collision() {
        let c = check_pair(
            &linear(0.0, 0.0, 0.0, 0.0),
            0.25,
            &linear(0.5, 0.0, 0.0, 0.0),
            0.25,
        );
        assert!(!c.is_collision());
        assert!(c.clearance.abs() < 1e-15);
    }

    #[test]
    fn obstacle_clearance_of_a_segment_through_a_wall() {
        let wall = StaticObstacle::new(&[
            DVec2::new(1.0, -1.0),
            DVec2::new(1.2, -1.0),
            DVec2::new(1.2, 1.0),
            DVec2::new(1.0, 1.0),
        ])
        .unwrap();
        let (c, _) = obstacle_clearance(&linear(0.0, 0.0, 15.0, 0.0), 0.25, &wall);
        assert!(c < -0.2);
        let (c, _) = obstacle_clearance(&linear(0.0, 0.0, 1.0, 0.0), 0.25, &wall);
        assert!((c - 0.65).abs() < 1e-9);
        let accel = StepMotion::ConstantAcceleration {
            start: DVec2::ZERO,
            velocity: DVec2::new(1.0, 0.0),
            accel: DVec2::new(2.0, 0.0),
            duration: 0.5,
        };
        let (c, _) = obstacle_clearance(&accel, 0.25, &wall);
        assert!((c - (1.0 - 0.75 - 0.25)).abs() < 1e-9);
    }
}
