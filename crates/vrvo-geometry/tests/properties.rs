//! Property tests of the cells over random non-overlapping discs (1,000 cases each).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use vrvo_geometry::{
    babvc, braking_cell, bvc, closest_points_segments, Bounds, Cell, ConvexPolygon, DVec2, Disc,
    HalfPlane, MovingDisc,
};

const LOCAL: Bounds = Bounds::Local { half_extent: 20.0 };
const TOL: f64 = 1e-7;

/// 1,000 cases by default; `PROPTEST_CASES` overrides it for longer hunts.
fn config() -> ProptestConfig {
    let mut c = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = 1000;
    }
    c
}

/// Keeps the discs that do not overlap an earlier one, so every scene is valid.
fn non_overlapping(raw: Vec<(f64, f64, f64)>) -> Vec<Disc> {
    let mut kept: Vec<Disc> = Vec::new();
    for (x, y, r) in raw {
        let d = Disc::new(DVec2::new(x, y), r);
        if kept
            .iter()
            .all(|k| k.center.distance(d.center) >= k.radius + d.radius)
        {
            kept.push(d);
        }
    }
    kept
}

fn scene(max: usize, equal_radii: bool) -> impl Strategy<Value = Vec<Disc>> {
    prop::collection::vec((-4.0..4.0f64, -4.0..4.0f64, 0.1..0.6f64), 2..max).prop_map(move |raw| {
        let raw = raw
            .into_iter()
            .map(|(x, y, r)| (x, y, if equal_radii { 0.25 } else { r }))
            .collect();
        non_overlapping(raw)
    })
}

fn cells(discs: &[Disc]) -> Vec<Cell> {
    (0..discs.len())
        .map(|i| {
            let others: Vec<Disc> = discs
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, d)| *d)
                .collect();
            bvc(&discs[i], &others, &[], &LOCAL).unwrap()
        })
        .collect()
}

/// Distance between two convex polygons (possibly degenerate): zero if one holds a vertex of the
/// other or their edges cross, else the least distance between edges.
fn polygon_distance(a: &ConvexPolygon, b: &ConvexPolygon) -> f64 {
    let inside = |p: &ConvexPolygon, q: &ConvexPolygon| {
        !p.is_degenerate() && q.vertices().iter().any(|v| p.signed_distance(*v) < 0.0)
    };
    if inside(a, b) || inside(b, a) {
        return 0.0;
    }
    let segs = |p: &ConvexPolygon| -> Vec<(DVec2, DVec2)> {
        let v = p.vertices();
        if v.len() == 1 {
            vec![(v[0], v[0])]
        } else {
            (0..v.len()).map(|i| (v[i], v[(i + 1) % v.len()])).collect()
        }
    };
    let mut best = f64::INFINITY;
    for (p1, q1) in segs(a) {
        for (p2, q2) in segs(b) {
            let (c1, c2) = closest_points_segments(p1, q1, p2, q2);
            best = best.min(c1.distance(c2));
        }
    }
    best
}

