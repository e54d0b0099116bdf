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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn blocked_directions_agree_with_dense_sampling_of_contains(cone in cone(), speed in 0.0..3.0f64) {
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
            let deep_inside = out.iter().any(|&(a0, a1)| angle > a0 + MARGIN && angle < a1 - MARGIN);
            let far_outside = out.iter().all(|&(a0, a1)| angle < a0 - MARGIN || angle > a1 + MARGIN);
            if deep_inside {
                prop_assert!(blocked, "{angle} inside {:?} but free", out);
            }
            if far_outside {
                prop_assert!(!blocked, "{angle} outside {:?} but blocked", out);
            }
        }
    }
}
