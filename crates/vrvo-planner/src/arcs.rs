//! The free boundary set `∂V_CF` (Eq. 3) as exact arcs, and `p_rvo` (Eq. 4).

use glam::DVec2;
use vrvo_geometry::ConvexPolygon;
use vrvo_vo::{
    blocked_sectors_union, diamond_angle, diamond_direction, merge_intervals, wrap_diamond,
    IntervalBuf, RvoCone, SpeedRule,
};

use crate::{FreeArc, FreeArcs, PlanError, EPSILON};

/// Fills `out` with the arcs of the boundary of `cell` that are outside every cone, for an agent at
/// `origin` whose commanded velocity towards a boundary point `p` is `rule.velocity(p - origin)`.
///
/// Exact: per edge, each cone's blocked parameter intervals come in closed form from
/// [`RvoCone::blocked_intervals`]; their union is merged and its complement in `[0, 1]` kept.
/// `scratch` and `buf` are reused buffers.
pub fn free_arcs(
    cell: &ConvexPolygon,
    origin: DVec2,
    cones: &[RvoCone],
    rule: &SpeedRule,
    out: &mut FreeArcs,
    scratch: &mut IntervalBuf,
    buf: &mut IntervalBuf,
) -> Result<(), PlanError> {
    out.clear();
    for e in cell.edges() {
        if e.length() <= EPSILON {
            continue;
        }
        scratch.clear();
        for cone in cones {
            cone.blocked_intervals(e.start - origin, e.end - origin, rule, buf)?;
            scratch.extend_from_slice(buf);
        }
        merge_intervals(scratch);
        let mut from = 0.0;
        for &(b0, b1) in scratch.iter() {
            if b0 > from {
                out.push(arc(&e, from, b0));
            }
            from = from.max(b1);
        }
        if from < 1.0 {
            out.push(arc(&e, from, 1.0));
        }
    }
    Ok(())
}

/// [`free_arcs`] for cones tested with velocities of one magnitude `speed` in every direction
/// ([`crate::ConeSpeed::Preferred`]): the same arcs, computed faster.
///
/// Each cone's blocked directions are computed once and merged over all cones
/// ([`vrvo_vo::blocked_sectors_union`]), then mapped onto each edge through the direction of its
/// points, which is monotone along an edge that does not pass through the agent. Edges on a line through the agent (it
/// touches its boundary) are left to [`free_arcs`]' per-edge computation with the same rule.
/// `blocked`, `scratch` and `buf` are reused buffers.
#[allow(clippy::too_many_arguments)]
pub fn free_arcs_by_direction(
    cell: &ConvexPolygon,
    origin: DVec2,
    cones: &[RvoCone],
    speed: f64,
    out: &mut FreeArcs,
    blocked: &mut IntervalBuf,
    scratch: &mut IntervalBuf,
    buf: &mut IntervalBuf,
) -> Result<(), PlanError> {
    out.clear();
    blocked_sectors_union(cones, speed, blocked)?;
    // The rule of the per-edge fallback: full speed at any distance beyond EPSILON.
    let rule = SpeedRule::new(speed, speed / EPSILON, f64::INFINITY)?;
    for e in cell.edges() {
        if e.length() <= EPSILON {
            continue;
        }
        let (a, b) = (e.start - origin, e.end - origin);
        scratch.clear();
        if a.length() <= EPSILON
            || b.length() <= EPSILON
            || a.perp_dot(b) <= EPSILON * a.length() * b.length()
        {
            for cone in cones {
                cone.blocked_intervals(a, b, &rule, buf)?;
                scratch.extend_from_slice(buf);
            }
            merge_intervals(scratch);
        } else {
            // Directions in diamond angles: from `base` over `span` (< 2, less than half a turn).
            let base = diamond_angle(a);
            let span = wrap_diamond(diamond_angle(b) - base);
            let d = b - a;
            let t_of = |rho: f64| {
                if rho <= 0.0 {
                    return 0.0;
                }
                if rho >= span {
                    return 1.0;
                }
                let u = diamond_direction(base + rho);
                (-u.perp_dot(a) / u.perp_dot(d)).clamp(0.0, 1.0)
            };
            for &(s0, s1) in blocked.iter() {
                let r0 = wrap_diamond(s0 - base);
                for shift in [0.0, -4.0] {
                    let (lo, hi) = ((r0 + shift).max(0.0), (r0 + shift + (s1 - s0)).min(span));
                    if lo <= hi {
                        scratch.push((t_of(lo), t_of(hi)));
                    }
                }
            }
            merge_intervals(scratch);
        }
        let mut from = 0.0;
        for &(b0, b1) in scratch.iter() {
            if b0 > from {
                out.push(arc(&e, from, b0));
            }
            from = from.max(b1);
        }
        if from < 1.0 {
            out.push(arc(&e, from, 1.0));
        }
    }
    Ok(())
}

