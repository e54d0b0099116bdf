//! Tests of the parent module.

use super::clearance_text;

#[test]
fn a_clearance_within_the_collision_tolerance_prints_as_touching_not_negative() {
    let touching = "0.0000 m (touching, within the monitor's 1e-9 m tolerance)";
    for c in [-5.551115123125783e-17, 0.0, -1e-9, 1e-9, 3e-12] {
        assert_eq!(clearance_text(c), touching, "{c}");
    }
    assert_eq!(
        clearance_text(-2e-9),
        "-2.0e-9 m (overlapping: a collision)"
    );
    assert_eq!(
        clearance_text(-0.3725),
        "-0.3725 m (overlapping: a collision)"
    );
    assert_eq!(clearance_text(4.2e-6), "4.2e-6 m");
    assert_eq!(clearance_text(0.1017), "0.1017 m");
}
