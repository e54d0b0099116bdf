//! The geometry on arbitrary input (10,000 cases each, or `PROPTEST_CASES`): obstacle polygons and
//! their queries, and the three cells, with finite, non-finite and extreme numbers. Nothing panics
//! (the cell builder's own debug assertion that the agent is in its cell included); non-finite
//! input is an error; an accepted obstacle or cell is finite.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use vrvo_geometry::{
    babvc, braking_cell, bvc, Aabb, Bounds, DVec2, Disc, MovingDisc, StaticObstacle,
};

fn config() -> ProptestConfig {
    if std::env::var_os("PROPTEST_CASES").is_some() {
        ProptestConfig::default()
    } else {
        ProptestConfig::with_cases(10_000)
    }
}

const NASTY: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    5e-324,
    1e-300,
    1e300,
    -1e300,
    0.0,
    -0.0,
    1e-12,
];

fn number(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        16 => lo..hi,
        1 => prop::sample::select(&NASTY[..]),
        1 => any::<f64>(),
    ]
}

fn point() -> impl Strategy<Value = DVec2> {
    (number(-5.0, 5.0), number(-5.0, 5.0)).prop_map(|(x, y)| DVec2::new(x, y))
}

/// Mostly convex polygons (points on a circle in angular order), sometimes arbitrary points.
fn polygon() -> impl Strategy<Value = Vec<DVec2>> {
    prop_oneof![
        (
            point(),
            number(0.01, 2.0),
            prop::collection::vec(0.0..std::f64::consts::TAU, 0..8)
        )
            .prop_map(|(c, r, mut a)| {
                a.sort_by(f64::total_cmp);
                a.iter().map(|&t| c + r * DVec2::from_angle(t)).collect()
            }),
        prop::collection::vec(point(), 0..8),
    ]
}

fn moving_disc() -> impl Strategy<Value = MovingDisc> {
    (point(), point(), number(0.05, 0.5), number(0.1, 3.0)).prop_map(
        |(center, velocity, radius, max_accel)| MovingDisc {
            center,
            velocity,
            radius,
            max_accel,
        },
    )
}

fn finite(d: &MovingDisc) -> bool {
    d.center.is_finite()
        && d.velocity.is_finite()
        && d.radius.is_finite()
        && d.max_accel.is_finite()
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn obstacles_and_their_queries_never_panic(vertices in polygon(), p in point(), q in point()) {
        if let Ok(o) = StaticObstacle::new(&vertices) {
            prop_assert!(vertices.iter().all(|v| v.is_finite()));
            prop_assert!(o.polygon().vertices().iter().all(|v| v.is_finite()));
            if p.is_finite() && q.is_finite() {
                let _ = o.distance_to_point(p);
                let _ = o.closest_point(p);
                let _ = o.closest_to_segment(p, q);
            }
        }
    }

    #[test]
    fn cells_never_panic_and_refuse_non_finite_input(
        agent in moving_disc(),
        neighbours in prop::collection::vec(moving_disc(), 0..8),
        moving in prop::collection::vec(moving_disc(), 0..3),
        polygons in prop::collection::vec(polygon(), 0..3),
        workspace in prop::option::of((point(), point())),
        half_extent in number(1.0, 10.0),
        obstacle_horizon in number(0.0, 3.0),
    ) {
        let obstacles: Vec<StaticObstacle> =
            polygons.iter().filter_map(|p| StaticObstacle::new(p).ok()).collect();
        let bounds = match workspace.map(|(a, b)| Aabb::new(a.min(b), a.max(b))) {
            Some(Ok(b)) => Bounds::Workspace(b),
            _ => Bounds::Local { half_extent },
        };
        let discs: Vec<Disc> = neighbours.iter().map(MovingDisc::disc).collect();
        // What each cell reads: bvc and babvc see the agent and its neighbours as discs only.
        let disc_finite = |d: &MovingDisc| d.center.is_finite() && d.radius.is_finite();
        let bounds_finite = matches!(bounds, Bounds::Workspace(_)) || half_extent.is_finite();
        let discs_finite = disc_finite(&agent) && neighbours.iter().all(disc_finite) && bounds_finite;
        let reads_finite = [
            discs_finite,
            discs_finite && moving.iter().all(finite),
            finite(&agent)
                && neighbours.iter().all(finite)
                && moving.iter().all(finite)
                && bounds_finite
                && obstacle_horizon.is_finite(),
        ];
        for (cell, inputs_finite) in [
            bvc(&agent.disc(), &discs, &obstacles, &bounds),
            babvc(&agent.disc(), &discs, &obstacles, &moving, &bounds),
            braking_cell(&agent, &neighbours, &obstacles, &moving, obstacle_horizon, &bounds),
        ]
        .into_iter()
        .zip(reads_finite)
        {
            if let Ok(c) = cell {
                prop_assert!(inputs_finite, "non-finite input accepted");
                prop_assert!(c.polygon.vertices().iter().all(|v| v.is_finite()), "{c:?}");
            }
        }
    }
}