fn arc(e: &vrvo_geometry::Edge, t0: f64, t1: f64) -> FreeArc {
    FreeArc {
        edge: e.index,
        t0,
        t1,
        start: e.point_at(t0),
        end: e.point_at(t1),
    }
}

/// Free boundary points closer than this to the agent (m) give no usable direction and are not
/// candidates for `p_rvo`: they arise where the agent touches its own boundary, and heading for one
/// would stand the agent still without counting a fallback.
pub const MIN_TARGET_DISTANCE: f64 = 1e-4;

/// Angles (rad) closer than this count as equal in [`select_p_rvo`].
pub const ANGLE_TIE: f64 = 1e-6;

/// The cost of heading for a boundary point in direction `d` (from the agent) when the goal is in
/// direction `goal_dir`: the absolute angle between them (rad), plus `right_preference` (rad) when
/// the point is to the left of the goal direction. The preference is the tie-break that makes
/// mirror-symmetric scenes (the antipodal circle) pass on the right instead of stalling.
pub fn angular_cost(d: DVec2, goal_dir: DVec2, right_preference: f64) -> f64 {
    cost_of_angle(goal_dir.angle_to(d), right_preference)
}

/// [`angular_cost`] of a signed angle from the goal direction (rad, positive to the left).
fn cost_of_angle(angle: f64, right_preference: f64) -> f64 {
    angle.abs() + if angle > 0.0 { right_preference } else { 0.0 }
}

/// `p_rvo` of Eq. 4 (read with directions `p - p_i` and `g_i - p_i`): the free boundary point of least
/// [`angular_cost`].
///
/// The boundary of a convex cell is star-shaped from the agent, so the angle is monotone along each
/// arc and the minimum is at the goal point `p_goal` (when it is free) or at an arc end point:
/// those are the only candidates, and the answer is exact. Points within [`MIN_TARGET_DISTANCE`]
/// of the agent (it touches its boundary) give no direction and are skipped. Ties (within [`ANGLE_TIE`]) go to the
/// point further right, then to the farther point: on an edge through the agent's own position
/// every point has the same direction, and the far end is the one that makes progress. `None`
/// when no arc is free.
pub fn select_p_rvo(
    arcs: &[FreeArc],
    origin: DVec2,
    goal_dir: DVec2,
    p_goal: Option<(usize, f64, DVec2)>,
    right_preference: f64,
) -> Option<DVec2> {
    if let Some((edge, t, point)) = p_goal {
        let free = arcs
            .iter()
            .any(|a| a.edge == edge && a.t0 <= t && t <= a.t1);
        if free && point.distance(origin) >= MIN_TARGET_DISTANCE {
            return Some(point);
        }
    }
    let mut best: Option<(f64, f64, f64, DVec2)> = None;
    for p in arcs.iter().flat_map(|a| [a.start, a.end]) {
        let d = p - origin;
        let dist = d.length();
        if dist < MIN_TARGET_DISTANCE {
            continue;
        }
        let angle = goal_dir.angle_to(d);
        let cost = cost_of_angle(angle, right_preference);
        let better = match best {
            None => true,
            Some((c, a, far, _)) => {
                if (cost - c).abs() > ANGLE_TIE {
                    cost < c
                } else if (angle - a).abs() > ANGLE_TIE {
                    angle < a
                } else {
                    dist > far
                }
            }
        };
        if better {
            best = Some((cost, angle, dist, p));
        }
    }
    best.map(|(_, _, _, p)| p)
}

