//! Truncated RVO cones (Eq. 2 of the V-RVO paper), the speed rule that turns a cell boundary point
//! into a commanded velocity (Eq. 9), and the exact blocked parameter intervals of a cell edge.

use glam::DVec2;
use smallvec::SmallVec;

use crate::error::{finite_vec, non_negative, positive, VoError};
use crate::vecmath::det;

/// A sorted list of disjoint closed parameter intervals `[t0, t1]` within `[0, 1]`.
///
/// Inline storage for four intervals; a buffer that once held more keeps its heap capacity, so a
/// reused buffer does not allocate in the steady state.
pub type IntervalBuf = SmallVec<[(f64, f64); 4]>;

/// Breakpoints of one piece of an edge: at most 2 end points + 8 crossings + 1 closest approach.
type Breakpoints = SmallVec<[f64; 16]>;

/// The speed rule of the V-RVO controller: maps the offset `d = p - p_i` (m) of a cell boundary
/// point `p` from the agent's position `p_i` to the commanded velocity (m/s).
///
/// `speed(|d|) = max_speed` if `|d| > saturation_distance`, else `min(max_speed, gain |d|)`; the
/// direction is `d / |d|` (zero velocity at `d = 0`).
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::SpeedRule;
/// // Eq. 9 of the paper: full speed beyond 1 m, speed = distance (in m/s per m) within 1 m.
/// let paper = SpeedRule::paper(2.0)?;
/// assert_eq!(paper.velocity(DVec2::new(0.5, 0.0)), DVec2::new(0.5, 0.0));
/// assert_eq!(paper.velocity(DVec2::new(3.0, 0.0)), DVec2::new(2.0, 0.0));
/// // The faster rule: reach the point within one step of 0.1 s, capped at 2 m/s.
/// let fast = SpeedRule::fast(2.0, 0.1)?;
/// assert!((fast.velocity(DVec2::new(0.05, 0.0)) - DVec2::new(0.5, 0.0)).length() < 1e-12);
/// # Ok::<(), vrvo_vo::VoError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedRule {
    max_speed: f64,
    gain: f64,
    saturation_distance: f64,
}

impl SpeedRule {
    /// A rule with maximum speed `max_speed` (m/s, finite, >= 0), proportional gain `gain` (1/s,
    /// finite, > 0) and saturation distance `saturation_distance` (m, > 0, may be `f64::INFINITY`).
    pub fn new(max_speed: f64, gain: f64, saturation_distance: f64) -> Result<Self, VoError> {
        non_negative("max_speed", max_speed)?;
        positive("gain", gain)?;
        if saturation_distance.is_nan() || saturation_distance <= 0.0 {
            return Err(VoError::NotPositive {
                name: "saturation_distance",
                value: saturation_distance,
            });
        }
        Ok(Self {
            max_speed,
            gain,
            saturation_distance,
        })
    }

    /// The paper's rule (Eq. 9): gain 1 /s and saturation distance 1 m, so the agent moves at
    /// `max_speed` towards points farther than 1 m and at `|d|` m/s (capped at `max_speed`) otherwise.
    pub fn paper(max_speed: f64) -> Result<Self, VoError> {
        Self::new(max_speed, 1.0, 1.0)
    }

    /// The faster rule `speed = min(max_speed, |d| / dt)`: gain `1/dt` (dt in s, > 0) and no
    /// saturation distance. It reaches a point closer than `max_speed dt` in one step of `dt`.
    pub fn fast(max_speed: f64, dt: f64) -> Result<Self, VoError> {
        positive("dt", dt)?;
        Self::new(max_speed, 1.0 / dt, f64::INFINITY)
    }

    /// The maximum speed (m/s).
    pub fn max_speed(&self) -> f64 {
        self.max_speed
    }

    /// The proportional gain (1/s).
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// The saturation distance (m); `f64::INFINITY` when there is none.
    pub fn saturation_distance(&self) -> f64 {
        self.saturation_distance
    }

    /// The distance (m) up to which the speed is `gain |d|` (linear); beyond it the speed is
    /// `max_speed`. It is `min(saturation_distance, max_speed / gain)`.
    pub fn linear_radius(&self) -> f64 {
        (self.max_speed / self.gain).min(self.saturation_distance)
    }

