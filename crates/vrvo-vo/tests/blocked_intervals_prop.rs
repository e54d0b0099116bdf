//! Property tests of `RvoCone::blocked_intervals` and `RvoCone::blocked_directions` against
//! dense sampling of `contains`.
//!
//! Random cones (reciprocal and non-reactive, some with overlapping discs), both speed rules with
//! random parameters, and random edges (some of zero length, some through the agent's position).
//! The closed-form intervals must be sorted, disjoint and within `[0, 1]`; of 4001 evenly spaced
//! samples, every one farther than `MARGIN` inside an interval must be blocked and every one
//! farther than `MARGIN` from all intervals must be free.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::DVec2;
use proptest::prelude::*;
use vrvo_vo::{IntervalBuf, RvoCone, SpeedRule};

/// Distance in the edge parameter within which a sample is not judged (the crossings are computed
/// in closed form; near-tangent crossings lose about half the digits).
const MARGIN: f64 = 1e-6;
const SAMPLES: usize = 4000;

fn vec2(range: f64) -> impl Strategy<Value = DVec2> {
    (-range..range, -range..range).prop_map(|(x, y)| DVec2::new(x, y))
}

#[derive(Debug, Clone)]
struct Case {
    cone: RvoCone,
    rule: SpeedRule,
    a: DVec2,
    b: DVec2,
}

fn case() -> impl Strategy<Value = Case> {
    let cone = (
        vec2(4.0),
        0.05..1.5f64,
        0.3..5.0f64,
        vec2(2.0),
        vec2(2.0),
        any::<bool>(),
    )
        .prop_map(|(p, r, tau, vi, vj, reciprocal)| {
            if reciprocal {
                RvoCone::reciprocal(p, r, tau, vi, vj).unwrap()
            } else {
                RvoCone::non_reactive(p, r, tau, vj).unwrap()
            }
        });
    let rule = (0.0..3.0f64, 0.02..0.5f64, any::<bool>()).prop_map(|(v_max, dt, paper)| {
        if paper {
            SpeedRule::paper(v_max).unwrap()
        } else {
            SpeedRule::fast(v_max, dt).unwrap()
        }
    });
    // Edge kinds: 0..=7 general, 8 through the origin, 9 zero length.
    let edge =
        (vec2(3.0), vec2(3.0), 0..10u8, 0.1..3.0f64).prop_map(|(a, b, kind, s)| match kind {
            8 => (a, -s * a),
            9 => (a, a),
            _ => (a, b),
        });
    (cone, rule, edge).prop_map(|(cone, rule, (a, b))| Case { cone, rule, a, b })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn blocked_intervals_agree_with_dense_sampling_of_contains(c in case()) {
        let mut out = IntervalBuf::new();
        c.cone.blocked_intervals(c.a, c.b, &c.rule, &mut out).unwrap();
        for (k, &(t0, t1)) in out.iter().enumerate() {
            prop_assert!((0.0..=1.0).contains(&t0) && (0.0..=1.0).contains(&t1));
            prop_assert!(t0 <= t1, "{:?}", out);
            if k > 0 {
                prop_assert!(out[k - 1].1 < t0, "not sorted and disjoint: {:?}", out);
            }
        }
        let e = c.b - c.a;
        for i in 0..=SAMPLES {
            let t = i as f64 / SAMPLES as f64;
            let blocked = c.cone.contains(c.rule.velocity(c.a + t * e));
            let deep_inside = out.iter().any(|&(t0, t1)| t > t0 + MARGIN && t < t1 - MARGIN);
            let far_outside = out.iter().all(|&(t0, t1)| t < t0 - MARGIN || t > t1 + MARGIN);
            if deep_inside {
                prop_assert!(blocked, "t = {t} inside {:?} but free", out);
            }
            if far_outside {
                prop_assert!(!blocked, "t = {t} outside {:?} but blocked", out);
            }
        }
    }
}

fn cone() -> impl Strategy<Value = RvoCone> {
    case().prop_map(|c| c.cone)
}

/// A random truncated cone and the speed whose circle of velocities passes through one of its
/// tangent points (where a leg meets the cut-off arc), or within `1e-7` m/s of it: there
/// `blocked_sectors` cannot take membership from the crossings and tests arcs instead.
fn cone_through_tangent_point() -> impl Strategy<Value = (RvoCone, f64)> {
    (cone(), any::<bool>(), -1e-7..1e-7f64)
        .prop_filter("discs apart", |(c, _, _)| !c.is_overlapping())
        .prop_map(|(cone, left, shift)| {
            let (p, r, tau) = (cone.rel_pos(), cone.combined_radius(), cone.tau());
            let half = (r / p.length()).asin();
            let leg = DVec2::from_angle(if left { half } else { -half }).rotate(p.normalize());
            let tangent = leg * (p.length_squared() - r * r).sqrt() / tau;
            // w = scale v - offset: the velocity of the tangent point, from two of them.
            let (v0, v1) = (DVec2::ZERO, DVec2::X);
            let (w0, w1) = (cone.relative_velocity(v0), cone.relative_velocity(v1));
            let scale = (w1 - w0).x;
            let v = (tangent - w0) / scale;
            (cone, (v.length() + shift).max(0.0))
        })
}

