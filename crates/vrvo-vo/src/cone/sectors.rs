//! The blocked directions and sectors of the speed circle, and their union over cones.

use glam::DVec2;

use super::*;

impl RvoCone {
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
        self.crossings(s, &[], &mut found);
        self.push_sectors(s, &mut found, |d0, d1| push_merged(out, d0, d1));
        Ok(())
    }

    /// The crossings of the circle `w = s u - offset` (`s = scale speed`, m/s) with the cone's
    /// boundary, unsorted, into `found`: the first half of [`RvoCone::blocked_sectors`].
    ///
    /// `union` holds sorted, disjoint [`diamond_angle`] intervals that the caller will merge this
    /// cone's sectors into (empty when there are none). When the legs' crossings show that every
    /// direction the cone can block is inside it ([`wedge_within`]), the cone is left out as if its
    /// circle did not reach it: merging its sectors would change nothing, to the bit.
    fn crossings(&self, s: f64, union: &[(f64, f64)], found: &mut Crossings) {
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
                    let legs =
                        [left_normal, right_normal].map(|n| unit_roots(n, n.dot(offset) / s));
                    if !union.is_empty() && wedge_within(&legs, union) {
                        found.reaches = false;
                        return;
                    }
                    // Inside the wedge is n·u <= gamma: the counter-clockwise root turns into it.
                    for [ccw, cw] in legs.into_iter().flatten() {
                        for (u, into) in [(ccw, true), (cw, false)] {
                            let h = along(u);
                            if h >= chord - margin {
                                push(u, into, h >= chord + margin);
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

    /// Gives `emit` the blocked sectors `[d0, d1]` that `found` (this cone's
    /// [`RvoCone::crossings`] with the circle of `s`, m/s) delimits, in increasing order; one may
    /// touch the next, and `emit` merges them: the second half of [`RvoCone::blocked_sectors`].
    fn push_sectors(&self, s: f64, found: &mut Crossings, mut emit: impl FnMut(f64, f64)) {
        if !found.reaches {
            return;
        }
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
                emit(0.0, 4.0);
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
                    emit(from, to);
                }
                follows = next;
            } else if next != follows {
                follows = Follows::Test;
            }
            from = to;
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
pub(super) fn unit_roots(n: DVec2, gamma: f64) -> Option<[DVec2; 2]> {
    if gamma.abs() <= 1.0 {
        let side = (1.0 - gamma * gamma).max(0.0).sqrt();
        let perp = DVec2::new(-n.y, n.x);
        Some([gamma * n + side * perp, gamma * n - side * perp])
    } else {
        None
    }
}

/// Whether the directions `u` with `n·u <= gamma` for both legs, whose crossings with the unit
/// circle are `legs` (as [`unit_roots`] gives them), all lie inside `union` (sorted, disjoint
/// [`diamond_angle`] intervals within `[0, 4]`), beyond doubt. Those directions put the circle of
/// relative velocities in the cone's wedge, so they hold every direction the cone blocks.
///
/// Each leg keeps an arc of the circle, from its counter-clockwise root on; their intersection is
/// up to two arcs, each widened by [`WITHIN_UNION_MARGIN`] before it is looked up in `union`. A leg
/// without roots, or with nearly coinciding ones (an arc of nearly nothing or nearly everything),
/// gives `false`.
fn wedge_within(legs: &[Option<[DVec2; 2]>; 2], union: &[(f64, f64)]) -> bool {
    let [Some([l_ccw, l_cw]), Some([r_ccw, r_cw])] = *legs else {
        return false;
    };
    let arc = |ccw: DVec2, cw: DVec2| {
        let from = diamond_angle(ccw);
        (from, from + wrap_diamond(diamond_angle(cw) - from))
    };
    let (a0, a1) = arc(l_ccw, l_cw);
    let (b0, b1) = arc(r_ccw, r_cw);
    if a1 - a0 < 1e-4 || b1 - b0 < 1e-4 {
        return false;
    }
    [-4.0, 0.0, 4.0].into_iter().all(|k| {
        let lo = a0.max(b0 + k) - WITHIN_UNION_MARGIN;
        let hi = a1.min(b1 + k) + WITHIN_UNION_MARGIN;
        lo > hi || arc_within(lo, hi, union)
    })
}

/// A difference of [`diamond_angle`]s, `x` within `(-4, 8)`, brought into `[0, 4)`: how far
/// counter-clockwise the second direction is from the first, in diamond units.
///
/// ```
/// use vrvo_vo::{diamond_angle, wrap_diamond};
/// use glam::DVec2;
/// // From -y (3) to +y (1), counter-clockwise: half a turn, 2 diamond units.
/// assert_eq!(wrap_diamond(diamond_angle(DVec2::Y) - diamond_angle(-DVec2::Y)), 2.0);
/// ```
pub fn wrap_diamond(x: f64) -> f64 {
    if x < 0.0 {
        x + 4.0
    } else if x >= 4.0 {
        x - 4.0
    } else {
        x
    }
}

/// How far (in [`diamond_angle`] units, at most one per radian) [`wedge_within`] widens its arcs.
/// The sectors' ends are accurate to about `1e-8`: near a tangency a crossing is the square root
/// of a quantity rounded at `1e-16`.
const WITHIN_UNION_MARGIN: f64 = 1e-6;

/// Whether the arc of diamond angles `[lo, hi]` (`lo` within `[-1, 8)`, `hi - lo` below 4, either
/// beyond `[0, 4]` where it wraps around +x) lies inside one interval of `union`, or, when it
/// wraps, inside the one ending at 4 and the one starting at 0.
fn arc_within(lo: f64, hi: f64, union: &[(f64, f64)]) -> bool {
    let shift = if lo < 0.0 {
        4.0
    } else if lo >= 4.0 {
        -4.0
    } else {
        0.0
    };
    let (lo, hi) = (lo + shift, hi + shift);
    let covered = |a: f64, b: f64| union.iter().any(|&(u0, u1)| u0 <= a && b <= u1);
    if hi <= 4.0 {
        covered(lo, hi)
    } else {
        covered(lo, 4.0) && covered(0.0, hi - 4.0)
    }
}

/// Appends `[t0, t1]` to the sorted interval list `out`, merging it with the last interval if they
/// touch.
pub(super) fn push_merged(out: &mut IntervalBuf, t0: f64, t1: f64) {
    if let Some(last) = out.last_mut() {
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
/// do not wait for one another; each cone's sectors are merged into the union as they come (the
/// union has few intervals), instead of sorting all of them at the end; and a cone whose wedge
/// meets the circle only inside the union of the cones before its batch is left out after its
/// legs' crossings, since its sectors would change nothing. In a crowd, most of the farther cones
/// are left out: the nearer ones block wider sectors.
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
            cone.crossings(cone.scale * speed, out, f);
        }
        for (f, cone) in found.iter_mut().zip(batch) {
            cone.push_sectors(cone.scale * speed, f, |d0, d1| insert_merged(out, d0, d1));
        }
    }
    Ok(())
}

/// Adds `[t0, t1]` to the sorted, disjoint intervals `buf`, merging it with every interval it
/// overlaps or touches: the same intervals as [`merge_intervals`] of them all.
fn insert_merged(buf: &mut IntervalBuf, t0: f64, t1: f64) {
    let n = buf.len();
    let mut first = 0;
    while first < n && buf[first].1 < t0 {
        first += 1;
    }
    if first == n || t1 < buf[first].0 {
        buf.insert(first, (t0, t1));
        return;
    }
    // `buf[first..last]` meet `[t0, t1]`; usually only `buf[first]` does.
    let mut last = first + 1;
    while last < n && buf[last].0 <= t1 {
        last += 1;
    }
    buf[first] = (t0.min(buf[first].0), t1.max(buf[last - 1].1));
    if last > first + 1 {
        buf.drain(first + 1..last);
    }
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
