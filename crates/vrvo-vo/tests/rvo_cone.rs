//! The truncated RVO cone (Eq. 2), the speed rule (Eq. 9) and blocked intervals on hand-computed
//! cases.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vrvo_vo::{IntervalBuf, RvoCone, SpeedRule, VoError};

/// Eq. 2 evaluated directly: `min over t in [0, tau] of |t w - p|` is reached at
/// `t = clamp(w·p / |w|², 0, tau)`; return that distance minus `R` (<= 0: inside).
fn eq2_margin(w: DVec2, p: DVec2, r: f64, tau: f64) -> f64 {
    let ww = w.length_squared();
    let t = if ww > 0.0 {
        (w.dot(p) / ww).clamp(0.0, tau)
    } else {
        0.0
    };
    (t * w - p).length() - r
}

#[test]
fn cone_membership_is_eq2_on_random_relative_velocities() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut inside = 0;
    let mut checked = 0;
    for _ in 0..200 {
        let p = DVec2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
        let r = rng.random_range(0.05..1.5);
        let tau = rng.random_range(0.3..5.0);
        if p.length() <= r {
            continue;
        }
        let cone = RvoCone::non_reactive(p, r, tau, DVec2::ZERO).unwrap();
        for _ in 0..500 {
            let w = DVec2::new(rng.random_range(-6.0..6.0), rng.random_range(-6.0..6.0));
            let margin = eq2_margin(w, p, r, tau);
            // Points within 1e-9 of the boundary can go either way in floating point.
            if margin.abs() < 1e-9 * (1.0 + w.length() * tau) {
                continue;
            }
            assert_eq!(
                cone.contains_relative(w),
                margin < 0.0,
                "p {p:?} R {r} tau {tau} w {w:?} margin {margin:e}"
            );
            inside += usize::from(margin < 0.0);
            checked += 1;
        }
    }
    assert!(
        inside > checked / 20,
        "too few points inside: {inside} of {checked}"
    );
}

#[test]
fn reciprocal_cone_tests_twice_the_velocity_minus_both_current_velocities() {
    let (vi, vj) = (DVec2::new(0.3, -0.2), DVec2::new(-0.5, 0.1));
    let cone = RvoCone::reciprocal(DVec2::new(2.0, 0.0), 0.5, 2.0, vi, vj).unwrap();
    let plain = RvoCone::non_reactive(DVec2::new(2.0, 0.0), 0.5, 2.0, DVec2::ZERO).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..1000 {
        let v = DVec2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
        let w = 2.0 * v - (vi + vj);
        assert!((cone.relative_velocity(v) - w).length() < 1e-12);
        assert_eq!(cone.contains(v), plain.contains_relative(w));
    }
}

#[test]
fn non_reactive_cone_tests_the_velocity_relative_to_the_obstacle() {
    let vj = DVec2::new(1.0, 0.0);
    let cone = RvoCone::non_reactive(DVec2::new(2.0, 0.0), 0.5, 2.0, vj).unwrap();
    // Following the obstacle at its own speed never closes the gap.
    assert!(!cone.contains(vj));
    // Going 1 m/s faster than it, straight at it, arrives within 2 s (gap 1.5 m).
    assert!(cone.contains(vj + DVec2::new(1.0, 0.0)));
    // 0.7 m/s faster does not (1.4 m in 2 s).
    assert!(!cone.contains(vj + DVec2::new(0.7, 0.0)));
}

#[test]
fn cone_boundary_is_closed() {
    // p = (2, 0), R = 1, tau = 2: the cut-off disc is D((1, 0), 0.5); its back point (0.5, 0) and a
    // point on the left leg beyond the chord are in the cone.
    let cone = RvoCone::non_reactive(DVec2::new(2.0, 0.0), 1.0, 2.0, DVec2::ZERO).unwrap();
    assert!(cone.contains_relative(DVec2::new(0.5, 0.0)));
    let leg = DVec2::new(30f64.to_radians().cos(), 30f64.to_radians().sin());
    assert!(cone.contains_relative(3.0 * leg));
    assert!(!cone.contains_relative(3.0 * leg + DVec2::new(-1e-9, 1e-9)));
}