    /// The commanded speed (m/s) towards a point at `distance` (m).
    pub fn speed(&self, distance: f64) -> f64 {
        if distance > self.saturation_distance {
            self.max_speed
        } else {
            self.max_speed.min(self.gain * distance)
        }
    }

    /// The commanded velocity (m/s) towards the offset `d` (m): `speed(|d|) d / |d|`, zero at `d = 0`.
    pub fn velocity(&self, d: DVec2) -> DVec2 {
        let len = d.length();
        if len > 0.0 {
            d * (self.speed(len) / len)
        } else {
            DVec2::ZERO
        }
    }
}

/// The geometry of the cone in relative-velocity space.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    /// `|p| > R`: the truncated cone `W ∩ (H ∪ D)` with the wedge `W` tangent to `D(p, R)`, the
    /// half-plane `H = { w : axis·w >= chord }` beyond the chord through the tangent points of the
    /// cut-off disc, and the cut-off disc `D = D(p/tau, R/tau)`.
    Truncated {
        /// `p / |p|`.
        axis: DVec2,
        /// Outward unit normal of the left leg (`W` has `left_normal·w <= 0`).
        left_normal: DVec2,
        /// Outward unit normal of the right leg (`W` has `right_normal·w <= 0`).
        right_normal: DVec2,
        /// `(|p|² - R²) / (tau |p|)` (m/s).
        chord: f64,
        /// `p / tau` (m/s).
        center: DVec2,
        /// `R / tau` (m/s).
        radius: f64,
        /// `(|p| - R) / tau` (m/s): how far along the axis the cone starts.
        near: f64,
    },
    /// `|p| <= R`: the discs already overlap. Blocked: `p·w > 0` (open half-plane).
    Overlapping {
        /// `p` (m).
        normal: DVec2,
    },
}

/// The truncated RVO cone of one neighbour (Eq. 2 of the paper):
/// `{ w : exists t in [0, tau] with t w in D(p_ji, R_ij) }`, the cone from the origin tangent to the
/// disc `D(p_ji, R_ij)`, cut off by the disc `D(p_ji / tau, R_ij / tau)`. The set is closed and convex.
///
/// A candidate velocity `v` (m/s) of agent `i` is tested through the relative velocity
/// `w = 2 v - v_i - v_j` for a neighbour that also avoids ([`RvoCone::reciprocal`], Van den Berg
/// 2008), and `w = v - v_j` for a non-reactive moving obstacle ([`RvoCone::non_reactive`]).
///
/// **Overlapping discs.** When `|p_ji| <= R_ij`, Eq. 2 holds for every `w` (take `t = 0`), which
/// would block every velocity. This crate blocks instead exactly the relative velocities that
/// approach the neighbour, `w · p_ji > 0`, and permits every velocity that keeps the distance or
/// increases it (an open half-plane; nothing is blocked when the centres coincide).
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::RvoCone;
/// // A neighbour 2 m ahead on +x, combined radius 0.5 m, horizon 2 s, both at rest.
/// let cone = RvoCone::reciprocal(DVec2::new(2.0, 0.0), 0.5, 2.0, DVec2::ZERO, DVec2::ZERO)?;
/// assert!(cone.contains(DVec2::new(1.0, 0.0)));   // w = (2, 0): head-on
/// assert!(!cone.contains(DVec2::new(0.0, 1.0)));  // sideways
/// assert!(!cone.contains(DVec2::new(0.3, 0.0)));  // too slow to arrive within 2 s
/// # Ok::<(), vrvo_vo::VoError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RvoCone {
    rel_pos: DVec2,
    combined_radius: f64,
    tau: f64,
    /// `w = scale v - offset`.
    scale: f64,
    offset: DVec2,
    shape: Shape,
}

