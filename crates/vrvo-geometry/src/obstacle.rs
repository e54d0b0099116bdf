//! Static convex polygon obstacles, stored as `parry2d-f64` shapes.
//!
//! This module is the one place where this crate talks to parry: parry's 2-D `f64` build uses
//! `glam::DVec2` as its vector type, so positions pass through unchanged (the workspace pins glam to
//! the version parry uses).

use std::sync::Arc;

use glam::DVec2;
use parry2d_f64::math::Pose;
use parry2d_f64::query::{self, ClosestPoints, PointQuery};
use parry2d_f64::shape::{self, Segment};

use crate::{ConvexPolygon, GeometryError, MAX_COORDINATE};

/// A static convex polygon obstacle (m).
///
/// Cloning is cheap (a shared reference), so a planner can keep a reused list of the obstacles in
/// range without copying their geometry.
#[derive(Debug, Clone)]
pub struct StaticObstacle {
    inner: Arc<Inner>,
}

#[derive(Debug)]
struct Inner {
    polygon: ConvexPolygon,
    shape: shape::ConvexPolygon,
}

impl StaticObstacle {
    /// An obstacle from the vertices of a convex polygon, in either orientation (it is stored
    /// counter-clockwise). Errors: non-finite coordinates, fewer than three distinct vertices, zero
    /// area, a non-convex or self-intersecting outline. Non-convex obstacles must be split into
    /// convex parts by the caller.
    pub fn new(vertices: &[DVec2]) -> Result<Self, GeometryError> {
        for (i, v) in vertices.iter().enumerate() {
            let value = v.abs().max_element();
            if value.is_finite() && value > MAX_COORDINATE {
                return Err(GeometryError::TooLarge {
                    what: format!("obstacle vertex {i}"),
                    value,
                });
            }
        }
        let twice_area: f64 = (0..vertices.len())
            .map(|i| vertices[i].perp_dot(vertices[(i + 1) % vertices.len()]))
            .sum();
        let polygon = if twice_area < 0.0 {
            let ccw: Vec<DVec2> = vertices.iter().rev().copied().collect();
            ConvexPolygon::new(&ccw)?
        } else {
            ConvexPolygon::new(vertices)?
        };
        let shape =
            shape::ConvexPolygon::from_convex_polyline_unmodified(polygon.vertices().to_vec())
                .ok_or(GeometryError::TooFewVertices {
                    count: polygon.len(),
                })?;
        Ok(Self {
            inner: Arc::new(Inner { polygon, shape }),
        })
    }

    /// The outline, counter-clockwise (m).
    pub fn polygon(&self) -> &ConvexPolygon {
        &self.inner.polygon
    }

    /// The point of the obstacle (boundary or interior) closest to `p`, and whether `p` is inside.
    pub fn closest_point(&self, p: DVec2) -> (DVec2, bool) {
        let proj = self.inner.shape.project_local_point(p, true);
        (proj.point, proj.is_inside)
    }

    /// Distance from `p` to the obstacle (m); zero inside.
    pub fn distance_to_point(&self, p: DVec2) -> f64 {
        self.inner.shape.distance_to_local_point(p, true)
    }

    /// The closest points of the segment `[a, b]` and the obstacle, or `None` when they touch or
    /// intersect. End points beyond [`MAX_COORDINATE`] are not given to parry (whose GJK asserts
    /// that its bounds are finite): the answer is computed edge by edge, without a panic but also
    /// without meaning for points whose squared coordinates overflow.
    pub fn closest_to_segment(&self, a: DVec2, b: DVec2) -> Option<(DVec2, DVec2)> {
        if a.abs().max(b.abs()).max_element() > MAX_COORDINATE {
            return self.closest_to_segment_by_edges(a, b);
        }
        if a.distance_squared(b) == 0.0 {
            let (c, inside) = self.closest_point(a);
            return (!inside && c != a).then_some((a, c));
        }
        let seg = Segment::new(a, b);
        match query::closest_points(
            &Pose::IDENTITY,
            &seg,
            &Pose::IDENTITY,
            &self.inner.shape,
            f64::MAX,
        ) {
            Ok(ClosestPoints::WithinMargin(p1, p2)) if p1 != p2 => Some((p1, p2)),
            _ => None,
        }
    }
}

impl StaticObstacle {
    /// [`StaticObstacle::closest_to_segment`] without parry: the nearest pair of points over the
    /// obstacle's edges, `None` if the segment crosses an edge or lies inside.
    fn closest_to_segment_by_edges(&self, a: DVec2, b: DVec2) -> Option<(DVec2, DVec2)> {
        if self.closest_point(a).1 || self.closest_point(b).1 {
            return None;
        }
        let v = self.polygon().vertices();
        let mut best: Option<(f64, DVec2, DVec2)> = None;
        for (k, &p) in v.iter().enumerate() {
            let q = v[(k + 1) % v.len()];
            let (on_segment, on_edge) = crate::closest_points_segments(a, b, p, q);
            let d = on_segment.distance_squared(on_edge);
            if d == 0.0 {
                return None;
            }
            if best.is_none_or(|(bd, _, _)| d < bd) {
                best = Some((d, on_segment, on_edge));
            }
        }
        best.map(|(_, s, o)| (s, o))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> StaticObstacle {
        StaticObstacle::new(&[DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y]).unwrap()
    }

    #[test]
    fn clockwise_outline_is_stored_counter_clockwise() {
        let o = StaticObstacle::new(&[DVec2::ZERO, DVec2::Y, DVec2::ONE, DVec2::X]).unwrap();
        assert!(o.polygon().area() > 0.99);
        assert_eq!(o.polygon().len(), 4);
    }

    #[test]
    fn non_convex_or_tiny_outline_is_rejected() {
        let l_shape = [
            DVec2::ZERO,
            DVec2::new(2.0, 0.0),
            DVec2::new(2.0, 1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(1.0, 2.0),
            DVec2::new(0.0, 2.0),
        ];
        assert!(matches!(
            StaticObstacle::new(&l_shape),
            Err(GeometryError::NotConvex { .. })
        ));
        assert!(StaticObstacle::new(&[DVec2::ZERO, DVec2::X]).is_err());
        assert!(StaticObstacle::new(&[]).is_err());
    }

    #[test]
    fn closest_point_outside_and_inside() {
        let o = square();
        let (c, inside) = o.closest_point(DVec2::new(2.0, 0.5));
        assert!(!inside);
        assert!(c.distance(DVec2::new(1.0, 0.5)) < 1e-12);
        assert!((o.distance_to_point(DVec2::new(2.0, 0.5)) - 1.0).abs() < 1e-12);
        let (_, inside) = o.closest_point(DVec2::splat(0.5));
        assert!(inside);
    }

    #[test]
    fn segment_closest_points_and_crossing_segment() {
        let o = square();
        let (s, c) = o
            .closest_to_segment(DVec2::new(2.0, -1.0), DVec2::new(2.0, 3.0))
            .unwrap();
        assert!((s.x - 2.0).abs() < 1e-9 && (c.x - 1.0).abs() < 1e-9);
        assert!((s.y - c.y).abs() < 1e-9);
        assert!(o
            .closest_to_segment(DVec2::new(-1.0, 0.5), DVec2::new(2.0, 0.5))
            .is_none());
        let (s, c) = o
            .closest_to_segment(DVec2::new(3.0, 0.5), DVec2::new(3.0, 0.5))
            .unwrap();
        assert_eq!(s, DVec2::new(3.0, 0.5));
        assert!(c.distance(DVec2::new(1.0, 0.5)) < 1e-12);
    }
}
