//! Tests of swap planning: leg profiles, rotations and staged plans.

use super::*;
use vrvo_geometry::{bvc, Bounds, Disc};

use crate::geometry::{point_segment_distance, Capsule};

fn limits() -> Limits {
    Limits::new(2.0, 1.0).unwrap()
}

fn mover(dynamics: DynamicsKind) -> Mover {
    Mover {
        radius: 0.25,
        limits: limits(),
        dynamics,
        max_angular_speed: std::f64::consts::PI,
    }
}

fn context(p0: DVec2, p1: DVec2, others: &[DVec2], dynamics: DynamicsKind) -> PlanContext {
    let bounds = Bounds::Local { half_extent: 6.0 };
    let discs: Vec<Disc> = others.iter().map(|&p| Disc::new(p, 0.25)).collect();
    let cells = [
        bvc(&Disc::new(p0, 0.25), &discs, &[], &bounds).unwrap(),
        bvc(&Disc::new(p1, 0.25), &discs, &[], &bounds).unwrap(),
    ];
    PlanContext {
        movers: [mover(dynamics); 2],
        start: [p0, p1],
        cells,
        others: others.iter().map(|&p| Capsule::point(p, 0.25)).collect(),
        statics: Vec::new(),
        walls: None,
        dt: 0.1,
        rotation_vertices: 8,
    }
}

#[test]
fn double_integrator_leg_is_rest_to_rest_within_the_limits() {
    for length in [1e-6, 0.01, 0.3, 1.0, 7.5] {
        let p = leg_profile(length, &limits(), DynamicsKind::Double, 0.1);
        assert!(p.accel <= 1.0 + 1e-15, "{p:?}");
        let t = f64::from(p.half) * 0.1;
        assert!((p.accel * t * t - length).abs() < 1e-12 * length.max(1.0));
        assert!(p.accel * t <= 2.0 + 1e-12);
        assert_eq!(p.steps, 2 * p.half);
    }
}

#[test]
fn single_integrator_leg_keeps_to_the_speed_limit() {
    for length in [1e-6, 0.2, 0.2000001, 3.0] {
        let p = leg_profile(length, &limits(), DynamicsKind::Single, 0.1);
        assert!(length / (f64::from(p.steps) * 0.1) <= 2.0);
        assert!(length / (f64::from(p.steps - 1).max(0.5) * 0.1) > 2.0 || p.steps == 1);
    }
}

#[test]
fn rotation_of_a_free_pair_keeps_their_start_distance() {
    let (p0, p1) = (DVec2::ZERO, DVec2::new(0.5, 0.0));
    let ctx = context(p0, p1, &[], DynamicsKind::Single);
    let plan = ctx.rotation(true).unwrap();
    assert_eq!(plan.waypoints.last(), Some(&[p1, p0]));
    for (f, t) in plan.phases() {
        let d = point_segment_distance(DVec2::ZERO, f[0] - f[1], t[0] - t[1]);
        assert!(d >= 0.5 - 1e-12, "{d}");
    }
}

#[test]
fn rotation_sweeps_both_sides_so_a_neighbour_on_either_side_refuses_it() {
    // Whatever the sense, one agent passes each side of the pair: a neighbour 0.7 m beside
    // the midpoint is 0.445 m from the path, less than two radii.
    let (p0, p1) = (DVec2::ZERO, DVec2::new(0.5, 0.0));
    for side in [1.0, -1.0] {
        let ctx = context(
            p0,
            p1,
            &[DVec2::new(0.25, 0.7 * side)],
            DynamicsKind::Single,
        );
        assert!(ctx.rotation(true).is_none() && ctx.rotation(false).is_none());
        assert!(matches!(
            ctx.best().map(|p| p.kind),
            Some(PlanKind::Staged { .. })
        ));
    }
    // 0.8 m away the neighbour is 0.545 m from the path, but the path leaves the union of the
    // two cells (each stops 0.17 m towards the neighbour): refused all the same.
    let ctx = context(p0, p1, &[DVec2::new(0.25, 0.8)], DynamicsKind::Single);
    assert!(ctx.rotation(true).is_none() && ctx.rotation(false).is_none());
    // 1.2 m away the path is inside the union: both senses fit.
    let ctx = context(p0, p1, &[DVec2::new(0.25, 1.2)], DynamicsKind::Single);
    assert!(ctx.rotation(true).is_some() && ctx.rotation(false).is_some());
}

#[test]
fn staged_plan_gets_an_agent_out_of_a_slot_between_two_neighbours() {
    // The partner sits in a slot between two neighbours 0.6 m apart (no room to circle), the
    // initiator outside, touching it.
    let slot = [DVec2::new(0.0, 0.6), DVec2::new(0.0, -0.6)];
    let (p0, p1) = (DVec2::new(0.5, 0.0), DVec2::ZERO);
    let ctx = context(p0, p1, &slot, DynamicsKind::Double);
    assert!(ctx.rotation(true).is_none() && ctx.rotation(false).is_none());
    let plan = ctx.best().unwrap();
    assert!(matches!(plan.kind, PlanKind::Staged { .. }));
    assert_eq!(plan.waypoints.last(), Some(&[p1, p0]));
    for (f, t) in plan.phases() {
        // One moves at a time.
        assert!(f[0] == t[0] || f[1] == t[1]);
    }
}
