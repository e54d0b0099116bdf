//! Swap plans: the straight legs two agents follow to trade places, and their checks.

use glam::DVec2;
use serde::Serialize;
use vrvo_dynamics::Limits;
use vrvo_geometry::{Aabb, Cell, StaticObstacle};

use crate::geometry::{
    point_segment_distance, segment_clear_of_static, segment_in_union, segment_inside_walls,
    Capsule,
};
use crate::{DynamicsKind, EPSILON};

/// Legs shorter than this are no motion (m).
pub(crate) const MIN_LEG: f64 = EPSILON;

/// Which family a swap plan is from. Index 0 is the initiator (the deadlocked agent), 1 its
/// partner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum PlanKind {
    /// Both agents move at once, point-symmetric about their midpoint `m`, along the polygon of
    /// `rotation_vertices` vertices that circumscribes the circle through them: every point of
    /// either path is at least `|p_i - p_k| / 2` from `m`, so the two stay at least their start
    /// distance apart. Counter-clockwise or clockwise about `m`.
    Rotation {
        /// The sense of the rotation.
        counter_clockwise: bool,
    },
    /// One agent moves at a time, the other stands still, along paths of straight legs on a
    /// roadmap of sample points: agent `first` goes to a staging point, the other to a staging
    /// point of its own (or straight to the first's start), the first on to the other's start, and
    /// the other to the first's start. For narrow places where the two cannot circle each other
    /// (an agent in a slot between held neighbours, two agents in a corridor).
    Staged {
        /// The agent that moves first (0: the initiator, 1: the partner).
        first: usize,
    },
}

/// A swap plan: phases of straight legs. In each phase both agents go from where the previous
/// phase left them to their waypoint (one of them may stay put), with a common time profile, so
/// their distance is linear in the profile's progress. Positions in m.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwapPlan {
    /// The family.
    pub kind: PlanKind,
    /// Where the two agents start, at rest: `[initiator, partner]`.
    pub start: [DVec2; 2],
    /// The end of each phase: `[initiator, partner]`. The last is `[start[1], start[0]]`.
    pub waypoints: Vec<[DVec2; 2]>,
}

impl SwapPlan {
    /// The phases as `(from, to)` pairs of positions.
    pub fn phases(&self) -> impl Iterator<Item = ([DVec2; 2], [DVec2; 2])> + '_ {
        std::iter::once(self.start)
            .chain(self.waypoints.iter().copied())
            .zip(self.waypoints.iter().copied())
    }

    /// Length of agent `who`'s path (m).
    pub fn path_length(&self, who: usize) -> f64 {
        self.phases().map(|(f, t)| f[who].distance(t[who])).sum()
    }
}

/// One agent of a swap, as planning sees it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Mover {
    pub radius: f64,
    pub limits: Limits,
    pub dynamics: DynamicsKind,
}

/// The time profile of one phase: `steps` steps; single integrator: constant velocity; double
/// integrator: `half` steps at `accel` along the leg, then `half` steps at `-accel` (rest to rest).
/// `length` is the leg it was made for (m); an agent with a shorter leg in the same phase scales
/// the acceleration by its length, so both cover the same fraction of their legs at every instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Profile {
    pub steps: u32,
    pub half: u32,
    pub accel: f64,
    pub length: f64,
}

/// The profile of a leg of `length` m for one agent (or two alike) with `limits`, step `dt`.
pub(crate) fn leg_profile(
    length: f64,
    limits: &Limits,
    dynamics: DynamicsKind,
    dt: f64,
) -> Profile {
    if length <= MIN_LEG {
        return Profile {
            steps: 0,
            half: 0,
            accel: 0.0,
            length: 0.0,
        };
    }
    let (v, a) = (limits.max_speed, limits.max_accel);
    match dynamics {
        DynamicsKind::Single => {
            let mut n = (length / (v * dt)).ceil().max(1.0);
            if length / (n * dt) > v {
                n += 1.0;
            }
            Profile {
                steps: n as u32,
                half: 0,
                accel: 0.0,
                length,
            }
        }
        DynamicsKind::Double => {
            // Rest to rest: length = accel (n dt)², peak speed accel n dt = length / (n dt).
            let mut n = ((length / a).sqrt() / dt)
                .ceil()
                .max((length / (v * dt)).ceil())
                .max(1.0);
            while length / (n * dt * n * dt) > a || length / (n * dt) > v {
                n += 1.0;
            }
            Profile {
                steps: 2 * n as u32,
                half: n as u32,
                accel: length / (n * dt * n * dt),
                length,
            }
        }
    }
}

