//! Yielding: deadlock resolution that only moves goals, so the planner's guarantee is untouched.
//!
//! An agent that has made no progress towards its goal for a while **asks for way**
//! ([`Progress`]): for [`YieldParams::request_steps`] steps it is *requesting*. Every agent that
//! takes part and is not requesting itself, and that stands in a requester's **corridor** (the
//! segment from the requester to its goal, widened by both radii and [`YieldParams::margin`]),
//! plans towards its own goal moved sideways out of that corridor, on the side where it stands
//! ([`yield_goal`]). Once the request ends it plans towards its own goal again.
//!
//! Nothing here commands a motion: the yielding agent's planner (V-RVO, BVC) still builds its cell
//! and keeps every step in it, so collision avoidance and, for double integrators, passive safety
//! hold exactly as without resolution. Measured on the randomised suites (`vrvo suite`,
//! `docs/results.md`, "Liveness"), it takes single-integrator V-RVO agents home where neither the
//! planner alone nor the swaps of Algorithm 2 did, and double integrators that track the single
//! integrator's velocity (`vrvo_planner::DiControl::Track`) where the planner alone did not.
//!
//! What an agent needs of its neighbours: position, radius, goal, and whether it is requesting;
//! with [`YieldParams::requesters_yield`] also how many requests it has made and its id. A robot
//! that broadcasts its goal, its request flag and its request count with its state can yield the
//! same way.

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::DeadlockError;

/// Parameters of yielding. The defaults are ours, measured on the randomised suites with the
/// paper's agents (radius 0.15–0.4 m, 2 m/s, 0.1 s steps).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct YieldParams {
    /// Steps without progress before an agent asks for way. Default 20 (2 s).
    pub stuck_steps: u32,
    /// Progress (m): getting closer to the goal than the best distance of the stretch by more than
    /// this restarts the count. Default 0.05 m.
    pub progress: f64,
    /// Steps a request lasts. Default 30 (3 s): long enough for the yielding agents to move aside
    /// and the requester to pass.
    pub request_steps: u32,
    /// Clearance (m) a yielding agent leaves beside a requester's corridor, beyond the two radii.
    /// Default 0.1 m.
    pub margin: f64,
    /// Whether a requester yields to the requesters that outrank it ([`YieldAgent::outranks`]),
    /// and asks for nothing while it does. Without it a requester keeps its own goal, and two
    /// requesters in each other's way both wait for the other. Default `false`; the deadlock
    /// parameters set it per dynamics ([`crate::DeadlockParams::double_integrator_yielding`]).
    pub requesters_yield: bool,
}

impl Default for YieldParams {
    fn default() -> Self {
        Self {
            stuck_steps: 20,
            progress: 0.05,
            request_steps: 30,
            margin: 0.1,
            requesters_yield: false,
        }
    }
}

impl YieldParams {
    /// Checks the parameters: step counts at least 1, `progress` and `margin` finite and
    /// non-negative.
    pub fn validate(&self) -> Result<(), DeadlockError> {
        for (what, v) in [("progress", self.progress), ("margin", self.margin)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(DeadlockError::BadParameter { what, value: v });
            }
        }
        for (what, v) in [
            ("stuck_steps", self.stuck_steps),
            ("request_steps", self.request_steps),
        ] {
            if v < 1 {
                return Err(DeadlockError::BadParameter {
                    what,
                    value: f64::from(v),
                });
            }
        }
        Ok(())
    }
}

/// One agent's record of progress towards its goal, updated once per step ([`Progress::observe`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    towards: Option<DVec2>,
    best: f64,
    since: u32,
    request_left: u32,
    requests: u64,
}

impl Default for Progress {
    fn default() -> Self {
        Self {
            towards: None,
            best: f64::INFINITY,
            since: 0,
            request_left: 0,
            requests: 0,
        }
    }
}

impl Progress {
    /// Whether the agent is asking for way in the coming step.
    pub fn requesting(&self) -> bool {
        self.request_left > 0
    }

    /// Whether the agent asks for way in the coming step, as its neighbours are told: when it is
    /// [`requesting`](Progress::requesting), but not while it yields to another requester (it
    /// did at its last step, `yielded`) if `params` has [`YieldParams::requesters_yield`].
    pub fn asks_for_way(&self, params: &YieldParams, yielded: bool) -> bool {
        self.requesting() && !(yielded && params.requesters_yield)
    }

    /// Requests made so far.
    pub fn requests(&self) -> u64 {
        self.requests
    }

