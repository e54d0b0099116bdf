//! [`PlanContext`]: everything a swap plan must keep clear of, the checks of legs, phases and
//! plans against it, the rotation plan, and the choice of the best plan.

use glam::DVec2;
use vrvo_geometry::{Aabb, Cell, StaticObstacle};

use super::{phase_profile, Mover, PlanKind, SwapPlan, MIN_LEG};
use crate::geometry::{
    point_segment_distance, segment_clear_of_static, segment_in_union, segment_inside_walls,
    Capsule,
};
use crate::EPSILON;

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
    pub(super) fn leg_ok(&self, who: usize, a: DVec2, b: DVec2) -> bool {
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

    pub(super) fn plan_ok(&self, plan: &SwapPlan) -> bool {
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
