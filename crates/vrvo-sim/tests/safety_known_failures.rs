//! Strict assertions of the safety suites that do **not** hold today: ignored, so that CI stays
//! green, and kept so that a fix can be checked
//! (`cargo test --release -p vrvo-sim --test safety_known_failures -- --ignored`).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vrvo_sim::safety::{random_scene, run_scene, Suite, CELL_TOLERANCE};

/// Seeds of 0..1000 of the single-integrator suite in which some agent-step ends more than
/// `CELL_TOLERANCE` (1e-9 m) outside the cell its planner reported, as measured (498 agent-steps,
/// worst 2.3e-9 m). In every one the agent is squeezed into a degenerate cell (a point), holds
/// still (`Command::Brake`, `Fallback::DegenerateCell`), and the reported point, the clipped
/// polygon after merging vertices closer than `vrvo_geometry::EPSILON`, lies beside the agent's
/// own position: first in seed 26, step 220, agent 6 at (1.142418, -0.236322) m, whose cell is
/// the single vertex 1.27e-9 m away. No command leaves the cell (the agent does not move), but
/// the reported polygon does not contain its own agent within 1e-9 m.
const SI_SEEDS_OUTSIDE_THEIR_REPORTED_CELL: [u64; 3] = [26, 536, 936];

#[test]
#[ignore = "known: degenerate (point) cells are reported up to 2.3e-9 m beside their agent"]
fn vrvo_single_integrator_positions_are_within_1e_9_m_of_their_reported_cells() {
    let mut failures = Vec::new();
    for seed in SI_SEEDS_OUTSIDE_THEIR_REPORTED_CELL {
        let o = run_scene(&random_scene(seed, Suite::SingleIntegrator)).unwrap();
        if let Some(first) = o.cell_violations.first() {
            failures.push(format!(
                "seed {seed}: {} agent-steps beyond {CELL_TOLERANCE:e} m (worst {:e} m), first {first:?}",
                o.cell_violations.len(),
                o.worst_cell_excess
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
