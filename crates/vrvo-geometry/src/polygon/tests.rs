//! Tests of [`ConvexPolygon`]: construction, clipping, containment, distances, rays and arc length.

use super::*;

fn unit_square() -> ConvexPolygon {
    ConvexPolygon::from_aabb(&Aabb::new(DVec2::ZERO, DVec2::ONE).unwrap())
}

#[test]
fn new_accepts_ccw_convex_and_rejects_others() {
    let sq = [DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y];
    assert!(ConvexPolygon::new(&sq).is_ok());
    let cw: Vec<_> = sq.iter().rev().copied().collect();
    assert!(matches!(
        ConvexPolygon::new(&cw),
        Err(GeometryError::NotConvex { .. })
    ));
    let dart = [
        DVec2::ZERO,
        DVec2::new(2.0, 0.0),
        DVec2::new(1.0, 0.2),
        DVec2::new(1.0, 2.0),
    ];
    assert!(matches!(
        ConvexPolygon::new(&dart),
        Err(GeometryError::NotConvex { .. })
    ));
    assert!(matches!(
        ConvexPolygon::new(&[DVec2::ZERO, DVec2::X, DVec2::X]),
        Err(GeometryError::TooFewVertices { count: 2 })
    ));
    assert!(ConvexPolygon::new(&[DVec2::ZERO, DVec2::X, DVec2::new(2.0, 0.0)]).is_err());
    assert!(ConvexPolygon::new(&[DVec2::ZERO, DVec2::X, DVec2::new(f64::NAN, 1.0)]).is_err());
}

#[test]
fn star_pentagram_is_rejected_as_not_convex() {
    let star: Vec<DVec2> = (0..5)
        .map(|k| DVec2::from_angle(k as f64 * 2.0 * std::f64::consts::TAU / 5.0))
        .collect();
    assert!(matches!(
        ConvexPolygon::new(&star),
        Err(GeometryError::NotConvex { .. })
    ));
}

#[test]
fn area_perimeter_of_unit_square() {
    let sq = unit_square();
    assert!((sq.area() - 1.0).abs() < 1e-15);
    assert!((sq.perimeter() - 4.0).abs() < 1e-15);
    assert!(!sq.is_degenerate());
}

#[test]
fn clip_by_diagonal_gives_triangle() {
    let h = HalfPlane::new(DVec2::ONE, 1.0).unwrap();
    let t = unit_square().clipped(&h);
    assert_eq!(t.len(), 3);
    assert!((t.area() - 0.5).abs() < 1e-12);
}

#[test]
fn clip_through_vertex_adds_no_duplicate() {
    // The line x + y = 0 touches the square only at the origin.
    let h = HalfPlane::new(-DVec2::ONE, 0.0).unwrap();
    let p = unit_square().clipped(&h);
    assert_eq!(p, unit_square());
    let h = HalfPlane::new(DVec2::ONE, 0.0).unwrap();
    let p = unit_square().clipped(&h);
    assert_eq!(p.vertices(), &[DVec2::ZERO]);
    assert!(p.is_degenerate());
}

#[test]
fn clip_by_disjoint_plane_empties_and_by_containing_plane_keeps() {
    let out = HalfPlane::new(DVec2::X, -1.0).unwrap();
    assert!(unit_square().clipped(&out).is_empty());
    let all = HalfPlane::new(DVec2::X, 5.0).unwrap();
    assert_eq!(unit_square().clipped(&all), unit_square());
    assert!(ConvexPolygon::empty().clipped(&all).is_empty());
}

#[test]
fn squeezed_cell_is_a_segment_that_contains_only_itself() {
    // Two opposite half-planes leave the segment x = 0.5 of the square.
    let mut p = unit_square();
    p.clip(&HalfPlane::new(DVec2::X, 0.5).unwrap());
    p.clip(&HalfPlane::new(-DVec2::X, -0.5).unwrap());
    assert!(p.is_degenerate());
    assert!(p.contains(DVec2::new(0.5, 0.3), 1e-9));
    assert!(!p.contains(DVec2::new(0.6, 0.3), 1e-9));
    assert!(!p.contains(DVec2::new(5.0, 5.0), 1e-9));
    assert_eq!(
        p.closest_point(DVec2::new(2.0, 0.5)),
        Some(DVec2::new(0.5, 0.5))
    );
    assert_eq!(p.ray_exit(DVec2::new(0.5, 0.5), DVec2::Y), None);
}

