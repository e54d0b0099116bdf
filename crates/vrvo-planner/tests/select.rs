//! The neighbour rule of `Surroundings`: neighbours by count, every body that could reach a cell,
//! and who is a neighbour and who a moving obstacle.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vrvo_planner::{
    Body, Cooperation, DVec2, DynamicsKind, Indexed, Limits, MovingObstacle, Nearby, PlanError,
    Selection, Surroundings,
};
use vrvo_vo::AgentNeighbors;

const DT: f64 = 0.1;

fn body(x: f64, y: f64, cooperation: Cooperation, dynamics: DynamicsKind) -> Body {
    let limits = Limits::new(1.0, 2.0).unwrap();
    Body::new(
        DVec2::new(x, y),
        DVec2::new(1.0, 0.0),
        0.3,
        dynamics,
        limits,
        cooperation,
        DT,
    )
}

fn positions(s: &Surroundings) -> (Vec<DVec2>, Vec<DVec2>) {
    (
        s.neighbours().iter().map(|n| n.position).collect(),
        s.moving().iter().map(|m| m.position).collect(),
    )
}

#[test]
fn a_cell_agent_gets_every_body_that_could_reach_it_whatever_the_count() {
    let me = body(0.0, 0.0, Cooperation::Cell, DynamicsKind::Single);
    // Reach: 0.3 + 0.3 + 0.1 + 0.1 = 0.8 m. Three within it, one beyond.
    let bodies = [
        body(0.7, 0.0, Cooperation::Cell, DynamicsKind::Single),
        body(-0.75, 0.0, Cooperation::Cell, DynamicsKind::Single),
        body(0.0, 0.65, Cooperation::Cell, DynamicsKind::Single),
        body(3.0, 0.0, Cooperation::Cell, DynamicsKind::Single),
    ];
    let one = Selection {
        neighbor_dist: 5.0,
        max_neighbors: 1,
    };
    let mut s = Surroundings::new();
    s.select(&me, &one, &bodies, &[]).unwrap();
    // The nearest by count, then the two others within reach, nearest first; not the far one.
    assert_eq!(s.chosen(), &[2, 0, 1]);
    assert_eq!(s.neighbours().len(), 3);
}

#[test]
fn a_double_integrator_reaches_by_its_braking_distance_too() {
    let me = body(0.0, 0.0, Cooperation::Cell, DynamicsKind::Double);
    // At its top speed of 1 m/s: 0.1 m within the step, then 1² / (2 · 2) = 0.25 m to stop.
    assert!((me.reach - (0.1 + 0.25)).abs() < 1e-12, "{}", me.reach);
    let other = body(1.0, 0.0, Cooperation::Cell, DynamicsKind::Single);
    let none = Selection {
        neighbor_dist: 5.0,
        max_neighbors: 0,
    };
    let mut s = Surroundings::new();
    s.select(&me, &none, &[other], &[]).unwrap();
    // 0.3 + 0.3 + 0.35 + 0.1 = 1.05 m > 1 m: within reach; a single integrator's 0.8 m is not.
    assert_eq!(s.chosen(), &[0]);
    let single = body(0.0, 0.0, Cooperation::Cell, DynamicsKind::Single);
    s.select(&single, &none, &[other], &[]).unwrap();
    assert!(s.chosen().is_empty());
}

#[test]
fn only_cell_agents_cooperate_with_cell_agents_and_orca_cooperates_with_all() {
    let bodies = [
        body(1.0, 0.0, Cooperation::Cell, DynamicsKind::Single),
        body(2.0, 0.0, Cooperation::Reciprocal, DynamicsKind::Single),
        body(3.0, 0.0, Cooperation::None, DynamicsKind::Single),
    ];
    let mut s = Surroundings::new();
    let cell = body(0.0, 0.0, Cooperation::Cell, DynamicsKind::Single);
    s.select(&cell, &Selection::default(), &bodies, &[])
        .unwrap();
    let (n, m) = positions(&s);
    assert_eq!(n, vec![DVec2::new(1.0, 0.0)]);
    assert_eq!(m, vec![DVec2::new(2.0, 0.0), DVec2::new(3.0, 0.0)]);
    let orca = body(0.0, 0.0, Cooperation::Reciprocal, DynamicsKind::Single);
    s.select(&orca, &Selection::default(), &bodies, &[])
        .unwrap();
    let (n, m) = positions(&s);
    assert_eq!(n.len(), 3);
    assert!(m.is_empty());
    // An ORCA agent adds nobody by reach: only the count decides.
    let one = Selection {
        neighbor_dist: 5.0,
        max_neighbors: 1,
    };
    s.select(&orca, &one, &bodies, &[]).unwrap();
    assert_eq!(s.chosen(), &[0]);
}

