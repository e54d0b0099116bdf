//! Property tests of the dynamics and the braking-aware plan (1,000 cases each).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use vrvo_dynamics::{
    plan_with_rollout, step_then_brake_stays_in, stopping_point, Command, DoubleIntegrator,
    Dynamics, KinematicState, Limits, StepMotion,
};
use vrvo_geometry::{Aabb, ConvexPolygon, DVec2, HalfPlane};

fn config() -> ProptestConfig {
    let mut c = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = 1000;
    }
    c
}

fn limits() -> Limits {
    Limits::new(2.0, 1.0).unwrap()
}

/// A random convex cell around the origin: a box cut by a few half-planes that keep the origin.
fn cell() -> impl Strategy<Value = ConvexPolygon> {
    prop::collection::vec((0.0..std::f64::consts::TAU, 0.1..3.0f64), 0..8).prop_map(|cuts| {
        let mut poly = ConvexPolygon::from_aabb(&Aabb::around(DVec2::ZERO, 4.0).unwrap());
        for (angle, offset) in cuts {
            poly.clip(&HalfPlane::new(DVec2::from_angle(angle), offset).unwrap());
        }
        poly
    })
}

fn vec2(max: f64) -> impl Strategy<Value = DVec2> {
    (-max..max, -max..max).prop_map(|(x, y)| DVec2::new(x, y))
}

/// Applies `accel` for `horizon` seconds, then brakes to rest; returns every sampled position and
/// the final position.
fn fly_plan_then_brake(s: &KinematicState, accel: DVec2, horizon: f64) -> (Vec<DVec2>, DVec2) {
    let l = limits();
    let first = StepMotion::ConstantAcceleration {
        start: s.position,
        velocity: s.velocity,
        accel,
        duration: horizon,
    };
    let mut pts: Vec<DVec2> = first.sample_positions(64).collect();
    let mut state = first.end_state();
    for _ in 0..100 {
        let m = DoubleIntegrator
            .motion(&state, &Command::Brake, &l, 0.1)
            .unwrap();
        pts.extend(m.sample_positions(16));
        state = m.end_state();
        if state.velocity == DVec2::ZERO {
            break;
        }
    }
    assert_eq!(state.velocity, DVec2::ZERO, "stopped within 10 s");
    (pts, state.position)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn accepted_plan_then_braking_stays_in_the_cell(
        cell in cell(),
        v in vec2(1.4),
        pick in 0.0..1.0f64,
        h in 0.2..2.0f64,
    ) {
        let s = KinematicState::new(DVec2::ZERO, v);
        // p_rvo: a point of the boundary, as the planner would choose.
        let target = cell.boundary_point(pick * cell.perimeter()).unwrap();
        if let Some(plan) = plan_with_rollout(&s, target, &limits(), h, 0.1, &cell, 1e-9) {
            prop_assert!(plan.accel.length() <= 1.0 + 1e-12);
            prop_assert!(plan.v_int.length() <= 2.0 + 1e-12);
            let (pts, stop) = fly_plan_then_brake(&s, plan.accel, plan.horizon);
            for p in pts {
                prop_assert!(cell.contains(p, 1e-9), "{p:?} left the cell");
            }
            prop_assert!(stop.distance(plan.stop) < 1e-9);
        }
    }

    #[test]
    fn along_one_axis_the_plan_stops_at_or_before_p_rvo(
        v in -1.0..2.0f64,
        target in 0.05..4.0f64,
        h in 0.2..2.0f64,
    ) {
        let cell = ConvexPolygon::from_aabb(&Aabb::new(DVec2::new(-8.0, -1.0), DVec2::new(target, 1.0)).unwrap());
        let s = KinematicState::new(DVec2::ZERO, DVec2::new(v, 0.0));
        if let Some(plan) = plan_with_rollout(&s, DVec2::new(target, 0.0), &limits(), h, 0.1, &cell, 1e-9) {
            let (pts, stop) = fly_plan_then_brake(&s, plan.accel, plan.horizon);
            prop_assert!(stop.x <= target + 1e-9, "stopped at {} past p_rvo {}", stop.x, target);
            prop_assert!(pts.iter().all(|p| p.x <= target + 1e-9));
        } else {
            // No plan only when braking now cannot stop before p_rvo... or the schedule found none.
            prop_assert!(v > 0.0);
        }
    }

    #[test]
    fn step_then_brake_check_agrees_with_flying_it(
        cell in cell(),
        v in vec2(1.4),
        u in vec2(1.5),
    ) {
        let s = KinematicState::new(DVec2::ZERO, v);
        prop_assume!(cell.contains(stopping_point(&s, 1.0), 0.0));
        if step_then_brake_stays_in(&s, u, &limits(), 0.1, &cell, 1e-9) {
            let m = DoubleIntegrator.motion(&s, &Command::Acceleration(u), &limits(), 0.1).unwrap();
            let end = m.end_state();
            let (pts, _) = fly_plan_then_brake(&end, DVec2::ZERO, 1e-9);
            for p in m.sample_positions(64).chain(pts) {
                prop_assert!(cell.contains(p, 1e-9));
            }
        }
        // Braking now always passes when the stopping point is in the cell.
        let brake = DoubleIntegrator.motion(&s, &Command::Brake, &limits(), 0.1).unwrap();
        prop_assert!(brake.stays_in(&cell, 1e-9));
    }

    #[test]
    fn double_integrator_respects_its_limits_at_every_instant(
        v in vec2(1.5),
        u in vec2(5.0),
        dt in 0.01..0.5f64,
    ) {
        prop_assume!(v.length() <= 2.0);
        let s = KinematicState::new(DVec2::ZERO, v);
        let m = DoubleIntegrator.motion(&s, &Command::Acceleration(u), &limits(), dt).unwrap();
        for k in 0..=32 {
            let t = dt * k as f64 / 32.0;
            prop_assert!(m.velocity_at(t).length() <= 2.0 + 1e-12);
        }
        let StepMotion::ConstantAcceleration { accel, .. } = m else { panic!("not constant acceleration") };
        prop_assert!(accel.length() <= 1.0 + 1e-12);
    }

    #[test]
    fn braking_never_reverses_and_ends_at_the_stopping_point(v in vec2(2.0), dt in 0.01..3.0f64) {
        let s = KinematicState::new(DVec2::new(1.0, -1.0), v);
        let m = DoubleIntegrator.motion(&s, &Command::Brake, &limits(), dt).unwrap();
        for k in 0..=32 {
            prop_assert!(m.velocity_at(dt * k as f64 / 32.0).dot(v) >= 0.0);
        }
        let end = m.end_state();
        if v.length() <= dt {
            prop_assert_eq!(end.velocity, DVec2::ZERO);
            prop_assert!(end.position.distance(stopping_point(&s, 1.0)) < 1e-12);
        } else {
            prop_assert!((end.velocity.length() - (v.length() - dt)).abs() < 1e-12);
        }
    }

    #[test]
    fn closest_approach_is_at_most_the_sampled_minimum(
        pa in vec2(2.0), va in vec2(2.0), aa in vec2(1.0),
        pb in vec2(2.0), vb in vec2(2.0),
        kind in 0..3usize,
    ) {
        let a = StepMotion::ConstantAcceleration { start: pa, velocity: va, accel: aa, duration: 1.0 };
        let b = match kind {
            0 => StepMotion::Linear { start: pb, velocity: vb, duration: 1.0 },
            1 => StepMotion::Braking { start: pb, velocity: vb, decel: 1.0, duration: 1.0 },
            _ => StepMotion::ConstantAcceleration { start: pb, velocity: vb, accel: -aa, duration: 1.0 },
        };
        let (d, t) = a.closest_approach(&b);
        prop_assert!((a.position_at(t).distance(b.position_at(t)) - d).abs() < 1e-9);
        let sampled = (0..=4000)
            .map(|k| { let t = k as f64 / 4000.0; a.position_at(t).distance(b.position_at(t)) })
            .fold(f64::INFINITY, f64::min);
        prop_assert!(d <= sampled + 1e-12);
        // The minimum moves at most (relative speed <= 8 m/s) × half a sample interval.
        prop_assert!(sampled - d <= 8.0 / 8000.0);
    }
}

