//! Closest points between segments.

use glam::DVec2;

/// The closest points of the segments `[p1, q1]` and `[p2, q2]` (either may be a point).
///
/// Returns `(c1, c2)` with `c1` on the first segment and `c2` on the second; they are equal when the
/// segments cross. After Ericson, *Real-Time Collision Detection*, 5.1.9.
pub fn closest_points_segments(p1: DVec2, q1: DVec2, p2: DVec2, q2: DVec2) -> (DVec2, DVec2) {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.length_squared();
    let e = d2.length_squared();
    let f = d2.dot(r);
    if a == 0.0 && e == 0.0 {
        return (p1, p2);
    }
    let (s, t);
    if a == 0.0 {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e == 0.0 {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let s0 = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            } else {
                t = t0;
                s = s0;
            }
        }
    }
    (p1 + s * d1, p2 + t * d2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_segments_meet_at_the_crossing() {
        let (a, b) = closest_points_segments(
            DVec2::new(-1.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(0.0, -1.0),
            DVec2::new(0.0, 1.0),
        );
        assert!(a.distance(DVec2::ZERO) < 1e-15 && b.distance(DVec2::ZERO) < 1e-15);
    }

    #[test]
    fn parallel_segments_are_one_offset_apart() {
        let (a, b) = closest_points_segments(
            DVec2::ZERO,
            DVec2::X,
            DVec2::new(0.5, 1.0),
            DVec2::new(3.0, 1.0),
        );
        assert!((a.distance(b) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn point_and_segment_and_two_points() {
        let (a, b) = closest_points_segments(
            DVec2::new(0.5, 2.0),
            DVec2::new(0.5, 2.0),
            DVec2::ZERO,
            DVec2::X,
        );
        assert_eq!((a, b), (DVec2::new(0.5, 2.0), DVec2::new(0.5, 0.0)));
        let (a, b) = closest_points_segments(
            DVec2::ZERO,
            DVec2::X,
            DVec2::new(3.0, 1.0),
            DVec2::new(3.0, 1.0),
        );
        assert_eq!((a, b), (DVec2::X, DVec2::new(3.0, 1.0)));
        let (a, b) = closest_points_segments(DVec2::ZERO, DVec2::ZERO, DVec2::ONE, DVec2::ONE);
        assert_eq!((a, b), (DVec2::ZERO, DVec2::ONE));
    }

    #[test]
    fn end_point_to_end_point_when_segments_diverge() {
        let (a, b) = closest_points_segments(
            DVec2::ZERO,
            DVec2::new(-1.0, -1.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(2.0, -1.0),
        );
        assert_eq!((a, b), (DVec2::ZERO, DVec2::X));
    }
}