/// The profile of a phase: the common profile of the agents that move in it, or `None` when two
/// agents of different dynamics would have to move at once (their in-step motions differ, so
/// their distance would not be linear in the progress).
pub(crate) fn phase_profile(
    movers: &[Mover; 2],
    from: [DVec2; 2],
    to: [DVec2; 2],
    dt: f64,
) -> Option<Profile> {
    let len = [from[0].distance(to[0]), from[1].distance(to[1])];
    let moving = [len[0] > MIN_LEG, len[1] > MIN_LEG];
    match moving {
        [false, false] => Some(leg_profile(0.0, &movers[0].limits, movers[0].dynamics, dt)),
        [true, false] => Some(leg_profile(
            len[0],
            &movers[0].limits,
            movers[0].dynamics,
            dt,
        )),
        [false, true] => Some(leg_profile(
            len[1],
            &movers[1].limits,
            movers[1].dynamics,
            dt,
        )),
        [true, true] => {
            if movers[0].dynamics != movers[1].dynamics {
                return None;
            }
            let limits = Limits {
                max_speed: movers[0].limits.max_speed.min(movers[1].limits.max_speed),
                max_accel: movers[0].limits.max_accel.min(movers[1].limits.max_accel),
            };
            Some(leg_profile(
                len[0].max(len[1]),
                &limits,
                movers[0].dynamics,
                dt,
            ))
        }
    }
}

/// Shortest paths from one source on a roadmap.
struct Tree {
    cost: Vec<u64>,
    prev: Vec<usize>,
}

impl Tree {
    fn cost(&self, v: usize) -> Option<u64> {
        (self.cost[v] != u64::MAX).then_some(self.cost[v])
    }

    /// The path from the source to `v` (sample indices, source first).
    fn path(&self, v: usize) -> Vec<usize> {
        let mut path = vec![v];
        let mut at = v;
        while self.prev[at] != usize::MAX {
            at = self.prev[at];
            path.push(at);
        }
        path.reverse();
        path
    }
}

/// Dijkstra from `source` over the edges that `allowed` admits (ties: lower index first).
fn dijkstra(
    adj: &[Vec<(usize, u64)>],
    points: &[DVec2],
    source: usize,
    allowed: impl Fn(DVec2, DVec2) -> bool,
) -> Tree {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let n = adj.len();
    let mut tree = Tree {
        cost: vec![u64::MAX; n],
        prev: vec![usize::MAX; n],
    };
    if source >= n || !allowed(points[source], points[source]) {
        return tree;
    }
    tree.cost[source] = 0;
    let mut heap = BinaryHeap::from([Reverse((0u64, source))]);
    while let Some(Reverse((c, u))) = heap.pop() {
        if c > tree.cost[u] {
            continue;
        }
        for &(v, w) in &adj[u] {
            let nc = c.saturating_add(w);
            if nc < tree.cost[v] && allowed(points[u], points[v]) {
                tree.cost[v] = nc;
                tree.prev[v] = u;
                heap.push(Reverse((nc, v)));
            }
        }
    }
    tree
}

