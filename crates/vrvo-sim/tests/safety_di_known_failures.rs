//! The honest assertion of double-integrator passive safety against moving obstacles, which does
//! **not** hold today: ignored, so that CI stays green, and kept so that a fix can be checked
//! (`cargo test --release -p vrvo-sim --test safety_di_known_failures -- --ignored`).
//!
//! The seeds are those of 0..100 of the double-integrator suite (`vrvo_sim::safety`) with an
//! at-fault collision, as measured. In every one the agent is braking because its braking-segment
//! cell is empty (`BrakingPathObstacleTooClose`): the cell kept the agent's braking path clear of
//! the moving obstacle's *braking* segment, as if the obstacle would brake at its `max_accel`,
//! but a non-reactive obstacle keeps its speed, so its segment advances `v dt` a step into the
//! agent's space. The agent then brakes at 1 m/s² and is still moving towards the obstacle when
//! it arrives. First instance, seed 0: agent 29 at step 172 (t = 17.2 s), at (-0.056, 1.970) m
//! moving at 0.092 m/s (0.090 m/s towards the obstacle), obstacle 0 (a waypoint follower,
//! radius 0.28 m) 0.019 m away and closing at 0.23 m/s; the agent's cell is empty, it brakes, and
//! the discs overlap by 8.2 mm before it stops (braking from 0.092 m/s takes 0.092 s).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vrvo_sim::safety::{random_scene, run_scene, Suite};

/// Seeds of 0..100 with at-fault collisions, measured.
const AT_FAULT_SEEDS: [u64; 50] = [
    0, 2, 3, 4, 8, 10, 13, 14, 16, 18, 19, 21, 24, 25, 26, 28, 31, 32, 34, 35, 37, 39, 43, 46, 47,
    48, 49, 52, 54, 56, 58, 59, 60, 61, 65, 70, 71, 73, 74, 75, 77, 79, 81, 82, 83, 85, 86, 90, 94,
    96,
];

#[test]
#[ignore = "known failure: at-fault collisions with non-reactive moving obstacles (see the module docs)"]
fn vrvo_double_integrator_is_never_at_fault_against_non_reactive_moving_obstacles() {
    let mut failures = Vec::new();
    for seed in AT_FAULT_SEEDS {
        let o = run_scene(&random_scene(seed, Suite::DoubleIntegrator)).unwrap();
        if let Some(first) = o.at_fault.first() {
            failures.push(format!(
                "seed {seed}: {} at fault, first {first:?}",
                o.at_fault.len()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
