//! Step 3 and 4 of a node's tick: the bodies of its neighbours from what it has heard, its
//! planner's inputs by the neighbour rule, and the planner's call.

use vrvo_deadlock::{yield_goal, YieldAgent};
use vrvo_planner::{AgentState, Body, Command, DVec2, DynamicsKind};

use super::known::Known;
use super::{Heard, Node, NodeError, MAX_LATENCY_SAMPLES};
use crate::watchdog::{watchdog_body, watchdog_steps};

impl Node {
    /// Plans tick `tick` from what has been delivered by then; `now_unix_ns` is the wall time of
    /// the plan (for the latency figures). Returns the command to apply over the step.
    pub fn plan(&mut self, tick: u64, now_unix_ns: u64) -> Result<Command, NodeError> {
        self.deliver(tick);
        let dt = self.config.dt;
        self.bodies.clear();
        self.ids.clear();
        match &mut self.moving_source {
            Some(source) => source.at_tick(tick, &mut self.moving),
            None => self.moving.clear(),
        }
        self.neighbour_bodies(tick);
        let mut agent = AgentState {
            heading: self.heading,
            angular_speed: 0.0,
            position: self.position,
            velocity: self.velocity,
            radius: self.config.radius,
            max_speed: self.config.limits.max_speed,
            max_accel: self.config.limits.max_accel,
            goal: self.config.goal,
        };
        let me = Body::of_agent(&agent, self.config.dynamics, self.cooperation, dt);
        let id = self.config.id;
        self.stats.ticks += 1;
        self.stats.arrived = self.arrived();
        if self.cooperation.is_reactive() {
            self.surroundings
                .select(&me, &self.config.selection, &self.bodies, &self.moving)
                .map_err(|source| NodeError::Plan { id, source })?;
            self.record_latencies(tick, now_unix_ns);
        }
        let unheard =
            (0..self.gate.roster().len() as u32).any(|j| j != id && !self.heard.contains_key(&j));
        if unheard && self.cooperation.is_reactive() {
            self.stats.waiting += 1;
            self.report.reset();
            return Ok(Command::Brake);
        }
        if self.cooperation.is_reactive() {
            agent.goal = self.yield_target(tick);
        }
        self.call_planner(&agent)
    }

    /// The goal to plan tick `tick` towards, as the world's yielding chooses it
    /// (`vrvo_deadlock::yield_goal`): its own goal moved out of the corridors of the requesting
    /// neighbours among the planner's inputs, from the yielding state each published (radii from
    /// the roster). It asks for way itself when its progress says so, and, with
    /// `requesters_yield`, not while it yields (it did at its last tick). Without yielding, its
    /// goal.
    fn yield_target(&mut self, tick: u64) -> DVec2 {
        let goal = self.config.goal;
        let Some(params) = self.config.yielding else {
            return goal;
        };
        self.requesting = self.progress.asks_for_way(&params, self.target != goal);
        let me = YieldAgent {
            position: self.position,
            radius: self.config.radius,
            goal,
            requesting: self.requesting,
            requests: self.progress.requests(),
            id: u64::from(self.config.id),
        };
        let (bodies, ids, heard, roster) =
            (&self.bodies, &self.ids, &self.heard, self.gate.roster());
        let others = self.surroundings.chosen().iter().filter_map(|&k| {
            let id = ids[k];
            let y = pick(heard.get(&id)?, tick)?.state.yielding?;
            Some(YieldAgent {
                position: bodies[k].position,
                radius: roster.get(id)?.radius,
                goal: y.target,
                requesting: y.requesting,
                requests: y.requests,
                id: u64::from(id),
            })
        });
        self.target = yield_goal(&me, others, &params);
        self.target
    }

    /// The bodies of every neighbour heard, by the rules of the type docs (step 3), into
    /// `self.bodies`, their ids into `self.ids`.
    fn neighbour_bodies(&mut self, tick: u64) {
        let dt = self.config.dt;
        let time = tick as f64 * dt;
        let own_travel = self
            .config
            .dynamics
            .reach(self.velocity.length(), &self.config.limits, dt)
            .1;
        let roster = self.gate.roster();
        for (&id, states) in &self.heard {
            let (Some(h), Some(entry)) = (pick(states, tick), roster.get(id)) else {
                continue;
            };
            let known = Known::of(&h.state, time);
            let gone = self.gone.get(&id);
            // With a watchdog of `w`, a neighbour may have died since its newest state, its base
            // then keeping the last command beyond the published step until the watchdog fires:
            // while fresh it cooperates, with the uncertainty of a state that much older (none
            // more when `w` is at most a step, for a base that stops in the cell of its last
            // plan). Once the fleet says it is gone, it is dead, where its base's watchdog takes
            // it (from the newer of its newest state heard and the one the fleet sent). Silence
            // alone is not death: a stale one is a non-reactive disc of its reach, as without a
            // watchdog (stopped where its watchdog would leave it, a live one whose states were
            // lost was run into).
            let stale = known.age.abs() > self.config.stale_after;
            let body = match entry.watchdog_s {
                Some(w) if gone.is_some() => {
                    self.stats.stale += 1;
                    let newest = match gone {
                        Some(Some(last)) if last.step > h.state.step => last,
                        _ => &h.state,
                    };
                    watchdog_body(newest, entry, w, tick, dt)
                }
                _ if !stale && gone.is_none() => {
                    self.stats.fresh += 1;
                    let beyond = entry
                        .watchdog_s
                        .map_or(0.0, |w| (watchdog_steps(w, dt) - 1) as f64 * dt);
                    let (known, spread) = dead_reckoned(known, entry.dynamics, beyond, dt);
                    known.neighbour(&h.state, entry, self.position, own_travel, spread, dt)
                }
                _ => {
                    self.stats.stale += 1;
                    known.stale(entry, dt)
                }
            };
            self.bodies.push(body);
            self.ids.push(id);
        }
    }

