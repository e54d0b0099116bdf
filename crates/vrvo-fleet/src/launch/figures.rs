//! A launched run's [`Metrics`]: the world's computation over the monitor's totals.

use vrvo_scenario::Scenario;
use vrvo_sim::{one_label, AgentFigures, Metrics, RunTotals};

use super::FleetRun;
use crate::{saturating_total, MonitorTotals};

impl FleetRun {
    /// The run's figures ([`Metrics::of_run`], as the world's): arrivals, clearances, collisions
    /// and paths from the monitor's `totals` of `scenario`'s run (an agent is home if the last
    /// step checked ended within the goal tolerance), fallbacks and planner time from the
    /// agents' reports (those of agents killed, or whose reports were lost, are missing), one
    /// thread (each agent plans alone) and no deadlock resolver (the fleet yields instead).
    pub fn metrics(&self, scenario: &Scenario, totals: &MonitorTotals) -> Metrics {
        let ends: Vec<_> = match &self.last {
            Some(c) => c.agents.iter().map(|a| a.end_position).collect(),
            None => scenario.agents.iter().map(|a| a.position).collect(),
        };
        let stats = || self.reports.iter().flatten();
        let mut fallbacks_by_kind = std::collections::BTreeMap::new();
        for s in stats() {
            for (kind, count) in &s.fallbacks_by_kind {
                let total: &mut u64 = fallbacks_by_kind.entry(*kind).or_insert(0);
                *total = total.saturating_add(*count);
            }
        }
        Metrics::of_run(&RunTotals {
            scenario: scenario.name.clone(),
            planner: one_label(scenario.agents.iter().map(|a| a.planner)),
            dynamics: one_label(scenario.agents.iter().map(|a| a.dynamics)),
            agents: scenario
                .agents
                .iter()
                .enumerate()
                .map(|(i, a)| AgentFigures {
                    start: a.position,
                    goal: a.goal,
                    path_length_m: totals.path_length_m.get(i).copied().unwrap_or(0.0),
                    arrived: ends
                        .get(i)
                        .is_some_and(|p| p.distance(a.goal) <= scenario.goal_tolerance),
                    arrived_at_s: totals.arrived_at.get(i).copied().flatten(),
                })
                .collect(),
            goal_tolerance: scenario.goal_tolerance,
            steps: totals.steps,
            time_s: totals.steps as f64 * scenario.dt,
            collisions: totals.collisions,
            colliding_pairs: totals.colliding_pairs,
            at_fault_collisions: totals.at_fault_collisions,
            obstacle_collisions: totals.obstacle_collisions,
            moving_obstacle_collisions: totals.moving_obstacle_collisions,
            min_clearance_m: totals.min_clearance_m,
            min_obstacle_clearance_m: totals.min_obstacle_clearance_m,
            deadlocks: Default::default(),
            fallbacks_by_kind,
            plan_ns: stats().map(|s| u128::from(s.plan_ns)).sum(),
            planned_agent_steps: saturating_total(stats().map(|s| s.ticks)),
            threads: 1,
            interrupted: self.interrupted,
        })
    }
}
