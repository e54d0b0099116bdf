//! The run's totals: what each step adds to them and to the event log, and the metrics.

use std::collections::{BTreeMap, BTreeSet};

use vrvo_deadlock::Resolver;
use vrvo_planner::FallbackKind;
use vrvo_scenario::AgentSpec;

use super::{Agent, AgentId, Other, SimEvent, World};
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
    /// The run's figures so far.
    pub fn metrics(&self) -> Metrics {
        let n = self.agents.len();
        let label = |f: &dyn Fn(&AgentSpec) -> String| {
            let mut names: Vec<String> = self.agents.iter().map(|a| f(&a.spec)).collect();
            names.dedup();
            match names.as_slice() {
                [one] => one.clone(),
                [] => "none".into(),
                _ => "mixed".into(),
            }
        };
        let arrived = self.agents().filter(|a| a.arrived).count();
        let all_arrived = arrived == n;
        // An agent that started at its goal arrived at time 0.
        let makespan = all_arrived.then(|| {
            self.agents
                .iter()
                .map(|a| a.arrived_at.unwrap_or(0.0))
                .fold(0.0, f64::max)
        });
        let total_path: f64 = self.agents.iter().map(|a| a.path_length).sum();
        let deadlock = self
            .deadlock
            .as_ref()
            .map(Resolver::counts)
            .unwrap_or_default();
        let ratios: Vec<f64> = self
            .agents
            .iter()
            .filter(|a| a.spec.position.distance(a.spec.goal) > self.config.goal_tolerance)
            .map(|a| a.path_length / a.spec.position.distance(a.spec.goal))
            .collect();
        Metrics {
            scenario: self.config.name.clone(),
            planner: label(&|s| s.planner.to_string()),
            dynamics: label(&|s| s.dynamics.to_string()),
            agents: n,
            steps: self.step,
            sim_time_s: self.time,
            all_arrived,
            arrived,
            makespan_s: makespan,
            collisions: self.log.tally.collisions,
            colliding_pairs: self.log.tally.pairs.len(),
            at_fault_collisions: self.log.tally.at_fault,
            obstacle_collisions: self.log.tally.obstacle_collisions,
            moving_obstacle_collisions: self.log.tally.moving_obstacle_collisions,
            min_clearance_m: self.log.tally.min_clearance,
            min_obstacle_clearance_m: self.log.tally.min_obstacle_clearance,
            deadlocks_detected: deadlock.detected,
            deadlocks_resolved: deadlock.resolved,
            deadlocks_cleared: deadlock.cleared,
            deadlocks_unresolved: deadlock.unresolved,
            swaps_started: deadlock.swaps_started,
            swaps_completed: deadlock.swaps_completed,
            fallbacks: self.log.tally.fallbacks.values().sum(),
            fallbacks_by_kind: self.log.tally.fallbacks.clone(),
            mean_path_length_m: if n > 0 { total_path / n as f64 } else { 0.0 },
            mean_speed_mps: if n > 0 && self.time > 0.0 {
                total_path / (n as f64 * self.time)
            } else {
                0.0
            },
            path_length_ratio: (!ratios.is_empty())
                .then(|| ratios.iter().sum::<f64>() / ratios.len() as f64),
            us_per_agent_step: if self.log.tally.agent_steps > 0 {
                self.log.tally.plan_ns as f64 / 1e3 / self.log.tally.agent_steps as f64
            } else {
                0.0
            },
            threads: self.config.threads,
            interrupted: false,
        }
    }
}
