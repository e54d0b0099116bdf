//! Modes, their changes (the events), and the run's counts.

use serde::{Deserialize, Serialize};

vrvo_dynamics::spelled_enum! {
    /// The three modes of the paper's Section "Deadlock", spelled `default`, `hold` and
    /// `deadlock` in every output (trajectories, events, fleet messages).
    Mode, "mode", default Default {
        /// Moving to its goal with its planner, or arrived.
        Default => "default",
        /// Velocity zero, cell kept, while a swap near it runs.
        Hold => "hold",
        /// Detected as deadlocked (waiting for a swap), or one of the two agents of a swap.
        Deadlock => "deadlock",
    }
}

vrvo_dynamics::spelled_enum! {
    /// Why a mode changed.
    Cause, "cause" {
        /// Stuck for `detect_steps` steps: `Default → Deadlock`.
        Detected => "detected",
        /// The initiator's swap starts (`Deadlock → Deadlock`, with the partner), or its partner
        /// joins it (`Default → Deadlock` or `Deadlock → Deadlock`).
        SwapStarted => "swap_started",
        /// Held for a swap: a Voronoi neighbour of one of its two agents, or an agent that would
        /// have come too close to it (the partner field names the initiator).
        Held => "held",
        /// The swap finished: its agents and held neighbours return to `Default`.
        SwapCompleted => "swap_completed",
        /// A waiting agent moved on by itself (faster than `eps_v`, or at its goal):
        /// `Deadlock → Default`.
        Cleared => "cleared",
        /// No neighbour admitted a swap plan: `Deadlock → Default`, retried after `retry_steps`.
        NoFeasibleSwap => "no_feasible_swap",
        /// Waited `max_wait_steps` for a partner at rest or for a free claim:
        /// `Deadlock → Default`.
        WaitedTooLong => "waited_too_long",
        /// A waiting agent was held for another agent's swap (lower id first):
        /// `Deadlock → Hold`.
        PreEmpted => "pre_empted",
        /// The swap did not finish before its time-out; the agents stopped: `→ Default`.
        TimedOut => "timed_out",
        /// The swap was stopped because a step failed its check or an agent left the world.
        Aborted => "aborted",
        /// The agent reached `max_attempts` or `max_swaps`: it is no longer detected
        /// (`→ Default`).
        GaveUp => "gave_up",
    }
}

/// One mode change: the event the simulator records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ModeChange {
    /// The step it happened in (the number the simulator passed).
    pub step: u64,
    /// The agent's id.
    pub agent: u64,
    /// Mode before.
    pub from: Mode,
    /// Mode after.
    pub to: Mode,
    /// The other agent of the swap (for held agents: its initiator), if any.
    pub partner: Option<u64>,
    /// Why.
    pub cause: Cause,
}

/// Totals over a run.
///
/// Every detection opens a deadlock episode, which ends in exactly one way: `resolved` (a swap
/// it took part in completed), `cleared` (it moved on by itself), or `unresolved` (no feasible
/// swap, waited too long, pre-empted, timed out, aborted, gave up). Episodes still open at the end
/// are `detected - resolved - cleared - unresolved`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Counts {
    /// Episodes opened (agents that entered `Deadlock` mode by detection).
    pub detected: u64,
    /// Episodes ended by a completed swap.
    pub resolved: u64,
    /// Episodes in which the agent moved on by itself.
    pub cleared: u64,
    /// Episodes ended without a swap otherwise; the sum of the four `unresolved_*` counts.
    pub unresolved: u64,
    /// Unresolved: no partner admitted a swap plan.
    pub unresolved_no_feasible_swap: u64,
    /// Unresolved: waited `max_wait_steps` for a partner at rest.
    pub unresolved_waited_too_long: u64,
    /// Unresolved: held for another agent's swap while waiting.
    pub unresolved_pre_empted: u64,
    /// Unresolved: its swap timed out or was aborted.
    pub unresolved_swap_stopped: u64,
    /// Swaps started.
    pub swaps_started: u64,
    /// Swaps completed.
    pub swaps_completed: u64,
    /// Swaps stopped before completion (time-out or abort).
    pub swaps_stopped: u64,
    /// Steps in which a swap paused (both agents braking) because a body that is not held came
    /// too close.
    pub pause_steps: u64,
    /// Agents that reached `max_attempts` or `max_swaps` (the episode an agent gives up in counts
    /// under its own reason above).
    pub gave_up: u64,
}
