//! Building a world from a validated scenario.

use vrvo_geometry::Aabb;
use vrvo_scenario::Scenario;

use crate::{SimError, World, WorldConfig};

impl World {
    /// The world of a scenario: its agents (in the scenario's order, ids `0..n`), obstacles,
    /// moving obstacles, time step, goal tolerance, walls and guidance switch, planning on `threads` threads.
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
        for m in &scenario.moving_obstacles {
            world.add_moving_obstacle(m.clone())?;
        }
        world.add_agents(scenario.agents.clone())?;
        Ok(world)
    }
}
