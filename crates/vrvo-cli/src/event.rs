//! Things that happen during a run, for the events CSV.

use serde::{Deserialize, Serialize};
use vrvo_planner::FallbackKind;

use crate::recording::{Mode, Other};

/// Something that happened to an agent at one step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// The step at which it happened.
    pub step: u64,
    /// The time of that step (s).
    pub time: f64,
    /// What happened. Serialised inline, with its name in an `event` field:
    /// `{"step":3,"time":0.3,"event":"fallback","agent":1,"kind":"no_cell"}`.
    #[serde(flatten)]
    pub kind: EventKind,
}

/// What happened; see [`crate::write_events_csv`] for how each kind is written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "event")]
pub enum EventKind {
    /// An agent's planner changed mode.
    ModeChange {
        /// The agent's id.
        agent: usize,
        /// The mode before.
        from: Mode,
        /// The mode after.
        to: Mode,
        /// The agent the change is about (the one it holds for or is deadlocked with), if any.
        partner: Option<usize>,
    },
    /// An agent's planner could not do its usual computation and fell back to something simpler.
    Fallback {
        /// The agent's id.
        agent: usize,
        /// The fallback's name, its kind as the world counts it in `Metrics::fallbacks_by_kind`:
        /// `"all_blocked"`, `"degenerate_cell"`, `"no_cell"`, `"no_safe_plan"` or
        /// `"orca_infeasible"`.
        kind: FallbackKind,
    },
    /// An agent touched or overlapped another agent or an obstacle.
    Collision {
        /// The agent's id.
        a: usize,
        /// What it touched.
        b: Other,
        /// The clearance (m): the distance between the shapes, negative when they overlap.
        clearance: f64,
        /// Whether agent `a` is to blame: for example `false` when a moving obstacle ran into it
        /// while it was braking or standing.
        at_fault: bool,
    },
}

impl EventKind {
    /// The `kind` column of the events CSV: `"mode"`, `"fallback"` or `"collision"`.
    pub fn name(&self) -> &'static str {
        match self {
            EventKind::ModeChange { .. } => "mode",
            EventKind::Fallback { .. } => "fallback",
            EventKind::Collision { .. } => "collision",
        }
    }

    /// The agent the event is about (the `agent` column).
    pub fn agent(&self) -> usize {
        match *self {
            EventKind::ModeChange { agent, .. } | EventKind::Fallback { agent, .. } => agent,
            EventKind::Collision { a, .. } => a,
        }
    }
}
