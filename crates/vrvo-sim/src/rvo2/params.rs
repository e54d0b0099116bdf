//! An agent's RVO2 parameters, as `addAgent`, `setAgentDefaults` and the `setAgent*` setters take
//! them, checked as they are set.

use glam::DVec2;

use super::error::{finite, positive, Rvo2Error};

/// An agent's RVO2 parameters (the defaults of new agents have the same fields).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentParams {
    /// Agents whose centres are closer than this are neighbours (m).
    pub neighbor_dist: f64,
    /// At most this many nearest agents are neighbours.
    pub max_neighbors: usize,
    /// Horizon of the velocity obstacles against agents (s).
    pub time_horizon: f64,
    /// Horizon of the velocity obstacles against static obstacles (s).
    pub time_horizon_obst: f64,
    /// Radius (m).
    pub radius: f64,
    /// Largest speed (m/s).
    pub max_speed: f64,
    /// The velocity a new agent starts with (m/s).
    pub velocity: DVec2,
}

impl AgentParams {
    /// The parameters, or an error in RVO2's names (`neighborDist must be finite and positive,
    /// got 0`) for one that is not finite and positive, or a velocity not finite.
    pub fn checked(self) -> Result<Self, Rvo2Error> {
        positive("neighborDist", self.neighbor_dist)?;
        positive("timeHorizon", self.time_horizon)?;
        positive("timeHorizonObst", self.time_horizon_obst)?;
        positive("radius", self.radius)?;
        positive("maxSpeed", self.max_speed)?;
        finite("velocity", self.velocity)?;
        Ok(self)
    }
}
