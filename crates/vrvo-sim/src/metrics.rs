//! The figures of a run.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// What a run measured. Written by the CLI as `metrics.json`. Lengths in m, times in s, speeds in
/// m/s; `None` is written as `null`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Scenario name.
    pub scenario: String,
    /// Planner of the agents (`vrvo`, `orca`, `bvc`, `none`), or `mixed`.
    pub planner: String,
    /// Dynamics of the agents (`single`, `double`), or `mixed`.
    pub dynamics: String,
    /// Number of agents at the end.
    pub agents: usize,
    /// Steps run.
    pub steps: u64,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Whether every agent is within the goal tolerance at the end.
    pub all_arrived: bool,
    /// Agents within the goal tolerance at the end.
    pub arrived: usize,
    /// Time at which the last agent first reached its goal, when all have (s).
    pub makespan_s: Option<f64>,
    /// Agent–agent pair-steps whose clearance fell below `-1e-9` m at some instant. This and the
    /// other collision counts and clearances are the safety monitor's: with
    /// [`crate::WorldConfig::monitor`] off nothing is checked, and they stay 0 and `None`.
    pub collisions: u64,
    /// Distinct agent pairs that collided.
    pub colliding_pairs: usize,
    /// Collisions (with agents or moving obstacles) in which a planning agent moved towards the
    /// other at the first instant of contact. Passive safety says these are zero.
    pub at_fault_collisions: u64,
    /// Agent–static-obstacle pair-steps below `-1e-9` m clearance.
    pub obstacle_collisions: u64,
    /// Agent–moving-obstacle pair-steps below `-1e-9` m clearance.
    pub moving_obstacle_collisions: u64,
    /// Least agent–agent clearance `|p_i - p_j| - R_i - R_j` over the run, at any instant (m);
    /// `None` when no pair came within [`crate::MONITOR_MARGIN`] of touching.
    pub min_clearance_m: Option<f64>,
    /// Least clearance to a static or moving obstacle (m), likewise.
    pub min_obstacle_clearance_m: Option<f64>,
    /// Deadlocks detected (deadlock resolution): agents that entered `Deadlock` mode, each the
    /// start of an episode that ends resolved, cleared or unresolved (see `vrvo_deadlock::Counts`).
    pub deadlocks_detected: u64,
    /// Deadlock episodes ended by a completed swap.
    #[serde(default)]
    pub deadlocks_resolved: u64,
    /// Deadlock episodes in which the agent moved on by itself before a swap started.
    #[serde(default)]
    pub deadlocks_cleared: u64,
    /// Deadlock episodes ended without a swap (no feasible swap, waited too long, pre-empted by
    /// another swap, timed out, aborted, gave up).
    #[serde(default)]
    pub deadlocks_unresolved: u64,
    /// Swaps started (deadlock resolution).
    #[serde(default)]
    pub swaps_started: u64,
    /// Swaps completed (deadlock resolution).
    pub swaps_completed: u64,
    /// Agent-steps in which a planner used a fallback.
    pub fallbacks: u64,
    /// The fallbacks by kind.
    pub fallbacks_by_kind: BTreeMap<vrvo_planner::FallbackKind, u64>,
    /// Mean path length of the agents (m).
    pub mean_path_length_m: f64,
    /// Mean speed: total path length over agent time (m/s).
    pub mean_speed_mps: f64,
    /// Mean over agents of path length over start-to-goal distance (agents whose goal is their
    /// start are left out).
    pub path_length_ratio: Option<f64>,
    /// Planning time per agent-step (µs): the wall time of the planner calls alone.
    pub us_per_agent_step: f64,
    /// Planning threads.
    pub threads: usize,
    /// Whether the run was stopped before its end (set by the CLI).
    pub interrupted: bool,
}

/// One agent's part in a run's [`Metrics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentFigures {
    /// Where it started (m).
    pub start: glam::DVec2,
    /// Its goal (m).
    pub goal: glam::DVec2,
    /// How far it travelled (m).
    pub path_length_m: f64,
    /// Whether it is home at the end of the run.
    pub arrived: bool,
    /// When it first reached its goal (s), if it did.
    pub arrived_at_s: Option<f64>,
}

