//! What the world shows of itself: its settings, its agents' ids and views, and its events.

use glam::DVec2;
use vrvo_deadlock::{Cause, Mode};
use vrvo_dynamics::{Command, StepMotion};
use vrvo_geometry::Aabb;
use vrvo_planner::{FallbackKind, PlanReport};
use vrvo_scenario::AgentSpec;

/// Settings of a world.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldConfig {
    /// Name of the scenario (for the metrics).
    pub name: String,
    /// Time step (s).
    pub dt: f64,
    /// An agent has arrived when its centre is within this distance of its goal (m). Default 0.05.
    pub goal_tolerance: f64,
    /// Workspace walls (m): V-RVO and BVC cells are clipped by them. ORCA does not see them
    /// (RVO2 has no walls); give walls as obstacles for ORCA.
    pub bounds: Option<Aabb>,
    /// Planning threads (1 = in the calling thread). Results are bit-for-bit the same for any count.
    pub threads: usize,
    /// Global guidance around the static obstacles (`vrvo-guidance`): each planning agent plans
    /// towards the next visible waypoint of a shortest path to its goal instead of the goal itself
    /// (see [`World`](super::World)). Default on; it changes nothing in a world without static obstacles.
    pub guidance: bool,
    /// The continuous-time safety monitor (step 5 of [`World`](super::World)). Default on. Off, a step skips
    /// it, for a caller that checks safety itself: nothing else changes (the same plans, motions
    /// and trajectories), but nothing is checked, so the metrics count no collisions and no
    /// clearances, and no collision events are written.
    pub monitor: bool,
}

impl Default for WorldConfig {
    /// The paper's step (0.1 s), 0.05 m goal tolerance, no walls, one thread, guidance and the
    /// safety monitor on.
    fn default() -> Self {
        Self {
            name: "world".into(),
            dt: 0.1,
            goal_tolerance: 0.05,
            bounds: None,
            threads: 1,
            guidance: true,
            monitor: true,
        }
    }
}

/// A stable agent identifier: ids are given in order of addition and never reused.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(transparent)]
pub struct AgentId(pub u64);

/// What an agent collided with: in the world's events, the fleet monitor's and every recording.
///
/// Serialised as `{"agent": 3}`, `{"static_obstacle": 1}` or `{"moving_obstacle": 0}`; displayed
/// (and written in the `other` column of the events CSV) as `3`, `static:1` or `moving:0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Other {
    /// Another agent, by its id (its index in the scenario).
    Agent(AgentId),
    /// The static obstacle with this index (in the scenario, and in a recording's obstacles).
    StaticObstacle(usize),
    /// The moving obstacle with this index (in the scenario, and in a frame's moving obstacles).
    MovingObstacle(usize),
}

impl std::fmt::Display for Other {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Other::Agent(id) => write!(f, "{}", id.0),
            Other::StaticObstacle(index) => write!(f, "static:{index}"),
            Other::MovingObstacle(index) => write!(f, "moving:{index}"),
        }
    }
}

/// Something that happened in a step, for logs and tests.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum SimEvent {
    /// A collision found by the continuous-time monitor.
    Collision {
        /// Step number (the step during which it happened, counting from 0).
        step: u64,
        /// Time of the least clearance (s since the start of the run).
        time: f64,
        /// The agent.
        agent: AgentId,
        /// What it collided with.
        other: Other,
        /// Least clearance in the step (m, negative).
        clearance: f64,
        /// Where (m).
        point: DVec2,
        /// Whether a planning agent of the pair was moving towards the other at first contact.
        at_fault: bool,
    },
    /// Deadlock resolution changed an agent's mode (see `vrvo_deadlock::ModeChange`). A swap's
    /// start is also recorded for its initiator (`Deadlock → Deadlock`, with the partner), and an
    /// agent that gives up as `Default → Default` with cause `GaveUp`.
    Mode {
        /// Step number.
        step: u64,
        /// The agent.
        agent: AgentId,
        /// Mode before.
        from: Mode,
        /// Mode after.
        to: Mode,
        /// The other agent of the swap (for a held agent: the swap's initiator), if any.
        partner: Option<AgentId>,
        /// Why.
        cause: Cause,
    },
    /// A planner used a fallback.
    Fallback {
        /// Step number.
        step: u64,
        /// The agent.
        agent: AgentId,
        /// Which fallback.
        kind: FallbackKind,
    },
}

/// One agent as seen from outside the world.
#[derive(Debug, Clone, Copy)]
pub struct AgentView<'a> {
    /// Its id.
    pub id: AgentId,
    /// Its description (start, goal, limits, planner).
    pub spec: &'a AgentSpec,
    /// Current position (m).
    pub position: DVec2,
    /// Current velocity (m/s).
    pub velocity: DVec2,
    /// Current heading (rad, in `(-π, π]`): a differential drive's own; for the integrators the
    /// direction they last moved in.
    pub heading: f64,
    /// Its exact motion over the last step (m, s): for a differential drive, the arc.
    pub motion: StepMotion,
    /// Whether it is within the goal tolerance now.
    pub arrived: bool,
    /// What its planner reported in the last step (the cell it planned in, `p_rvo`, ...).
    pub report: &'a PlanReport,
    /// The command it applied in the last step.
    pub command: Command,
    /// The point its planner planned towards in the last step (m): its goal, or with guidance
    /// the waypoint it was given, moved aside when it yielded to a stuck neighbour (its goal
    /// before the first step).
    pub target: DVec2,
    /// Where guidance sent it in the last step (m): its goal, or the next waypoint round the
    /// static obstacles (its goal before the first step).
    pub route: DVec2,
    /// Whether it is asking its neighbours for way (yielding, `vrvo_deadlock::Progress`).
    pub requesting: bool,
}