#[test]
fn contains_with_tolerance_on_edges_and_vertices() {
    let sq = unit_square();
    assert!(sq.contains(DVec2::new(0.5, 0.5), 0.0));
    assert!(sq.contains(DVec2::new(1.0, 0.5), 0.0));
    assert!(sq.contains(DVec2::ONE, 0.0));
    assert!(!sq.contains(DVec2::new(1.0 + 1e-6, 0.5), 1e-9));
    assert!(sq.contains(DVec2::new(1.0 + 1e-10, 0.5), 1e-9));
    assert!(!sq.contains(DVec2::new(f64::NAN, 0.5), 1.0));
    assert!(!ConvexPolygon::empty().contains(DVec2::ZERO, 1.0));
}

#[test]
fn closest_point_inside_is_itself_outside_is_on_boundary() {
    let sq = unit_square();
    assert_eq!(
        sq.closest_point(DVec2::splat(0.25)),
        Some(DVec2::splat(0.25))
    );
    assert_eq!(
        sq.closest_point(DVec2::new(2.0, 0.5)),
        Some(DVec2::new(1.0, 0.5))
    );
    assert_eq!(sq.closest_point(DVec2::new(-1.0, -1.0)), Some(DVec2::ZERO));
    assert_eq!(ConvexPolygon::empty().closest_point(DVec2::ZERO), None);
    assert!((sq.signed_distance(DVec2::splat(0.25)) + 0.25).abs() < 1e-15);
    assert!((sq.signed_distance(DVec2::new(3.0, 0.5)) - 2.0).abs() < 1e-15);
}

#[test]
fn ray_exit_from_interior_and_from_boundary() {
    let sq = unit_square();
    let hit = sq
        .ray_exit(DVec2::splat(0.5), DVec2::new(1.0, 0.0))
        .unwrap();
    assert_eq!(hit.point, DVec2::new(1.0, 0.5));
    assert_eq!(hit.edge, 1);
    assert!((hit.edge_t - 0.5).abs() < 1e-15);
    assert!((hit.t - 0.5).abs() < 1e-15);
    // From a point on the right edge, moving outwards: exits at once.
    let hit = sq.ray_exit(DVec2::new(1.0, 0.5), DVec2::X).unwrap();
    assert_eq!(hit.t, 0.0);
    // Through a corner.
    let hit = sq.ray_exit(DVec2::splat(0.5), DVec2::ONE).unwrap();
    assert!(hit.point.distance(DVec2::ONE) < 1e-15);
    assert_eq!(sq.ray_exit(DVec2::splat(0.5), DVec2::ZERO), None);
}

#[test]
fn boundary_arc_length_walks_counter_clockwise() {
    let sq = unit_square();
    assert_eq!(sq.boundary_point(0.0), Some(DVec2::ZERO));
    assert_eq!(sq.boundary_point(1.5), Some(DVec2::new(1.0, 0.5)));
    assert_eq!(sq.boundary_point(4.25), Some(DVec2::new(0.25, 0.0)));
    let arcs: Vec<f64> = sq.edges().map(|e| e.arc_start).collect();
    assert_eq!(arcs, vec![0.0, 1.0, 2.0, 3.0]);
    assert_eq!(ConvexPolygon::empty().boundary_point(1.0), None);
    assert_eq!(sq.edges().next().unwrap().outward_normal(), -DVec2::Y);
}

#[test]
fn closest_on_segment_clamps_to_end_points() {
    assert_eq!(
        closest_on_segment(DVec2::new(-1.0, 1.0), DVec2::ZERO, DVec2::X),
        DVec2::ZERO
    );
    assert_eq!(
        closest_on_segment(DVec2::new(0.5, 1.0), DVec2::ZERO, DVec2::X),
        DVec2::new(0.5, 0.0)
    );
    assert_eq!(closest_on_segment(DVec2::ONE, DVec2::X, DVec2::X), DVec2::X);
}
