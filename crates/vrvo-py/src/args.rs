//! The keyword arguments an agent (of `vrvo.World`) or a planner (`vrvo.VRvo`, ...) is made with:
//! one struct built once at the Python boundary, every argument left out taken from
//! `vrvo_sim::AgentSpec::default()`, so that Python states no default of its own.

use pyo3::prelude::*;
use vrvo_planner::Selection;
use vrvo_sim::AgentSpec;

/// An agent's parameters as Python passed them: `None` for every one left out.
#[derive(Debug, Clone, Copy, Default)]
pub struct AgentArgs<'a> {
    /// Radius (m).
    pub radius: Option<f64>,
    /// Speed bound (m/s).
    pub max_speed: Option<f64>,
    /// Acceleration bound (m/s²).
    pub max_accel: Option<f64>,
    /// `"vrvo"`, `"orca"`, `"bvc"` or `"none"`.
    pub planner: Option<&'a str>,
    /// `"single"`, `"double"` or `"differential-drive"`.
    pub dynamics: Option<&'a str>,
    /// A differential drive's largest angular speed (rad/s).
    pub max_angular_speed: Option<f64>,
    /// A differential drive's largest reverse speed (m/s).
    pub max_reverse_speed: Option<f64>,
    /// RVO2's neighbour distance (m); also the half-side of the square bounding V-RVO and BVC
    /// cells.
    pub neighbor_dist: Option<f64>,
    /// RVO2's neighbour count.
    pub max_neighbors: Option<usize>,
    /// Horizon of the velocity obstacles against agents (s).
    pub time_horizon: Option<f64>,
    /// Horizon of ORCA's velocity obstacles against static obstacles (s).
    pub time_horizon_obst: Option<f64>,
    /// Whether the agent takes part in deadlock resolution.
    pub deadlock: Option<bool>,
}

impl AgentArgs<'_> {
    /// The agent's spec: the arguments given, the rest `AgentSpec::default()`'s (its start, goal
    /// and velocity too, for the caller to set). Unknown planner or dynamics words are
    /// `ValueError`s with the CLI's message; values are checked by whoever takes the spec.
    pub fn spec(&self) -> PyResult<AgentSpec> {
        let d = AgentSpec::default();
        Ok(AgentSpec {
            radius: self.radius.unwrap_or(d.radius),
            max_speed: self.max_speed.unwrap_or(d.max_speed),
            max_accel: self.max_accel.unwrap_or(d.max_accel),
            dynamics: match self.dynamics {
                Some(word) => crate::convert::kind(word)?,
                None => d.dynamics,
            },
            max_angular_speed: self.max_angular_speed.unwrap_or(d.max_angular_speed),
            max_reverse_speed: self.max_reverse_speed.unwrap_or(d.max_reverse_speed),
            planner: match self.planner {
                Some(word) => crate::convert::kind(word)?,
                None => d.planner,
            },
            neighbor_dist: self.neighbor_dist.unwrap_or(d.neighbor_dist),
            max_neighbors: self.max_neighbors.unwrap_or(d.max_neighbors),
            time_horizon: self.time_horizon.unwrap_or(d.time_horizon),
            time_horizon_obst: self.time_horizon_obst.unwrap_or(d.time_horizon_obst),
            deadlock: self.deadlock.unwrap_or(d.deadlock),
            ..d
        })
    }
}

/// The neighbour selection of an agent of `spec`: its `neighbor_dist` (m) and `max_neighbors`,
/// as the world selects them.
pub fn selection(spec: &AgentSpec) -> Selection {
    Selection {
        neighbor_dist: spec.neighbor_dist,
        max_neighbors: spec.max_neighbors,
    }
}
