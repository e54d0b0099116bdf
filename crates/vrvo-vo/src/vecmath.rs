//! Vector arithmetic in the exact form RVO2's `Vector2.h` uses, so that the port rounds the same
//! way (in f64 instead of f32).

use glam::DVec2;

/// RVO2's `det(a, b) = a.x b.y - a.y b.x` (the 2-D cross product).
#[inline]
pub(crate) fn det(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// RVO2's `v / s`: multiplies by the reciprocal (glam's `/` divides each component).
#[inline]
pub(crate) fn div(v: DVec2, s: f64) -> DVec2 {
    let inv = 1.0 / s;
    DVec2::new(v.x * inv, v.y * inv)
}

/// RVO2's `normalize(v) = v / abs(v)`. Gives NaN for the zero vector, as RVO2 does; callers guard
/// the cases where the zero vector can occur.
#[inline]
pub(crate) fn normalize(v: DVec2) -> DVec2 {
    div(v, v.dot(v).sqrt())
}

/// `normalize(v)`, or `fallback` when `v` is zero (where RVO2 would produce NaN).
#[inline]
pub(crate) fn normalize_or(v: DVec2, fallback: DVec2) -> DVec2 {
    let len_sq = v.dot(v);
    if len_sq > 0.0 {
        div(v, len_sq.sqrt())
    } else {
        fallback
    }
}