/// A motion of each kind, with zero velocities and accelerations among them.
fn motion() -> impl Strategy<Value = StepMotion> {
    let maybe_zero = |v: DVec2, zero: bool| if zero { DVec2::ZERO } else { v };
    (
        0..3u8,
        vec2(2.0),
        vec2(2.0),
        vec2(2.0),
        any::<bool>(),
        0.05..1.0f64,
        0.01..2.0f64,
    )
        .prop_map(
            move |(kind, start, v, a, zero, duration, decel)| match kind {
                0 => StepMotion::Linear {
                    start,
                    velocity: maybe_zero(v, zero),
                    duration,
                },
                1 => StepMotion::ConstantAcceleration {
                    start,
                    velocity: v,
                    accel: maybe_zero(a, zero),
                    duration,
                },
                _ => StepMotion::Braking {
                    start,
                    velocity: maybe_zero(v, zero),
                    decel,
                    duration,
                },
            },
        )
}

/// A half-plane for `m`: a random one (kind 0), one through the position at `at` (fraction of the
/// duration; kind 1), or one `shift` m inside the line tangent to the path at `at`, on the side the
/// path bends away from (kind 2: the path's farthest point is between the piece ends, so only the
/// vertex of the signed distance decides).
fn plane_for(m: &StepMotion, kind: u8, angle: f64, offset: f64, at: f64, shift: f64) -> HalfPlane {
    let t = at * m.duration();
    let n = DVec2::from_angle(angle);
    match kind {
        0 => HalfPlane::new(n, offset).unwrap(),
        1 => HalfPlane::through(m.position_at(t), n).unwrap(),
        _ => {
            let across = m.velocity_at(t).perp().normalize_or(n);
            let bend = m.velocity_at(t + 1e-3 * m.duration()) - m.velocity_at(t);
            let n = if across.dot(bend) > 0.0 {
                -across
            } else {
                across
            };
            HalfPlane::new(n, n.dot(m.position_at(t)) - shift).unwrap()
        }
    }
}

proptest! {
    #![proptest_config(config())]

    /// `stays_in_planes` evaluates the piece ends once for all planes; it must decide exactly as
    /// the maximum signed distance over the motion does, plane by plane and for all of them.
    #[test]
    fn stays_in_planes_decides_as_the_maximum_signed_distance(
        m in motion(),
        planes in prop::collection::vec(
            (0..3u8, 0.0..std::f64::consts::TAU, -1.0..3.0f64, 0.0..1.0f64, -0.01..0.01f64),
            1..6,
        ),
        tolerance in prop_oneof![Just(0.0), 0.0..0.01f64],
    ) {
        let planes: Vec<HalfPlane> = planes
            .into_iter()
            .map(|(kind, angle, offset, at, shift)| plane_for(&m, kind, angle, offset, at, shift))
            .collect();
        for h in &planes {
            prop_assert_eq!(
                m.stays_in_planes([h], tolerance),
                m.max_signed_distance(h) <= tolerance,
                "{:?}", h
            );
        }
        let by_maximum = planes.iter().all(|h| m.max_signed_distance(h) <= tolerance);
        prop_assert_eq!(m.stays_in_planes(&planes, tolerance), by_maximum);
    }
}
