//! Tests of the safety suites: the cell check of a run, and the scenes' determinism.

use super::*;
use vrvo_dynamics::Command;
use vrvo_planner::{
    AgentState, Cooperation, MovingObstacle, Neighbour, PlanError, PlanReport, Planner,
    StaticObstacles,
};

/// A planner that reports a cell around its agent but commands a velocity that leaves it.
struct Cheat;

impl Planner for Cheat {
    fn plan_into(
        &mut self,
        agent: &AgentState,
        _: &[Neighbour],
        _: &StaticObstacles,
        _: &[MovingObstacle],
        _: f64,
        report: &mut PlanReport,
    ) -> Result<Command, PlanError> {
        let box_ = vrvo_geometry::Aabb::around(agent.position, 0.01)?;
        report.reset();
        report.cell = vrvo_geometry::ConvexPolygon::from_aabb(&box_);
        Ok(Command::Velocity(DVec2::new(1.0, 0.0)))
    }

    fn cooperation(&self) -> Cooperation {
        Cooperation::Cell
    }
}

#[test]
fn a_step_out_of_the_reported_cell_is_counted_as_a_violation() {
    let mut world = World::new(WorldConfig::default()).unwrap_or_else(|e| panic!("{e}"));
    let spec = AgentSpec {
        goal: DVec2::new(5.0, 0.0),
        ..AgentSpec::default()
    };
    world
        .add_agent_with(spec, Box::new(Cheat))
        .unwrap_or_else(|e| panic!("{e}"));
    let outcome = run_world(&mut world, 7, 3).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(outcome.cell_checks, 3);
    assert_eq!(outcome.cell_violations.len(), 3);
    // 0.1 m per step out of a box of half-side 0.01 m.
    assert!((outcome.worst_cell_excess - 0.09).abs() < 1e-12);
    assert_eq!(outcome.cell_violations[0].to, DVec2::new(0.1, 0.0));
    assert!(!outcome.cell_violations[0].held_still_in_a_degenerate_cell());
}

#[test]
fn scenes_are_deterministic_and_valid_for_the_world() {
    for seed in 0..20 {
        for suite in [Suite::SingleIntegrator, Suite::DoubleIntegrator] {
            let a = random_scene(seed, suite);
            let b = random_scene(seed, suite);
            assert_eq!(a.agents, b.agents);
            assert_eq!(a.obstacles, b.obstacles);
            assert_eq!(a.moving_obstacles, b.moving_obstacles);
            assert!(
                a.agents.len() >= 2,
                "seed {seed}: {} agents",
                a.agents.len()
            );
            let mut world = World::new(WorldConfig::default()).unwrap_or_else(|e| panic!("{e}"));
            world
                .set_obstacles(a.obstacles.clone())
                .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            world
                .add_agents(a.agents.clone())
                .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        }
    }
}