impl RvoCone {
    /// The reciprocal cone of a neighbour that also avoids: `w = 2 v - v_i - v_j`.
    ///
    /// `rel_pos = p_j - p_i` (m), `combined_radius = R_i + R_j` (m, >= 0), `tau` the time horizon
    /// (s, > 0), `v_i` and `v_j` the current velocities (m/s). All finite.
    #[inline]
    pub fn reciprocal(
        rel_pos: DVec2,
        combined_radius: f64,
        tau: f64,
        v_i: DVec2,
        v_j: DVec2,
    ) -> Result<Self, VoError> {
        finite_vec("v_i", v_i)?;
        finite_vec("v_j", v_j)?;
        Self::build(rel_pos, combined_radius, tau, 2.0, v_i + v_j)
    }

    /// The plain velocity obstacle of a non-reactive moving obstacle: `w = v - v_j`.
    ///
    /// `rel_pos = p_j - p_i` (m), `combined_radius` (m, >= 0), `tau` (s, > 0), `v_j` the obstacle's
    /// velocity (m/s). All finite.
    pub fn non_reactive(
        rel_pos: DVec2,
        combined_radius: f64,
        tau: f64,
        v_j: DVec2,
    ) -> Result<Self, VoError> {
        finite_vec("v_j", v_j)?;
        Self::build(rel_pos, combined_radius, tau, 1.0, v_j)
    }

    #[inline]
    fn build(
        rel_pos: DVec2,
        combined_radius: f64,
        tau: f64,
        scale: f64,
        offset: DVec2,
    ) -> Result<Self, VoError> {
        finite_vec("rel_pos", rel_pos)?;
        non_negative("combined_radius", combined_radius)?;
        positive("tau", tau)?;
        let dist_sq = rel_pos.length_squared();
        let r_sq = combined_radius * combined_radius;
        let shape = if dist_sq <= r_sq {
            Shape::Overlapping { normal: rel_pos }
        } else {
            let dist = dist_sq.sqrt();
            let leg = (dist_sq - r_sq).sqrt();
            let (p, r) = (rel_pos, combined_radius);
            // The legs rotated by +-alpha from p, sin(alpha) = R/|p|, as RVO2 writes them.
            let left = DVec2::new(p.x * leg - p.y * r, p.x * r + p.y * leg) / dist_sq;
            let right = DVec2::new(p.x * leg + p.y * r, -p.x * r + p.y * leg) / dist_sq;
            Shape::Truncated {
                axis: rel_pos / dist,
                left_normal: DVec2::new(-left.y, left.x),
                right_normal: DVec2::new(right.y, -right.x),
                chord: (dist_sq - r_sq) / (tau * dist),
                center: rel_pos / tau,
                radius: combined_radius / tau,
                near: (dist - combined_radius) / tau,
            }
        };
        Ok(Self {
            rel_pos,
            combined_radius,
            tau,
            scale,
            offset,
            shape,
        })
    }

    /// The relative position `p_j - p_i` (m).
    pub fn rel_pos(&self) -> DVec2 {
        self.rel_pos
    }

    /// The combined radius `R_i + R_j` (m).
    pub fn combined_radius(&self) -> f64 {
        self.combined_radius
    }

    /// The time horizon (s).
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// Whether the discs already overlap (`|p_ji| <= R_ij`); see the type's docs for what is blocked then.
    pub fn is_overlapping(&self) -> bool {
        matches!(self.shape, Shape::Overlapping { .. })
    }

    /// The relative velocity `w` (m/s) that a candidate velocity `v` (m/s) of agent `i` is tested with.
    pub fn relative_velocity(&self, v: DVec2) -> DVec2 {
        self.scale * v - self.offset
    }

