//! The exact motion of an agent within one step.

use glam::DVec2;
use serde::{Deserialize, Serialize};
use vrvo_geometry::{ConvexPolygon, HalfPlane};

use crate::arc::Arc;
use crate::{KinematicState, EPSILON};

/// How an agent moves during one step of `duration` seconds. Positions in m, velocities in m/s,
/// accelerations in m/s², times in s from the start of the step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum StepMotion {
    /// Constant velocity: `p(t) = start + velocity t`.
    Linear {
        /// Position at the start of the step.
        start: DVec2,
        /// Constant velocity.
        velocity: DVec2,
        /// Step length.
        duration: f64,
    },
    /// Constant acceleration: `p(t) = start + velocity t + accel t² / 2`.
    ConstantAcceleration {
        /// Position at the start of the step.
        start: DVec2,
        /// Velocity at the start of the step.
        velocity: DVec2,
        /// Constant acceleration.
        accel: DVec2,
        /// Step length.
        duration: f64,
    },
    /// Deceleration at `decel` against the velocity until the agent stops, then rest: a straight
    /// path that ends at the stopping point `start + velocity |velocity| / (2 decel)` or earlier.
    Braking {
        /// Position at the start of the step.
        start: DVec2,
        /// Velocity at the start of the step.
        velocity: DVec2,
        /// Deceleration magnitude (positive).
        decel: f64,
        /// Step length.
        duration: f64,
    },
    /// A unicycle's step at constant linear and angular speed: an arc of radius
    /// `|speed / angular_speed|`, a segment when `angular_speed` is 0, a turn in place when `speed`
    /// is 0. `p(t) = start + speed t sinc(ω t / 2) u(heading + ω t / 2)` with `u(φ) = (cos φ, sin φ)`.
    Arc {
        /// Position at the start of the step.
        start: DVec2,
        /// Heading at the start of the step (rad, counter-clockwise from +x).
        heading: f64,
        /// Linear speed along the heading (m/s); negative when reversing.
        speed: f64,
        /// Angular speed (rad/s), counter-clockwise positive.
        angular_speed: f64,
        /// Step length.
        duration: f64,
    },
}

/// A piece of motion with `p(t) = c0 + c1 t + c2 t²` for `t` in `[t0, t1]` (absolute step time).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Piece {
    pub(crate) t0: f64,
    pub(crate) t1: f64,
    pub(crate) c: [DVec2; 3],
}

impl StepMotion {
    /// The step length (s).
    pub fn duration(&self) -> f64 {
        match *self {
            StepMotion::Linear { duration, .. }
            | StepMotion::ConstantAcceleration { duration, .. }
            | StepMotion::Braking { duration, .. }
            | StepMotion::Arc { duration, .. } => duration,
        }
    }

    /// The unicycle arc, if this is one.
    pub(crate) fn arc(&self) -> Option<Arc> {
        match *self {
            StepMotion::Arc {
                start,
                heading,
                speed,
                angular_speed,
                duration,
            } => Some(Arc {
                start,
                heading,
                speed,
                angular_speed,
                duration,
            }),
            _ => None,
        }
    }

    /// The heading at `t` (rad, in `(-π, π]`): an arc's, otherwise the direction of the velocity,
    /// 0 at rest.
    pub fn heading_at(&self, t: f64) -> f64 {
        match self.arc() {
            Some(a) => crate::arc::wrap_angle(a.heading_at(t.clamp(0.0, a.duration))),
            None => KinematicState::new(DVec2::ZERO, self.velocity_at(t)).heading,
        }
    }

    /// The state at the start of the step.
    pub fn start_state(&self) -> KinematicState {
        self.state_at(0.0)
    }

    /// The state at the end of the step.
    pub fn end_state(&self) -> KinematicState {
        self.state_at(self.duration())
    }

