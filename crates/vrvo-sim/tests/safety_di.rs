//! V-RVO with double integrators (default braking-segment cells) over seeded random dense scenes
//! with static obstacles and non-reactive moving obstacles at up to 1 m/s (`vrvo_sim::safety`):
//! no agent–agent collision, no collision with a static obstacle, no at-fault collision (an agent
//! moving towards the other at first contact) with anyone, and no agent-step that leaves its
//! reported cell (within 1e-9 m). Moving obstacles do run into agents that stand still: those
//! collisions are counted (`moving_obstacle_collisions`) and allowed.
//!
//! History: before main's d3dbb45 the braking-segment cell kept the agent's braking path clear of
//! a moving obstacle's *braking* segment only, as if the obstacle would brake; a non-reactive one
//! keeps going, the cell emptied and the agent, braking, was still moving towards it at contact:
//! 249 at-fault pair-steps in 50 of seeds 0..100 (the first: seed 0, agent 29, step 172). The cell
//! now keeps clear of where the obstacle can be until the agent stops, and 1,000 scenes measure
//! zero. Figures: `docs/results.md`, section "Safety".
//!
//! The default run takes 100 scenes; the full 1,000 are `#[ignore]`d
//! (`cargo test --release -p vrvo-sim --test safety_di -- --ignored`; `.ci/run` runs them in its
//! profile `ci`).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{assert_safety_guarantees, CellRule};
use vrvo_sim::safety::{run_suite, summarise, Suite};

fn assert_double_integrator_guarantees(scenes: u64) {
    let outcomes = run_suite(Suite::DoubleIntegrator, 0..scenes, 2).unwrap();
    assert_safety_guarantees(&outcomes, CellRule::NoStepOutOfItsCell);
    let s = summarise(&outcomes);
    assert_eq!(s.scenes as u64, scenes);
    assert!(s.scenes_with_obstacles.0 > 0 && s.scenes_with_obstacles.1 > 0);
    assert!(
        s.moving_obstacle_collisions > 0,
        "the obstacles reach agents: the at-fault rule is exercised"
    );
    println!(
        "V-RVO DI: {} scenes ({} with static, {} with moving obstacles), {} agents, {} \
         agent-steps; agent collisions {}, static-obstacle collisions {}, moving-obstacle \
         collisions {} (at fault {}), cell violations {}, min clearance {:?} m, min obstacle \
         clearance {:?} m",
        s.scenes,
        s.scenes_with_obstacles.0,
        s.scenes_with_obstacles.1,
        s.agents,
        s.agent_steps,
        s.collisions,
        s.obstacle_collisions,
        s.moving_obstacle_collisions,
        s.at_fault,
        s.cell_violations,
        s.min_clearance,
        s.min_obstacle_clearance,
    );
}

#[test]
fn vrvo_double_integrator_is_never_at_fault_and_keeps_to_its_cell_on_100_random_scenes() {
    assert_double_integrator_guarantees(100);
}

#[test]
#[ignore = "1,000 scenes, minutes in release: cargo test --release -p vrvo-sim --test safety_di -- --ignored"]
fn vrvo_double_integrator_is_never_at_fault_and_keeps_to_its_cell_on_1000_random_scenes() {
    assert_double_integrator_guarantees(1000);
}
