//! The closest approach of two motions of one step, for the continuous-time safety monitor.

use glam::DVec2;

use crate::motion::{cubic_roots_in, piece_at, StepMotion};

/// How close (m) the closest approach of motions with an [arc](StepMotion::Arc) is to the exact
/// one: the search stops refining once its lower bound is within this of the least distance found.
pub const APPROACH_TOLERANCE: f64 = 1e-10;

/// The most intervals the search over arcs examines; beyond it the answer is its lower bound
/// (never above the true closest approach, so no contact is missed).
const MAX_INTERVALS: usize = 1 << 14;

impl StepMotion {
    /// The closest approach of two motions of the same step: `(distance, time)`, centre to centre
    /// (m, s). Exact up to rounding for polynomial motions: on each polynomial piece the squared
    /// distance is a quartic in `t`, minimised at the piece ends or at a real root of its cubic
    /// derivative. With an [arc](StepMotion::Arc) (not polynomial), within
    /// [`APPROACH_TOLERANCE`] and never above the true distance: a branch and bound over the step,
    /// each interval bounded below by the closest approach of the motions' local quadratics less
    /// their Taylor remainders (`|v| ω² h³ / 6` on a half-width `h`), and above by the true
    /// distance at that instant.
    pub fn closest_approach(&self, other: &StepMotion) -> (f64, f64) {
        let (pa, na) = self.pieces();
        let (pb, nb) = other.pieces();
        let end = self.duration().min(other.duration());
        let mut cuts = [0.0, end, end, end, end];
        let mut k = 1;
        for p in pa[..na].iter().chain(&pb[..nb]) {
            if p.t0 > 0.0 && p.t0 < end {
                cuts[k] = p.t0;
                k += 1;
            }
        }
        cuts[k] = end;
        let cuts = &mut cuts[..=k];
        cuts.sort_by(f64::total_cmp);
        if self.arc().is_some() || other.arc().is_some() {
            let (d, t) = self.approach_by_bounds(other, cuts);
            return (d.max(0.0), t);
        }
        let mut best = (f64::INFINITY, 0.0);
        for w in cuts.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            let mid = 0.5 * (t0 + t1);
            let a = piece_at(&pa[..na], mid);
            let b = piece_at(&pb[..nb], mid);
            let r = [a.c[0] - b.c[0], a.c[1] - b.c[1], a.c[2] - b.c[2]];
            let (d2, t) = quadratic_min(r, t0, t1);
            if d2 < best.0 {
                best = (d2, t);
            }
        }
        (best.0.sqrt(), best.1)
    }

    /// The quadratic in absolute time that follows the motion on `[t0, t1]`, and how far from it
    /// the motion may be there (m): exact for polynomial pieces, a Taylor expansion at the middle
    /// for an arc.
    fn local_quadratic(&self, t0: f64, t1: f64) -> ([DVec2; 3], f64) {
        let (mid, half) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
        match self.arc() {
            Some(a) => a.taylor(mid, half),
            None => {
                let (pieces, n) = self.pieces();
                (piece_at(&pieces[..n], mid).c, 0.0)
            }
        }
    }

    fn approach_by_bounds(&self, other: &StepMotion, cuts: &[f64]) -> (f64, f64) {
        minimise_by_bounds(cuts, |t0, t1| {
            let (a, ea) = self.local_quadratic(t0, t1);
            let (b, eb) = other.local_quadratic(t0, t1);
            let r = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
            let (d2, t) = quadratic_min(r, t0, t1);
            let lower = d2.sqrt() - ea - eb;
            (lower, self.position_at(t).distance(other.position_at(t)), t)
        })
    }
}