/// A non-reactive truncated cone and a speed whose circle of velocities is tangent to a leg at
/// the leg's tangent point on the cut-off disc (or within `1e-7` m/s of it), from inside the
/// cone or from outside: the doubly degenerate case, where crossings of the legs, the cut-off
/// circle and their extensions all fall close together.
fn circle_tangent_at_a_tangent_point() -> impl Strategy<Value = (RvoCone, f64)> {
    (
        vec2(4.0),
        0.05..1.5f64,
        0.3..5.0f64,
        any::<bool>(),
        prop_oneof![-3.0..-0.1f64, 0.1..3.0f64],
        -1e-7..1e-7f64,
    )
        .prop_filter("discs apart", |(p, r, ..)| p.length() > r + 1e-3)
        .prop_map(|(p, r, tau, left, k, shift)| {
            let half = (r / p.length()).asin();
            let leg = DVec2::from_angle(if left { half } else { -half }).rotate(p.normalize());
            let tangent = leg * (p.length_squared() - r * r).sqrt() / tau;
            // w = v - v_j: with v_j = k perp(leg) - tangent, the velocity k perp(leg) (on the circle
            // of radius |k|, perpendicular to the leg) has w at the tangent point.
            let v_j = k * leg.perp() - tangent;
            let cone = RvoCone::non_reactive(p, r, tau, v_j).unwrap();
            (cone, (k.abs() + shift).max(0.0))
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn blocked_directions_agree_with_dense_sampling_of_contains(cone in cone(), speed in 0.0..3.0f64) {
        check_directions(&cone, speed)?;
    }

    #[test]
    fn blocked_directions_through_a_tangent_point_agree_with_dense_sampling(
        (cone, speed) in cone_through_tangent_point()
    ) {
        check_directions(&cone, speed)?;
    }

    #[test]
    fn blocked_directions_of_a_circle_tangent_at_a_tangent_point_agree_with_dense_sampling(
        (cone, speed) in circle_tangent_at_a_tangent_point()
    ) {
        check_directions(&cone, speed)?;
    }
}

/// `blocked_directions` at `speed` against dense sampling of `contains`.
fn check_directions(cone: &RvoCone, speed: f64) -> Result<(), TestCaseError> {
    use std::f64::consts::PI;
    let mut out = IntervalBuf::new();
    cone.blocked_directions(speed, &mut out).unwrap();
    for (k, &(a0, a1)) in out.iter().enumerate() {
        prop_assert!((-PI..=PI).contains(&a0) && (-PI..=PI).contains(&a1) && a0 <= a1);
        if k > 0 {
            prop_assert!(out[k - 1].1 < a0, "not sorted and disjoint: {:?}", out);
        }
    }
    for i in 0..=SAMPLES {
        let angle = -PI + 2.0 * PI * i as f64 / SAMPLES as f64;
        let blocked = cone.contains(speed * DVec2::new(angle.cos(), angle.sin()));
        let deep_inside = out
            .iter()
            .any(|&(a0, a1)| angle > a0 + MARGIN && angle < a1 - MARGIN);
        let far_outside = out
            .iter()
            .all(|&(a0, a1)| angle < a0 - MARGIN || angle > a1 + MARGIN);
        if deep_inside {
            prop_assert!(blocked, "{angle} inside {:?} but free", out);
        }
        if far_outside {
            prop_assert!(!blocked, "{angle} outside {:?} but blocked", out);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    /// The union computed in batches is exactly (bit for bit) the merge of each cone's sectors,
    /// for up to 20 cones: more than one batch, and cones whose sectors wrap around +x.
    #[test]
    fn blocked_sectors_union_is_the_merge_of_each_cones_sectors(
        cones in prop::collection::vec(cone(), 0..20),
        speed in 0.0..3.0f64,
    ) {
        union_is_merge_of_each(&cones, speed)?;
    }

    /// As above, for a crowd ahead, as an agent at a crowd's edge sees it: most cones after the
    /// first batch lie inside the union of the nearer ones and are left out, which must change
    /// nothing. A cone whose circle passes through a tangent point sits among them.
    #[test]
    fn blocked_sectors_union_of_a_crowd_ahead_is_the_merge_of_each_cones_sectors(
        near in prop::collection::vec(crowd_cone(), 8..12),
        far in prop::collection::vec(crowd_cone(), 1..12),
        (odd, speed) in cone_through_tangent_point(),
    ) {
        let mut cones = near;
        cones.push(odd);
        cones.extend(far);
        union_is_merge_of_each(&cones, speed)?;
    }
}

/// `blocked_sectors_union` of `cones` is, bit for bit, the merge of each cone's sectors.
fn union_is_merge_of_each(cones: &[RvoCone], speed: f64) -> Result<(), TestCaseError> {
    let (mut each, mut one) = (IntervalBuf::new(), IntervalBuf::new());
    for cone in cones {
        cone.blocked_sectors(speed, &mut one).unwrap();
        each.extend_from_slice(&one);
    }
    vrvo_vo::merge_intervals(&mut each);
    let mut union = IntervalBuf::new();
    vrvo_vo::blocked_sectors_union(cones, speed, &mut union).unwrap();
    prop_assert_eq!(union, each);
    Ok(())
}

/// A reciprocal cone of a neighbour ahead (within about 45° of +x, 0.6 to 4 m away), both agents
/// moving at up to 2 m/s.
fn crowd_cone() -> impl Strategy<Value = RvoCone> {
    (
        -0.8..0.8f64,
        0.6..4.0f64,
        0.4..0.6f64,
        0.5..3.0f64,
        vec2(2.0),
        vec2(2.0),
    )
        .prop_map(|(angle, dist, r, tau, vi, vj)| {
            RvoCone::reciprocal(dist * DVec2::from_angle(angle), r, tau, vi, vj).unwrap()
        })
}
