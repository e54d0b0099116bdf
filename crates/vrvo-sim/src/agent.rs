//! How an agent's description becomes a planner: the one place that reads `PlannerKind`.

use vrvo_dynamics::DynamicsKind;
use vrvo_geometry::{Aabb, Bounds};
use vrvo_planner::{
    Bvc, Cooperation, Orca, OrcaConfig, OrcaSolverKind, PlanError, Planner, Straight, Turning,
    VRvo, VRvoConfig,
};
use vrvo_scenario::{AgentSpec, PlannerKind};

/// The V-RVO (and BVC) configuration of an agent: its own parameters, the planner defaults for the
/// rest, and as bounds the workspace walls, or else a box of half-side `neighbor_dist` around it.
pub fn vrvo_config(spec: &AgentSpec, walls: Option<Aabb>) -> VRvoConfig {
    VRvoConfig {
        dynamics: spec.dynamics,
        turning: turning(spec),
        time_horizon: spec.time_horizon,
        speed_rule: spec.speed_rule,
        right_preference: spec.right_preference,
        braking_horizon: spec.braking_horizon,
        di_cell: spec.di_cell,
        di_control: spec.di_control,
        bounds: match walls {
            Some(b) => Bounds::Workspace(b),
            None => Bounds::Local {
                half_extent: spec.neighbor_dist,
            },
        },
        obstacle_range: spec.neighbor_dist,
        target_rule: spec.target_rule,
        cone_horizon: spec.cone_horizon,
        ..VRvoConfig::default()
    }
}

/// The ORCA configuration of an agent.
pub fn orca_config(spec: &AgentSpec) -> OrcaConfig {
    OrcaConfig {
        dynamics: spec.dynamics,
        time_horizon: spec.time_horizon,
        time_horizon_obst: spec.time_horizon_obst,
        solver: OrcaSolverKind::Incremental,
        turning: turning(spec),
        tracking_error: spec.tracking_error,
        avoidance_share: spec.avoidance_share,
    }
}

/// A differential drive's turning limits, from its description.
pub fn turning(spec: &AgentSpec) -> Turning {
    Turning {
        max_angular_speed: spec.max_angular_speed,
        max_reverse_speed: spec.max_reverse_speed,
        acceleration: spec.drive_acceleration(),
    }
}

/// The planner an agent's description asks for; [`Straight`] for a non-reactive agent.
pub fn make_planner(spec: &AgentSpec, walls: Option<Aabb>) -> Result<Box<dyn Planner>, PlanError> {
    Ok(match spec.planner {
        PlannerKind::Vrvo => Box::new(VRvo::new(vrvo_config(spec, walls))?),
        PlannerKind::Bvc => Box::new(Bvc::new(vrvo_config(spec, walls))?),
        PlannerKind::Orca => Box::new(Orca::new(orca_config(spec))?),
        PlannerKind::None => Box::new(Straight {
            turning: (spec.dynamics == DynamicsKind::DifferentialDrive).then(|| turning(spec)),
        }),
    })
}

/// How the planner of `kind` takes part in avoidance, as [`make_planner`]'s planner reports it
/// ([`Planner::cooperation`]): V-RVO and BVC keep to cells, ORCA is reciprocal, a non-reactive
/// agent avoids no one.
pub fn cooperation_of(kind: PlannerKind) -> Cooperation {
    match kind {
        PlannerKind::Vrvo | PlannerKind::Bvc => Cooperation::Cell,
        PlannerKind::Orca => Cooperation::Reciprocal,
        PlannerKind::None => Cooperation::None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_kinds_cooperation_is_what_its_planner_reports() {
        for &kind in PlannerKind::ALL {
            let spec = AgentSpec {
                planner: kind,
                ..AgentSpec::default()
            };
            let planner = make_planner(&spec, None).unwrap();
            assert_eq!(cooperation_of(kind), planner.cooperation(), "{kind}");
        }
    }
}