    fn state_at(&self, t: f64) -> KinematicState {
        let turning = self.arc().map_or(0.0, |a| a.angular_speed);
        KinematicState::with_heading(self.position_at(t), self.velocity_at(t), self.heading_at(t))
            .with_angular_speed(turning)
    }

    /// Position at time `t` (clamped to `[0, duration]`).
    pub fn position_at(&self, t: f64) -> DVec2 {
        let t = t.clamp(0.0, self.duration());
        match *self {
            StepMotion::Linear {
                start, velocity, ..
            } => start + velocity * t,
            StepMotion::ConstantAcceleration {
                start,
                velocity,
                accel,
                ..
            } => start + velocity * t + 0.5 * accel * t * t,
            StepMotion::Braking {
                start,
                velocity,
                decel,
                ..
            } => {
                let speed = velocity.length();
                if speed == 0.0 {
                    return start;
                }
                let t = t.min(speed / decel);
                start + velocity * t - 0.5 * decel * (velocity / speed) * t * t
            }
            StepMotion::Arc { .. } => self.arc().map_or(DVec2::ZERO, |a| a.position_at(t)),
        }
    }

    /// Velocity at time `t` (clamped to `[0, duration]`).
    pub fn velocity_at(&self, t: f64) -> DVec2 {
        let t = t.clamp(0.0, self.duration());
        match *self {
            StepMotion::Linear { velocity, .. } => velocity,
            StepMotion::ConstantAcceleration {
                velocity, accel, ..
            } => velocity + accel * t,
            StepMotion::Braking {
                velocity, decel, ..
            } => {
                let speed = velocity.length();
                if speed <= decel * t {
                    DVec2::ZERO
                } else {
                    velocity * (1.0 - decel * t / speed)
                }
            }
            StepMotion::Arc { .. } => self.arc().map_or(DVec2::ZERO, |a| a.velocity_at(t)),
        }
    }

    /// The motion as at most two polynomial pieces.
    pub(crate) fn pieces(&self) -> ([Piece; 2], usize) {
        let d = self.duration();
        let hold = |t0: f64, p: DVec2| Piece {
            t0,
            t1: d,
            c: [p, DVec2::ZERO, DVec2::ZERO],
        };
        match *self {
            StepMotion::Linear {
                start, velocity, ..
            } => (
                [
                    Piece {
                        t0: 0.0,
                        t1: d,
                        c: [start, velocity, DVec2::ZERO],
                    },
                    hold(d, start),
                ],
                1,
            ),
            StepMotion::ConstantAcceleration {
                start,
                velocity,
                accel,
                ..
            } => (
                [
                    Piece {
                        t0: 0.0,
                        t1: d,
                        c: [start, velocity, 0.5 * accel],
                    },
                    hold(d, start),
                ],
                1,
            ),
            StepMotion::Braking {
                start,
                velocity,
                decel,
                ..
            } => {
                let speed = velocity.length();
                let ts = if speed == 0.0 {
                    0.0
                } else {
                    (speed / decel).min(d)
                };
                let dir = velocity.normalize_or_zero();
                let moving = Piece {
                    t0: 0.0,
                    t1: ts,
                    c: [start, velocity, -0.5 * decel * dir],
                };
                if ts < d {
                    ([moving, hold(ts, self.position_at(ts))], 2)
                } else {
                    ([moving, hold(d, start)], 1)
                }
            }
            // Not polynomial: the methods above treat arcs on their own before asking for pieces,
            // and the closest approach takes local quadratics (`local_quadratic`). This is the one
            // at mid-step, so the function stays total.
            StepMotion::Arc { start, .. } => {
                let c = self.arc().map_or([start, DVec2::ZERO, DVec2::ZERO], |a| {
                    a.taylor(0.5 * d, 0.5 * d).0
                });
                ([Piece { t0: 0.0, t1: d, c }, hold(d, start)], 1)
            }
        }
    }

