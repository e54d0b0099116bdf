//! V-RVO with single integrators never collides over seeded random scenes (the continuous-time
//! monitor checks every pair over every whole step).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use vrvo_scenario::{DynamicsKind, PlannerKind};

/// 200 scenes, N from 2 to 60 (N = 2 + seed mod 59), mixed radii 0.15–0.4 m, at 0.5 agents per m²,
/// 400 steps (40 s) each.
#[test]
fn vrvo_single_integrator_never_collides_on_200_random_scenes() {
    let (mut all_arrived, mut agent_steps) = (0, 0);
    for seed in 0..200u64 {
        let n = 2 + (seed as usize % 59);
        let specs = common::random_scene(seed, n, 0.5);
        let mut w = common::world(&specs, PlannerKind::Vrvo, DynamicsKind::Single, 2);
        let m = w.run(400).unwrap();
        assert_eq!(m.collisions, 0, "seed {seed}: {m:?}");
        assert_eq!(m.at_fault_collisions, 0, "seed {seed}");
        all_arrived += usize::from(m.all_arrived);
        agent_steps += m.steps as usize * n;
    }
    println!("V-RVO SI: every agent arrived in {all_arrived} of 200 random scenes ({agent_steps} agent-steps checked)");
}
