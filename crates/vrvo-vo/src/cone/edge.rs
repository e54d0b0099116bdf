//! The exact blocked parameter intervals of a cell edge.

use glam::DVec2;

use super::sectors::{push_merged, unit_roots};
use super::*;

impl RvoCone {
    /// The exact parameter intervals of an edge where the commanded velocity lies in the cone.
    ///
    /// The edge has end points `a` and `b` (m) given **relative to `p_i`**, so the offset of the
    /// point at parameter `t` is `d(t) = a + t (b - a)`, `t in [0, 1]`. `out` is cleared and receives
    /// the sorted, merged, disjoint closed intervals `[t0, t1]` of `[0, 1]` on which
    /// `self.contains(rule.velocity(d(t)))` holds.
    ///
    /// Closed form, no sampling: the edge is split where `|d(t)|` crosses
    /// [`SpeedRule::linear_radius`] (a quadratic). Where the speed is linear the relative velocity
    /// runs along a segment, and its crossings with the two legs, the chord and the cut-off circle
    /// are linear or quadratic in `t`. Where the speed is saturated it runs on a circle; its crossings
    /// with the same curves are directions `u` with `n·u = gamma`, mapped back to `t` by the (monotone)
    /// direction of `d(t)`. Between consecutive crossings membership is constant and is decided at
    /// the midpoint. Reported intervals are closures: an interval whose end is a jump of the paper's
    /// rule, or an open boundary (overlapping discs), includes its end point; isolated tangency
    /// points (zero length) are not reported.
    ///
    /// Edges of zero length are blocked everywhere or nowhere. Errors if `a` or `b` is not finite.
    ///
    /// ```
    /// use glam::DVec2;
    /// use vrvo_vo::{IntervalBuf, RvoCone, SpeedRule};
    /// // A static obstacle 2 m ahead (combined radius 1 m): the cone's half-angle is 30 degrees.
    /// let cone = RvoCone::non_reactive(DVec2::new(2.0, 0.0), 1.0, 2.0, DVec2::ZERO)?;
    /// let rule = SpeedRule::fast(2.0, 0.1)?;
    /// let mut out = IntervalBuf::new();
    /// // A vertical edge 1 m ahead: blocked where the direction is within 30 degrees of +x.
    /// cone.blocked_intervals(DVec2::new(1.0, -1.0), DVec2::new(1.0, 1.0), &rule, &mut out)?;
    /// let half = 0.5 * (30f64).to_radians().tan();
    /// assert_eq!(out.len(), 1);
    /// assert!((out[0].0 - (0.5 - half)).abs() < 1e-12 && (out[0].1 - (0.5 + half)).abs() < 1e-12);
    /// # Ok::<(), vrvo_vo::VoError>(())
    /// ```
    pub fn blocked_intervals(
        &self,
        a: DVec2,
        b: DVec2,
        rule: &SpeedRule,
        out: &mut IntervalBuf,
    ) -> Result<(), VoError> {
        out.clear();
        finite_vec("a", a)?;
        finite_vec("b", b)?;
        let e = b - a;
        let ee = e.length_squared();
        if ee == 0.0 {
            if self.contains(rule.velocity(a)) {
                out.push((0.0, 1.0));
            }
            return Ok(());
        }

        // Split [0, 1] where |a + t e| = rho: linear speed inside, saturated outside.
        let rho = rule.linear_radius();
        let mut pieces: SmallVec<[(f64, f64, bool); 3]> = SmallVec::new();
        if rho.is_infinite() {
            pieces.push((0.0, 1.0, true));
        } else {
            let half_b = a.dot(e);
            let c = a.length_squared() - rho * rho;
            let disc = half_b * half_b - ee * c;
            if disc <= 0.0 {
                pieces.push((0.0, 1.0, false));
            } else {
                let q = -(half_b + half_b.signum() * disc.sqrt());
                let (r1, r2) = (q / ee, c / q);
                let (t1, t2) = (r1.min(r2), r1.max(r2));
                if t1 > 0.0 {
                    pieces.push((0.0, t1.min(1.0), false));
                }
                let (lo, hi) = (t1.max(0.0), t2.min(1.0));
                if lo < hi {
                    pieces.push((lo, hi, true));
                }
                if t2 < 1.0 {
                    pieces.push((t2.max(0.0), 1.0, false));
                }
            }
        }

        let mut ts = Breakpoints::new();
        for &(lo, hi, linear) in &pieces {
            if hi <= lo {
                continue;
            }
            ts.clear();
            ts.push(lo);
            ts.push(hi);
            if linear {
                self.linear_breakpoints(a, e, rule.gain(), lo, hi, &mut ts);
            } else {
                self.saturated_breakpoints(a, e, rule.max_speed(), lo, hi, &mut ts);
            }
            ts.sort_unstable_by(f64::total_cmp);
            for pair in ts.windows(2) {
                let (t0, t1) = (pair[0], pair[1]);
                if t1 <= t0 {
                    continue;
                }
                let d = a + 0.5 * (t0 + t1) * e;
                let v = if linear {
                    rule.gain() * d
                } else {
                    let len = d.length();
                    if len > 0.0 {
                        d * (rule.max_speed() / len)
                    } else {
                        DVec2::ZERO
                    }
                };
                if self.contains(v) {
                    push_merged(out, t0, t1);
                }
            }
        }
        Ok(())
    }