/// Found by `cells_never_panic_and_refuse_non_finite_input`: local bounds of half-side 5.5e307 m
/// overflow the cell's area, the polygon no longer contained the agent, and the cell builder's
/// debug assertion panicked (in release the cell was returned without its agent).
#[test]
fn cell_whose_bounds_overflow_is_an_error_not_a_panic() {
    let agent = Disc::new(DVec2::ZERO, 0.05);
    let bounds = Bounds::Local {
        half_extent: 5.488396585345982e307,
    };
    assert!(matches!(
        bvc(&agent, &[], &[], &bounds),
        Err(vrvo_geometry::GeometryError::AgentOutsideCell { .. })
    ));
}

/// Found by `cells_never_panic_and_refuse_non_finite_input`: a deceleration of 5e-324 m/s² (finite
/// and positive, so accepted) put the braking segment's end at infinity, and parry's GJK asserted.
#[test]
fn braking_cell_with_a_subnormal_deceleration_is_an_error_not_a_panic() {
    let agent = MovingDisc {
        center: DVec2::new(1.71881075419331, 0.0),
        velocity: DVec2::new(-0.4351817437586668, 5e-324),
        radius: 0.05,
        max_accel: 5e-324,
    };
    let wall = StaticObstacle::new(&[
        DVec2::new(0.01, 0.0),
        DVec2::new(0.0069704995615348835, -0.007170225649353165),
        DVec2::new(0.009530937990037892, -0.0030267509032050333),
    ])
    .unwrap();
    let local = Bounds::Local { half_extent: 1.0 };
    assert!(matches!(
        braking_cell(&agent, &[], &[wall], &[], 1.0, &local),
        Err(vrvo_geometry::GeometryError::NonFinite { .. })
    ));
}

/// Found by `obstacles_and_their_queries_never_panic`: a segment from `(-f64::MAX, f64::MAX)` to
/// the origin made parry's GJK assert; and obstacles with such vertices are refused.
#[test]
fn obstacle_queries_with_points_at_f64_max_do_not_panic() {
    let o = StaticObstacle::new(&[
        DVec2::new(-4.080658902152993, 0.0),
        DVec2::new(-4.100476105714684, 0.0019032903688947429),
        DVec2::new(-4.092936499646843, -0.0097371735968918),
    ])
    .unwrap();
    let far = DVec2::new(-f64::MAX, f64::MAX);
    let _ = o.closest_to_segment(far, DVec2::ZERO);
    // Far from the obstacle on both sides: the edge-by-edge answer is still right.
    let (s, c) = o
        .closest_to_segment(DVec2::new(0.0, -2e150), DVec2::new(0.0, 2e150))
        .unwrap();
    assert!(
        s.x == 0.0 && (c.x - -4.080658902152993).abs() < 1e-12,
        "{s:?} {c:?}"
    );
    assert!(matches!(
        StaticObstacle::new(&[DVec2::ZERO, DVec2::new(1e151, 0.0), DVec2::ONE]),
        Err(vrvo_geometry::GeometryError::TooLarge { .. })
    ));
}