/// The least value of a function of time over the intervals between consecutive `cuts` (s), by a
/// best-first branch and bound: `bound(t0, t1)` gives a lower bound of the function on
/// `[t0, t1]`, a value it takes there and a label of that value (for the closest approach, its
/// instant). The interval of least lower bound is split in halves until that bound is within
/// [`APPROACH_TOLERANCE`] of the least value found; after `MAX_INTERVALS` intervals, the least
/// lower bound left is the answer (never above the true least value). Returns the least value
/// and its label.
pub fn minimise_by_bounds<T: Copy>(
    cuts: &[f64],
    mut bound: impl FnMut(f64, f64) -> (f64, f64, T),
) -> (f64, T) {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    /// An interval ordered by its lower bound.
    struct Open(f64, f64, f64);
    impl PartialEq for Open {
        fn eq(&self, o: &Self) -> bool {
            self.0.total_cmp(&o.0).is_eq()
        }
    }
    impl Eq for Open {}
    impl PartialOrd for Open {
        fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(o))
        }
    }
    impl Ord for Open {
        fn cmp(&self, o: &Self) -> std::cmp::Ordering {
            self.0.total_cmp(&o.0)
        }
    }
    // The least value found and its label, and the intervals still open.
    let mut best: Option<(f64, T)> = None;
    let mut open = BinaryHeap::new();
    let mut pending: Vec<(f64, f64)> = cuts.windows(2).map(|w| (w[0], w[1])).collect();
    let mut examined = 0;
    loop {
        for (t0, t1) in pending.drain(..) {
            examined += 1;
            let (lower, value, label) = bound(t0, t1);
            if best.is_none_or(|(b, _)| value < b) {
                best = Some((value, label));
            }
            open.push(Reverse(Open(lower, t0, t1)));
        }
        let (Some(Reverse(Open(lower, t0, t1))), Some((value, label))) = (open.pop(), best) else {
            return best.unwrap_or((f64::INFINITY, bound(0.0, 0.0).2));
        };
        if lower >= value - APPROACH_TOLERANCE {
            return (value, label);
        }
        let mid = 0.5 * (t0 + t1);
        if examined >= MAX_INTERVALS || mid <= t0 || mid >= t1 {
            return (lower, label);
        }
        pending.extend([(t0, mid), (mid, t1)]);
    }
}

/// The least `|r(t)|²` of `r(t) = r0 + r1 t + r2 t²` over `[t0, t1]`, and when: at an end or at a
/// real root of `d/dt |r|² / 2 = r · r'`, a cubic.
fn quadratic_min(r: [DVec2; 3], t0: f64, t1: f64) -> (f64, f64) {
    let dist2 = |t: f64| (r[0] + r[1] * t + r[2] * t * t).length_squared();
    // d/dt |r|² / 2 = r · r' = c0 + c1 t + c2 t² + c3 t³.
    let cubic = [
        r[0].dot(r[1]),
        r[1].dot(r[1]) + 2.0 * r[0].dot(r[2]),
        3.0 * r[1].dot(r[2]),
        2.0 * r[2].dot(r[2]),
    ];
    let mut best = (f64::INFINITY, 0.0);
    let mut consider = |t: f64| {
        let d2 = dist2(t);
        if d2 < best.0 {
            best = (d2, t);
        }
    };
    consider(t0);
    consider(t1);
    for t in cubic_roots_in(cubic, t0, t1).into_iter().flatten() {
        consider(t);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense(a: &StepMotion, b: &StepMotion) -> f64 {
        (0..=200_000)
            .map(|k| {
                let t = a.duration() * k as f64 / 200_000.0;
                a.position_at(t).distance(b.position_at(t))
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn the_closest_approach_of_two_arcs_is_the_true_one_not_the_chords() {
        // Two robots turning towards each other: their chords stay 0.2 m apart, their arcs touch.
        let a = StepMotion::Arc {
            start: DVec2::new(-1.0, 0.0),
            heading: 0.0,
            speed: 1.0,
            angular_speed: 1.0,
            duration: 2.0,
        };
        let b = StepMotion::Arc {
            start: DVec2::new(1.0, 0.0),
            heading: std::f64::consts::PI,
            speed: 1.0,
            angular_speed: -1.0,
            duration: 2.0,
        };
        let (d, _) = a.closest_approach(&b);
        let sampled = dense(&a, &b);
        assert!(d <= sampled + 1e-12 && sampled - d < 1e-8, "{d} {sampled}");
        let chord = |m: &StepMotion| (m.position_at(0.0), m.position_at(2.0));
        let ((a0, a1), (b0, b1)) = (chord(&a), chord(&b));
        let chord_gap = (0..=1000)
            .map(|k| {
                let s = k as f64 / 1000.0;
                (a0.lerp(a1, s)).distance(b0.lerp(b1, s))
            })
            .fold(f64::INFINITY, f64::min);
        assert!(chord_gap > d + 0.1, "chords {chord_gap}, arcs {d}");
    }

    #[test]
    fn an_arc_beside_a_braking_motion_matches_dense_sampling() {
        let a = StepMotion::Arc {
            start: DVec2::new(0.0, 0.0),
            heading: 0.4,
            speed: 0.8,
            angular_speed: -2.5,
            duration: 1.0,
        };
        let b = StepMotion::Braking {
            start: DVec2::new(0.9, 0.1),
            velocity: DVec2::new(-0.6, 0.2),
            decel: 1.0,
            duration: 1.0,
        };
        let (d, t) = a.closest_approach(&b);
        let sampled = dense(&a, &b);
        assert!(d <= sampled + 1e-12 && sampled - d < 1e-8, "{d} {sampled}");
        assert!((a.position_at(t).distance(b.position_at(t)) - d).abs() < 1e-9);
    }
}
