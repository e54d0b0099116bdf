//! One agent of the simulator: its state, its parameters, its planner and the reused buffers of
//! its velocity computation.

use glam::DVec2;
use vrvo_dynamics::{DynamicsKind, StepMotion};
use vrvo_planner::{Bvc, PlanReport, Planner, Surroundings, VRvo};
use vrvo_vo::{AgentNeighbors, IncrementalLp, Line, ObstacleNeighbor};

use super::engine::Engine;
use super::params::AgentParams;

/// A cell planner, by value (a boxed `dyn Planner` would not be `Sync`, which Python's class
/// needs).
pub(super) enum CellPlanner {
    /// V-RVO.
    Vrvo(VRvo),
    /// BVC.
    Bvc(Bvc),
}

impl CellPlanner {
    /// The planner, to plan with.
    pub(super) fn planner(&mut self) -> &mut dyn Planner {
        match self {
            CellPlanner::Vrvo(p) => p,
            CellPlanner::Bvc(p) => p,
        }
    }
}

/// One agent: its state, parameters, and the reused buffers of its velocity computation.
pub(super) struct Agent {
    /// Position (m).
    pub(super) position: DVec2,
    /// Velocity (m/s): the one applied in the last step.
    pub(super) velocity: DVec2,
    /// Preferred velocity (m/s), as set.
    pub(super) pref_velocity: DVec2,
    pub(super) params: AgentParams,
    /// What computes its velocity.
    pub(super) engine: Engine,
    /// Whether it avoids collisions (`false`: it moves at its preferred velocity and the others
    /// plan around it, [`super::Simulator::set_agent_cooperating`]).
    pub(super) cooperating: bool,
    /// The share of a pair's avoidance this agent takes as an ORCA agent, in (0, 1]
    /// ([`super::Simulator::set_agent_avoidance_share`]).
    pub(super) share: f64,
    /// The bound on its acceleration (m/s²) as a V-RVO or BVC agent, if any
    /// ([`super::Simulator::set_agent_max_acceleration`]): with one it is a double integrator.
    pub(super) max_accel: Option<f64>,
    /// The velocity computed for the step under way (m/s).
    pub(super) new_velocity: DVec2,
    /// A double integrator's motion over the step under way, then over the last step (its end is
    /// the new state); `None` for a single integrator, which moves by RVO2's
    /// `position += velocity * dt`.
    pub(super) new_motion: Option<StepMotion>,
    /// RVO2's neighbour list of the last step (indices, nearest first).
    pub(super) nearest: AgentNeighbors,
    /// V-RVO and BVC: every agent that could reach this one's cell within the step.
    pub(super) reach: AgentNeighbors,
    /// ORCA's lines of the last step.
    pub(super) lines: Vec<Line>,
    pub(super) lp: IncrementalLp,
    /// ORCA's obstacle edges of the last step.
    pub(super) obstacle_neighbors: Vec<ObstacleNeighbor>,
    /// The cell planner (V-RVO or BVC), made when first needed and again after a parameter or
    /// the engine changes.
    pub(super) planner: Option<CellPlanner>,
    pub(super) inputs: Surroundings,
    pub(super) report: PlanReport,
}

impl Agent {
    /// An agent at `position` (m) with `params`, at their velocity, planned by `engine`.
    pub(super) fn new(position: DVec2, params: AgentParams, engine: Engine) -> Self {
        Self {
            position,
            velocity: params.velocity,
            pref_velocity: DVec2::ZERO,
            params,
            engine,
            cooperating: true,
            share: vrvo_vo::RESPONSIBILITY,
            max_accel: None,
            new_velocity: DVec2::ZERO,
            new_motion: None,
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
    pub(super) fn set_params(&mut self, params: AgentParams) {
        if params.max_neighbors != self.params.max_neighbors {
            self.nearest = AgentNeighbors::new(params.max_neighbors);
        }
        self.params = params;
        self.planner = None;
    }

    /// The engine changed: the planner is made again and the last step's ORCA lines and obstacle
    /// neighbours, which the new engine would not have computed, are forgotten.
    pub(super) fn set_engine(&mut self, engine: Engine) {
        if engine != self.engine {
            self.engine = engine;
            self.planner = None;
            self.lines.clear();
            self.obstacle_neighbors.clear();
        }
    }

    /// Its dynamics: a double integrator when it plans in cells with an acceleration bound, else
    /// a single integrator (RVO2's agents; ORCA does not use the bound).
    pub(super) fn dynamics(&self) -> DynamicsKind {
        if self.cooperating && self.engine.uses_cells() && self.max_accel.is_some() {
            DynamicsKind::Double
        } else {
            DynamicsKind::Single
        }
    }

    /// The velocity of a non-cooperating agent (m/s): its preferred velocity, at most `maxSpeed`.
    pub(super) fn passive_velocity(&self) -> DVec2 {
        self.pref_velocity.clamp_length_max(self.params.max_speed)
    }

    /// The speed limit of this step (m/s): V-RVO and BVC go no faster than they are asked to,
    /// ORCA up to `maxSpeed`.
    pub(super) fn step_speed(&self) -> f64 {
        let pref = self.pref_velocity.length();
        if self.engine.caps_speed_at_preferred() && pref > vrvo_planner::MIN_POSITIVE {
            pref.min(self.params.max_speed)
        } else {
            self.params.max_speed
        }
    }
}
