//! A fleet from a scenario file: one node per agent, with the world's planner for it.

use vrvo_dynamics::{DynamicsKind, KinematicState};
use vrvo_geometry::Aabb;
use vrvo_planner::{Cooperation, DVec2, Selection, StaticObstacles};
use vrvo_scenario::{AgentSpec, Scenario};
use vrvo_sim::{DeadlockParams, YieldParams};

use crate::gate::{Plausibility, Roster, RosterEntry};
use crate::{Faults, Node, NodeConfig, NodeError, ScriptedObstacles, SimulatedBody};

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

/// Checks that `scenario` can run as a fleet: its walls, static and moving obstacles are ones the
/// world takes, every differential drive starts at rest or moving along its heading (a state
/// moving across its heading is one no receiver takes), and none has acceleration limits (the
/// fleet's nodes drive kinematic bases only).
pub fn check_fleet_scenario(scenario: &Scenario) -> Result<(), FleetScenarioError> {
    for (i, spec) in scenario.agents.iter().enumerate() {
        let s = start_state(spec);
        let across = s.velocity.dot(DVec2::from_angle(s.heading).perp()).abs();
        if spec.dynamics == DynamicsKind::DifferentialDrive && across > 1e-9 {
            return Err(FleetScenarioError::Scene {
                scenario: scenario.name.clone(),
                what: format!(
                    "agent {i} is a differential drive whose initial velocity is not along its heading"
                ),
            });
        }
        if spec.drive_acceleration().is_some() {
            return Err(FleetScenarioError::Scene {
                scenario: scenario.name.clone(),
                what: format!(
                    "agent {i} is an acceleration-limited differential drive (max_angular_accel), \
                     which the fleet's nodes do not drive yet"
                ),
            });
        }
    }
    walls(scenario)?;
    scenario_obstacles(scenario)?;
    scenario_moving_obstacles(scenario)?;
    Ok(())
}

/// The scripted moving obstacles of `scenario`, which every node and the monitor run on the fleet
/// clock.
pub fn scenario_moving_obstacles(
    scenario: &Scenario,
) -> Result<ScriptedObstacles, FleetScenarioError> {
    ScriptedObstacles::new(&scenario.moving_obstacles, scenario.dt).map_err(|e| {
        FleetScenarioError::Scene {
            scenario: scenario.name.clone(),
            what: format!("moving obstacles: {e}"),
        }
    })
}

/// The walls of `scenario` as a planner takes them.
fn walls(scenario: &Scenario) -> Result<Option<Aabb>, FleetScenarioError> {
    scenario
        .bounds
        .map(|b| Aabb::new(b.min, b.max))
        .transpose()
        .map_err(|e| FleetScenarioError::Scene {
            scenario: scenario.name.clone(),
            what: format!("bounds: {e}"),
        })
}

/// The roster of `scenario` as fleet `fleet` in the run of `session`: every agent's radius,
/// limits, dynamics, cooperation (its planner's), watchdog and start.
pub fn scenario_roster(
    scenario: &Scenario,
    fleet: &str,
    session: &str,
) -> Result<Roster, FleetScenarioError> {
    check_fleet_scenario(scenario)?;
    let walls = walls(scenario)?;
    let agents = scenario
        .agents
        .iter()
        .enumerate()
        .map(|(id, spec)| {
            let planner =
                vrvo_sim::make_planner(spec, walls).map_err(|e| FleetScenarioError::Scene {
                    scenario: scenario.name.clone(),
                    what: format!("agent {id}: {e}"),
                })?;
            Ok(RosterEntry {
                radius: spec.radius,
                limits: vrvo_planner::Limits {
                    max_speed: spec.max_speed,
                    max_accel: spec.max_accel,
                },
                dynamics: spec.dynamics,
                cooperation: planner.cooperation(),
                watchdog_s: spec.watchdog_s,
                start: start_state(spec),
            })
        })
        .collect::<Result<Vec<_>, FleetScenarioError>>()?;
    Ok(Roster {
        fleet: fleet.to_owned(),
        session: session.to_owned(),
        dt: scenario.dt,
        agents,
    })
}

/// Sets every agent's watchdog to `watchdog_s` (`vrvo fleet --watchdog`).
pub fn set_watchdog(scenario: &mut Scenario, watchdog_s: f64) {
    for a in &mut scenario.agents {
        a.watchdog_s = Some(watchdog_s);
    }
}

/// The node of agent `id` of `scenario` in `roster` ([`scenario_roster`]), planning with the
/// world's planner for it (`vrvo_sim::make_planner`), its receive path injecting `faults`, and
/// its simulated body; neighbours are stale after `stale_after` s.
pub fn scenario_node(
    scenario: &Scenario,
    roster: Roster,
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
    let planner = vrvo_sim::make_planner(spec, walls(scenario)?)
        .map_err(|e| scene(format!("agent {id}: {e}")))?;
    let obstacles = scenario_obstacles(scenario)?;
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
        watchdog_s: spec.watchdog_s,
        plausibility: Plausibility::default(),
        yielding: yielding(spec, planner.cooperation()),
    };
    let start = start_state(spec);
    let node = Node::new(config, roster, planner, obstacles, start, faults)?
        .with_moving_obstacles(scenario_moving_obstacles(scenario)?);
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
fn yielding(spec: &AgentSpec, cooperation: Cooperation) -> Option<YieldParams> {
    let params = DeadlockParams::default();
    vrvo_sim::resolution_of(spec, cooperation, Some(&params))
        .yields()
        .then(|| params.yielding(spec.dynamics))
}

/// Where the agent of `spec` starts (m, m/s, rad), as the world starts it
/// ([`AgentSpec::initial_heading`]).
fn start_state(spec: &AgentSpec) -> KinematicState {
    KinematicState::with_heading(spec.position, spec.velocity, spec.initial_heading())
}

/// The static obstacles of `scenario`, as the planners and the monitor take them.
pub fn scenario_obstacles(scenario: &Scenario) -> Result<StaticObstacles, FleetScenarioError> {
    StaticObstacles::from_polygons(&scenario.obstacles).map_err(|e| FleetScenarioError::Scene {
        scenario: scenario.name.clone(),
        what: format!("obstacles: {e}"),
    })
}

/// The goals of `scenario`'s agents, by id (m).
pub fn scenario_goals(scenario: &Scenario) -> Vec<DVec2> {
    scenario.agents.iter().map(|a| a.goal).collect()
}

/// The seed of agent `id`'s receive path in a fleet seeded with `seed`: distinct per agent.
pub fn agent_seed(seed: u64, id: u32) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(u64::from(id) + 1)
}