    /// Records the end of a step: the agent is `distance` m from `towards`, the point it heads
    /// for (its goal, or a waypoint on the way), and `arrived` when it is within the goal
    /// tolerance (an arrived agent never requests, and its record restarts). When `towards`
    /// changes (the next waypoint), the stretch restarts: progress is measured towards the new
    /// point from here on.
    pub fn observe(&mut self, distance: f64, towards: DVec2, arrived: bool, params: &YieldParams) {
        self.request_left = self.request_left.saturating_sub(1);
        if self.towards != Some(towards) {
            self.towards = Some(towards);
            self.best = f64::INFINITY;
            self.since = 0;
        }
        if arrived {
            *self = Progress {
                requests: self.requests,
                towards: self.towards,
                ..Progress::default()
            };
            return;
        }
        if distance < self.best - params.progress {
            self.best = distance;
            self.since = 0;
            return;
        }
        self.since += 1;
        if self.since >= params.stuck_steps {
            self.request_left = params.request_steps;
            self.requests += 1;
            self.since = 0;
            self.best = distance;
        }
    }
}

/// What [`yield_goal`] needs of an agent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YieldAgent {
    /// Position (m).
    pub position: DVec2,
    /// Radius (m).
    pub radius: f64,
    /// The goal it plans towards (m).
    pub goal: DVec2,
    /// Whether it is asking for way ([`Progress::requesting`]).
    pub requesting: bool,
    /// Its priority among requesters: the requests it has made ([`Progress::requests`]), so that
    /// the longer an agent has been stuck, the more others make way for it.
    pub requests: u64,
    /// Its id: the lower id has priority between requesters that made as many requests.
    pub id: u64,
}

impl YieldAgent {
    /// Whether `self` has priority over `other` as requesters: more requests made, then the lower id.
    pub fn outranks(&self, other: &YieldAgent) -> bool {
        (self.requests, std::cmp::Reverse(self.id)) > (other.requests, std::cmp::Reverse(other.id))
    }
}

/// The goal `me` plans towards this step: its own goal, moved sideways out of the corridor of every
/// requesting neighbour ahead of which `me` stands (in the order given), on the side of the
/// corridor's line where `me` is (the right of the requester's direction when exactly on it). A
/// requesting agent keeps its own goal, or with [`YieldParams::requesters_yield`] yields only to
/// requesters that outrank it ([`YieldAgent::outranks`]), so that of two requesters in each
/// other's way one makes room.
///
/// A corridor runs from the requester's position to its goal, extended by the two radii and the
/// margin at both ends, and is `2 (r_me + r_j + margin)` wide. `me` is ahead when its position
/// projects onto that length in front of the requester, wherever it is beside the line: an agent
/// that has stepped out stays out while the request lasts, instead of going back to its goal in
/// the corridor and out again.
pub fn yield_goal(
    me: &YieldAgent,
    neighbours: impl IntoIterator<Item = YieldAgent>,
    params: &YieldParams,
) -> DVec2 {
    let mut goal = me.goal;
    for j in neighbours {
        if !j.requesting || (me.requesting && !(params.requesters_yield && j.outranks(me))) {
            continue;
        }
        let along = j.goal - j.position;
        let len = along.length();
        if len <= crate::EPSILON {
            continue;
        }
        let u = along / len;
        let width = me.radius + j.radius + params.margin;
        let rel = me.position - j.position;
        let t = rel.dot(u);
        let lateral = u.perp_dot(rel);
        if t <= 0.0 || t > len + width {
            continue;
        }
        let side = if lateral.abs() <= crate::EPSILON {
            -1.0
        } else {
            lateral.signum()
        };
        let g = goal - j.position;
        let (gt, gl) = (g.dot(u), u.perp_dot(g));
        if gt > -width && gt < len + width && gl * side < width {
            goal = j.position + u * gt + u.perp() * (side * width);
        }
    }
    goal
}

#[cfg(test)]
mod tests {
    use super::*;

    fn agent(x: f64, y: f64, gx: f64, gy: f64, requesting: bool) -> YieldAgent {
        YieldAgent {
            position: DVec2::new(x, y),
            radius: 0.25,
            goal: DVec2::new(gx, gy),
            requesting,
            requests: 0,
            id: 0,
        }
    }

    #[test]
    fn an_agent_in_a_requesters_corridor_moves_its_goal_out_on_its_own_side() {
        let params = YieldParams::default();
        let j = agent(0.0, 0.0, 4.0, 0.0, true);
        // Standing at its goal, 0.2 m left of the corridor's line, 2 m ahead.
        let me = agent(2.0, 0.2, 2.0, 0.2, false);
        let g = yield_goal(&me, [j], &params);
        assert!((g - DVec2::new(2.0, 0.6)).length() < 1e-12, "{g}");
        // Mirrored: it goes right.
        let me = agent(2.0, -0.2, 2.0, -0.2, false);
        let g = yield_goal(&me, [j], &params);
        assert!((g - DVec2::new(2.0, -0.6)).length() < 1e-12, "{g}");
        // Exactly on the line: to the requester's right.
        let me = agent(2.0, 0.0, 2.0, 0.0, false);
        assert!(yield_goal(&me, [j], &params).y < -0.59);
    }

