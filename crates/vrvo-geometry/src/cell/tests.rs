//! Tests of the cell constructions: [`bvc`], [`babvc`] and [`braking_cell`], and the rebuild in place.

use super::*;
use crate::{Aabb, Bounds, EmptyCellReason, StaticObstacle};

const R: f64 = 0.25;
const LOCAL: Bounds = Bounds::Local { half_extent: 5.0 };

fn disc(x: f64, y: f64) -> Disc {
    Disc::new(DVec2::new(x, y), R)
}

fn still(x: f64, y: f64) -> MovingDisc {
    MovingDisc {
        center: DVec2::new(x, y),
        velocity: DVec2::ZERO,
        radius: R,
        max_accel: 1.0,
    }
}

#[test]
fn a_cell_rebuilt_in_place_equals_a_new_one() {
    // One buffer through a big cell, a small one, a failed build and a braking cell.
    let mut out = Cell::default();
    let ring: Vec<Disc> = (0..12)
        .map(|k| {
            let u = DVec2::from_angle(k as f64 * 0.5);
            Disc::new(u * (1.0 + 0.1 * k as f64), R)
        })
        .collect();
    bvc_into(&disc(0.0, 0.0), &[], &[], &LOCAL, &mut out).unwrap();
    assert_eq!(out, bvc(&disc(0.0, 0.0), &[], &[], &LOCAL).unwrap());
    bvc_into(&disc(0.0, 0.0), &ring, &[], &LOCAL, &mut out).unwrap();
    assert_eq!(out, bvc(&disc(0.0, 0.0), &ring, &[], &LOCAL).unwrap());
    assert!(bvc_into(&disc(0.0, 0.0), &[disc(0.1, 0.0)], &[], &LOCAL, &mut out).is_err());
    let movers: Vec<MovingDisc> = ring
        .iter()
        .map(|d| MovingDisc {
            center: d.center,
            velocity: DVec2::new(0.1, 0.0),
            radius: d.radius,
            max_accel: 1.0,
        })
        .collect();
    let me = still(0.0, 0.0);
    braking_cell_into(&me, &movers, &[], &[], 0.5, &LOCAL, &mut out).unwrap();
    assert_eq!(
        out,
        braking_cell(&me, &movers, &[], &[], 0.5, &LOCAL).unwrap()
    );
    babvc_into(
        &disc(0.0, 0.0),
        &ring[..3],
        &[],
        &movers[3..5],
        &LOCAL,
        &mut out,
    )
    .unwrap();
    assert_eq!(
        out,
        babvc(&disc(0.0, 0.0), &ring[..3], &[], &movers[3..5], &LOCAL).unwrap()
    );
}

#[test]
fn no_neighbours_gives_the_bounding_box() {
    let cell = bvc(&disc(1.0, 1.0), &[], &[], &LOCAL).unwrap();
    assert!((cell.polygon.area() - 100.0).abs() < 1e-9);
    assert_eq!(cell.touching(1e-9).count(), 4);
}

#[test]
fn one_neighbour_cuts_at_half_the_gap() {
    let cell = bvc(&disc(0.0, 0.0), &[disc(2.0, 0.0)], &[], &LOCAL).unwrap();
    let right = cell
        .polygon
        .vertices()
        .iter()
        .map(|v| v.x)
        .fold(f64::MIN, f64::max);
    assert!((right - 0.75).abs() < 1e-12);
    assert!(cell
        .touching(1e-9)
        .any(|s| s == ConstraintSource::Neighbour(0)));
}

#[test]
fn neighbour_exactly_at_two_radii_puts_agent_on_boundary() {
    let cell = bvc(&disc(0.0, 0.0), &[disc(2.0 * R, 0.0)], &[], &LOCAL).unwrap();
    assert!(cell.contains(DVec2::ZERO, 0.0));
    assert!(cell.on_boundary(DVec2::ZERO, 1e-12));
    assert!(!cell.contains(DVec2::new(1e-6, 0.0), 1e-9));
}

#[test]
fn neighbours_touching_on_both_sides_leave_a_segment_only() {
    let cell = bvc(
        &disc(0.0, 0.0),
        &[disc(2.0 * R, 0.0), disc(-2.0 * R, 0.0)],
        &[],
        &LOCAL,
    )
    .unwrap();
    assert!(cell.polygon.is_degenerate());
    assert!(cell.contains(DVec2::new(0.0, 1.0), 1e-9));
    assert!(!cell.contains(DVec2::new(0.1, 1.0), 1e-9));
    assert!(!cell.contains(DVec2::new(3.0, 3.0), 1e-9));
}

