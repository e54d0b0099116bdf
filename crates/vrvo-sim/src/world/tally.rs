//! The run's totals: what each step adds to them and to the event log, and the metrics.

use std::collections::{BTreeMap, BTreeSet};

use vrvo_deadlock::Resolver;
use vrvo_planner::FallbackKind;

use super::{Agent, AgentId, Other, SimEvent, World};
use crate::metrics::{one_label, AgentFigures, RunTotals};
use crate::Metrics;

/// The events since they were last taken, and the run totals.
#[derive(Default)]
pub(super) struct Log {
    pub(super) events: Vec<SimEvent>,
    tally: Tally,
    /// What this step adds to the totals, agent by agent (a buffer reused from step to step).
    pub(super) step: Vec<AgentTally>,
}

/// What one agent's step adds to the run totals, read in the parallel pass that checks it, so
/// that the totals are summed from these (compact, in order) rather than from the agents.
#[derive(Clone, Copy, Default)]
pub(super) struct AgentTally {
    plan_ns: u64,
    reactive: bool,
    /// Whether it has events: a fallback or collisions.
    has_events: bool,
    min_clearance: Option<f64>,
    min_obstacle_clearance: Option<f64>,
}

impl AgentTally {
    /// The tally of `a`, once the monitor has checked its step.
    pub(super) fn of(a: &Agent) -> Self {
        Self {
            plan_ns: a.plan_ns,
            reactive: a.cooperation.is_reactive(),
            has_events: a.report.fallback.is_some() || !a.checks.collisions.is_empty(),
            min_clearance: a.checks.min_clearance,
            min_obstacle_clearance: a.checks.min_obstacle_clearance,
        }
    }
}

/// Run totals.
#[derive(Default)]
struct Tally {
    collisions: u64,
    pairs: BTreeSet<(AgentId, AgentId)>,
    at_fault: u64,
    obstacle_collisions: u64,
    moving_obstacle_collisions: u64,
    min_clearance: Option<f64>,
    min_obstacle_clearance: Option<f64>,
    fallbacks: BTreeMap<FallbackKind, u64>,
    plan_ns: u128,
    agent_steps: u64,
}

pub(super) fn min_opt(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

impl Log {
    /// Takes the events recorded since the last call.
    pub(super) fn take_events(&mut self) -> Vec<SimEvent> {
        std::mem::take(&mut self.events)
    }

    /// Adds this step's (number `step`, starting at `time` s) checks, fallbacks and timings to the
    /// run totals, from [`Log::step`], and its events to the event log, in agent order.
    pub(super) fn record(&mut self, step: u64, time: f64, agents: &mut [Agent]) {
        for (t, a) in self.step.iter().zip(agents) {
            self.tally.plan_ns += u128::from(t.plan_ns);
            self.tally.agent_steps += u64::from(t.reactive);
            self.tally.min_clearance = min_opt(self.tally.min_clearance, t.min_clearance);
            self.tally.min_obstacle_clearance =
                min_opt(self.tally.min_obstacle_clearance, t.min_obstacle_clearance);
            if !t.has_events {
                continue;
            }
            if let Some(f) = &a.report.fallback {
                let kind = f.kind();
                *self.tally.fallbacks.entry(kind).or_default() += 1;
                self.events.push(SimEvent::Fallback {
                    step,
                    agent: a.id,
                    kind,
                });
            }
            for (other, check, at_fault) in a.checks.collisions.drain(..) {
                match other {
                    Other::Agent(b) => {
                        self.tally.collisions += 1;
                        self.tally.pairs.insert((a.id.min(b), a.id.max(b)));
                    }
                    Other::StaticObstacle(_) => self.tally.obstacle_collisions += 1,
                    Other::MovingObstacle(_) => self.tally.moving_obstacle_collisions += 1,
                }
                self.tally.at_fault += u64::from(at_fault);
                self.events.push(SimEvent::Collision {
                    step,
                    time: time + check.time,
                    agent: a.id,
                    other,
                    clearance: check.clearance,
                    point: check.point,
                    at_fault,
                });
            }
        }
    }
}

impl World {
    /// The run's figures so far ([`Metrics::of_run`] of its totals).
    pub fn metrics(&self) -> Metrics {
        let tally = &self.log.tally;
        Metrics::of_run(&RunTotals {
            scenario: self.config.name.clone(),
            planner: one_label(self.agents.iter().map(|a| a.spec.planner)),
            dynamics: one_label(self.agents.iter().map(|a| a.spec.dynamics)),
            agents: self
                .agents
                .iter()
                .map(|a| AgentFigures {
                    start: a.spec.position,
                    goal: a.spec.goal,
                    path_length_m: a.path_length,
                    arrived: a.position.distance(a.spec.goal) <= self.config.goal_tolerance,
                    arrived_at_s: a.arrived_at,
                })
                .collect(),
            goal_tolerance: self.config.goal_tolerance,
            steps: self.step,
            time_s: self.time,
            collisions: tally.collisions,
            colliding_pairs: tally.pairs.len(),
            at_fault_collisions: tally.at_fault,
            obstacle_collisions: tally.obstacle_collisions,
            moving_obstacle_collisions: tally.moving_obstacle_collisions,
            min_clearance_m: tally.min_clearance,
            min_obstacle_clearance_m: tally.min_obstacle_clearance,
            deadlocks: self
                .deadlock
                .as_ref()
                .map(Resolver::counts)
                .unwrap_or_default(),
            fallbacks_by_kind: tally.fallbacks.clone(),
            plan_ns: tally.plan_ns,
            planned_agent_steps: tally.agent_steps,
            threads: self.config.threads,
            interrupted: false,
        })
    }
}