/// The totals a run's [`Metrics`] are computed from ([`Metrics::of_run`]): the world's
/// ([`crate::World::metrics`]) or a fleet monitor's, so both count the same way.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunTotals {
    /// Scenario name.
    pub scenario: String,
    /// The agents' planner ([`one_label`]).
    pub planner: String,
    /// The agents' dynamics ([`one_label`]).
    pub dynamics: String,
    /// Every agent's figures.
    pub agents: Vec<AgentFigures>,
    /// The goal tolerance (m): an agent that starts within it of its goal has no path-length
    /// ratio.
    pub goal_tolerance: f64,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time (s).
    pub time_s: f64,
    /// Agent–agent collision pair-steps.
    pub collisions: u64,
    /// Distinct colliding pairs.
    pub colliding_pairs: usize,
    /// Collision pair-steps with an agent at fault.
    pub at_fault_collisions: u64,
    /// Agent–static obstacle collision steps.
    pub obstacle_collisions: u64,
    /// Agent–moving obstacle collision steps.
    pub moving_obstacle_collisions: u64,
    /// Smallest agent–agent clearance (m).
    pub min_clearance_m: Option<f64>,
    /// Smallest agent–obstacle clearance (m).
    pub min_obstacle_clearance_m: Option<f64>,
    /// The deadlock resolver's counts.
    pub deadlocks: vrvo_deadlock::Counts,
    /// Planner fallbacks by kind.
    pub fallbacks_by_kind: BTreeMap<vrvo_planner::FallbackKind, u64>,
    /// Wall time in the planners (ns).
    pub plan_ns: u128,
    /// The planner calls timed.
    pub planned_agent_steps: u64,
    /// Worker threads.
    pub threads: usize,
    /// Whether the run was interrupted.
    pub interrupted: bool,
}

/// The agents' choices as one label: its name when all agree, `"none"` for no agent, else
/// `"mixed"`.
pub fn one_label<T: ToString>(values: impl IntoIterator<Item = T>) -> String {
    let mut names = values.into_iter().map(|v| v.to_string());
    let Some(first) = names.next() else {
        return "none".into();
    };
    if names.all(|n| n == first) {
        first
    } else {
        "mixed".into()
    }
}

impl Metrics {
    /// The figures of a run from its totals: the one computation of every run's metrics.
    pub fn of_run(t: &RunTotals) -> Self {
        let n = t.agents.len();
        let arrived = t.agents.iter().filter(|a| a.arrived).count();
        let all_arrived = arrived == n;
        // An agent that started at its goal arrived at time 0.
        let makespan = all_arrived.then(|| {
            t.agents
                .iter()
                .map(|a| a.arrived_at_s.unwrap_or(0.0))
                .fold(0.0, f64::max)
        });
        let total_path: f64 = t.agents.iter().map(|a| a.path_length_m).sum();
        let ratios: Vec<f64> = t
            .agents
            .iter()
            .filter(|a| a.start.distance(a.goal) > t.goal_tolerance)
            .map(|a| a.path_length_m / a.start.distance(a.goal))
            .collect();
        let d = &t.deadlocks;
        Metrics {
            scenario: t.scenario.clone(),
            planner: t.planner.clone(),
            dynamics: t.dynamics.clone(),
            agents: n,
            steps: t.steps,
            sim_time_s: t.time_s,
            all_arrived,
            arrived,
            makespan_s: makespan,
            collisions: t.collisions,
            colliding_pairs: t.colliding_pairs,
            at_fault_collisions: t.at_fault_collisions,
            obstacle_collisions: t.obstacle_collisions,
            moving_obstacle_collisions: t.moving_obstacle_collisions,
            min_clearance_m: t.min_clearance_m,
            min_obstacle_clearance_m: t.min_obstacle_clearance_m,
            deadlocks_detected: d.detected,
            deadlocks_resolved: d.resolved,
            deadlocks_cleared: d.cleared,
            deadlocks_unresolved: d.unresolved,
            swaps_started: d.swaps_started,
            swaps_completed: d.swaps_completed,
            fallbacks: t.fallbacks_by_kind.values().sum(),
            fallbacks_by_kind: t.fallbacks_by_kind.clone(),
            mean_path_length_m: if n > 0 { total_path / n as f64 } else { 0.0 },
            mean_speed_mps: if n > 0 && t.time_s > 0.0 {
                total_path / (n as f64 * t.time_s)
            } else {
                0.0
            },
            path_length_ratio: (!ratios.is_empty())
                .then(|| ratios.iter().sum::<f64>() / ratios.len() as f64),
            us_per_agent_step: if t.planned_agent_steps > 0 {
                t.plan_ns as f64 / 1e3 / t.planned_agent_steps as f64
            } else {
                0.0
            },
            threads: t.threads,
            interrupted: t.interrupted,
        }
    }
}