#[test]
fn four_touching_neighbours_leave_a_point() {
    let nbs = [
        disc(0.5, 0.0),
        disc(-0.5, 0.0),
        disc(0.0, 0.5),
        disc(0.0, -0.5),
    ];
    let cell = bvc(&disc(0.0, 0.0), &nbs, &[], &LOCAL).unwrap();
    assert_eq!(cell.polygon.len(), 1);
    assert!(cell.contains(DVec2::ZERO, 1e-12));
    assert!(!cell.contains(DVec2::new(0.0, 1e-6), 1e-9));
    assert_eq!(cell.touching(1e-9).count(), 4);
}

#[test]
fn regression_tiny_squeezed_cell_still_contains_its_agent() {
    // Random scene seed 54 (N = 56): three neighbours leave a triangle 3e-5 m across. It is
    // degenerate for planning, yet the agent inside it is in it.
    let p = DVec2::new(-1.979268299465464, 0.3900682010846233);
    let planes = [
        (
            DVec2::new(-0.9429103330307463, 0.3330466992237679),
            6.171220688022672e-6,
        ),
        (
            DVec2::new(0.9347849866889676, 0.35521406033673114),
            1.6396339595825538e-5,
        ),
        (
            DVec2::new(-0.6048347160101222, -0.7963510320888364),
            2.7105148152628544e-6,
        ),
    ];
    let mut poly = ConvexPolygon::from_aabb(&Aabb::around(p, 5.0).unwrap());
    for (n, slack) in planes {
        poly.clip(&HalfPlane::new(n, n.dot(p) + slack).unwrap());
    }
    assert_eq!(poly.len(), 3);
    assert!(poly.is_degenerate());
    assert!(poly.contains(p, 0.0));
    assert!(!poly.contains(p + DVec2::new(1e-4, 0.0), 1e-7));
}

#[test]
fn collinear_neighbours_only_the_nearest_cuts() {
    let cell = bvc(
        &disc(0.0, 0.0),
        &[disc(1.0, 0.0), disc(2.0, 0.0), disc(3.0, 0.0)],
        &[],
        &LOCAL,
    )
    .unwrap();
    let touching: Vec<_> = cell
        .touching(1e-9)
        .filter(|s| *s != ConstraintSource::Bounds)
        .collect();
    assert_eq!(touching, vec![ConstraintSource::Neighbour(0)]);
}

#[test]
fn many_neighbours_on_a_ring_give_a_regular_polygon() {
    let n = 20;
    let nbs: Vec<Disc> = (0..n)
        .map(|k| {
            let p = 2.0 * DVec2::from_angle(k as f64 * std::f64::consts::TAU / n as f64);
            disc(p.x, p.y)
        })
        .collect();
    let cell = bvc(&disc(0.0, 0.0), &nbs, &[], &LOCAL).unwrap();
    assert_eq!(cell.polygon.len(), n);
    for v in cell.polygon.vertices() {
        // Apothem 0.75 m (half of 2 m minus R), circumradius 0.75 / cos(pi / n).
        assert!((v.length() - 0.75 / (std::f64::consts::PI / n as f64).cos()).abs() < 1e-9);
    }
}

#[test]
fn unequal_radii_split_the_free_gap_evenly() {
    let agent = Disc::new(DVec2::ZERO, 0.5);
    let small = Disc::new(DVec2::new(1.0, 0.0), 0.1);
    let cell = bvc(&agent, &[small], &[], &LOCAL).unwrap();
    let other = bvc(&small, &[agent], &[], &LOCAL).unwrap();
    let right = cell
        .polygon
        .vertices()
        .iter()
        .map(|v| v.x)
        .fold(f64::MIN, f64::max);
    let left = other
        .polygon
        .vertices()
        .iter()
        .map(|v| v.x)
        .fold(f64::MAX, f64::min);
    // Gap 0.4 m: 0.2 m each; the two cells are R_i + R_j = 0.6 m apart.
    assert!((right - 0.2).abs() < 1e-12);
    assert!((left - 0.8).abs() < 1e-12);
}