    #[test]
    fn agents_behind_beside_or_requesting_keep_their_goals() {
        let params = YieldParams::default();
        let j = agent(0.0, 0.0, 4.0, 0.0, true);
        for me in [
            agent(-1.0, 0.0, -1.0, 0.0, false),
            agent(2.0, 0.61, 2.0, 0.61, false),
            agent(2.0, 3.0, 2.0, 3.0, false),
            agent(2.0, 0.0, 2.0, 0.0, true),
            agent(5.0, 0.0, 5.0, 0.0, false),
        ] {
            assert_eq!(yield_goal(&me, [j], &params), me.goal, "{me:?}");
        }
        let quiet = agent(0.0, 0.0, 4.0, 0.0, false);
        let me = agent(2.0, 0.0, 2.0, 0.0, false);
        assert_eq!(yield_goal(&me, [quiet], &params), me.goal);
    }

    #[test]
    fn with_requesters_yield_a_requester_yields_only_to_the_requester_that_outranks_it() {
        let params = YieldParams {
            requesters_yield: true,
            ..YieldParams::default()
        };
        // Two requesters head on, each with its goal in the other's corridor.
        let mut a = agent(0.0, 0.0, 1.5, 0.0, true);
        let mut b = agent(2.0, 0.1, 0.5, 0.1, true);
        (a.id, b.id) = (1, 2);
        // Equal requests: the lower id outranks, so b steps aside and a keeps its goal.
        assert_eq!(yield_goal(&a, [b], &params), a.goal);
        assert_ne!(yield_goal(&b, [a], &params), b.goal);
        // More requests outrank a lower id.
        b.requests = 3;
        assert_ne!(yield_goal(&a, [b], &params), a.goal);
        assert_eq!(yield_goal(&b, [a], &params), b.goal);
        // Without the rule both keep their goals.
        let off = YieldParams::default();
        assert_eq!(yield_goal(&a, [b], &off), a.goal);
        assert_eq!(yield_goal(&b, [a], &off), b.goal);
    }

    #[test]
    fn a_goal_outside_the_corridor_is_kept_by_an_agent_passing_through() {
        let params = YieldParams::default();
        let j = agent(0.0, 0.0, 4.0, 0.0, true);
        let me = agent(2.0, 0.1, 2.0, 3.0, false);
        assert_eq!(yield_goal(&me, [j], &params), me.goal);
    }

    #[test]
    fn progress_requests_after_the_stuck_steps_for_the_request_steps_then_again() {
        let params = YieldParams {
            stuck_steps: 3,
            request_steps: 2,
            ..YieldParams::default()
        };
        let mut p = Progress::default();
        let mut seen = Vec::new();
        for _ in 0..8 {
            p.observe(5.0, DVec2::ZERO, false, &params);
            seen.push(p.requesting());
        }
        // The first observation sets the best distance; three stuck steps then ask for way for
        // two, and the count goes on meanwhile, so a request is renewed while the agent is stuck.
        assert_eq!(seen, [false, false, false, true, true, false, true, true]);
        assert_eq!(p.requests(), 2);
        p.observe(4.0, DVec2::ZERO, false, &params);
        p.observe(0.0, DVec2::ZERO, true, &params);
        assert!(!p.requesting());
        assert_eq!(p.requests(), 2);
    }

    #[test]
    fn progress_by_more_than_the_threshold_restarts_the_count() {
        let params = YieldParams {
            stuck_steps: 3,
            ..YieldParams::default()
        };
        let mut p = Progress::default();
        for k in 0..20 {
            p.observe(10.0 - 0.06 * f64::from(k), DVec2::ZERO, false, &params);
            assert!(!p.requesting(), "step {k}");
        }
    }

    #[test]
    fn a_new_waypoint_restarts_the_stretch() {
        let params = YieldParams {
            stuck_steps: 3,
            ..YieldParams::default()
        };
        let mut p = Progress::default();
        // Farther from each new waypoint than from the last: no request, the stretch restarts.
        for k in 0..10 {
            p.observe(
                5.0 + f64::from(k),
                DVec2::new(f64::from(k), 0.0),
                false,
                &params,
            );
            assert!(!p.requesting(), "step {k}");
        }
        for _ in 0..3 {
            p.observe(20.0, DVec2::ZERO, false, &params);
        }
        assert!(!p.requesting());
        p.observe(20.0, DVec2::ZERO, false, &params);
        assert!(p.requesting());
    }

    #[test]
    fn bad_parameters_are_refused() {
        for params in [
            YieldParams {
                stuck_steps: 0,
                ..YieldParams::default()
            },
            YieldParams {
                margin: f64::NAN,
                ..YieldParams::default()
            },
            YieldParams {
                progress: -1.0,
                ..YieldParams::default()
            },
        ] {
            assert!(params.validate().is_err(), "{params:?}");
        }
        assert!(YieldParams::default().validate().is_ok());
    }
}