/// Everything a swap plan must keep clear of, and the room it may use.
pub(crate) struct PlanContext {
    /// The two agents: initiator, partner.
    pub movers: [Mover; 2],
    /// Their start positions, at rest (m).
    pub start: [DVec2; 2],
    /// The initiator's cell computed without the partner, and the partner's without the initiator.
    pub cells: [Cell; 2],
    /// Every other body near: its braking path (a point for a body at rest) and radius.
    pub others: Vec<Capsule>,
    /// Static obstacles near.
    pub statics: Vec<StaticObstacle>,
    /// Walls.
    pub walls: Option<Aabb>,
    /// Time step (s).
    pub dt: f64,
    /// Vertices per half turn of the rotation polygon.
    pub rotation_vertices: u32,
}

impl PlanContext {
    /// Whether agent `who` may move along `[a, b]` with the others where they are: inside the
    /// union of the two cells, clear of every other body's braking path, of the static obstacles
    /// and inside the walls.
    fn leg_ok(&self, who: usize, a: DVec2, b: DVec2) -> bool {
        let r = self.movers[who].radius;
        let leg = Capsule { a, b, radius: r };
        segment_in_union(&self.cells, a, b, EPSILON)
            && self.others.iter().all(|o| leg.clear_of(o))
            && self
                .statics
                .iter()
                .all(|o| segment_clear_of_static(o, a, b, r))
            && self.walls.is_none_or(|w| segment_inside_walls(&w, a, b, r))
    }

    /// Whether a phase from `from` to `to` is safe: both legs are (see `leg_ok`), and the two
    /// agents stay at least their radii apart throughout (exact: with a common profile the
    /// difference of their positions moves along a segment).
    fn phase_ok(&self, from: [DVec2; 2], to: [DVec2; 2]) -> bool {
        if phase_profile(&self.movers, from, to, self.dt).is_none() {
            return false;
        }
        let reach = self.movers[0].radius + self.movers[1].radius;
        point_segment_distance(DVec2::ZERO, from[0] - from[1], to[0] - to[1]) >= reach - EPSILON
            && (0..2).all(|w| from[w].distance(to[w]) <= MIN_LEG || self.leg_ok(w, from[w], to[w]))
    }

    fn plan_ok(&self, plan: &SwapPlan) -> bool {
        plan.phases().all(|(f, t)| self.phase_ok(f, t))
    }

    /// Steps the plan takes.
    pub(crate) fn steps(&self, plan: &SwapPlan) -> u64 {
        plan.phases()
            .map(|(f, t)| {
                phase_profile(&self.movers, f, t, self.dt)
                    .map_or(u64::MAX / 4, |p| u64::from(p.steps))
            })
            .sum()
    }

    /// The rotation plan in one sense, if it is safe.
    pub(crate) fn rotation(&self, counter_clockwise: bool) -> Option<SwapPlan> {
        let [p0, p1] = self.start;
        let m = 0.5 * (p0 + p1);
        let r0 = p0.distance(m);
        if r0 <= MIN_LEG {
            return None;
        }
        let n = self.rotation_vertices.max(2);
        let delta = std::f64::consts::PI / f64::from(n);
        let rv = r0 / (0.5 * delta).cos();
        let theta0 = (p0 - m).to_angle();
        let sense = if counter_clockwise { 1.0 } else { -1.0 };
        let mut waypoints: Vec<[DVec2; 2]> = (0..n)
            .map(|j| {
                let w = m + rv * DVec2::from_angle(theta0 + sense * (0.5 + f64::from(j)) * delta);
                [w, 2.0 * m - w]
            })
            .collect();
        waypoints.push([p1, p0]);
        let plan = SwapPlan {
            kind: PlanKind::Rotation { counter_clockwise },
            start: self.start,
            waypoints,
        };
        self.plan_ok(&plan).then_some(plan)
    }