#[test]
fn overlapping_discs_block_exactly_the_approaching_relative_velocities() {
    let cone = RvoCone::non_reactive(DVec2::new(0.3, 0.0), 0.5, 2.0, DVec2::ZERO).unwrap();
    assert!(cone.is_overlapping());
    assert!(cone.contains(DVec2::new(0.1, 5.0)));
    assert!(!cone.contains(DVec2::new(0.0, 5.0))); // keeps the distance (to first order)
    assert!(!cone.contains(DVec2::new(-0.1, 0.0)));
    let coincident = RvoCone::non_reactive(DVec2::ZERO, 0.5, 2.0, DVec2::ZERO).unwrap();
    assert!(!coincident.contains(DVec2::new(1.0, 1.0)));
}

#[test]
fn invalid_cone_parameters_are_errors_not_panics() {
    let ok = DVec2::new(2.0, 0.0);
    assert!(matches!(
        RvoCone::non_reactive(ok, 0.5, 0.0, DVec2::ZERO),
        Err(VoError::NotPositive { name: "tau", .. })
    ));
    assert!(RvoCone::non_reactive(ok, -0.1, 1.0, DVec2::ZERO).is_err());
    assert!(RvoCone::non_reactive(DVec2::new(f64::NAN, 0.0), 0.5, 1.0, DVec2::ZERO).is_err());
    assert!(RvoCone::reciprocal(ok, 0.5, 1.0, DVec2::splat(f64::INFINITY), DVec2::ZERO).is_err());
    assert!(SpeedRule::paper(-1.0).is_err());
    assert!(SpeedRule::fast(2.0, 0.0).is_err());
    assert!(SpeedRule::new(2.0, 1.0, f64::NAN).is_err());
    let cone = RvoCone::non_reactive(ok, 0.5, 1.0, DVec2::ZERO).unwrap();
    let mut out = IntervalBuf::new();
    let rule = SpeedRule::paper(2.0).unwrap();
    assert!(cone
        .blocked_intervals(DVec2::new(f64::NAN, 0.0), ok, &rule, &mut out)
        .is_err());
}

#[test]
fn paper_speed_rule_jumps_to_full_speed_beyond_one_metre() {
    let rule = SpeedRule::paper(2.0).unwrap();
    assert_eq!(rule.speed(0.5), 0.5);
    assert_eq!(rule.speed(1.0), 1.0);
    assert_eq!(rule.speed(1.0 + 1e-12), 2.0);
    assert_eq!(rule.linear_radius(), 1.0);
    assert_eq!(rule.velocity(DVec2::ZERO), DVec2::ZERO);
    // With v_max below 1 m/s the rule saturates before 1 m, continuously.
    let slow = SpeedRule::paper(0.5).unwrap();
    assert_eq!(slow.speed(0.7), 0.5);
    assert_eq!(slow.linear_radius(), 0.5);
}

#[test]
fn fast_speed_rule_reaches_the_point_in_one_step_or_runs_at_full_speed() {
    let rule = SpeedRule::fast(2.0, 0.1).unwrap();
    assert!((rule.speed(0.05) - 0.5).abs() < 1e-12);
    assert_eq!(rule.speed(0.3), 2.0);
    assert!((rule.linear_radius() - 0.2).abs() < 1e-12);
    let v = rule.velocity(DVec2::new(3.0, 4.0));
    assert!((v - DVec2::new(1.2, 1.6)).length() < 1e-12);
}

fn single(out: &IntervalBuf) -> (f64, f64) {
    assert_eq!(out.len(), 1, "{out:?}");
    out[0]
}

fn assert_close(got: (f64, f64), want: (f64, f64)) {
    assert!(
        (got.0 - want.0).abs() < 1e-12 && (got.1 - want.1).abs() < 1e-12,
        "got {got:?}, want {want:?}"
    );
}