    /// Whether the whole motion stays in the convex polygon, up to `tolerance` m outside. Exact:
    /// for each edge the signed distance along the motion is a quadratic in `t` whose maximum is
    /// checked at the piece ends and at its vertex. A degenerate polygon contains only motions whose
    /// positions at those instants all lie on it.
    pub fn stays_in(&self, polygon: &ConvexPolygon, tolerance: f64) -> bool {
        if polygon.is_empty() {
            return false;
        }
        let degenerate = polygon.is_degenerate();
        if let Some(a) = self.arc() {
            return if degenerate {
                // Its positions at the ends and where it is extreme along either axis.
                [DVec2::X, DVec2::Y]
                    .iter()
                    .flat_map(|&axis| a.stationary_times(axis).collect::<Vec<_>>())
                    .chain([0.0, a.duration])
                    .all(|t| polygon.contains(a.position_at(t), tolerance))
            } else {
                polygon.edges().all(|e| {
                    let n = e.outward_normal();
                    n == DVec2::ZERO || a.max_along(n) <= n.dot(e.start) + tolerance
                })
            };
        }
        let (pieces, n) = self.pieces();
        for piece in &pieces[..n] {
            let mut instants = [piece.t0, piece.t1, f64::NAN, f64::NAN];
            if degenerate {
                // Extreme points along both axes.
                for (k, axis) in [DVec2::X, DVec2::Y].into_iter().enumerate() {
                    instants[2 + k] = vertex_time(piece, axis);
                }
                if instants
                    .iter()
                    .filter(|t| t.is_finite())
                    .any(|&t| !polygon.contains(eval(piece, t), tolerance))
                {
                    return false;
                }
                continue;
            }
            for e in polygon.edges() {
                let n = e.outward_normal();
                if n == DVec2::ZERO {
                    continue;
                }
                let limit = n.dot(e.start) + tolerance;
                instants[2] = vertex_time(piece, n);
                if instants[..3]
                    .iter()
                    .filter(|t| t.is_finite())
                    .any(|&t| n.dot(eval(piece, t)) > limit)
                {
                    return false;
                }
            }
        }
        true
    }

    /// The largest signed distance (m) from the boundary of `plane` over the whole motion: positive
    /// when the motion leaves the half-plane somewhere. Exact (a quadratic per piece).
    pub fn max_signed_distance(&self, plane: &HalfPlane) -> f64 {
        let normal = plane.normal();
        if let Some(a) = self.arc() {
            // The signed distance is `normal · x` less a constant.
            let offset = normal.dot(a.start) - plane.signed_distance(a.start);
            return a.max_along(normal) - offset;
        }
        let (pieces, n) = self.pieces();
        pieces[..n]
            .iter()
            .flat_map(|p| [p.t0, p.t1, vertex_time(p, normal)].map(|t| (p, t)))
            .filter(|(_, t)| t.is_finite())
            .map(|(p, t)| plane.signed_distance(eval(p, t)))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Whether the whole motion stays in every half-plane of `planes`, up to `tolerance` m outside.
    /// Exact; use it with a cell's own constraints to avoid the polygon's vertex rounding.
    pub fn stays_in_planes<'a>(
        &self,
        planes: impl IntoIterator<Item = &'a HalfPlane>,
        tolerance: f64,
    ) -> bool {
        if self.arc().is_some() {
            return planes
                .into_iter()
                .all(|h| self.max_signed_distance(h) <= tolerance);
        }
        // What `max_signed_distance(h) <= tolerance` decides, plane by plane, with the piece ends
        // (which do not depend on the plane) evaluated once: every instant of a finite time is
        // within the tolerance, or its distance is NaN, which the maximum ignores.
        let (pieces, n) = self.pieces();
        let ends = pieces.map(|p| [(p.t0, eval(&p, p.t0)), (p.t1, eval(&p, p.t1))]);
        let pieces = &pieces[..n];
        planes.into_iter().all(|h| {
            let within = |(t, x): (f64, DVec2)| {
                let d = h.signed_distance(x);
                !t.is_finite() || d <= tolerance || d.is_nan()
            };
            pieces.iter().zip(&ends).all(|(p, &[start, end])| {
                let t = vertex_time(p, h.normal());
                within(start) && within(end) && (t.is_nan() || within((t, eval(p, t))))
            })
        })
    }