    /// The sample points of the staged planner: the two starts, rings around the pair's midpoint
    /// and around each start (0.5 to 3 times the sum of the radii), and a grid of spacing
    /// `spacing` (coarser if that would give more than about 600 points) over the bounding box of
    /// the two cells, within 3 times the sum of the radii of the midpoint. Only points where agent
    /// 0 or 1 could stand are kept.
    fn sample_points(&self, spacing: f64) -> Vec<DVec2> {
        let [p0, p1] = self.start;
        let reach = self.movers[0].radius + self.movers[1].radius;
        let m = 0.5 * (p0 + p1);
        let axis = (p1 - p0).to_angle();
        let mut points = vec![p0, p1];
        let ring = |points: &mut Vec<DVec2>, c: DVec2, f: f64, n: u32| {
            for j in 0..n {
                let a = axis + f64::from(j) * std::f64::consts::TAU / f64::from(n);
                points.push(c + f * reach * DVec2::from_angle(a));
            }
        };
        for f in [0.55, 1.05, 1.5, 2.0, 3.0] {
            ring(&mut points, m, f, 24);
        }
        for c in [p0, p1] {
            for f in [0.5, 1.0, 1.5] {
                ring(&mut points, c, f, 16);
            }
        }
        let extent = 3.0 * reach + 0.5 * p0.distance(p1);
        let (mut lo, mut hi) = (m - DVec2::splat(extent), m + DVec2::splat(extent));
        let (mut clo, mut chi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for v in self.cells.iter().flat_map(|c| c.polygon.vertices()) {
            clo = clo.min(*v);
            chi = chi.max(*v);
        }
        lo = lo.max(clo);
        hi = hi.min(chi);
        // At most about 600 grid points.
        let area = ((hi.x - lo.x) * (hi.y - lo.y)).max(0.0);
        let spacing = spacing.max((area / 600.0).sqrt());
        let n = ((hi - lo) / spacing).ceil();
        if n.x.is_finite() && n.y.is_finite() && n.x >= 0.0 && n.y >= 0.0 {
            for ix in 0..=(n.x as u32) {
                for iy in 0..=(n.y as u32) {
                    points.push(lo + spacing * DVec2::new(f64::from(ix), f64::from(iy)));
                }
            }
        }
        let mut kept = vec![p0, p1];
        kept.extend(
            points
                .into_iter()
                .skip(2)
                .filter(|&p| self.leg_ok(0, p, p) || self.leg_ok(1, p, p)),
        );
        kept
    }

    /// The roadmap of agent `who`: between every two sample points at most `link` apart (or
    /// either a start), the straight legs that pass [`Self::leg_ok`], weighted by their steps.
    fn roadmap(&self, who: usize, points: &[DVec2], link: f64) -> Vec<Vec<(usize, u64)>> {
        let mv = &self.movers[who];
        let free: Vec<bool> = points.iter().map(|&p| self.leg_ok(who, p, p)).collect();
        let mut adj = vec![Vec::new(); points.len()];
        for u in 0..points.len() {
            for v in u + 1..points.len() {
                let d = points[u].distance(points[v]);
                if !(free[u] && free[v]) || (d > link && u > 1) || d <= MIN_LEG {
                    continue;
                }
                if self.leg_ok(who, points[u], points[v]) {
                    let w = u64::from(leg_profile(d, &mv.limits, mv.dynamics, self.dt).steps);
                    adj[u].push((v, w));
                    adj[v].push((u, w));
                }
            }
        }
        adj
    }

    /// Shortens a path of agent `who` with the other agent standing at `other`: from each point,
    /// straight to the farthest later point the leg allows.
    fn shortcut(&self, who: usize, path: &[DVec2], other: DVec2) -> Vec<DVec2> {
        let reach = self.movers[0].radius + self.movers[1].radius;
        let ok = |a: DVec2, b: DVec2| {
            point_segment_distance(other, a, b) >= reach - EPSILON && self.leg_ok(who, a, b)
        };
        let mut out = Vec::with_capacity(path.len());
        let mut i = 0;
        while i < path.len() {
            out.push(path[i]);
            let next = (i + 1..path.len())
                .rev()
                .find(|&j| ok(path[i], path[j]))
                .unwrap_or(i + 1);
            i = next;
        }
        out
    }

    /// The staged plan: agent `first` moves first. One agent moves at a time along roadmap
    /// paths: the first to a staging point `s_a` (the other at its start), the other to a staging
    /// point `s_b` or straight to the first's start, the first on to the other's start, the other
    /// to the first's start. Pairs of staging points are tried in order of total steps; the first
    /// plan that passes the phase checks is taken, with its paths shortened.
    pub(crate) fn staged(&self, first: usize) -> Option<SwapPlan> {
        let (fa, fb) = (first, 1 - first);
        let (ia, ib) = (fa, fb); // sample index of each start (0 and 1)
        let (pa, pb) = (self.start[fa], self.start[fb]);
        let reach = self.movers[0].radius + self.movers[1].radius;
        let spacing = 0.4 * self.movers[0].radius.min(self.movers[1].radius);
        let points = self.sample_points(spacing);
        let link = 2.5 * spacing.max(0.1 * reach);
        let adj_a = self.roadmap(fa, &points, link);
        let adj_b = self.roadmap(fb, &points, link);
        let avoid = |at: DVec2| {
            move |u: DVec2, v: DVec2| point_segment_distance(at, u, v) >= reach - EPSILON
        };
        let t1 = dijkstra(&adj_a, &points, ia, avoid(pb));
        let t3 = dijkstra(&adj_a, &points, ib, |_, _| true);
        let t2 = dijkstra(&adj_b, &points, ib, |_, _| true);
        let t4 = dijkstra(&adj_b, &points, ia, avoid(pb));
        let mut firsts: Vec<(u64, usize)> = (2..points.len())
            .filter_map(|s| Some((t1.cost(s)?.checked_add(t3.cost(s)?)?, s)))
            .collect();
        let mut seconds: Vec<(u64, usize)> = std::iter::once(ia)
            .chain(2..points.len())
            .filter_map(|s| Some((t2.cost(s)?.checked_add(t4.cost(s)?)?, s)))
            .collect();
        firsts.sort_unstable();
        seconds.sort_unstable();
        let path2: Vec<Vec<usize>> = seconds.iter().map(|&(_, s)| t2.path(s)).collect();
        let path3: Vec<Vec<usize>> = firsts.iter().map(|&(_, s)| t3.path(s)).collect();
        let clear_of = |path: &[usize], p: DVec2| {
            path.first()
                .is_some_and(|&s| points[s].distance(p) >= reach - EPSILON)
                && path.windows(2).all(|w| {
                    point_segment_distance(p, points[w[0]], points[w[1]]) >= reach - EPSILON
                })
        };
        // The cheapest pairs that pass the quick necessary conditions (the second's way out keeps
        // clear of the first's staging point, the first's way in of the second's), cheapest first;
        // both lists are sorted, so the inner loop stops at the first pair too dear to be kept.
        const KEEP: usize = 64;
        let mut pairs: std::collections::BinaryHeap<(u64, usize, usize)> =
            std::collections::BinaryHeap::new();
        for (ia_, &(ca, sa)) in firsts.iter().enumerate() {
            if pairs.len() >= KEEP && pairs.peek().is_some_and(|t| ca >= t.0) {
                break;
            }
            for (ib_, &(cb, sb)) in seconds.iter().enumerate() {
                let c = ca + cb;
                if pairs.len() >= KEEP && pairs.peek().is_some_and(|t| c >= t.0) {
                    break;
                }
                if clear_of(&path2[ib_], points[sa]) && clear_of(&path3[ia_], points[sb]) {
                    pairs.push((c, sa, sb));
                    if pairs.len() > KEEP {
                        pairs.pop();
                    }
                }
            }
        }
        let pairs = pairs.into_sorted_vec();
        let pair = |a: DVec2, b: DVec2| if fa == 0 { [a, b] } else { [b, a] };
        let pts = |idx: Vec<usize>| idx.into_iter().map(|v| points[v]).collect::<Vec<DVec2>>();
        for &(_, sa, sb) in &pairs {
            let (a, b) = (points[sa], points[sb]);
            let legs = [
                (fa, self.shortcut(fa, &pts(t1.path(sa)), pb)),
                (fb, self.shortcut(fb, &pts(t2.path(sb)), a)),
                (
                    fa,
                    self.shortcut(
                        fa,
                        &pts(t3.path(sa)).into_iter().rev().collect::<Vec<_>>(),
                        b,
                    ),
                ),
                (
                    fb,
                    self.shortcut(
                        fb,
                        &pts(t4.path(sb)).into_iter().rev().collect::<Vec<_>>(),
                        pb,
                    ),
                ),
            ];
            let mut waypoints = Vec::new();
            let (mut at_a, mut at_b) = (pa, pb);
            for (who, path) in &legs {
                for &q in path.iter().skip(1) {
                    if *who == fa {
                        at_a = q;
                    } else {
                        at_b = q;
                    }
                    waypoints.push(pair(at_a, at_b));
                }
            }
            let plan = SwapPlan {
                kind: PlanKind::Staged { first },
                start: self.start,
                waypoints,
            };
            if plan.waypoints.last() == Some(&[self.start[1], self.start[0]]) && self.plan_ok(&plan)
            {
                return Some(plan);
            }
        }
        None
    }

    /// The quickest safe rotation (agents of the same dynamics), else the quickest safe staged
    /// plan; ties go to counter-clockwise and to the initiator moving first.
    pub(crate) fn best(&self) -> Option<SwapPlan> {
        let quickest = |plans: &mut dyn Iterator<Item = SwapPlan>| {
            plans
                .map(|p| (self.steps(&p), p))
                .min_by_key(|(s, _)| *s)
                .map(|(_, p)| p)
        };
        quickest(
            &mut [true, false]
                .into_iter()
                .filter_map(|ccw| self.rotation(ccw)),
        )
        .or_else(|| quickest(&mut [0, 1].into_iter().filter_map(|first| self.staged(first))))
    }

    /// The region a plan sweeps: one capsule per moving leg, and the two starts.
    pub(crate) fn zone(&self, plan: &SwapPlan) -> Vec<Capsule> {
        let mut zone: Vec<Capsule> = (0..2)
            .map(|w| Capsule::point(plan.start[w], self.movers[w].radius))
            .collect();
        for (f, t) in plan.phases() {
            for w in 0..2 {
                if f[w].distance(t[w]) > MIN_LEG {
                    zone.push(Capsule {
                        a: f[w],
                        b: t[w],
                        radius: self.movers[w].radius,
                    });
                }
            }
        }
        zone
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vrvo_geometry::{bvc, Bounds, Disc};

    fn limits() -> Limits {
        Limits::new(2.0, 1.0).unwrap()
    }

    fn mover(dynamics: DynamicsKind) -> Mover {
        Mover {
            radius: 0.25,
            limits: limits(),
            dynamics,
        }
    }

    fn context(p0: DVec2, p1: DVec2, others: &[DVec2], dynamics: DynamicsKind) -> PlanContext {
        let bounds = Bounds::Local { half_extent: 6.0 };
        let discs: Vec<Disc> = others.iter().map(|&p| Disc::new(p, 0.25)).collect();
        let cells = [
            bvc(&Disc::new(p0, 0.25), &discs, &[], &bounds).unwrap(),
            bvc(&Disc::new(p1, 0.25), &discs, &[], &bounds).unwrap(),
        ];
        PlanContext {
            movers: [mover(dynamics); 2],
            start: [p0, p1],
            cells,
            others: others.iter().map(|&p| Capsule::point(p, 0.25)).collect(),
            statics: Vec::new(),
            walls: None,
            dt: 0.1,
            rotation_vertices: 8,
        }
    }

    #[test]
    fn double_integrator_leg_is_rest_to_rest_within_the_limits() {
        for length in [1e-6, 0.01, 0.3, 1.0, 7.5] {
            let p = leg_profile(length, &limits(), DynamicsKind::Double, 0.1);
            assert!(p.accel <= 1.0 + 1e-15, "{p:?}");
            let t = f64::from(p.half) * 0.1;
            assert!((p.accel * t * t - length).abs() < 1e-12 * length.max(1.0));
            assert!(p.accel * t <= 2.0 + 1e-12);
            assert_eq!(p.steps, 2 * p.half);
        }
    }

    #[test]
    fn single_integrator_leg_keeps_to_the_speed_limit() {
        for length in [1e-6, 0.2, 0.2000001, 3.0] {
            let p = leg_profile(length, &limits(), DynamicsKind::Single, 0.1);
            assert!(length / (f64::from(p.steps) * 0.1) <= 2.0);
            assert!(length / (f64::from(p.steps - 1).max(0.5) * 0.1) > 2.0 || p.steps == 1);
        }
    }

    #[test]
    fn rotation_of_a_free_pair_keeps_their_start_distance() {
        let (p0, p1) = (DVec2::ZERO, DVec2::new(0.5, 0.0));
        let ctx = context(p0, p1, &[], DynamicsKind::Single);
        let plan = ctx.rotation(true).unwrap();
        assert_eq!(plan.waypoints.last(), Some(&[p1, p0]));
        for (f, t) in plan.phases() {
            let d = point_segment_distance(DVec2::ZERO, f[0] - f[1], t[0] - t[1]);
            assert!(d >= 0.5 - 1e-12, "{d}");
        }
    }

    #[test]
    fn rotation_sweeps_both_sides_so_a_neighbour_on_either_side_refuses_it() {
        // Whatever the sense, one agent passes each side of the pair: a neighbour 0.7 m beside
        // the midpoint is 0.445 m from the path, less than two radii.
        let (p0, p1) = (DVec2::ZERO, DVec2::new(0.5, 0.0));
        for side in [1.0, -1.0] {
            let ctx = context(
                p0,
                p1,
                &[DVec2::new(0.25, 0.7 * side)],
                DynamicsKind::Single,
            );
            assert!(ctx.rotation(true).is_none() && ctx.rotation(false).is_none());
            assert!(matches!(
                ctx.best().map(|p| p.kind),
                Some(PlanKind::Staged { .. })
            ));
        }
        // 0.8 m away the neighbour is 0.545 m from the path, but the path leaves the union of the
        // two cells (each stops 0.17 m towards the neighbour): refused all the same.
        let ctx = context(p0, p1, &[DVec2::new(0.25, 0.8)], DynamicsKind::Single);
        assert!(ctx.rotation(true).is_none() && ctx.rotation(false).is_none());
        // 1.2 m away the path is inside the union: both senses fit.
        let ctx = context(p0, p1, &[DVec2::new(0.25, 1.2)], DynamicsKind::Single);
        assert!(ctx.rotation(true).is_some() && ctx.rotation(false).is_some());
    }

    #[test]
    fn staged_plan_gets_an_agent_out_of_a_slot_between_two_neighbours() {
        // The partner sits in a slot between two neighbours 0.6 m apart (no room to circle), the
        // initiator outside, touching it.
        let slot = [DVec2::new(0.0, 0.6), DVec2::new(0.0, -0.6)];
        let (p0, p1) = (DVec2::new(0.5, 0.0), DVec2::ZERO);
        let ctx = context(p0, p1, &slot, DynamicsKind::Double);
        assert!(ctx.rotation(true).is_none() && ctx.rotation(false).is_none());
        let plan = ctx.best().unwrap();
        assert!(matches!(plan.kind, PlanKind::Staged { .. }));
        assert_eq!(plan.waypoints.last(), Some(&[p1, p0]));
        for (f, t) in plan.phases() {
            // One moves at a time.
            assert!(f[0] == t[0] || f[1] == t[1]);
        }
    }
}