    /// Whether the relative velocity `w` (m/s) lies in the closed truncated cone (or, for overlapping
    /// discs, approaches the neighbour).
    pub fn contains_relative(&self, w: DVec2) -> bool {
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
                left_normal.dot(w) <= 0.0
                    && right_normal.dot(w) <= 0.0
                    && (axis.dot(w) >= chord || (w - center).length_squared() <= radius * radius)
            }
            Shape::Overlapping { normal } => normal.dot(w) > 0.0,
        }
    }

    /// Whether the candidate velocity `v` (m/s) of agent `i` is blocked by this cone.
    pub fn contains(&self, v: DVec2) -> bool {
        self.contains_relative(self.relative_velocity(v))
    }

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
                    push_merged(out, 0, t0, t1);
                }
            }
        }
        Ok(())
    }

    /// The directions in which a velocity of magnitude `speed` (m/s) is blocked: the sorted,
    /// merged, disjoint angle intervals `[θ0, θ1]` within `[-π, π]` (rad, from +x, counter-clockwise)
    /// of the unit directions `u` with `self.contains(speed u)`. An interval that wraps around `±π`
    /// comes as two, one ending at `π` and one starting at `-π`.
    ///
    /// Closed form: the velocities lie on a circle, whose crossings with the legs and the cut-off
    /// circle are directions with `n·u = γ`. Isolated tangency points are not reported. This is
    /// [`RvoCone::blocked_sectors`] (which gives the same set in [`diamond_angle`]s, without
    /// trigonometry, and says how membership between crossings is decided) converted to radians.
    ///
    /// ```
    /// use glam::DVec2;
    /// use vrvo_vo::{IntervalBuf, RvoCone};
    /// // A static obstacle 2 m ahead (combined radius 1 m): 30° either side of +x is blocked at 2 m/s.
    /// let cone = RvoCone::non_reactive(DVec2::new(2.0, 0.0), 1.0, 2.0, DVec2::ZERO)?;
    /// let mut out = IntervalBuf::new();
    /// cone.blocked_directions(2.0, &mut out)?;
    /// let half = 30f64.to_radians();
    /// assert_eq!(out.len(), 1);
    /// assert!((out[0].0 + half).abs() < 1e-12 && (out[0].1 - half).abs() < 1e-12);
    /// # Ok::<(), vrvo_vo::VoError>(())
    /// ```
    pub fn blocked_directions(&self, speed: f64, out: &mut IntervalBuf) -> Result<(), VoError> {
        use std::f64::consts::PI;
        let mut sectors = IntervalBuf::new();
        self.blocked_sectors(speed, &mut sectors)?;
        out.clear();
        let rad = |d: f64| {
            let u = diamond_direction(d);
            u.y.atan2(u.x)
        };
        // Diamond angles run from +x (0) through -x (2) back to +x (4); radians from -pi at -x.
        for &(d0, d1) in &sectors {
            if d0 < 2.0 && d1 > 2.0 {
                out.push((rad(d0), PI));
                out.push((-PI, rad(d1)));
            } else if d1 <= 2.0 {
                out.push((rad(d0), if d1 == 2.0 { PI } else { rad(d1) }));
            } else {
                out.push((
                    if d0 == 2.0 { -PI } else { rad(d0) },
                    if d1 == 4.0 { 0.0 } else { rad(d1) },
                ));
            }
        }
        merge_intervals(out);
        Ok(())
    }

    /// The directions in which a velocity of magnitude `speed` (m/s) is blocked, as sorted, merged,
    /// disjoint intervals of [`diamond_angle`] within `[0, 4]` (a monotone stand-in for the angle
    /// from +x, counter-clockwise; [`diamond_direction`] inverts it). An interval that wraps around
    /// +x comes as two, one ending at 4 and one starting at 0. The same set as
    /// [`RvoCone::blocked_directions`], computed without trigonometry.
    ///
    /// The crossings of the circle of relative velocities with the cone's boundary split the
    /// directions into arcs of constant membership. Which root of its boundary curve a crossing is
    /// tells whether the circle turns into the cone or out of it there, going counter-clockwise,
    /// so an arc takes the membership its first crossing gives. An arc is decided by testing its
    /// midpoint instead when that is not certain: after a crossing within a small margin of a
    /// tangent point of the cut-off disc (where the legs meet the cut-off arc, and a crossing may
    /// be one of a curve's extension), after crossings at one angle that disagree, and when there
    /// is no crossing.
    pub fn blocked_sectors(&self, speed: f64, out: &mut IntervalBuf) -> Result<(), VoError> {
        out.clear();
        non_negative("speed", speed)?;
        let s = self.scale * speed;
        let mut found = Crossings::NONE;
        self.crossings(s, &mut found);
        self.push_sectors(s, &mut found, out);
        Ok(())
    }

    /// The crossings of the circle `w = s u - offset` (`s = scale speed`, m/s) with the cone's
    /// boundary, unsorted, into `found`: the first half of [`RvoCone::blocked_sectors`].
    fn crossings(&self, s: f64, found: &mut Crossings) {
        let offset = self.offset;
        found.reaches = true;
        found.len = 0;
        let mut push = |u: DVec2, into: bool, certain: bool| {
            found.at[found.len] = (diamond_angle(u), Follows::after(into, certain));
            found.len += 1;
        };
        match self.shape {
            Shape::Truncated {
                axis,
                left_normal,
                right_normal,
                chord,
                center,
                radius,
                near,
            } => {
                // The cone starts (|p| - R)/tau along its axis; a circle that does not reach that
                // far along the axis blocks nothing.
                if s - axis.dot(offset) < near {
                    found.reaches = false;
                    return;
                }
                if s > 0.0 {
                    // The boundary is the two legs beyond the chord and the cut-off arc before it.
                    // Crossings of the legs' and the circle's extensions are left out, with a
                    // margin that keeps those near the tangent points; the arcs after these are
                    // tested.
                    let margin = 1e-6 * (chord + radius + s);
                    let along = |u: DVec2| axis.dot(s * u - offset);
                    for n in [left_normal, right_normal] {
                        // Inside the wedge is n·u <= gamma: the counter-clockwise root turns into it.
                        if let Some([ccw, cw]) = unit_roots(n, n.dot(offset) / s) {
                            for (u, into) in [(ccw, true), (cw, false)] {
                                let h = along(u);
                                if h >= chord - margin {
                                    push(u, into, h >= chord + margin);
                                }
                            }
                        }
                    }
                    let q = offset + center;
                    let q_len = q.length();
                    if q_len > 0.0 {
                        let gamma = (s * s + q_len * q_len - radius * radius) / (2.0 * s * q_len);
                        // Inside the disc is u·q/|q| >= gamma: the clockwise root turns into it.
                        if let Some([ccw, cw]) = unit_roots(q / q_len, gamma) {
                            for (u, into) in [(ccw, false), (cw, true)] {
                                let h = along(u);
                                if h <= chord + margin {
                                    push(u, into, h <= chord - margin);
                                }
                            }
                        }
                    }
                }
            }
            Shape::Overlapping { normal } => {
                let len = normal.length();
                if len > 0.0 && s > 0.0 {
                    let n = normal / len;
                    // Blocked is n·u > gamma: the clockwise root turns into it.
                    if let Some([ccw, cw]) = unit_roots(n, n.dot(offset) / s) {
                        push(ccw, false, true);
                        push(cw, true, true);
                    }
                }
            }
        }
    }

    /// Appends to `out` the blocked sectors that `found` (this cone's [`RvoCone::crossings`] with
    /// the circle of `s`, m/s) delimits, sorted and merged among themselves: the second half of
    /// [`RvoCone::blocked_sectors`]. What `out` held before is left as it is.
    fn push_sectors(&self, s: f64, found: &mut Crossings, out: &mut IntervalBuf) {
        if !found.reaches {
            return;
        }
        let first = out.len();
        let blocked_at = |d: f64| {
            let u = diamond_direction(d);
            self.contains_relative(s / u.length() * u - self.offset)
        };
        let crossings = &mut found.at[..found.len];
        // At most six: insertion sort. The order of crossings at one angle does not matter.
        for k in 1..crossings.len() {
            let mut j = k;
            while j > 0 && crossings[j - 1].0 > crossings[j].0 {
                crossings.swap(j - 1, j);
                j -= 1;
            }
        }
        let Some(&(_, last)) = crossings.last() else {
            if blocked_at(2.0) {
                out.push((0.0, 4.0));
            }
            return;
        };
        // The arc from 0 to the first crossing and the one from the last crossing to 4 are the
        // two halves of the arc through +x, which follows the last crossing.
        let mut from = 0.0;
        let mut follows = last;
        for k in 0..=crossings.len() {
            let (to, next) = crossings.get(k).copied().unwrap_or((4.0, follows));
            if to > from {
                let blocked = match follows {
                    Follows::Inside => true,
                    Follows::Outside => false,
                    Follows::Test => blocked_at(0.5 * (from + to)),
                };
                if blocked {
                    push_merged(out, first, from, to);
                }
                follows = next;
            } else if next != follows {
                follows = Follows::Test;
            }
            from = to;
        }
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

/// The membership of the arc of directions after a crossing (counter-clockwise), in
/// [`RvoCone::blocked_sectors`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Follows {
    /// The circle turns into the cone.
    Inside,
    /// The circle turns out of the cone.
    Outside,
    /// Not certain: test the arc's midpoint.
    Test,
}