    /// `n + 1` positions evenly spaced in time over the step, start and end included.
    pub fn sample_positions(&self, n: usize) -> impl Iterator<Item = DVec2> + '_ {
        let n = n.max(1);
        let d = self.duration();
        (0..=n).map(move |k| self.position_at(d * k as f64 / n as f64))
    }
}

fn eval(p: &Piece, t: f64) -> DVec2 {
    p.c[0] + p.c[1] * t + p.c[2] * t * t
}

/// The time in the piece where `n · p(t)` has its extremum, or NaN if none inside.
fn vertex_time(p: &Piece, n: DVec2) -> f64 {
    let (b, a) = (n.dot(p.c[1]), n.dot(p.c[2]));
    if a.abs() <= EPSILON * EPSILON {
        return f64::NAN;
    }
    let t = -b / (2.0 * a);
    if t > p.t0 && t < p.t1 {
        t
    } else {
        f64::NAN
    }
}

pub(crate) fn piece_at(pieces: &[Piece], t: f64) -> Piece {
    pieces
        .iter()
        .copied()
        .find(|p| t >= p.t0 && t <= p.t1)
        .unwrap_or(pieces[pieces.len() - 1])
}

/// The real roots in `(lo, hi)` of `c0 + c1 t + c2 t² + c3 t³`: the interval is split at the
/// cubic's critical points into monotone parts, and each part with a sign change is bisected.
pub(crate) fn cubic_roots_in(c: [f64; 4], lo: f64, hi: f64) -> [Option<f64>; 3] {
    let f = |t: f64| c[0] + t * (c[1] + t * (c[2] + t * c[3]));
    // Critical points: c1 + 2 c2 t + 3 c3 t² = 0.
    let mut cuts = [lo, hi, hi, hi];
    let mut k = 1;
    let (qa, qb, qc) = (3.0 * c[3], 2.0 * c[2], c[1]);
    if qa.abs() > 0.0 {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let s = disc.sqrt();
            for t in [(-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa)] {
                if t > lo && t < hi {
                    cuts[k] = t;
                    k += 1;
                }
            }
        }
    } else if qb.abs() > 0.0 {
        let t = -qc / qb;
        if t > lo && t < hi {
            cuts[k] = t;
            k += 1;
        }
    }
    cuts[k] = hi;
    let cuts = &mut cuts[..=k];
    cuts.sort_by(f64::total_cmp);
    let mut roots = [None; 3];
    for (slot, w) in roots.iter_mut().zip(cuts.windows(2)) {
        let (mut a, mut b) = (w[0], w[1]);
        let (fa, fb) = (f(a), f(b));
        if fa == 0.0 {
            *slot = Some(a);
            continue;
        }
        if fa.signum() == fb.signum() {
            continue;
        }
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            if f(m).signum() == fa.signum() {
                a = m;
            } else {
                b = m;
            }
        }
        *slot = Some(0.5 * (a + b));
    }
    roots
}

#[cfg(test)]
mod tests {
    use super::*;
    use vrvo_geometry::Aabb;

    fn square(h: f64) -> ConvexPolygon {
        ConvexPolygon::from_aabb(&Aabb::around(DVec2::ZERO, h).unwrap())
    }

    #[test]
    fn parabola_bulging_out_between_inside_end_points_is_detected() {
        let top = HalfPlane::new(DVec2::Y, 0.45).unwrap();
        // Starts and ends at y = 0 but reaches y = 0.5 at t = 1.
        let m = StepMotion::ConstantAcceleration {
            start: DVec2::new(-0.5, 0.0),
            velocity: DVec2::new(0.5, 1.0),
            accel: DVec2::new(0.0, -1.0),
            duration: 2.0,
        };
        assert!((m.end_state().position - DVec2::new(0.5, 0.0)).length() < 1e-15);
        assert!(m.stays_in(&square(0.6), 0.0));
        assert!(!m.stays_in(&square(0.45), 0.0));
        assert!((m.max_signed_distance(&top) - 0.05).abs() < 1e-15);
        assert!(!m.stays_in_planes([&top], 0.0));
        assert!(m.stays_in_planes([&top.shrunk(-0.06)], 0.0));
    }

