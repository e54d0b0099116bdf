//! One agent's waypoint follower.

use std::sync::Arc;

use glam::DVec2;

use crate::roadmap::{Field, Roadmap};

/// When a [`Guide`] gives up on its waypoint and queries the roadmap afresh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuideParams {
    /// Calls of [`Guide::target`] (steps) without progress after which the guide queries again.
    pub stall_calls: u32,
    /// Progress is getting this much closer (m) to the waypoint than ever before since it was
    /// chosen.
    pub progress: f64,
    /// How far beyond a waypoint the target is put (m), along the line from the agent through
    /// it, as far as that stays visible. A planner that stops at its target (a double
    /// integrator brakes for it) then keeps its speed up to the corner instead of stopping there;
    /// the braking distance at full speed, `v_max² / (2 a_max)`, is a good value. Zero: the
    /// waypoint itself.
    pub lead: f64,
}

impl Default for GuideParams {
    /// 20 calls (2 s at the paper's 0.1 s step) without getting 0.05 m closer; a lead of 2 m (the
    /// braking distance of the paper's 2 m/s at 1 m/s²).
    fn default() -> Self {
        Self {
            stall_calls: 20,
            progress: 0.05,
            lead: 2.0,
        }
    }
}

/// What the agent aims for now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Aim {
    /// Nothing yet: [`Guide::target`] has not been called.
    Unset,
    /// The real goal: it is visible, or no path is known.
    Goal,
    /// This node of the roadmap.
    Node(usize),
}

/// One agent's global guidance: the target its local planner should aim for, this step.
///
/// It holds the roadmap of the agent's radius (shared) and, computed once for the agent's goal,
/// every node's distance to the goal along the roadmap. Each call of [`Guide::target`] then costs
/// a few segment tests:
/// 1. the goal is passable ([`Roadmap::passable`]: the disc can move straight to it, even if
///    closer to an obstacle than the margin): aim for it;
/// 2. else the current waypoint is still passable, and the agent has made progress towards it
///    within [`GuideParams::stall_calls`] calls: keep it, moving on to the next waypoint of its
///    path as soon as that one is visible;
/// 3. else query: the visible node with the shortest path to the goal ("replan").
///
/// When no node visible from the agent has a path to the goal (the goal is walled off, or the
/// agent is trapped), the target is the real goal: local planning alone, as without guidance.
#[derive(Debug, Clone)]
pub struct Guide {
    roadmap: Arc<Roadmap>,
    goal: DVec2,
    field: Field,
    params: GuideParams,
    aim: Aim,
    /// Least distance to the waypoint since it was chosen (m), and calls since it last shrank by
    /// `params.progress`.
    closest: f64,
    stalled_for: u32,
    queries: u64,
}

impl Guide {
    /// The guide of an agent going to `goal` (m) on `roadmap` (built for its radius). Runs
    /// Dijkstra from the goal over the roadmap once. A non-finite goal leaves every node without
    /// a path, so the target is always the goal.
    pub fn new(roadmap: Arc<Roadmap>, goal: DVec2, params: GuideParams) -> Self {
        let field = roadmap.field(goal);
        Self {
            roadmap,
            goal,
            field,
            params,
            aim: Aim::Unset,
            closest: f64::INFINITY,
            stalled_for: 0,
            queries: 0,
        }
    }

    /// The real goal (m).
    pub fn goal(&self) -> DVec2 {
        self.goal
    }

    /// The roadmap it follows.
    pub fn roadmap(&self) -> &Arc<Roadmap> {
        &self.roadmap
    }

    /// The waypoint chosen by the last call of [`Guide::target`], `None` when it aimed for the goal.
    pub fn waypoint(&self) -> Option<DVec2> {
        match self.aim {
            Aim::Unset | Aim::Goal => None,
            Aim::Node(i) => Some(self.roadmap.nodes()[i]),
        }
    }

    /// How far the agent at `position` (m) still has to go along the route of the last call of
    /// [`Guide::target`] (m): to the waypoint and from there along the roadmap to the goal, or
    /// straight to the goal. Unlike the distance to the point [`Guide::target`] returns, it does not
    /// jump when the waypoint moves on along the path, so it measures progress along the route.
    pub fn remaining(&self, position: DVec2) -> f64 {
        match self.aim {
            Aim::Node(i) => position.distance(self.roadmap.nodes()[i]) + self.field.cost[i],
            Aim::Unset | Aim::Goal => position.distance(self.goal),
        }
    }

    /// How many times it has queried the roadmap (step 3 of the type docs).
    pub fn queries(&self) -> u64 {
        self.queries
    }

    /// Whether the goal has a path from some node, or is visible from `position`.
    pub fn reachable_from(&self, position: DVec2) -> bool {
        self.roadmap.visible(position, self.goal)
            || self.roadmap.best_visible(position, &self.field).is_some()
    }

    /// The point (m) the agent at `position` (m) should plan towards this step: the goal when it
    /// is visible, else the next waypoint of a shortest path (see the type docs). Call it once per
    /// step: the stall count counts calls.
    pub fn target(&mut self, position: DVec2) -> DVec2 {
        // Straight for the goal whenever the disc can get there straight; a waypoint is taken when
        // visible (with the margin) and kept while passable (without).
        if self.roadmap.passable(position, self.goal) {
            self.aim = Aim::Goal;
            return self.goal;
        }
        let kept = match self.aim {
            Aim::Node(i) if self.stalled_for < self.params.stall_calls => self
                .roadmap
                .passable(position, self.roadmap.nodes()[i])
                .then_some(i),
            _ => None,
        };
        match kept {
            Some(mut i) => {
                // Cut the corner as soon as the next waypoint is in sight.
                while let Some(n) = self.field.next[i] {
                    if !self.roadmap.visible(position, self.roadmap.nodes()[n]) {
                        break;
                    }
                    i = n;
                }
                self.choose(Aim::Node(i));
            }
            None => {
                self.queries += 1;
                let aim = self
                    .roadmap
                    .best_visible(position, &self.field)
                    .map_or(Aim::Goal, Aim::Node);
                self.closest = f64::INFINITY;
                self.stalled_for = 0;
                self.aim = aim;
            }
        }
        let waypoint = match self.aim {
            Aim::Unset | Aim::Goal => return self.goal,
            Aim::Node(i) => self.roadmap.nodes()[i],
        };
        let d = position.distance(waypoint);
        if d < self.closest - self.params.progress {
            self.closest = d;
            self.stalled_for = 0;
        } else {
            self.stalled_for += 1;
        }
        self.lead_past(position, waypoint)
    }

    /// The point [`GuideParams::lead`] beyond `waypoint` on the line from `position`, or half as
    /// far, or a quarter, whichever is visible first; else the waypoint.
    fn lead_past(&self, position: DVec2, waypoint: DVec2) -> DVec2 {
        let ahead = (waypoint - position).normalize_or_zero();
        // A NaN lead counts as none.
        if ahead == DVec2::ZERO || self.params.lead.is_nan() || self.params.lead <= 0.0 {
            return waypoint;
        }
        [1.0, 0.5, 0.25]
            .into_iter()
            .map(|f| waypoint + f * self.params.lead * ahead)
            .find(|&p| self.roadmap.visible(position, p))
            .unwrap_or(waypoint)
    }

    /// Switches to `aim`, restarting the progress count when it is a new waypoint.
    fn choose(&mut self, aim: Aim) {
        if aim != self.aim {
            self.aim = aim;
            self.closest = f64::INFINITY;
            self.stalled_for = 0;
        }
    }
}