#[test]
fn saturated_edge_is_blocked_where_its_direction_is_within_the_cone_half_angle() {
    // p = (2, 0), R = 1: half-angle 30 degrees. Speed 2 m/s is beyond the chord (0.75 m/s).
    let cone = RvoCone::non_reactive(DVec2::new(2.0, 0.0), 1.0, 2.0, DVec2::ZERO).unwrap();
    let rule = SpeedRule::fast(2.0, 0.1).unwrap();
    let mut out = IntervalBuf::new();
    cone.blocked_intervals(DVec2::new(1.0, -1.0), DVec2::new(1.0, 1.0), &rule, &mut out)
        .unwrap();
    let h = 0.5 * 30f64.to_radians().tan();
    assert_close(single(&out), (0.5 - h, 0.5 + h));
}

#[test]
fn slow_saturated_edge_is_blocked_only_where_it_meets_the_cut_off_disc() {
    // Speed 0.6 m/s: the circle |w| = 0.6 meets the cut-off circle |w - (1, 0)| = 0.5 where
    // cos(theta) = 1.11 / 1.2, and stays behind the chord (0.75 m/s).
    let cone = RvoCone::non_reactive(DVec2::new(2.0, 0.0), 1.0, 2.0, DVec2::ZERO).unwrap();
    let rule = SpeedRule::fast(0.6, 0.1).unwrap();
    let mut out = IntervalBuf::new();
    cone.blocked_intervals(DVec2::new(1.0, -1.0), DVec2::new(1.0, 1.0), &rule, &mut out)
        .unwrap();
    let theta = (1.11f64 / 1.2).acos();
    let h = 0.5 * theta.tan();
    assert_close(single(&out), (0.5 - h, 0.5 + h));
}

#[test]
fn linear_edge_is_blocked_across_the_legs_and_across_the_cut_off_disc() {
    // v = d (gain 1 /s, no saturation within reach), tau = 1: the cone of D((2, 0), 1) itself.
    let cone = RvoCone::non_reactive(DVec2::new(2.0, 0.0), 1.0, 1.0, DVec2::ZERO).unwrap();
    let rule = SpeedRule::new(100.0, 1.0, f64::INFINITY).unwrap();
    let mut out = IntervalBuf::new();
    // x = 2 is beyond the chord (1.5): blocked between the legs, |y| <= 2 tan 30.
    cone.blocked_intervals(DVec2::new(2.0, -2.0), DVec2::new(2.0, 2.0), &rule, &mut out)
        .unwrap();
    let h = 2.0 * 30f64.to_radians().tan() / 4.0;
    assert_close(single(&out), (0.5 - h, 0.5 + h));
    // x = 1.2 is behind the chord: blocked inside the disc, |y| <= 0.6.
    cone.blocked_intervals(DVec2::new(1.2, -2.0), DVec2::new(1.2, 2.0), &rule, &mut out)
        .unwrap();
    assert_close(single(&out), (0.35, 0.65));
}

#[test]
fn paper_rule_discontinuity_at_one_metre_starts_a_blocked_interval() {
    // Along the axis the cone blocks speeds >= (|p| - R) / tau = 1.8 / 1.5 = 1.2 m/s. On the radial
    // edge from 0.5 m to 1.5 m the paper's rule commands |d| m/s up to 1 m, then 2 m/s.
    let cone = RvoCone::non_reactive(DVec2::new(2.0, 0.0), 0.2, 1.5, DVec2::ZERO).unwrap();
    let rule = SpeedRule::paper(2.0).unwrap();
    let mut out = IntervalBuf::new();
    cone.blocked_intervals(DVec2::new(0.5, 0.0), DVec2::new(1.5, 0.0), &rule, &mut out)
        .unwrap();
    assert_close(single(&out), (0.5, 1.0));
}