    /// Crossings of the segment `w(t) = scale gain (a + t e) - offset` with the cone's boundary
    /// curves (full lines and the full cut-off circle; extra crossings only refine the split).
    fn linear_breakpoints(
        &self,
        a: DVec2,
        e: DVec2,
        gain: f64,
        lo: f64,
        hi: f64,
        ts: &mut Breakpoints,
    ) {
        let w0 = self.scale * gain * a - self.offset;
        let w1 = self.scale * gain * e;
        let mut add = |t: f64| {
            if t > lo && t < hi {
                ts.push(t);
            }
        };
        let mut line = |n: DVec2, h: f64| {
            let den = n.dot(w1);
            if den != 0.0 {
                add((h - n.dot(w0)) / den);
            }
        };
        match self.shape {
            Shape::Truncated {
                axis,
                left_normal,
                right_normal,
                chord,
                center,
                radius,
                ..
            } => {
                line(left_normal, 0.0);
                line(right_normal, 0.0);
                line(axis, chord);
                // |w0 - c + t w1|² = r²
                let f = w0 - center;
                let qa = w1.length_squared();
                let half_b = f.dot(w1);
                let qc = f.length_squared() - radius * radius;
                let disc = half_b * half_b - qa * qc;
                if qa > 0.0 && disc >= 0.0 {
                    let q = -(half_b + half_b.signum() * disc.sqrt());
                    if q != 0.0 {
                        add(q / qa);
                        add(qc / q);
                    } else {
                        add(0.0);
                    }
                }
            }
            Shape::Overlapping { normal } => line(normal, 0.0),
        }
    }

    /// Crossings of the circle `w(u) = scale max_speed u - offset` (u the unit direction of `d(t)`)
    /// with the cone's boundary curves, mapped back to `t`, plus the closest approach of the edge's
    /// line to the origin (where the direction flips if the line passes through it).
    fn saturated_breakpoints(
        &self,
        a: DVec2,
        e: DVec2,
        max_speed: f64,
        lo: f64,
        hi: f64,
        ts: &mut Breakpoints,
    ) {
        let t_closest = -a.dot(e) / e.length_squared();
        if t_closest > lo && t_closest < hi {
            ts.push(t_closest);
        }
        let s = self.scale * max_speed;
        if s <= 0.0 {
            return;
        }
        // The t at which d(t) = a + t e points along the unit direction u (at most one on a piece
        // that does not contain the origin).
        let mut add_direction = |u: DVec2| {
            let den = det(u, e);
            if den != 0.0 {
                let t = -det(u, a) / den;
                if t > lo && t < hi && u.dot(a + t * e) > 0.0 {
                    ts.push(t);
                }
            }
        };
        // The unit directions u with n·u = gamma (n a unit vector).
        let mut directions = |n: DVec2, gamma: f64| {
            for u in unit_roots(n, gamma).into_iter().flatten() {
                add_direction(u);
            }
        };
        match self.shape {
            Shape::Truncated {
                axis,
                left_normal,
                right_normal,
                chord,
                center,
                radius,
                ..
            } => {
                // n·(s u - offset) = h  =>  n·u = (h + n·offset) / s
                for (n, h) in [(left_normal, 0.0), (right_normal, 0.0), (axis, chord)] {
                    directions(n, (h + n.dot(self.offset)) / s);
                }
                // |s u - q|² = r², q = offset + center  =>  u·q = (s² + |q|² - r²) / (2 s)
                let q = self.offset + center;
                let q_len = q.length();
                if q_len > 0.0 {
                    let gamma = (s * s + q_len * q_len - radius * radius) / (2.0 * s * q_len);
                    directions(q / q_len, gamma);
                }
            }
            Shape::Overlapping { normal } => {
                let len = normal.length();
                if len > 0.0 {
                    let n = normal / len;
                    directions(n, n.dot(self.offset) / s);
                }
            }
        }
    }
}
