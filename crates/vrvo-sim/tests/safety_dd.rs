//! The differential-drive guarantees of V-RVO, measured over the seeded random dense scenes of
//! the differential-drive suite (`vrvo_sim::safety`, `Suite::DifferentialDrive`: the single
//! integrators' scenes, each robot facing a random heading): no collision with another agent or
//! a static obstacle (the world's continuous-time monitor checks every pair over every whole arc),
//! and no arc of any step that leaves the cell the planner reported, within `CELL_TOLERANCE`
//! (checked exactly over the arc, `StepMotion::stays_in`), but for robots holding still in a
//! degenerate cell as in `tests/safety_si.rs`.
//!
//! The same for the acceleration-limited drives of `Suite::AcceleratedDrive`, whose planned steps
//! keep their braking in the cell too: no collision, none at fault, no planned arc out of its cell.
//!
//! The default runs take 60 scenes; 500 (200 with acceleration limits) are `#[ignore]`d
//! (`cargo test --release -p vrvo-sim --test safety_dd -- --ignored`; `.ci/run` runs them in its
//! profile `ci`).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{assert_safety_guarantees, CellRule};
use vrvo_sim::safety::{run_suite, summarise, Suite};

fn assert_differential_drive_guarantees(suite: Suite, scenes: u64) {
    let outcomes = run_suite(suite, 0..scenes, 2).unwrap();
    // An acceleration-limited robot whose cell cannot be built (two braking discs closer than the
    // radii, by rounding) brakes without one; no planned step leaves its cell.
    let rule = match suite {
        Suite::AcceleratedDrive => CellRule::NoStepOutOfItsCell,
        _ => CellRule::EveryStepInItsCell,
    };
    assert_safety_guarantees(&outcomes, rule);
    let s = summarise(&outcomes);
    assert_eq!(s.scenes as u64, scenes);
    println!(
        "V-RVO {suite}: {} scenes, {} agents, {} agent-steps, all arrived in {}; \
         collisions {}, cell violations {}, worst excess {:e} m, min clearance {:?} m",
        s.scenes,
        s.agents,
        s.agent_steps,
        s.all_arrived,
        s.collisions,
        s.cell_violations,
        s.worst_cell_excess,
        s.min_clearance,
    );
}

#[test]
fn vrvo_differential_drives_never_collide_and_no_arc_leaves_its_cell_on_60_random_scenes() {
    assert_differential_drive_guarantees(Suite::DifferentialDrive, 60);
}

#[test]
fn vrvo_acceleration_limited_drives_never_collide_and_no_planned_arc_leaves_its_cell_on_60_random_scenes(
) {
    assert_differential_drive_guarantees(Suite::AcceleratedDrive, 60);
}

#[test]
#[ignore = "500 scenes, a minute in release: cargo test --release -p vrvo-sim --test safety_dd -- --ignored"]
fn vrvo_differential_drives_never_collide_and_no_arc_leaves_its_cell_on_500_random_scenes() {
    assert_differential_drive_guarantees(Suite::DifferentialDrive, 500);
}

#[test]
#[ignore = "200 scenes: cargo test --release -p vrvo-sim --test safety_dd -- --ignored"]
fn vrvo_acceleration_limited_drives_never_collide_and_no_planned_arc_leaves_its_cell_on_200_random_scenes(
) {
    assert_differential_drive_guarantees(Suite::AcceleratedDrive, 200);
}
