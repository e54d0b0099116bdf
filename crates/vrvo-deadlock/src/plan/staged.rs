//! The staged swap plan ([`PlanKind::Staged`]): sample points around the pair, each agent's
//! roadmap over them, shortest paths on it, and the staging points the plan goes through.

use glam::DVec2;

use super::{leg_profile, PlanContext, PlanKind, SwapPlan, MIN_LEG};
use crate::geometry::point_segment_distance;
use crate::EPSILON;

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

/// The four shortest-path trees of a staged plan, one per phase: `t1` of the first mover from its
/// start, keeping clear of the other's start; `t2` of the other from its start; `t3` of the first
/// mover from the other's start (its phase 3, walked backwards); `t4` of the other from the first
/// mover's start (its phase 4, walked backwards), keeping clear of the other's start.
struct StagingTrees {
    t1: Tree,
    t2: Tree,
    t3: Tree,
    t4: Tree,
}

impl PlanContext {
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
        let ia = first; // sample index of the first mover's start (0 or 1)
        let reach = self.movers[0].radius + self.movers[1].radius;
        let spacing = 0.4 * self.movers[0].radius.min(self.movers[1].radius);
        let points = self.sample_points(spacing);
        let link = 2.5 * spacing.max(0.1 * reach);
        let trees = self.staging_trees(first, &points, link);
        let (firsts, seconds) = staging_costs(&trees, ia, points.len());
        let pairs = cheapest_pairs(&trees, &points, reach, &firsts, &seconds);
        for &(_, sa, sb) in &pairs {
            let plan = self.staged_through(first, &points, &trees, sa, sb);
            if plan.waypoints.last() == Some(&[self.start[1], self.start[0]]) && self.plan_ok(&plan)
            {
                return Some(plan);
            }
        }
        None
    }

    /// The four shortest-path trees of a staged plan with agent `first` moving first, on the two
    /// agents' roadmaps over `points` (legs at most `link` apart): see [`StagingTrees`].
    fn staging_trees(&self, first: usize, points: &[DVec2], link: f64) -> StagingTrees {
        let (fa, fb) = (first, 1 - first);
        let (ia, ib) = (fa, fb); // sample index of each start (0 and 1)
        let pb = self.start[fb];
        let reach = self.movers[0].radius + self.movers[1].radius;
        let adj_a = self.roadmap(fa, points, link);
        let adj_b = self.roadmap(fb, points, link);
        let avoid = |at: DVec2| {
            move |u: DVec2, v: DVec2| point_segment_distance(at, u, v) >= reach - EPSILON
        };
        StagingTrees {
            t1: dijkstra(&adj_a, points, ia, avoid(pb)),
            t3: dijkstra(&adj_a, points, ib, |_, _| true),
            t2: dijkstra(&adj_b, points, ib, |_, _| true),
            t4: dijkstra(&adj_b, points, ia, avoid(pb)),
        }
    }

    /// The staged plan through the staging points `sa` (of the first mover, agent `first`) and
    /// `sb` (of the other): the four phases' roadmap paths, each shortened, as waypoints in which
    /// one agent moves at a time. Not yet checked.
    fn staged_through(
        &self,
        first: usize,
        points: &[DVec2],
        trees: &StagingTrees,
        sa: usize,
        sb: usize,
    ) -> SwapPlan {
        let (fa, fb) = (first, 1 - first);
        let (pa, pb) = (self.start[fa], self.start[fb]);
        let pair = |a: DVec2, b: DVec2| if fa == 0 { [a, b] } else { [b, a] };
        let pts = |idx: Vec<usize>| idx.into_iter().map(|v| points[v]).collect::<Vec<DVec2>>();
        let (a, b) = (points[sa], points[sb]);
        let legs = [
            (fa, self.shortcut(fa, &pts(trees.t1.path(sa)), pb)),
            (fb, self.shortcut(fb, &pts(trees.t2.path(sb)), a)),
            (
                fa,
                self.shortcut(
                    fa,
                    &pts(trees.t3.path(sa)).into_iter().rev().collect::<Vec<_>>(),
                    b,
                ),
            ),
            (
                fb,
                self.shortcut(
                    fb,
                    &pts(trees.t4.path(sb)).into_iter().rev().collect::<Vec<_>>(),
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
        SwapPlan {
            kind: PlanKind::Staged { first },
            start: self.start,
            waypoints,
        }
    }
}

/// Staging points ranked by the total steps through them: `(steps, sample index)`, cheapest first.
type Ranked = Vec<(u64, usize)>;

/// The staging points of each mover, ranked by their phases' costs: the first mover's points
/// (any sample but the starts) by the steps of phases 1 and 3, the other's (the first's start,
/// `ia`, or any sample but the starts) by the steps of phases 2 and 4; unreachable points are
/// left out.
fn staging_costs(trees: &StagingTrees, ia: usize, n_points: usize) -> (Ranked, Ranked) {
    let mut firsts: Ranked = (2..n_points)
        .filter_map(|s| Some((trees.t1.cost(s)?.checked_add(trees.t3.cost(s)?)?, s)))
        .collect();
    let mut seconds: Ranked = std::iter::once(ia)
        .chain(2..n_points)
        .filter_map(|s| Some((trees.t2.cost(s)?.checked_add(trees.t4.cost(s)?)?, s)))
        .collect();
    firsts.sort_unstable();
    seconds.sort_unstable();
    (firsts, seconds)
}

/// The cheapest pairs of staging points `(steps, s_a, s_b)` that pass the quick necessary
/// conditions (the second's way out keeps clear of the first's staging point, the first's way in
/// of the second's), at most 64 of them, cheapest first. Agents are `reach` apart at contact.
fn cheapest_pairs(
    trees: &StagingTrees,
    points: &[DVec2],
    reach: f64,
    firsts: &[(u64, usize)],
    seconds: &[(u64, usize)],
) -> Vec<(u64, usize, usize)> {
    let path2: Vec<Vec<usize>> = seconds.iter().map(|&(_, s)| trees.t2.path(s)).collect();
    let path3: Vec<Vec<usize>> = firsts.iter().map(|&(_, s)| trees.t3.path(s)).collect();
    let clear_of = |path: &[usize], p: DVec2| {
        path.first()
            .is_some_and(|&s| points[s].distance(p) >= reach - EPSILON)
            && path
                .windows(2)
                .all(|w| point_segment_distance(p, points[w[0]], points[w[1]]) >= reach - EPSILON)
    };
    // Both lists are sorted, so the inner loop stops at the first pair too dear to be kept.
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
    pairs.into_sorted_vec()
}
