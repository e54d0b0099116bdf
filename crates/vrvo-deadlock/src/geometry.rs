//! Exact geometric checks of swap paths: segments in the union of two convex cells, clearances
//! of segments, capsules and step motions.

use glam::DVec2;
use vrvo_dynamics::StepMotion;
use vrvo_geometry::{
    closest_on_segment, closest_points_segments, Aabb, Cell, MovingDisc, StaticObstacle,
};

use crate::EPSILON;

/// A segment swept by a disc: a body at rest (`a == b`), a braking path, or a leg of a swap (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// One end (m).
    pub a: DVec2,
    /// The other end (m).
    pub b: DVec2,
    /// Radius of the disc (m).
    pub radius: f64,
}

impl Capsule {
    /// A disc at rest.
    pub fn point(p: DVec2, radius: f64) -> Self {
        Self { a: p, b: p, radius }
    }

    /// The path of a disc that brakes now at its largest deceleration: from its centre to its
    /// [stopping point](MovingDisc::stopping_point).
    pub fn braking(disc: &MovingDisc) -> Self {
        Self {
            a: disc.center,
            b: disc.stopping_point(),
            radius: disc.radius,
        }
    }

    /// Distance between the two segments' centre lines (m).
    pub fn axis_distance(&self, other: &Capsule) -> f64 {
        segment_distance(self.a, self.b, other.a, other.b)
    }

    /// Whether the two capsules are clear of each other: axis distance at least the sum of the
    /// radii, up to [`EPSILON`].
    pub fn clear_of(&self, other: &Capsule) -> bool {
        self.axis_distance(other) >= self.radius + other.radius - EPSILON
    }
}

/// Distance between segments `[a0, a1]` and `[b0, b1]` (m).
pub fn segment_distance(a0: DVec2, a1: DVec2, b0: DVec2, b1: DVec2) -> f64 {
    let (p, q) = closest_points_segments(a0, a1, b0, b1);
    p.distance(q)
}

/// Distance from `p` to the segment `[a, b]` (m).
pub fn point_segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    closest_on_segment(p, a, b).distance(p)
}

/// The parameters `t` in `[0, 1]` for which `a + t (b - a)` satisfies every half-plane of `cell`
/// up to `tolerance` metres: an interval, or `None`. Exact (one linear inequality per plane).
fn cell_interval(cell: &Cell, a: DVec2, b: DVec2, tolerance: f64) -> Option<(f64, f64)> {
    if cell.polygon.is_empty() {
        return None;
    }
    let d = b - a;
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for c in &cell.constraints {
        let f0 = c.plane.signed_distance(a) - tolerance;
        let f1 = c.plane.normal().dot(d);
        if f1.abs() <= f64::EPSILON * (1.0 + f0.abs()) {
            if f0 > 0.0 {
                return None;
            }
        } else if f1 > 0.0 {
            hi = hi.min(-f0 / f1);
        } else {
            lo = lo.max(-f0 / f1);
        }
        if lo > hi {
            return None;
        }
    }
    Some((lo, hi))
}

/// Whether the whole segment `[a, b]` lies in the union of the convex `cells`, up to `tolerance`
/// metres outside each. Exact: each cell keeps one parameter interval, and the intervals must
/// cover `[0, 1]`.
pub fn segment_in_union(cells: &[Cell], a: DVec2, b: DVec2, tolerance: f64) -> bool {
    let mut intervals: Vec<(f64, f64)> = cells
        .iter()
        .filter_map(|c| cell_interval(c, a, b, tolerance))
        .collect();
    intervals.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut covered = 0.0_f64;
    for (lo, hi) in intervals {
        if lo > covered + 1e-12 {
            return false;
        }
        covered = covered.max(hi);
    }
    covered >= 1.0 - 1e-12
}

/// Whether a step motion stays in the union of the convex `cells`, up to `tolerance` metres.
///
/// Exact for straight motions (every motion a swap commands is straight: a leg at constant
/// velocity, or accelerating and braking along the leg): 33 positions over the step must lie on
/// the segment from the first to the last, and that segment must be in the union. A motion that
/// is not straight is reported as not contained.
pub fn motion_in_union(cells: &[Cell], motion: &StepMotion, tolerance: f64) -> bool {
    let start = motion.position_at(0.0);
    let end = motion.position_at(motion.duration());
    let d = end - start;
    let len2 = d.length_squared();
    let straight = motion.sample_positions(32).all(|p| {
        if len2 == 0.0 {
            return p.distance(start) <= EPSILON;
        }
        let t = (p - start).dot(d) / len2;
        let off = (p - start).perp_dot(d).abs() / len2.sqrt();
        off <= EPSILON && (-1e-9..=1.0 + 1e-9).contains(&t)
    });
    straight && segment_in_union(cells, start, end, tolerance)
}

