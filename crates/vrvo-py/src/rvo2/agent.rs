//! One agent of the drop-in: its state, its parameters and the reused buffers of its velocity
//! computation, whichever engine computes it.

use glam::DVec2;
use vrvo_planner::{PlanReport, Surroundings, VRvo};
use vrvo_vo::{AgentNeighbors, IncrementalLp, Line, ObstacleNeighbor};

use super::engine::Engine;
use super::params::Params;

/// One agent: its state, parameters, and the reused buffers of its velocity computation.
pub(super) struct Agent {
    /// Position (m).
    pub(super) position: DVec2,
    /// Velocity (m/s): the one applied in the last step.
    pub(super) velocity: DVec2,
    /// Preferred velocity (m/s), as set.
    pub(super) pref_velocity: DVec2,
    pub(super) params: Params,
    /// The velocity computed for the step under way (m/s).
    pub(super) new_velocity: DVec2,
    /// RVO2's neighbour list of the last step (indices, nearest first).
    pub(super) nearest: AgentNeighbors,
    /// V-RVO: every agent that could reach this one's cell within the step.
    pub(super) reach: AgentNeighbors,
    /// ORCA's lines of the last step.
    pub(super) lines: Vec<Line>,
    pub(super) lp: IncrementalLp,
    /// ORCA's obstacle edges of the last step.
    pub(super) obstacle_neighbors: Vec<ObstacleNeighbor>,
    /// V-RVO's planner, made when first needed and again after a parameter changes.
    pub(super) planner: Option<VRvo>,
    pub(super) inputs: Surroundings,
    pub(super) report: PlanReport,
}

impl Agent {
    /// An agent at `position` (m) with `params`, at their velocity.
    pub(super) fn new(position: DVec2, params: Params) -> Self {
        Self {
            position,
            velocity: params.velocity,
            pref_velocity: DVec2::ZERO,
            params,
            new_velocity: DVec2::ZERO,
            nearest: AgentNeighbors::new(params.max_neighbors),
            reach: AgentNeighbors::new(16),
            lines: Vec::new(),
            lp: IncrementalLp::new(),
            obstacle_neighbors: Vec::new(),
            planner: None,
            inputs: Surroundings::new(),
            report: PlanReport::default(),
        }
    }

    /// Parameters changed: the neighbour list and the planner are made again.
    pub(super) fn set_params(&mut self, params: Params) {
        if params.max_neighbors != self.params.max_neighbors {
            self.nearest = AgentNeighbors::new(params.max_neighbors);
        }
        self.params = params;
        self.planner = None;
    }

    /// The speed limit of this step (m/s): V-RVO goes no faster than it is asked to, ORCA up to
    /// `maxSpeed`.
    pub(super) fn step_speed(&self, engine: Engine) -> f64 {
        let pref = self.pref_velocity.length();
        if engine.caps_speed_at_preferred() && pref > vrvo_planner::MIN_POSITIVE {
            pref.min(self.params.max_speed)
        } else {
            self.params.max_speed
        }
    }
}