    #[test]
    fn braking_motion_holds_after_stopping() {
        let m = StepMotion::Braking {
            start: DVec2::ZERO,
            velocity: DVec2::new(0.05, 0.0),
            decel: 1.0,
            duration: 0.1,
        };
        assert_eq!(m.velocity_at(0.06), DVec2::ZERO);
        assert!((m.position_at(0.1).x - 0.00125).abs() < 1e-15);
        assert_eq!(m.position_at(0.07), m.position_at(0.1));
        let stays = StepMotion::Braking {
            start: DVec2::ZERO,
            velocity: DVec2::ZERO,
            decel: 1.0,
            duration: 0.1,
        };
        assert_eq!(stays.end_state().position, DVec2::ZERO);
    }

    #[test]
    fn closest_approach_of_crossing_linear_motions() {
        let a = StepMotion::Linear {
            start: DVec2::new(-1.0, 0.0),
            velocity: DVec2::new(1.0, 0.0),
            duration: 2.0,
        };
        let b = StepMotion::Linear {
            start: DVec2::new(0.0, -1.0),
            velocity: DVec2::new(0.0, 1.0),
            duration: 2.0,
        };
        let (d, t) = a.closest_approach(&b);
        assert!(d.abs() < 1e-12 && (t - 1.0).abs() < 1e-9);
    }

    #[test]
    fn closest_approach_between_samples_is_found() {
        // Two agents pass each other mid-step: at both ends they are 2 m apart, at t = 0.05 s only 0.1 m.
        let a = StepMotion::Linear {
            start: DVec2::new(-1.0, 0.05),
            velocity: DVec2::new(20.0, 0.0),
            duration: 0.1,
        };
        let b = StepMotion::Linear {
            start: DVec2::new(1.0, -0.05),
            velocity: DVec2::new(-20.0, 0.0),
            duration: 0.1,
        };
        let (d, t) = a.closest_approach(&b);
        assert!((d - 0.1).abs() < 1e-12);
        assert!((t - 0.05).abs() < 1e-9);
    }

    #[test]
    fn closest_approach_with_braking_and_acceleration_matches_dense_sampling() {
        let a = StepMotion::Braking {
            start: DVec2::new(0.0, 0.0),
            velocity: DVec2::new(0.3, 0.1),
            decel: 1.0,
            duration: 1.0,
        };
        let b = StepMotion::ConstantAcceleration {
            start: DVec2::new(0.6, 0.4),
            velocity: DVec2::new(-0.2, -0.5),
            accel: DVec2::new(0.3, 0.9),
            duration: 1.0,
        };
        let (d, _) = a.closest_approach(&b);
        let sampled = (0..=100_000)
            .map(|k| {
                let t = k as f64 / 100_000.0;
                a.position_at(t).distance(b.position_at(t))
            })
            .fold(f64::INFINITY, f64::min);
        assert!(d <= sampled + 1e-12);
        assert!(sampled - d < 1e-8);
    }

    #[test]
    fn cubic_roots_are_found_in_each_monotone_part() {
        // (t - 0.2)(t - 0.5)(t - 0.9)
        let c = [-0.09, 0.73, -1.6, 1.0];
        let roots: Vec<f64> = cubic_roots_in(c, 0.0, 1.0).into_iter().flatten().collect();
        assert_eq!(roots.len(), 3);
        for (r, e) in roots.iter().zip([0.2, 0.5, 0.9]) {
            assert!((r - e).abs() < 1e-12);
        }
    }
}