impl Follows {
    /// What follows a crossing where the circle turns `into` the cone or out of it, if `certain`.
    fn after(into: bool, certain: bool) -> Self {
        match (certain, into) {
            (false, _) => Self::Test,
            (true, true) => Self::Inside,
            (true, false) => Self::Outside,
        }
    }
}

/// At most this many crossings of a circle with a cone's boundary: two per leg, two on the cut-off
/// circle.
const MAX_CROSSINGS: usize = 6;

/// A cone's crossings with the circle of one speed, as [`RvoCone::crossings`] finds them.
#[derive(Debug, Clone, Copy)]
struct Crossings {
    /// Whether the circle reaches the cone at all (when not, nothing is blocked).
    reaches: bool,
    /// How many of `at` are crossings.
    len: usize,
    /// The crossings' [`diamond_angle`]s and what follows each, unsorted.
    at: [(f64, Follows); MAX_CROSSINGS],
}

impl Crossings {
    /// A circle that does not reach the cone.
    const NONE: Self = Self {
        reaches: false,
        len: 0,
        at: [(0.0, Follows::Test); MAX_CROSSINGS],
    };
}

/// The unit vectors `u` with `n·u = gamma` (`n` a unit vector), the counter-clockwise one first
/// (equal at a tangency); `None` when `|gamma| > 1`.
fn unit_roots(n: DVec2, gamma: f64) -> Option<[DVec2; 2]> {
    if gamma.abs() <= 1.0 {
        let side = (1.0 - gamma * gamma).max(0.0).sqrt();
        let perp = DVec2::new(-n.y, n.x);
        Some([gamma * n + side * perp, gamma * n - side * perp])
    } else {
        None
    }
}

