//! Obstacles grown by the agent's radius, and the segment test the visibility graph is made of.

use glam::DVec2;
use vrvo_geometry::{ConvexPolygon, EPSILON};

/// Pieces of a quarter turn: the arc of the disc sum at a vertex is replaced by tangent lines every
/// `π / ARC_PIECES_PER_HALF_TURN`, so the polygon contains the exact sum and sticks out of it by at
/// most `R (1 / cos(π / 8) - 1)`, about 8 % of `R`.
const ARC_PIECES_PER_HALF_TURN: f64 = 4.0;

/// A convex polygon in the form the segment test wants: counter-clockwise vertices, unit outward
/// normals and offsets (`n_k · x <= c_k` inside), and a bounding box.
#[derive(Debug, Clone)]
pub(crate) struct Hull {
    pub(crate) vertices: Vec<DVec2>,
    normals: Vec<DVec2>,
    offsets: Vec<f64>,
    min: DVec2,
    max: DVec2,
}

impl Hull {
    /// The hull of counter-clockwise, convex `vertices` (at least three, distinct neighbours).
    pub(crate) fn new(vertices: Vec<DVec2>) -> Self {
        let n = vertices.len();
        let mut normals = Vec::with_capacity(n);
        let mut offsets = Vec::with_capacity(n);
        for k in 0..n {
            let (p, q) = (vertices[k], vertices[(k + 1) % n]);
            let d = q - p;
            let normal = DVec2::new(d.y, -d.x).normalize_or_zero();
            normals.push(normal);
            offsets.push(normal.dot(p));
        }
        let min = vertices.iter().copied().fold(DVec2::INFINITY, DVec2::min);
        let max = vertices
            .iter()
            .copied()
            .fold(DVec2::NEG_INFINITY, DVec2::max);
        Self {
            vertices,
            normals,
            offsets,
            min,
            max,
        }
    }

    /// `polygon` grown by `distance` (m): the offset edges joined, at each vertex, by tangents to
    /// the circle of radius `distance` (a polygon around the exact disc sum).
    pub(crate) fn inflated(polygon: &ConvexPolygon, distance: f64) -> Self {
        let v = polygon.vertices();
        let n = v.len();
        let normal = |k: usize| {
            let d = v[(k + 1) % n] - v[k];
            DVec2::new(d.y, -d.x).normalize_or_zero()
        };
        let mut out = Vec::with_capacity(4 * n);
        for (k, &corner) in v.iter().enumerate() {
            let before = normal((k + n - 1) % n);
            let after = normal(k);
            // The exterior angle at vertex k, in [0, π) for a convex polygon.
            let turn = before.perp_dot(after).atan2(before.dot(after)).max(0.0);
            let pieces = (turn * ARC_PIECES_PER_HALF_TURN / std::f64::consts::PI)
                .ceil()
                .max(1.0);
            let piece = turn / pieces;
            let reach = distance / (0.5 * piece).cos();
            let start = before.to_angle();
            for j in 0..pieces as usize {
                let a = start + (j as f64 + 0.5) * piece;
                out.push(corner + reach * DVec2::from_angle(a));
            }
        }
        Self::new(out)
    }

    /// Whether `p` is inside, farther than [`EPSILON`] from the boundary.
    pub(crate) fn contains(&self, p: DVec2) -> bool {
        self.normals
            .iter()
            .zip(&self.offsets)
            .all(|(n, c)| n.dot(p) < c - EPSILON)
    }

    /// Whether the segment `[a, b]` passes through the inside (deeper than [`EPSILON`]); a segment
    /// along an edge or through a vertex does not. Cyrus–Beck clipping.
    pub(crate) fn cut_by(&self, a: DVec2, b: DVec2) -> bool {
        if a.max(b).cmplt(self.min).any() || a.min(b).cmpgt(self.max).any() {
            return false;
        }
        let d = b - a;
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        for (n, c) in self.normals.iter().zip(&self.offsets) {
            // Inside this edge's line where n·(a + t d) < c - EPSILON.
            let slack = c - EPSILON - n.dot(a);
            let rate = n.dot(d);
            if rate == 0.0 {
                if slack <= 0.0 {
                    return false;
                }
            } else if rate > 0.0 {
                t1 = t1.min(slack / rate);
            } else {
                t0 = t0.max(slack / rate);
            }
            if t0 >= t1 {
                return false;
            }
        }
        t0 < t1
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn unit_square() -> ConvexPolygon {
        ConvexPolygon::new(&[DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y]).unwrap()
    }

    #[test]
    fn inflated_square_contains_the_disc_sum_and_little_more() {
        let r = 0.5;
        let h = Hull::inflated(&unit_square(), r);
        let square = unit_square();
        // Points just outside the exact sum are outside or within the 8 % bulge; points just
        // inside it are inside.
        for k in 0..720 {
            let dir = DVec2::from_angle(k as f64 * std::f64::consts::TAU / 720.0);
            let centre = DVec2::splat(0.5);
            // March out from the centre to the exact sum's boundary (distance r from the square).
            let mut t = 0.0;
            while square.signed_distance(centre + t * dir) < r {
                t += 1e-4;
            }
            let edge = centre + t * dir;
            assert!(h.contains(edge - 1e-3 * dir), "inside at {k}");
            assert!(!h.contains(edge + (0.09 * r) * dir), "outside at {k}");
        }
    }

    #[test]
    fn segment_through_the_inside_is_cut_and_one_along_an_edge_is_not() {
        let h = Hull::new(unit_square().vertices().to_vec());
        assert!(h.cut_by(DVec2::new(-1.0, 0.5), DVec2::new(2.0, 0.5)));
        assert!(h.cut_by(DVec2::splat(0.5), DVec2::splat(0.6)));
        assert!(!h.cut_by(DVec2::new(-1.0, 0.0), DVec2::new(2.0, 0.0)));
        assert!(!h.cut_by(DVec2::ZERO, DVec2::ONE * -1.0));
        assert!(!h.cut_by(DVec2::new(-1.0, 1.0), DVec2::new(1.0, -1.0)));
        assert!(!h.cut_by(DVec2::new(2.0, 2.0), DVec2::new(3.0, 0.5)));
        // The diagonal of the square goes through it; a vertex-to-vertex edge does not.
        assert!(h.cut_by(DVec2::ZERO, DVec2::ONE));
        assert!(!h.cut_by(DVec2::X, DVec2::ONE));
    }
}
