//! The unicycle's motion over a step: a circular arc (or a straight segment, or a turn in place)
//! at constant linear speed `v` (m/s) and angular speed `ω` (rad/s), integrated exactly.
//!
//! From position `p` and heading `θ` (rad), after `t` seconds:
//! `x(t) = p + v t sinc(ω t / 2) u(θ + ω t / 2)`, heading `θ + ω t`, where `u(φ) = (cos φ, sin φ)`
//! and `sinc(s) = sin(s) / s`: the chord of the arc, of length `2 (v/ω) sin(ω t / 2)`, points
//! along the mean heading. The form has no division by `ω`, so it is exact as `ω → 0`.

use glam::DVec2;
use std::f64::consts::PI;

/// The unit vector of heading `phi` (rad).
pub fn unit(phi: f64) -> DVec2 {
    let (s, c) = phi.sin_cos();
    DVec2::new(c, s)
}

/// `sin(s) / s`, 1 at 0, accurate near it.
fn sinc(s: f64) -> f64 {
    if s.abs() < 1e-4 {
        1.0 - s * s / 6.0
    } else {
        s.sin() / s
    }
}

/// An arc: the motion of a unicycle with constant `speed` and `angular_speed` from `start`,
/// facing `heading`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Arc {
    pub start: DVec2,
    pub heading: f64,
    pub speed: f64,
    pub angular_speed: f64,
    pub duration: f64,
}

impl Arc {
    pub fn position_at(&self, t: f64) -> DVec2 {
        let half = 0.5 * self.angular_speed * t;
        self.start + self.speed * t * sinc(half) * unit(self.heading + half)
    }

    pub fn heading_at(&self, t: f64) -> f64 {
        self.heading + self.angular_speed * t
    }

    pub fn velocity_at(&self, t: f64) -> DVec2 {
        self.speed * unit(self.heading_at(t))
    }

    fn accel_at(&self, t: f64) -> DVec2 {
        self.speed * self.angular_speed * unit(self.heading_at(t)).perp()
    }

    /// A bound on `|x'''|` (m/s³): `|v| ω²`.
    fn jerk(&self) -> f64 {
        self.speed.abs() * self.angular_speed * self.angular_speed
    }

    /// The instants in `(0, duration)` where `n · x(t)` is stationary: where the velocity is
    /// perpendicular to `n`, which the heading passes every `π / |ω|` seconds.
    pub fn stationary_times(&self, n: DVec2) -> impl Iterator<Item = f64> + '_ {
        let w = self.angular_speed;
        let (first, period) = if w == 0.0 || self.speed == 0.0 {
            (f64::INFINITY, f64::INFINITY)
        } else {
            // Headings with u(φ) · n = 0: φ = atan2(n) + π/2 (mod π).
            let phi = n.y.atan2(n.x) + 0.5 * PI;
            let ahead = if w > 0.0 {
                phi - self.heading
            } else {
                self.heading - phi
            };
            (ahead.rem_euclid(PI) / w.abs(), PI / w.abs())
        };
        (0..)
            .map(move |k| first + k as f64 * period)
            .take_while(move |&t| t < self.duration)
            .filter(|&t| t > 0.0)
    }

    /// The largest `n · x(t)` over the step (m, for a unit `n`): exact, at an end or at a
    /// stationary instant.
    pub fn max_along(&self, n: DVec2) -> f64 {
        let ends = n
            .dot(self.position_at(0.0))
            .max(n.dot(self.position_at(self.duration)));
        self.stationary_times(n)
            .map(|t| n.dot(self.position_at(t)))
            .fold(ends, f64::max)
    }

    /// The quadratic `c0 + c1 t + c2 t²` (absolute time) that matches the arc's position,
    /// velocity and acceleration at `mid`, and a bound on its distance from the arc (m) for
    /// `|t - mid| <= half`: the Taylor remainder `|x'''| half³ / 6`.
    pub fn taylor(&self, mid: f64, half: f64) -> ([DVec2; 3], f64) {
        let (p, v, a) = (
            self.position_at(mid),
            self.velocity_at(mid),
            self.accel_at(mid),
        );
        let c2 = 0.5 * a;
        let c1 = v - a * mid;
        let c0 = p - v * mid + c2 * mid * mid;
        ([c0, c1, c2], self.jerk() * half * half * half / 6.0)
    }
}

/// Headings in `(-π, π]`.
pub fn wrap_angle(a: f64) -> f64 {
    let r = (a + PI).rem_euclid(2.0 * PI) - PI;
    if r == -PI {
        PI
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arc(w: f64) -> Arc {
        Arc {
            start: DVec2::new(1.0, 2.0),
            heading: 0.3,
            speed: 0.7,
            angular_speed: w,
            duration: 2.0,
        }
    }

    #[test]
    fn an_arcs_positions_lie_on_its_circle_and_its_length_is_speed_times_time() {
        let a = arc(1.3);
        let r = a.speed / a.angular_speed;
        let centre = a.start + r * unit(a.heading).perp();
        let mut length = 0.0;
        let mut last = a.start;
        for k in 1..=20_000 {
            let p = a.position_at(2.0 * k as f64 / 20_000.0);
            assert!((p.distance(centre) - r).abs() < 1e-12);
            length += p.distance(last);
            last = p;
        }
        assert!((length - 1.4).abs() < 1e-8, "{length}");
    }

    #[test]
    fn a_straight_arc_is_a_segment_and_a_turn_in_place_does_not_move() {
        let a = arc(0.0);
        assert!(a.position_at(2.0).distance(a.start + 1.4 * unit(0.3)) < 1e-15);
        let mut turn = arc(2.0);
        turn.speed = 0.0;
        assert_eq!(turn.position_at(1.5), turn.start);
        assert!((turn.heading_at(1.5) - 3.3).abs() < 1e-15);
    }

    #[test]
    fn the_largest_extent_along_a_direction_matches_dense_sampling() {
        for w in [-3.0, -0.4, 1e-9, 0.8, 2.5, 7.0] {
            let a = arc(w);
            for k in 0..16 {
                let n = unit(k as f64 * PI / 8.0 + 0.1);
                let sampled = (0..=100_000)
                    .map(|i| n.dot(a.position_at(2.0 * i as f64 / 100_000.0)))
                    .fold(f64::NEG_INFINITY, f64::max);
                let exact = a.max_along(n);
                assert!(
                    exact >= sampled - 1e-12 && exact - sampled < 1e-9,
                    "{w} {k}"
                );
            }
        }
    }

    #[test]
    fn the_taylor_quadratic_is_within_its_bound() {
        let a = arc(2.0);
        let (c, bound) = a.taylor(1.0, 0.25);
        for i in 0..=100 {
            let t = 0.75 + 0.5 * i as f64 / 100.0;
            let q = c[0] + c[1] * t + c[2] * t * t;
            assert!(q.distance(a.position_at(t)) <= bound + 1e-15);
        }
    }

    #[test]
    fn angles_wrap_into_the_half_open_circle() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
        assert!((wrap_angle(7.0) - (7.0 - 2.0 * PI)).abs() < 1e-12);
    }
}
