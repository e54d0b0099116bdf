//! How an agent's description becomes a planner and dynamics.

use vrvo_geometry::{Aabb, Bounds};
use vrvo_planner::{
    Bvc, ConeHorizon, DiCell, Orca, OrcaConfig, OrcaSolverKind, PlanError, Planner, SpeedRuleKind,
    TargetRule, VRvo, VRvoConfig,
};
use vrvo_scenario::{AgentSpec, DiCellKind, DynamicsKind, PlannerKind};

/// The planner dynamics kind of a scenario dynamics kind.
pub(crate) fn dynamics_kind(d: DynamicsKind) -> vrvo_planner::DynamicsKind {
    match d {
        DynamicsKind::Single => vrvo_planner::DynamicsKind::Single,
        DynamicsKind::Double => vrvo_planner::DynamicsKind::Double,
    }
}

/// The deadlock-resolution dynamics kind of a scenario dynamics kind.
pub(crate) fn deadlock_dynamics(d: DynamicsKind) -> vrvo_deadlock::DynamicsKind {
    match d {
        DynamicsKind::Single => vrvo_deadlock::DynamicsKind::Single,
        DynamicsKind::Double => vrvo_deadlock::DynamicsKind::Double,
    }
}

/// The V-RVO (and BVC) configuration of an agent: its own parameters, the planner defaults for the
/// rest, and as bounds the workspace walls, or else a box of half-side `neighbor_dist` around it.
pub fn vrvo_config(spec: &AgentSpec, walls: Option<Aabb>) -> VRvoConfig {
    VRvoConfig {
        dynamics: dynamics_kind(spec.dynamics),
        time_horizon: spec.time_horizon,
        speed_rule: match spec.speed_rule {
            vrvo_scenario::SpeedRuleKind::Fast => SpeedRuleKind::Fast,
            vrvo_scenario::SpeedRuleKind::Paper => SpeedRuleKind::Paper,
        },
        right_preference: spec.right_preference,
        braking_horizon: spec.braking_horizon,
        di_cell: match spec.di_cell {
            DiCellKind::BrakingSegments => DiCell::BrakingSegments,
            DiCellKind::Paper => DiCell::Paper,
        },
        bounds: match walls {
            Some(b) => Bounds::Workspace(b),
            None => Bounds::Local {
                half_extent: spec.neighbor_dist,
            },
        },
        obstacle_range: spec.neighbor_dist,
        target_rule: match spec.target_rule {
            vrvo_scenario::TargetRuleKind::NearestGoal => TargetRule::NearestGoal,
            vrvo_scenario::TargetRuleKind::LeastAngle => TargetRule::LeastAngle,
        },
        cone_horizon: match spec.cone_horizon {
            vrvo_scenario::ConeHorizonKind::UntilGoal => ConeHorizon::UntilGoal,
            vrvo_scenario::ConeHorizonKind::Fixed => ConeHorizon::Fixed,
        },
        ..VRvoConfig::default()
    }
}

/// The ORCA configuration of an agent.
pub fn orca_config(spec: &AgentSpec) -> OrcaConfig {
    OrcaConfig {
        dynamics: dynamics_kind(spec.dynamics),
        time_horizon: spec.time_horizon,
        time_horizon_obst: spec.time_horizon_obst,
        solver: OrcaSolverKind::Incremental,
    }
}

/// The planner an agent's description asks for; `None` for a non-reactive agent.
pub fn make_planner(
    spec: &AgentSpec,
    walls: Option<Aabb>,
) -> Result<Option<Box<dyn Planner>>, PlanError> {
    Ok(match spec.planner {
        PlannerKind::Vrvo => Some(Box::new(VRvo::new(vrvo_config(spec, walls))?)),
        PlannerKind::Bvc => Some(Box::new(Bvc::new(vrvo_config(spec, walls))?)),
        PlannerKind::Orca => Some(Box::new(Orca::new(orca_config(spec))?)),
        PlannerKind::None => None,
    })
}

/// Whether an agent planning with `me` may treat an agent planning with `other` as a cooperating
/// neighbour. V-RVO and BVC cells assume the neighbour keeps to its own cell, so only V-RVO and BVC
/// agents cooperate with each other; every other agent is a moving obstacle to them (a plain
/// velocity obstacle and its stopping distance kept free). ORCA assumes every agent takes half of
/// the avoidance, as RVO2 does.
pub(crate) fn cooperates(me: PlannerKind, other: PlannerKind) -> bool {
    match me {
        PlannerKind::Vrvo | PlannerKind::Bvc => {
            matches!(other, PlannerKind::Vrvo | PlannerKind::Bvc)
        }
        PlannerKind::Orca => true,
        PlannerKind::None => false,
    }
}