#[test]
fn agent_on_the_workspace_edge_is_in_its_cell() {
    let ws = Bounds::Workspace(Aabb::new(DVec2::ZERO, DVec2::splat(4.0)).unwrap());
    let cell = bvc(&disc(R, 2.0), &[disc(1.0, 2.0)], &[], &ws).unwrap();
    assert!(cell.contains(DVec2::new(R, 2.0), 0.0));
    assert!(cell.on_boundary(DVec2::new(R, 2.0), 1e-12));
    assert!(!cell.contains(DVec2::new(0.2, 2.0), 1e-9));
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let a = disc(0.0, 0.0);
    assert_eq!(
        bvc(&a, &[disc(0.0, 0.0)], &[], &LOCAL),
        Err(GeometryError::CoincidentAgents { neighbour: 0 })
    );
    assert!(matches!(
        bvc(&a, &[disc(3.0, 0.0), disc(0.3, 0.0)], &[], &LOCAL),
        Err(GeometryError::Overlap { neighbour: 1, .. })
    ));
    assert!(matches!(
        bvc(&disc(f64::NAN, 0.0), &[], &[], &LOCAL),
        Err(GeometryError::NonFinite { .. })
    ));
    assert!(matches!(
        bvc(&a, &[disc(f64::INFINITY, 0.0)], &[], &LOCAL),
        Err(GeometryError::NonFinite { .. })
    ));
    assert!(matches!(
        bvc(&Disc::new(DVec2::ZERO, 0.0), &[], &[], &LOCAL),
        Err(GeometryError::NonPositiveRadius { .. })
    ));
    assert!(matches!(
        bvc(&a, &[Disc::new(DVec2::X, -1.0)], &[], &LOCAL),
        Err(GeometryError::NonPositiveRadius { .. })
    ));
    let ws = Bounds::Workspace(Aabb::new(DVec2::ONE, DVec2::splat(4.0)).unwrap());
    assert!(matches!(
        bvc(&a, &[], &[], &ws),
        Err(GeometryError::OutsideBounds { .. })
    ));
}

#[test]
fn static_obstacle_cuts_through_its_closest_point_minus_radius() {
    let wall = StaticObstacle::new(&[
        DVec2::new(1.0, -1.0),
        DVec2::new(2.0, -1.0),
        DVec2::new(2.0, 1.0),
        DVec2::new(1.0, 1.0),
    ])
    .unwrap();
    let cell = bvc(&disc(0.0, 0.0), &[], std::slice::from_ref(&wall), &LOCAL).unwrap();
    assert!(cell.contains(DVec2::new(0.75, 0.0), 1e-12));
    assert!(!cell.contains(DVec2::new(0.76, 0.0), 1e-9));
    assert!(matches!(
        bvc(&disc(0.9, 0.0), &[], std::slice::from_ref(&wall), &LOCAL),
        Err(GeometryError::ObstacleOverlap { obstacle: 0, .. })
    ));
    assert!(matches!(
        bvc(&disc(1.5, 0.0), &[], &[wall], &LOCAL),
        Err(GeometryError::ObstacleOverlap { obstacle: 0, .. })
    ));
}

#[test]
fn babvc_moves_the_obstacle_plane_by_its_stopping_distance() {
    let o = MovingDisc {
        center: DVec2::new(3.0, 0.0),
        velocity: DVec2::new(-1.0, 0.0),
        radius: R,
        max_accel: 2.0,
    };
    let cell = babvc(&disc(0.0, 0.0), &[], &[], &[o], &LOCAL).unwrap();
    let right = cell
        .polygon
        .vertices()
        .iter()
        .map(|v| v.x)
        .fold(f64::MIN, f64::max);
    // Half of the 2.5 m gap, minus 1² / (2 · 2) = 0.25 m.
    assert!((right - 1.0).abs() < 1e-12);
    let plain = bvc(&disc(0.0, 0.0), &[o.disc()], &[], &LOCAL).unwrap();
    assert!(cell.polygon.area() < plain.polygon.area());
}

#[test]
fn babvc_says_which_obstacle_empties_the_cell() {
    let fast = MovingDisc {
        center: DVec2::new(1.0, 0.0),
        velocity: DVec2::new(0.0, 2.0),
        radius: R,
        max_accel: 1.0,
    };
    assert_eq!(
        babvc(&disc(0.0, 0.0), &[], &[], &[still(0.0, 3.0), fast], &LOCAL),
        Err(GeometryError::EmptyCell(
            EmptyCellReason::MovingObstacleTooClose { obstacle: 1 }
        ))
    );
}

#[test]
fn braking_cell_with_zero_velocities_is_the_bvc() {
    let agent = still(0.0, 0.0);
    let nbs = [still(1.0, 0.2), still(-0.7, 0.9), still(0.1, -1.3)];
    let a = braking_cell(&agent, &nbs, &[], &[], 0.0, &LOCAL).unwrap();
    let discs: Vec<Disc> = nbs.iter().map(MovingDisc::disc).collect();
    let b = bvc(&agent.disc(), &discs, &[], &LOCAL).unwrap();
    assert_eq!(a.polygon, b.polygon);
}

