//! A fleet from a scenario file: one node per agent, with the world's planner for it.

use vrvo_dynamics::KinematicState;
use vrvo_geometry::Aabb;
use vrvo_planner::{Cooperation, Selection, StaticObstacles};
use vrvo_scenario::Scenario;
use vrvo_sim::{DeadlockParams, YieldParams};

use crate::{Faults, MonitoredAgent, Node, NodeConfig, NodeError, SimulatedBody};

/// Why a scenario cannot run as a fleet.
#[derive(Debug, thiserror::Error)]
pub enum FleetScenarioError {
    /// There is no agent with this id.
    #[error("{scenario}: no agent {id} (the scenario has {count} agents, ids 0 to {last})", last = .count.saturating_sub(1))]
    NoAgent {
        /// Scenario name.
        scenario: String,
        /// The id asked for.
        id: u32,
        /// How many agents there are.
        count: usize,
    },
    /// Moving obstacles are not simulated by a fleet.
    #[error("{scenario}: the scenario has {count} moving obstacles, which a fleet does not simulate (they would have to be sensed)")]
    MovingObstacles {
        /// Scenario name.
        scenario: String,
        /// How many.
        count: usize,
    },
    /// The scenario's walls or obstacles were refused.
    #[error("{scenario}: {what}")]
    Scene {
        /// Scenario name.
        scenario: String,
        /// What is wrong.
        what: String,
    },
    /// The node refused its settings.
    #[error(transparent)]
    Node(#[from] NodeError),
}

/// Checks that `scenario` can run as a fleet: no moving obstacles.
pub fn check_fleet_scenario(scenario: &Scenario) -> Result<(), FleetScenarioError> {
    if !scenario.moving_obstacles.is_empty() {
        return Err(FleetScenarioError::MovingObstacles {
            scenario: scenario.name.clone(),
            count: scenario.moving_obstacles.len(),
        });
    }
    Ok(())
}

/// The node of agent `id` of `scenario`, planning with the world's planner for it
/// (`vrvo_sim::make_planner`), its receive path injecting `faults`, and its simulated body;
/// neighbours are stale after `stale_after` s.
pub fn scenario_node(
    scenario: &Scenario,
    id: u32,
    stale_after: f64,
    faults: Faults,
) -> Result<(Node, SimulatedBody), FleetScenarioError> {
    check_fleet_scenario(scenario)?;
    let scene = |what: String| FleetScenarioError::Scene {
        scenario: scenario.name.clone(),
        what,
    };
    let spec = scenario
        .agents
        .get(id as usize)
        .ok_or_else(|| FleetScenarioError::NoAgent {
            scenario: scenario.name.clone(),
            id,
            count: scenario.agents.len(),
        })?;
    let walls = scenario
        .bounds
        .map(|b| Aabb::new(b.min, b.max))
        .transpose()
        .map_err(|e| scene(format!("bounds: {e}")))?;
    let planner =
        vrvo_sim::make_planner(spec, walls).map_err(|e| scene(format!("agent {id}: {e}")))?;
    let obstacles = StaticObstacles::from_polygons(&scenario.obstacles)
        .map_err(|e| scene(format!("obstacles: {e}")))?;
    let limits = vrvo_planner::Limits {
        max_speed: spec.max_speed,
        max_accel: spec.max_accel,
    };
    let config = NodeConfig {
        id,
        radius: spec.radius,
        limits,
        dynamics: spec.dynamics,
        goal: spec.goal,
        goal_tolerance: scenario.goal_tolerance,
        selection: Selection {
            neighbor_dist: spec.neighbor_dist,
            max_neighbors: spec.max_neighbors,
        },
        dt: scenario.dt,
        stale_after,
        fleet_size: scenario.agents.len(),
        yielding: yielding(spec, planner.cooperation()),
    };
    let start = KinematicState::new(spec.position, spec.velocity);
    let node = Node::new(config, planner, obstacles, start, faults)?;
    let body = SimulatedBody {
        dynamics: spec.dynamics,
        limits,
    };
    Ok((node, body))
}

/// How the agent of `spec` yields in the fleet: as in the world with its default deadlock
/// parameters ([`vrvo_sim::resolution_of`]), or `None`. Swaps need one resolver for every agent in
/// the same step, which a fleet of processes does not have: a node whose resolution swaps only
/// yields (with `yield-and-swap`) or resolves nothing (with `swap`).
fn yielding(spec: &vrvo_scenario::AgentSpec, cooperation: Cooperation) -> Option<YieldParams> {
    let params = DeadlockParams::default();
    vrvo_sim::resolution_of(spec, cooperation, Some(&params))
        .yields()
        .then(|| params.yielding(spec.dynamics))
}

/// The monitor's view of a scenario's agents, by id.
pub fn monitored_agents(scenario: &Scenario) -> Vec<MonitoredAgent> {
    scenario
        .agents
        .iter()
        .map(|a| MonitoredAgent {
            start: a.position,
            goal: a.goal,
            radius: a.radius,
        })
        .collect()
}

/// The seed of agent `id`'s receive path in a fleet seeded with `seed`: distinct per agent.
pub fn agent_seed(seed: u64, id: u32) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(u64::from(id) + 1)
}
