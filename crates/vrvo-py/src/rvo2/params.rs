//! An agent's RVO2 parameters, as `addAgent`, `setAgentDefaults` and the `setAgent*` setters take
//! them, checked as they are set.

use glam::DVec2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::positive;

/// An agent's RVO2 parameters (the defaults of new agents have the same fields).
#[derive(Debug, Clone, Copy)]
pub(super) struct Params {
    /// Agents whose centres are closer than this are neighbours (m).
    pub(super) neighbor_dist: f64,
    /// At most this many nearest agents are neighbours.
    pub(super) max_neighbors: usize,
    /// Horizon of the velocity obstacles against agents (s).
    pub(super) time_horizon: f64,
    /// Horizon of the velocity obstacles against static obstacles (s).
    pub(super) time_horizon_obst: f64,
    /// Radius (m).
    pub(super) radius: f64,
    /// Largest speed (m/s).
    pub(super) max_speed: f64,
    /// The velocity a new agent starts with (m/s).
    pub(super) velocity: DVec2,
}

impl Params {
    /// The parameters, or a `ValueError` in RVO2's names (`neighborDist must be finite and
    /// positive, got 0`) for one that is not finite and positive, or a velocity not finite.
    pub(super) fn checked(self) -> PyResult<Self> {
        positive("neighborDist", self.neighbor_dist)?;
        positive("timeHorizon", self.time_horizon)?;
        positive("timeHorizonObst", self.time_horizon_obst)?;
        positive("radius", self.radius)?;
        positive("maxSpeed", self.max_speed)?;
        if !self.velocity.is_finite() {
            return Err(PyValueError::new_err("velocity is not finite"));
        }
        Ok(self)
    }
}