#[test]
fn moving_obstacles_count_within_the_neighbour_distance_and_the_agents_reach() {
    let me = body(0.0, 0.0, Cooperation::Cell, DynamicsKind::Single);
    let obstacle = |x: f64| MovingObstacle {
        position: DVec2::new(x, 0.0),
        velocity: DVec2::ZERO,
        radius: 0.5,
        max_accel: 1.0,
    };
    let mut s = Surroundings::new();
    // 5 m + 0.5 m + 0.1 m = 5.6 m.
    let moving = [obstacle(5.55), obstacle(5.65)];
    s.select(&me, &Selection::default(), &[], &moving).unwrap();
    assert_eq!(positions(&s).1, vec![DVec2::new(5.55, 0.0)]);
}

#[test]
fn a_body_with_a_bad_value_is_an_error_naming_it() {
    let me = body(0.0, 0.0, Cooperation::Cell, DynamicsKind::Single);
    let mut bad = body(1.0, 0.0, Cooperation::Cell, DynamicsKind::Single);
    bad.position.x = f64::NAN;
    let mut s = Surroundings::new();
    let e = s
        .select(&me, &Selection::default(), &[bad], &[])
        .unwrap_err();
    assert_eq!(e, PlanError::NonFinite { what: "neighbour" });
    bad = body(1.0, 0.0, Cooperation::Cell, DynamicsKind::Single);
    bad.radius = 0.0;
    let e = s
        .select(&me, &Selection::default(), &[bad], &[])
        .unwrap_err();
    assert!(
        matches!(
            e,
            PlanError::BadParameter {
                what: "neighbour",
                ..
            }
        ),
        "{e}"
    );
    let far = Selection {
        neighbor_dist: -1.0,
        max_neighbors: 3,
    };
    let e = s.select(&me, &far, &[], &[]).unwrap_err();
    assert!(
        matches!(
            e,
            PlanError::BadParameter {
                what: "neighbor_dist",
                ..
            }
        ),
        "{e}"
    );
}

/// Every body of the slice, for `Surroundings::complete`.
struct All(usize);

impl Nearby for All {
    fn for_each_near(&self, _: DVec2, _: f64, f: impl FnMut(usize)) {
        (0..self.0).for_each(f);
    }
}

#[test]
fn an_index_of_neighbours_by_count_gives_the_bodies_that_select_finds_by_search() {
    // Random crowds, dense and sparse, and lists short and long: `complete` may skip its search
    // when the list's farthest is beyond reach, and must still give what `select` finds by
    // searching every body.
    let mut seed = 7_u64;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1_u64 << 53) as f64
    };
    for side in [2.0, 4.0, 8.0] {
        for k in [1, 3, 8, 20] {
            let bodies: Vec<Body> = (0..40)
                .map(|_| {
                    let (x, y) = (side * uniform(), side * uniform());
                    body(x, y, Cooperation::Cell, DynamicsKind::Single)
                })
                .collect();
            let selection = Selection {
                neighbor_dist: 5.0,
                max_neighbors: k,
            };
            let mut searched = Surroundings::new();
            searched
                .select(&bodies[0], &selection, &bodies[1..], &[])
                .unwrap();
            let mut nearest = AgentNeighbors::new(k);
            let mut range_sq = 25.0;
            for (j, b) in bodies.iter().enumerate().skip(1) {
                nearest.insert(
                    bodies[0].position.distance_squared(b.position),
                    j,
                    &mut range_sq,
                );
            }
            let around = Indexed {
                bodies: &bodies,
                me: Some(0),
                nearest: &nearest,
                nearby: &All(bodies.len()),
                max_radius_reach: bodies
                    .iter()
                    .map(|b| b.radius + b.reach)
                    .fold(0.0, f64::max),
            };
            let mut indexed = Surroundings::new();
            indexed.complete(&bodies[0], 5.0, around, &[]);
            let shifted: Vec<usize> = searched.chosen().iter().map(|j| j + 1).collect();
            assert_eq!(indexed.chosen(), shifted, "side {side}, {k} neighbours");
        }
    }
}