    /// Records the latency of every state the neighbour rule chose that no plan had used yet.
    fn record_latencies(&mut self, tick: u64, now_unix_ns: u64) {
        for &k in self.surroundings.chosen() {
            let states = self.heard.get_mut(&self.ids[k]);
            if let Some(h) = states.and_then(|st| pick_mut(st, tick)) {
                if !h.used {
                    h.used = true;
                    // Untimed (0), or sent after this plan by the sender's clock: not a latency.
                    let timed = h.state.sent_unix_ns > 0 && h.state.sent_unix_ns <= now_unix_ns;
                    if timed && self.stats.latencies_ms.len() < MAX_LATENCY_SAMPLES {
                        let ns = now_unix_ns.saturating_sub(h.state.sent_unix_ns);
                        self.stats.latencies_ms.push(ns as f64 * 1e-6);
                    }
                }
            }
        }
    }

    /// Calls the planner for `agent` with its chosen inputs (none for a non-reactive agent), counting its time, fallbacks and
    /// errors.
    fn call_planner(&mut self, agent: &AgentState) -> Result<Command, NodeError> {
        let (id, dt) = (self.config.id, self.config.dt);
        let (neighbours, moving) = if self.cooperation.is_reactive() {
            (self.surroundings.neighbours(), self.surroundings.moving())
        } else {
            (&[][..], &[][..])
        };
        let start = std::time::Instant::now();
        let result = self.planner.plan_into(
            agent,
            neighbours,
            &self.obstacles,
            moving,
            dt,
            &mut self.report,
        );
        self.stats.plan_ns += start.elapsed().as_nanos() as u64;
        match result {
            Ok(command) => {
                if let Some(f) = &self.report.fallback {
                    self.stats.fallbacks += 1;
                    *self.stats.fallbacks_by_kind.entry(f.kind()).or_default() += 1;
                }
                Ok(command)
            }
            Err(source) => {
                self.stats.plan_errors += 1;
                self.report.reset();
                Err(NodeError::Plan { id, source })
            }
        }
    }
}

/// A fresh neighbour, as [`Known::neighbour`] is to be given it, when it may have died since its
/// newest state and its base then keeps that state's command for `beyond` s (after the published
/// step, until its watchdog fires), and the spread (m) to add to its uncertainty. A single
/// integrator known exactly now moves, if dead, along the segment its velocity (its command)
/// traces in `beyond`: it is given at the segment's middle, spread by half its length (it may be
/// alive at either end, or on it). Otherwise the command is unknown, or a double integrator's
/// path bends: it is given as known `beyond` s earlier than it is. A state of a later tick
/// (this node behind) is as uncertain backwards.
fn dead_reckoned(known: Known, dynamics: DynamicsKind, beyond: f64, dt: f64) -> (Known, f64) {
    let exact = known.age.abs() < 0.5 * dt;
    let age = known.age;
    match dynamics {
        _ if beyond == 0.0 => (known, 0.0),
        DynamicsKind::Single if exact => {
            let mut k = known;
            k.state.position += k.state.velocity * (0.5 * beyond);
            (k, 0.5 * beyond * k.state.velocity.length())
        }
        _ if age < -0.5 * dt => (
            Known {
                age: age - beyond,
                ..known
            },
            0.0,
        ),
        _ => (
            Known {
                age: age.max(0.0) + beyond,
                ..known
            },
            0.0,
        ),
    }
}

/// The state of a neighbour to plan tick `tick` from: the newest of a step up to `tick`, else (a
/// node running behind its neighbours) the earliest.
fn pick(states: &[Heard], tick: u64) -> Option<&Heard> {
    states
        .iter()
        .rev()
        .find(|h| h.state.step <= tick)
        .or(states.first())
}

fn pick_mut(states: &mut [Heard], tick: u64) -> Option<&mut Heard> {
    let k = states
        .iter()
        .rposition(|h| h.state.step <= tick)
        .unwrap_or(0);
    states.get_mut(k)
}
