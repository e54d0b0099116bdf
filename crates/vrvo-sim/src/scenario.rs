//! Building a world from a validated scenario.

use vrvo_geometry::Aabb;
use vrvo_planner::SensingError;
use vrvo_scenario::Scenario;

use crate::{SimError, World, WorldConfig};

impl World {
    /// The world of a scenario: its agents (in the scenario's order, ids `0..n`), obstacles,
    /// moving obstacles, time step, goal tolerance, walls, guidance switch and sensing errors
    /// ([`World::set_sensing`], from the scenario's seed), planning on `threads` threads.
    pub fn from_scenario(scenario: &Scenario, threads: usize) -> Result<Self, SimError> {
        let bounds = scenario
            .bounds
            .map(|b| Aabb::new(b.min, b.max))
            .transpose()
            .map_err(|_| SimError::BadParameter {
                what: "bounds",
                value: f64::NAN,
            })?;
        let mut world = World::new(WorldConfig {
            name: scenario.name.clone(),
            dt: scenario.dt,
            goal_tolerance: scenario.goal_tolerance,
            bounds,
            threads,
            guidance: scenario.guidance,
            monitor: true,
        })?;
        world.set_obstacles(scenario.obstacles.clone())?;
        let sensing = &scenario.sensing;
        let error = SensingError::new(sensing.position_error, sensing.velocity_error)
            .map_err(SimError::Sensing)?;
        world.set_sensing(
            SensingError {
                margin: sensing.margin,
                ..error
            },
            scenario.seed,
        );
        for m in &scenario.moving_obstacles {
            world.add_moving_obstacle(m.clone())?;
        }
        world.add_agents(scenario.agents.clone())?;
        Ok(world)
    }
}