/// A random point of a polygon: a convex combination of its vertices.
fn point_in(poly: &ConvexPolygon, weights: &[f64]) -> DVec2 {
    let v = poly.vertices();
    let (mut sum, mut w) = (DVec2::ZERO, 0.0);
    for (k, p) in v.iter().enumerate() {
        let wk = weights[k % weights.len()];
        sum += wk * *p;
        w += wk;
    }
    sum / w
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn agent_position_is_in_its_own_cell(discs in scene(14, false)) {
        for (d, c) in discs.iter().zip(cells(&discs)) {
            prop_assert!(c.contains(d.center, 1e-9), "agent at {:?} outside {:?}", d.center, c.polygon);
        }
    }

    #[test]
    fn cells_of_different_agents_are_at_least_the_radii_apart(discs in scene(10, false)) {
        let cs = cells(&discs);
        for i in 0..discs.len() {
            for j in i + 1..discs.len() {
                let gap = polygon_distance(&cs[i].polygon, &cs[j].polygon);
                prop_assert!(gap >= discs[i].radius + discs[j].radius - TOL, "cells {i} and {j} only {gap} m apart");
            }
        }
    }

    #[test]
    fn discs_anywhere_in_their_own_cells_never_overlap(
        discs in scene(10, false),
        weights in prop::collection::vec(0.0..1.0f64, 1..8),
    ) {
        let cs = cells(&discs);
        let pts: Vec<DVec2> = cs.iter().map(|c| point_in(&c.polygon, &weights)).collect();
        for i in 0..discs.len() {
            for j in i + 1..discs.len() {
                prop_assert!(pts[i].distance(pts[j]) >= discs[i].radius + discs[j].radius - TOL);
            }
        }
    }

    #[test]
    fn every_cell_point_is_a_radius_from_the_voronoi_bisectors(discs in scene(12, true)) {
        let cs = cells(&discs);
        for (i, c) in cs.iter().enumerate() {
            for (_, dj) in discs.iter().enumerate().filter(|(j, _)| *j != i) {
                let di = discs[i];
                let n = (dj.center - di.center).normalize();
                let mid = 0.5 * (di.center + dj.center);
                for v in c.polygon.vertices() {
                    prop_assert!((*v - mid).dot(n) <= -di.radius + TOL);
                }
            }
        }
    }

    #[test]
    fn clipping_never_grows_a_polygon(
        discs in scene(8, false),
        nx in -1.0..1.0f64, ny in -1.0..1.0f64, c in -5.0..5.0f64,
    ) {
        prop_assume!(nx.abs() + ny.abs() > 1e-3);
        let h = HalfPlane::new(DVec2::new(nx, ny), c).unwrap();
        for cell in cells(&discs) {
            let clipped = cell.polygon.clipped(&h);
            prop_assert!(clipped.area() <= cell.polygon.area() + 1e-9);
            for v in clipped.vertices() {
                prop_assert!(cell.polygon.contains(*v, TOL));
                prop_assert!(h.contains(*v, TOL));
            }
        }
    }

    #[test]
    fn squeezed_agent_keeps_a_degenerate_cell_that_contains_only_its_points(
        angle in 0.0..std::f64::consts::TAU,
        r in 0.1..0.5f64,
        far in 0.5..3.0f64,
    ) {
        // Neighbours touching on two opposite sides, plus one further away.
        let agent = Disc::new(DVec2::new(1.0, -2.0), r);
        let u = DVec2::from_angle(angle);
        let nbs = [
            Disc::new(agent.center + 2.0 * r * u, r),
            Disc::new(agent.center - 2.0 * r * u, r),
            Disc::new(agent.center + (2.0 * r + far) * u.perp(), r),
        ];
        let cell = bvc(&agent, &nbs, &[], &LOCAL).unwrap();
        prop_assert!(cell.polygon.is_degenerate());
        prop_assert!(cell.contains(agent.center, 1e-9));
        prop_assert!(!cell.contains(agent.center + 1e-6 * u, 1e-9));
        prop_assert!(!cell.contains(agent.center - 1e-6 * u, 1e-9));
        prop_assert!(!cell.contains(agent.center + u.perp() * (far + 1.0), 1e-9));
    }

    #[test]
    fn babvc_lies_inside_the_bvc_with_the_obstacles_as_neighbours(
        discs in scene(8, false),
        vx in -1.0..1.0f64, vy in -1.0..1.0f64,
    ) {
        prop_assume!(discs.len() >= 2);
        let (agent, obstacle) = (discs[0], discs[1]);
        let moving = MovingDisc { center: obstacle.center, velocity: DVec2::new(vx, vy), radius: obstacle.radius, max_accel: 1.0 };
        let others: Vec<Disc> = discs[2..].to_vec();
        let mut with_obstacle = others.clone();
        with_obstacle.push(obstacle);
        let plain = bvc(&agent, &with_obstacle, &[], &LOCAL).unwrap();
        if let Ok(cell) = babvc(&agent, &others, &[], &[moving], &LOCAL) {
            prop_assert!(cell.contains(agent.center, 1e-9));
            for v in cell.polygon.vertices() {
                prop_assert!(plain.contains(*v, TOL));
            }
        }
    }

    #[test]
    fn braking_cells_hold_their_braking_segments_and_stay_apart(
        discs in scene(8, false),
        vels in prop::collection::vec((-2.0..2.0f64, -2.0..2.0f64), 8),
    ) {
        let movers: Vec<MovingDisc> = discs
            .iter()
            .zip(&vels)
            .map(|(d, v)| MovingDisc { center: d.center, velocity: DVec2::new(v.0, v.1), radius: d.radius, max_accel: 1.0 })
            .collect();
        let cells: Vec<Option<Cell>> = (0..movers.len())
            .map(|i| {
                let others: Vec<MovingDisc> = movers.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, m)| *m).collect();
                braking_cell(&movers[i], &others, &[], &[], 0.0, &LOCAL).ok()
            })
            .collect();
        for (i, c) in cells.iter().enumerate() {
            let Some(c) = c else { continue };
            prop_assert!(c.contains(movers[i].center, 1e-9));
            prop_assert!(c.contains(movers[i].stopping_point(), 1e-9));
            for (j, cj) in cells.iter().enumerate().skip(i + 1) {
                if let Some(cj) = cj {
                    let gap = polygon_distance(&c.polygon, &cj.polygon);
                    prop_assert!(gap >= movers[i].radius + movers[j].radius - TOL);
                }
            }
        }
    }
}
