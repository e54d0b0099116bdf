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
