//! The position guarantee over random scenes: the commanded step never leaves the agent's cell
//! (1,000 cases each).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use vrvo_dynamics::{
    stopping_point, Command, DoubleIntegrator, Dynamics, KinematicState, Limits, SingleIntegrator,
};
use vrvo_geometry::{braking_cell, bvc, Bounds, DVec2, Disc, MovingDisc};
use vrvo_planner::{
    AgentState, DiCell, DynamicsKind, Neighbour, Planner, SpeedRuleKind, StaticObstacles, VRvo,
    VRvoConfig,
};

const DT: f64 = 0.1;
const LOCAL: Bounds = Bounds::Local { half_extent: 5.0 };

fn config() -> ProptestConfig {
    let mut c = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = 1000;
    }
    c
}

/// An agent at the origin and up to 20 non-overlapping neighbours within 3 m, with velocities.
fn scene() -> impl Strategy<Value = (AgentState, Vec<Neighbour>)> {
    let body = (
        -3.0..3.0f64,
        -3.0..3.0f64,
        -2.0..2.0f64,
        -2.0..2.0f64,
        0.1..0.5f64,
    );
    (
        (
            -1.5..1.5f64,
            -1.5..1.5f64,
            -8.0..8.0f64,
            -8.0..8.0f64,
            0.1..0.5f64,
        ),
        prop::collection::vec(body, 0..20),
    )
        .prop_map(|((vx, vy, gx, gy, r), raw)| {
            let a = AgentState {
                heading: 0.0,
                angular_speed: 0.0,
                position: DVec2::ZERO,
                velocity: DVec2::new(vx, vy).clamp_length_max(1.9),
                radius: r,
                max_speed: 2.0,
                max_accel: 1.0,
                goal: DVec2::new(gx, gy),
            };
            let mut nbs: Vec<Neighbour> = Vec::new();
            for (x, y, vx, vy, rr) in raw {
                let p = DVec2::new(x, y);
                let clear = p.length() >= r + rr
                    && nbs.iter().all(|n| n.position.distance(p) >= n.radius + rr);
                if clear {
                    nbs.push(Neighbour {
                        position: p,
                        velocity: DVec2::new(vx, vy),
                        radius: rr,
                        max_accel: 1.0,
                    });
                }
            }
            (a, nbs)
        })
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn single_integrator_next_position_is_inside_the_bvc(
        (a, nbs) in scene(),
        paper_rule in any::<bool>(),
    ) {
        let speed_rule = if paper_rule { SpeedRuleKind::Paper } else { SpeedRuleKind::Fast };
        let mut p = VRvo::new(VRvoConfig { speed_rule, ..VRvoConfig::default() }).unwrap();
        let (cmd, _) = p.plan(&a, &nbs, &StaticObstacles::new(), &[], DT).unwrap();
        let l = Limits::new(2.0, 1.0).unwrap();
        let motion = SingleIntegrator.motion(&KinematicState::new(a.position, a.velocity), &cmd, &l, DT).unwrap();
        let discs: Vec<Disc> = nbs.iter().map(|n| Disc::new(n.position, n.radius)).collect();
        let cell = bvc(&Disc::new(a.position, a.radius), &discs, &[], &LOCAL).unwrap();
        // Checked against every half-plane, exactly.
        for c in &cell.constraints {
            prop_assert!(c.plane.signed_distance(motion.end_state().position) <= 1e-12);
        }
        prop_assert!(motion.end_state().velocity.length() <= 2.0 + 1e-12);
    }

    #[test]
    fn double_integrator_braking_segment_step_keeps_braking_inside_the_cell(
        (a, nbs) in scene(),
    ) {
        let mut p = VRvo::new(VRvoConfig { dynamics: DynamicsKind::Double, di_cell: DiCell::BrakingSegments, ..VRvoConfig::default() }).unwrap();
        let (cmd, _) = p.plan(&a, &nbs, &StaticObstacles::new(), &[], DT).unwrap();
        let movers: Vec<MovingDisc> = nbs.iter().map(Neighbour::moving_disc).collect();
        if let Ok(cell) = braking_cell(&a.moving_disc(), &movers, &[], &[], 0.2, &LOCAL) {
            let l = Limits::new(2.0, 1.0).unwrap();
            let motion = DoubleIntegrator.motion(&KinematicState::new(a.position, a.velocity), &cmd, &l, DT).unwrap();
            let end = motion.end_state();
            let stop = stopping_point(&end, 1.0);
            for c in &cell.constraints {
                prop_assert!(motion.max_signed_distance(&c.plane) <= 1e-12, "{cmd:?} leaves the cell");
                prop_assert!(c.plane.signed_distance(stop) <= 1e-12, "braking after {cmd:?} leaves the cell");
            }
        } else {
            prop_assert_eq!(cmd, Command::Brake);
        }
    }
}