/// Whether the segment `[a, b]` keeps a disc of `radius` clear of the static obstacle.
pub fn segment_clear_of_static(o: &StaticObstacle, a: DVec2, b: DVec2, radius: f64) -> bool {
    match o.closest_to_segment(a, b) {
        Some((p, q)) => p.distance(q) >= radius - EPSILON,
        None => false,
    }
}

/// Whether a disc of `radius` at both ends of `[a, b]` (so along it) is inside the walls.
pub fn segment_inside_walls(walls: &Aabb, a: DVec2, b: DVec2, radius: f64) -> bool {
    walls
        .shrunk(radius - EPSILON)
        .is_some_and(|w| w.contains(a) && w.contains(b))
}

/// The least distance (m) from a step motion to the segment `[a, b]`, from below: 17 positions
/// over the step, minus half the largest distance the motion covers between two of them (its
/// speed is largest at an end of the step, since speed is convex in time along these motions).
pub fn motion_segment_distance_lower(motion: &StepMotion, a: DVec2, b: DVec2) -> f64 {
    let d = motion.duration();
    let top = motion
        .velocity_at(0.0)
        .length()
        .max(motion.velocity_at(d).length());
    let slack = 0.5 * top * d / 16.0;
    motion
        .sample_positions(16)
        .map(|p| point_segment_distance(p, a, b))
        .fold(f64::INFINITY, f64::min)
        - slack
}

#[cfg(test)]
mod tests {
    use super::*;
    use vrvo_geometry::{bvc, Bounds, Disc};

    fn square_cell(center: DVec2, half: f64) -> Cell {
        bvc(
            &Disc::new(center, 0.1),
            &[],
            &[],
            &Bounds::Local { half_extent: half },
        )
        .unwrap()
    }

    #[test]
    fn segment_crossing_from_one_cell_into_the_other_is_in_the_union() {
        let cells = [
            square_cell(DVec2::ZERO, 1.0),
            square_cell(DVec2::new(1.5, 0.0), 1.0),
        ];
        assert!(segment_in_union(
            &cells,
            DVec2::new(-0.5, 0.0),
            DVec2::new(2.0, 0.5),
            0.0
        ));
    }

    #[test]
    fn segment_through_a_gap_between_two_cells_is_not_in_the_union() {
        let cells = [
            square_cell(DVec2::ZERO, 1.0),
            square_cell(DVec2::new(2.5, 0.0), 1.0),
        ];
        // The cells are [-1, 1] and [1.5, 3.5] along x: the gap (1, 1.5) is outside both.
        assert!(!segment_in_union(
            &cells,
            DVec2::new(0.0, 0.0),
            DVec2::new(3.0, 0.0),
            0.0
        ));
        assert!(segment_in_union(
            &cells,
            DVec2::new(1.6, 0.0),
            DVec2::new(3.0, 0.0),
            0.0
        ));
    }

    #[test]
    fn segment_leaving_both_cells_at_a_corner_is_not_in_the_union() {
        let cells = [
            square_cell(DVec2::ZERO, 1.0),
            square_cell(DVec2::new(1.5, 0.0), 1.0),
        ];
        // Ends in both squares, but cuts outside near (0.95, 1.05).
        assert!(!segment_in_union(
            &cells,
            DVec2::new(0.5, 0.95),
            DVec2::new(1.5, 1.1),
            0.0
        ));
    }

    #[test]
    fn curved_motion_is_never_reported_as_contained() {
        let cells = [square_cell(DVec2::ZERO, 5.0)];
        let curved = StepMotion::ConstantAcceleration {
            start: DVec2::ZERO,
            velocity: DVec2::X,
            accel: DVec2::Y,
            duration: 0.1,
        };
        assert!(!motion_in_union(&cells, &curved, 0.0));
        let straight = StepMotion::ConstantAcceleration {
            start: DVec2::ZERO,
            velocity: DVec2::X,
            accel: -DVec2::X,
            duration: 0.1,
        };
        assert!(motion_in_union(&cells, &straight, 0.0));
    }

    #[test]
    fn motion_distance_bound_is_below_the_exact_distance() {
        let m = StepMotion::ConstantAcceleration {
            start: DVec2::ZERO,
            velocity: DVec2::new(2.0, 0.0),
            accel: DVec2::new(0.0, 3.0),
            duration: 0.1,
        };
        let (a, b) = (DVec2::new(0.1, 0.3), DVec2::new(0.1, 1.0));
        let exact = (0..=10_000)
            .map(|k| point_segment_distance(m.position_at(0.1 * k as f64 / 1e4), a, b))
            .fold(f64::INFINITY, f64::min);
        let lower = motion_segment_distance_lower(&m, a, b);
        assert!(lower <= exact + 1e-12, "{lower} > {exact}");
        assert!(exact - lower < 0.02);
    }
}