/// Appends `[t0, t1]` to a sorted interval list that starts at `out[first]`, merging it with the
/// last interval if that is in the list and they touch.
fn push_merged(out: &mut IntervalBuf, first: usize, t0: f64, t1: f64) {
    if let Some(last) = out[first..].last_mut() {
        if t0 <= last.1 {
            last.1 = last.1.max(t1);
            return;
        }
    }
    out.push((t0, t1));
}

/// The union of the [`RvoCone::blocked_sectors`] of all `cones` at `speed` (m/s, >= 0): sorted,
/// merged, disjoint [`diamond_angle`] intervals within `[0, 4]`, written into `out`.
///
/// The same set as merging every cone's sectors, computed faster: the crossings of a few cones are
/// found before any of them is sorted, so that the square roots and divisions of different cones
/// do not wait for one another.
///
/// ```
/// use glam::DVec2;
/// use vrvo_vo::{blocked_sectors_union, IntervalBuf, RvoCone};
/// // Two obstacles at rest, 2 m ahead on +x and on +y: two separate sectors at 1 m/s.
/// let cones = [
///     RvoCone::non_reactive(DVec2::new(2.0, 0.0), 1.0, 2.0, DVec2::ZERO)?,
///     RvoCone::non_reactive(DVec2::new(0.0, 2.0), 1.0, 2.0, DVec2::ZERO)?,
/// ];
/// let mut out = IntervalBuf::new();
/// blocked_sectors_union(&cones, 1.0, &mut out)?;
/// assert_eq!(out.len(), 3); // +y, and the sector around +x in two halves (ending at 4, from 0)
/// # Ok::<(), vrvo_vo::VoError>(())
/// ```
pub fn blocked_sectors_union(
    cones: &[RvoCone],
    speed: f64,
    out: &mut IntervalBuf,
) -> Result<(), VoError> {
    /// Cones whose crossings are found together.
    const BATCH: usize = 8;
    out.clear();
    non_negative("speed", speed)?;
    for batch in cones.chunks(BATCH) {
        let mut found = [Crossings::NONE; BATCH];
        for (f, cone) in found.iter_mut().zip(batch) {
            cone.crossings(cone.scale * speed, f);
        }
        for (f, cone) in found.iter_mut().zip(batch) {
            cone.push_sectors(cone.scale * speed, f, out);
        }
    }
    merge_intervals(out);
    Ok(())
}