/// A random convex cell around the origin (the agent), touching it sometimes.
fn cell_around_origin() -> impl Strategy<Value = vrvo_geometry::ConvexPolygon> {
    prop::collection::vec((0.0..std::f64::consts::TAU, 0.0..3.0f64), 0..8).prop_map(|cuts| {
        let mut poly = vrvo_geometry::ConvexPolygon::from_aabb(
            &vrvo_geometry::Aabb::around(DVec2::ZERO, 4.0).unwrap(),
        );
        for (angle, offset) in cuts {
            poly.clip(&vrvo_geometry::HalfPlane::new(DVec2::from_angle(angle), offset).unwrap());
        }
        poly
    })
}

proptest! {
    #![proptest_config(config())]

    /// The fast path (blocked directions mapped onto edges) finds the same free arcs as the per-edge
    /// closed form with the same full-speed rule.
    #[test]
    fn free_arcs_by_direction_match_the_per_edge_computation(
        cell in cell_around_origin(),
        (a, nbs) in scene(),
    ) {
        use vrvo_vo::{IntervalBuf, RvoCone, SpeedRule};
        use vrvo_planner::{free_arcs, free_arcs_by_direction, FreeArcs};
        prop_assume!(!cell.is_degenerate());
        let cones: Vec<RvoCone> = nbs
            .iter()
            .map(|n| RvoCone::reciprocal(n.position, a.radius + n.radius, 2.0, a.velocity, n.velocity).unwrap())
            .collect();
        let (mut fast, mut slow) = (FreeArcs::new(), FreeArcs::new());
        let (mut b1, mut b2, mut b3) = (IntervalBuf::new(), IntervalBuf::new(), IntervalBuf::new());
        free_arcs_by_direction(&cell, DVec2::ZERO, &cones, 2.0, &mut fast, &mut b1, &mut b2, &mut b3).unwrap();
        let rule = SpeedRule::new(2.0, 2.0 / 1e-9, f64::INFINITY).unwrap();
        free_arcs(&cell, DVec2::ZERO, &cones, &rule, &mut slow, &mut b1, &mut b2).unwrap();
        // Compare as sets of edge parameters: sample every edge densely.
        for e in cell.edges() {
            for k in 0..=400 {
                let t = k as f64 / 400.0;
                let inside = |arcs: &FreeArcs, m: f64| arcs.iter().any(|x| x.edge == e.index && x.t0 + m < t && t < x.t1 - m);
                let outside = |arcs: &FreeArcs, m: f64| arcs.iter().all(|x| x.edge != e.index || t < x.t0 - m || t > x.t1 + m);
                prop_assert!(!(inside(&fast, 1e-6) && outside(&slow, 1e-6)), "edge {} t {t}: fast free, slow blocked", e.index);
                prop_assert!(!(inside(&slow, 1e-6) && outside(&fast, 1e-6)), "edge {} t {t}: slow free, fast blocked", e.index);
            }
        }
    }
}