#[test]
fn edge_through_the_origin_is_blocked_on_the_side_facing_the_cone() {
    let cone = RvoCone::non_reactive(DVec2::new(2.0, 0.0), 1.0, 2.0, DVec2::ZERO).unwrap();
    let rule = SpeedRule::fast(2.0, 0.1).unwrap();
    let mut out = IntervalBuf::new();
    // d(t) = (-1 + 2t, 0). Linear within 0.2 m (v = 10 d), blocked from v.x = 0.5 (the back of the
    // cut-off disc), i.e. from x = 0.05, t = 0.525; saturated (2 m/s along +x) beyond.
    cone.blocked_intervals(DVec2::new(-1.0, 0.0), DVec2::new(1.0, 0.0), &rule, &mut out)
        .unwrap();
    assert_close(single(&out), (0.525, 1.0));
}

#[test]
fn zero_length_edge_is_blocked_everywhere_or_nowhere() {
    let cone = RvoCone::non_reactive(DVec2::new(2.0, 0.0), 1.0, 2.0, DVec2::ZERO).unwrap();
    let rule = SpeedRule::fast(2.0, 0.1).unwrap();
    let mut out = IntervalBuf::new();
    let ahead = DVec2::new(1.0, 0.0);
    cone.blocked_intervals(ahead, ahead, &rule, &mut out)
        .unwrap();
    assert_eq!(out.as_slice(), &[(0.0, 1.0)]);
    let behind = DVec2::new(-1.0, 0.0);
    cone.blocked_intervals(behind, behind, &rule, &mut out)
        .unwrap();
    assert!(out.is_empty());
}

#[test]
fn overlapping_neighbour_blocks_the_half_of_an_edge_that_approaches_it() {
    let cone = RvoCone::non_reactive(DVec2::new(0.3, 0.0), 0.5, 2.0, DVec2::ZERO).unwrap();
    let rule = SpeedRule::fast(2.0, 0.1).unwrap();
    let mut out = IntervalBuf::new();
    cone.blocked_intervals(DVec2::new(-1.0, 1.0), DVec2::new(1.0, 1.0), &rule, &mut out)
        .unwrap();
    assert_close(single(&out), (0.5, 1.0));
}

#[test]
fn saturated_circle_crossing_the_cone_twice_gives_two_intervals() {
    // An obstacle moving at v_j = (0, -3): w = v - v_j lies on the circle of radius 2 around
    // (0, 3). The axis of p = (1, 3) passes 0.95 from that centre, so the wedge (half-angle 10.9
    // degrees) crosses the circle in two arcs.
    let vj = DVec2::new(0.0, -3.0);
    let cone = RvoCone::non_reactive(DVec2::new(1.0, 3.0), 0.6, 100.0, vj).unwrap();
    let rule = SpeedRule::fast(2.0, 0.01).unwrap();
    // A big square around the agent, traversed edge by edge, covers every direction once.
    let corners = [
        DVec2::new(5.0, -5.0),
        DVec2::new(5.0, 5.0),
        DVec2::new(-5.0, 5.0),
        DVec2::new(-5.0, -5.0),
    ];
    let mut out = IntervalBuf::new();
    let mut pieces = 0;
    for k in 0..4 {
        cone.blocked_intervals(corners[k], corners[(k + 1) % 4], &rule, &mut out)
            .unwrap();
        for &(t0, t1) in &out {
            // Interior points are blocked, points just outside are not.
            let d = |t: f64| corners[k] + t * (corners[(k + 1) % 4] - corners[k]);
            assert!(cone.contains(rule.velocity(d(0.5 * (t0 + t1)))));
            if t0 > 1e-6 {
                assert!(!cone.contains(rule.velocity(d(t0 - 1e-6))));
            }
            if t1 < 1.0 - 1e-6 {
                assert!(!cone.contains(rule.velocity(d(t1 + 1e-6))));
            }
        }
        pieces += out.len();
    }
    // The two arcs of directions; a corner may split one of them across two edges.
    assert!((2..=3).contains(&pieces), "{pieces} pieces");
}