/// Sorts intervals by start and merges overlapping or touching ones, in place. Use it to form the
/// union of the blocked intervals of several cones on one edge.
///
/// ```
/// use vrvo_vo::{merge_intervals, IntervalBuf};
/// let mut buf: IntervalBuf = [(0.5, 0.7), (0.1, 0.2), (0.15, 0.3), (0.7, 0.8)].into_iter().collect();
/// merge_intervals(&mut buf);
/// assert_eq!(buf.as_slice(), &[(0.1, 0.3), (0.5, 0.8)]);
/// ```
pub fn merge_intervals(buf: &mut IntervalBuf) {
    buf.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    let mut write = 0;
    for read in 0..buf.len() {
        let (t0, t1) = buf[read];
        if write > 0 && t0 <= buf[write - 1].1 {
            buf[write - 1].1 = buf[write - 1].1.max(t1);
        } else {
            buf[write] = (t0, t1);
            write += 1;
        }
    }
    buf.truncate(write);
}

/// A monotone stand-in for the angle of `v` from +x, counter-clockwise, in `[0, 4)`: the position of
/// `v / (|v.x| + |v.y|)` along the unit diamond (0 at +x, 1 at +y, 2 at -x, 3 at -y). Cheap and
/// exact to invert ([`diamond_direction`]); zero for the zero vector.
pub fn diamond_angle(v: DVec2) -> f64 {
    let l1 = v.x.abs() + v.y.abs();
    if l1 == 0.0 {
        return 0.0;
    }
    if v.y >= 0.0 {
        if v.x >= 0.0 {
            v.y / l1
        } else {
            1.0 - v.x / l1
        }
    } else if v.x < 0.0 {
        2.0 - v.y / l1
    } else {
        3.0 + v.x / l1
    }
}

/// The direction (a vector on the unit diamond `|x| + |y| = 1`, not of unit length) whose
/// [`diamond_angle`] is `d` (taken modulo 4).
pub fn diamond_direction(d: f64) -> DVec2 {
    let d = if (0.0..4.0).contains(&d) {
        d
    } else {
        d.rem_euclid(4.0)
    };
    if d < 1.0 {
        DVec2::new(1.0 - d, d)
    } else if d < 2.0 {
        DVec2::new(1.0 - d, 2.0 - d)
    } else if d < 3.0 {
        DVec2::new(d - 3.0, 2.0 - d)
    } else {
        DVec2::new(d - 3.0, d - 4.0)
    }
}

#[cfg(test)]
mod diamond_tests {
    use super::*;

    #[test]
    fn diamond_angle_inverts_and_orders_like_the_angle() {
        let mut last = -1.0;
        for k in 0..3600 {
            let a = (k as f64 / 10.0).to_radians();
            let v = DVec2::new(a.cos(), a.sin()) * 3.7;
            let d = diamond_angle(v);
            assert!(d > last && (0.0..4.0).contains(&d), "{a}: {d} after {last}");
            last = d;
            let u = diamond_direction(d);
            assert!((u.x.abs() + u.y.abs() - 1.0).abs() < 1e-12);
            assert!(
                u.perp_dot(v).abs() < 1e-9 && u.dot(v) > 0.0,
                "same direction at {a}"
            );
        }
        assert_eq!(diamond_angle(DVec2::ZERO), 0.0);
        assert_eq!(diamond_direction(4.5), diamond_direction(0.5));
    }
}