#[test]
fn braking_cell_contains_the_whole_braking_segment() {
    let agent = MovingDisc {
        center: DVec2::ZERO,
        velocity: DVec2::new(1.5, 0.0),
        radius: R,
        max_accel: 1.0,
    };
    let oncoming = MovingDisc {
        center: DVec2::new(2.5, 0.3),
        velocity: DVec2::new(-1.0, 0.0),
        radius: R,
        max_accel: 1.0,
    };
    let cell = braking_cell(&agent, &[oncoming], &[], &[], 0.0, &LOCAL).unwrap();
    assert!(cell.contains(agent.center, 1e-12));
    assert!(cell.contains(agent.stopping_point(), 1e-12));
    let plain = bvc(&agent.disc(), &[oncoming.disc()], &[], &LOCAL).unwrap();
    assert!(
        !plain.contains(agent.stopping_point(), 1e-9),
        "the plain BVC cuts the braking path"
    );
}

#[test]
fn braking_cell_reports_braking_paths_that_cross() {
    let agent = MovingDisc {
        center: DVec2::ZERO,
        velocity: DVec2::new(2.0, 0.0),
        radius: R,
        max_accel: 1.0,
    };
    let crossing = MovingDisc {
        center: DVec2::new(1.0, -1.0),
        velocity: DVec2::new(0.0, 2.0),
        radius: R,
        max_accel: 1.0,
    };
    assert_eq!(
        braking_cell(&agent, &[crossing], &[], &[], 0.0, &LOCAL),
        Err(GeometryError::EmptyCell(
            EmptyCellReason::BrakingPathsTooClose { neighbour: 0 }
        ))
    );
    assert_eq!(
        braking_cell(&agent, &[], &[], &[crossing], 2.0, &LOCAL),
        Err(GeometryError::EmptyCell(
            EmptyCellReason::BrakingPathObstacleTooClose { obstacle: 0 }
        ))
    );
    let wall = StaticObstacle::new(&[
        DVec2::new(1.5, -1.0),
        DVec2::new(3.0, -1.0),
        DVec2::new(3.0, 1.0),
        DVec2::new(1.5, 1.0),
    ])
    .unwrap();
    assert_eq!(
        braking_cell(&agent, &[], &[wall], &[], 0.0, &LOCAL),
        Err(GeometryError::EmptyCell(
            EmptyCellReason::BrakingPathHitsStaticObstacle { obstacle: 0 }
        ))
    );
}

#[test]
fn braking_cell_keeps_clear_of_where_a_moving_obstacle_can_be_before_the_agent_stops() {
    let agent = still(0.0, 0.0);
    // An obstacle 4 m away coming at 1 m/s (it may accelerate at 0.5 m/s²).
    let o = MovingDisc {
        center: DVec2::new(4.0, 0.0),
        velocity: DVec2::new(-1.0, 0.0),
        radius: R,
        max_accel: 0.5,
    };
    let right = |cell: &Cell| {
        cell.polygon
            .vertices()
            .iter()
            .map(|v| v.x)
            .fold(f64::MIN, f64::max)
    };
    // Over 2 s it gets to x = 2, give or take 0.5 · 0.5 · 2² = 1 m.
    let cell = braking_cell(&agent, &[], &[], &[o], 2.0, &LOCAL).unwrap();
    assert!((right(&cell) - (2.0 - 1.0 - 2.0 * R)).abs() < 1e-12);
    // Had it to keep going for 4 s, it could already be here: no room is left.
    assert_eq!(
        braking_cell(&agent, &[], &[], &[o], 4.0, &LOCAL),
        Err(GeometryError::EmptyCell(
            EmptyCellReason::BrakingPathObstacleTooClose { obstacle: 0 }
        ))
    );
    assert!(braking_cell(&agent, &[], &[], &[o], f64::NAN, &LOCAL).is_err());
}

#[test]
fn braking_cell_rejects_bad_acceleration() {
    let mut agent = still(0.0, 0.0);
    agent.max_accel = 0.0;
    assert!(matches!(
        braking_cell(&agent, &[], &[], &[], 0.0, &LOCAL),
        Err(GeometryError::NonPositiveAcceleration { .. })
    ));
    agent.max_accel = 1.0;
    agent.velocity = DVec2::new(f64::NAN, 0.0);
    assert!(matches!(
        braking_cell(&agent, &[], &[], &[], 0.0, &LOCAL),
        Err(GeometryError::NonFinite { .. })
    ));
}