/// `p_rvo` by [`crate::TargetRule::NearestGoal`]: the free boundary point nearest `goal`, exact (the
/// nearest point of each arc's segment). Points within [`MIN_TARGET_DISTANCE`] of the agent at
/// `origin` are skipped, as in [`select_p_rvo`]; distances within [`ANGLE_TIE`] m count as equal
/// and go to the point right of the goal direction. `None` when no arc is free.
pub fn nearest_free_point(arcs: &[FreeArc], origin: DVec2, goal: DVec2) -> Option<DVec2> {
    let goal_dir = goal - origin;
    let mut best: Option<(f64, f64, DVec2)> = None;
    for a in arcs {
        let e = a.end - a.start;
        let l2 = e.length_squared();
        let t = if l2 > 0.0 {
            ((goal - a.start).dot(e) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = a.start + e * t;
        if q.distance(origin) < MIN_TARGET_DISTANCE {
            continue;
        }
        let dist = q.distance(goal);
        let left = goal_dir.perp_dot(q - origin);
        let better = match best {
            None => true,
            Some((d, l, _)) if (dist - d).abs() <= ANGLE_TIE => left < l,
            Some((d, _, _)) => dist < d,
        };
        if better {
            best = Some((dist, left, q));
        }
    }
    best.map(|(_, _, q)| q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use vrvo_geometry::Aabb;

    fn square() -> ConvexPolygon {
        ConvexPolygon::from_aabb(&Aabb::around(DVec2::ZERO, 1.0).unwrap())
    }

    fn arcs_for(cones: &[RvoCone]) -> FreeArcs {
        let rule = SpeedRule::fast(2.0, 0.1).unwrap();
        let mut out = FreeArcs::new();
        free_arcs(
            &square(),
            DVec2::ZERO,
            cones,
            &rule,
            &mut out,
            &mut IntervalBuf::new(),
            &mut IntervalBuf::new(),
        )
        .unwrap();
        out
    }

    #[test]
    fn no_cones_leave_the_whole_boundary_free() {
        let arcs = arcs_for(&[]);
        assert_eq!(arcs.len(), 4);
        assert!(arcs.iter().all(|a| a.t0 == 0.0 && a.t1 == 1.0));
    }

    #[test]
    fn a_cone_ahead_blocks_the_middle_of_the_right_edge() {
        // Neighbour 3 m to the right at rest: the reciprocal cone blocks directions near +x.
        let cone =
            RvoCone::reciprocal(DVec2::new(3.0, 0.0), 0.5, 2.0, DVec2::ZERO, DVec2::ZERO).unwrap();
        let arcs = arcs_for(&[cone]);
        let right: Vec<_> = arcs.iter().filter(|a| a.edge == 1).collect();
        assert_eq!(
            right.len(),
            2,
            "right edge split around the blocked middle: {arcs:?}"
        );
        // Half-angle asin(0.5/3) ≈ 9.6°: the blocked part spans ±tan(9.6°) ≈ ±0.169 m of the edge.
        let gap = right[1].start.y - right[0].end.y;
        assert!((gap - 2.0 * (0.5f64 / 3.0).asin().tan()).abs() < 1e-9);
    }

    #[test]
    fn p_rvo_is_the_goal_point_when_free() {
        let arcs = arcs_for(&[]);
        let p = select_p_rvo(
            &arcs,
            DVec2::ZERO,
            DVec2::X,
            Some((1, 0.5, DVec2::new(1.0, 0.0))),
            0.1,
        );
        assert_eq!(p, Some(DVec2::new(1.0, 0.0)));
    }

    #[test]
    fn p_rvo_deviates_to_the_nearest_free_end_preferring_the_right() {
        let cone =
            RvoCone::reciprocal(DVec2::new(3.0, 0.0), 0.5, 2.0, DVec2::ZERO, DVec2::ZERO).unwrap();
        let arcs = arcs_for(&[cone]);
        let goal = Some((1, 0.5, DVec2::new(1.0, 0.0)));
        let p = select_p_rvo(&arcs, DVec2::ZERO, DVec2::X, goal, 0.1).unwrap();
        assert!(
            p.y < 0.0 && (p.x - 1.0).abs() < 1e-12,
            "passes on the right: {p:?}"
        );
        // Without a preference the exact tie still goes right.
        let p = select_p_rvo(&arcs, DVec2::ZERO, DVec2::X, goal, 0.0).unwrap();
        assert!(p.y < 0.0);
        // A goal slightly left of the cone makes the left end nearer despite the preference.
        let dir = DVec2::from_angle(0.2);
        let p = select_p_rvo(&arcs, DVec2::ZERO, dir, None, 0.1).unwrap();
        assert!(p.y > 0.0);
    }

    #[test]
    fn no_free_arc_gives_none() {
        assert_eq!(select_p_rvo(&[], DVec2::ZERO, DVec2::X, None, 0.1), None);
    }

    #[test]
    fn angular_cost_penalises_the_left_only() {
        assert!((angular_cost(DVec2::from_angle(0.3), DVec2::X, 0.1) - 0.4).abs() < 1e-12);
        assert!((angular_cost(DVec2::from_angle(-0.3), DVec2::X, 0.1) - 0.3).abs() < 1e-12);
    }
}
