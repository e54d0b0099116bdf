//! How often swaps resolve deadlocks on seeded random dense scenes (`tests/common` scenes: mixed
//! radii 0.15-0.4 m, random starts and goals), with and without resolution. The full table (100
//! scenes per row) is an `--ignored` test that prints it:
//!
//! `cargo test --release -p vrvo-sim --test deadlock_random -- --ignored --nocapture`
//!
//! The default run checks 8 scenes per configuration.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use vrvo_deadlock::{Counts, DeadlockParams, SpeedTest};
use vrvo_scenario::{AgentSpec, DynamicsKind, PlannerKind};
use vrvo_sim::{Metrics, SimEvent, World, WorldConfig};

/// Agents per m².
const DENSITY: f64 = 0.5;
/// Steps per scene (60 s).
const STEPS: u64 = 600;

/// Scene `seed`: N = 20 + seed mod 21 agents (20 to 40).
fn scene(seed: u64) -> Vec<AgentSpec> {
    common::random_scene(seed, 20 + (seed as usize % 21), DENSITY)
}

/// Totals over scenes of one configuration.
#[derive(Debug, Default, Clone, Copy)]
struct Row {
    scenes: u64,
    all_arrived: u64,
    short: u64,
    detected: u64,
    resolved: u64,
    cleared: u64,
    unresolved: u64,
    swaps: u64,
    stopped: u64,
    collisions: u64,
    at_fault: u64,
    mode_events: u64,
    /// How unresolved episodes ended: no feasible swap, waited too long, pre-empted, swap timed
    /// out or aborted; and the agents that gave up.
    no_swap: u64,
    waited: u64,
    pre_empted: u64,
    stopped_swap: u64,
    gave_up: u64,
}

fn run_scene(
    specs: &[AgentSpec],
    planner: PlannerKind,
    dynamics: DynamicsKind,
    resolution: Option<Resolution>,
) -> (Metrics, Counts, u64) {
    let mut w = World::new(WorldConfig::default()).unwrap();
    for s in specs {
        w.add_agent(AgentSpec {
            planner,
            dynamics,
            deadlock: resolution.is_some(),
            ..s.clone()
        })
        .unwrap();
    }
    if let Some(Resolution::Test(test)) = resolution {
        w.set_deadlock_params(DeadlockParams {
            single_integrator_test: test,
            double_integrator_test: test,
            ..DeadlockParams::default()
        })
        .unwrap();
    }
    let mut events = 0;
    while w.step_count() < STEPS && !w.all_arrived() {
        w.step().unwrap();
        events += w
            .take_events()
            .iter()
            .filter(|e| matches!(e, SimEvent::Mode { .. }))
            .count() as u64;
    }
    let counts = w.deadlock().map(|r| r.counts()).unwrap_or_default();
    (w.metrics(), counts, events)
}

fn measure(
    seeds: std::ops::Range<u64>,
    planner: PlannerKind,
    dynamics: DynamicsKind,
    resolution: Option<Resolution>,
) -> Row {
    let mut row = Row::default();
    for seed in seeds {
        let specs = scene(seed);
        let (m, c, events) = run_scene(&specs, planner, dynamics, resolution);
        row.scenes += 1;
        row.all_arrived += u64::from(m.all_arrived);
        row.short += (m.agents - m.arrived) as u64;
        row.detected += m.deadlocks_detected;
        row.resolved += m.deadlocks_resolved;
        row.cleared += m.deadlocks_cleared;
        row.unresolved += m.deadlocks_unresolved;
        row.swaps += m.swaps_completed;
        row.stopped += c.swaps_stopped;
        row.collisions += m.collisions;
        row.at_fault += m.at_fault_collisions;
        row.mode_events += events;
        row.no_swap += c.unresolved_no_feasible_swap;
        row.waited += c.unresolved_waited_too_long;
        row.pre_empted += c.unresolved_pre_empted;
        row.stopped_swap += c.unresolved_swap_stopped;
        row.gave_up += c.gave_up;
    }
    row
}

/// Resolution with the default parameters, or with one detection test for both dynamics.
#[derive(Debug, Clone, Copy)]
enum Resolution {
    Default,
    Test(SpeedTest),
}

fn configurations() -> Vec<(PlannerKind, DynamicsKind, Option<Resolution>)> {
    let mut out = Vec::new();
    for planner in [PlannerKind::Vrvo, PlannerKind::Bvc] {
        for dynamics in [DynamicsKind::Single, DynamicsKind::Double] {
            for resolution in [
                None,
                Some(Resolution::Default),
                Some(Resolution::Test(SpeedTest::Instantaneous)),
                Some(Resolution::Test(SpeedTest::WindowMean)),
                Some(Resolution::Test(SpeedTest::NoProgress)),
            ] {
                out.push((planner, dynamics, resolution));
            }
        }
    }
    out
}

fn label(resolution: Option<Resolution>) -> &'static str {
    match resolution {
        None => "off",
        Some(Resolution::Default) => "on (defaults)",
        Some(Resolution::Test(SpeedTest::Instantaneous)) => "on, speed test",
        Some(Resolution::Test(SpeedTest::WindowMean)) => "on, mean-speed test",
        Some(Resolution::Test(SpeedTest::NoProgress)) => "on, no-progress test",
    }
}

#[test]
#[ignore = "the full table: 100 scenes per configuration, minutes in release"]
fn deadlock_resolution_on_100_random_dense_scenes_table() {
    println!(
        "100 scenes (seeds 0-99), N = 20 + seed mod 21 agents, radii 0.15-0.4 m, {DENSITY} agents/m², {STEPS} steps of 0.1 s"
    );
    println!(
        "| planner | dynamics | resolution | scenes all arrived | agents short | deadlocks detected | resolved | cleared | unresolved | swaps completed | swaps stopped | collisions | at fault |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut causes = Vec::new();
    for (planner, dynamics, resolution) in configurations() {
        let r = measure(0..100, planner, dynamics, resolution);
        if resolution.is_some() {
            causes.push((planner, dynamics, label(resolution), r));
        }
        println!(
            "| {planner} | {dynamics} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            label(resolution),
            r.all_arrived,
            r.short,
            r.detected,
            r.resolved,
            r.cleared,
            r.unresolved,
            r.swaps,
            r.stopped,
            r.collisions,
            r.at_fault
        );
        assert_eq!(
            r.collisions,
            0,
            "{planner} {dynamics} {}",
            label(resolution)
        );
    }
    println!();
    println!(
        "How the unresolved episodes ended, and how many agents gave up (after max_attempts unresolved episodes, or max_swaps swaps):"
    );
    println!(
        "| planner | dynamics | resolution | unresolved | no feasible swap | waited too long | pre-empted | swap timed out or aborted | agents that gave up |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (planner, dynamics, label, r) in causes {
        println!(
            "| {planner} | {dynamics} | {label} | {} | {} | {} | {} | {} | {} |",
            r.unresolved, r.no_swap, r.waited, r.pre_empted, r.stopped_swap, r.gave_up
        );
    }
}

/// Every detected deadlock ends in one way or is still open at the end (its agent short of its
/// goal); resolution adds no collision.
#[test]
fn resolution_on_random_dense_scenes_is_collision_free_and_accounts_for_every_deadlock() {
    for (planner, dynamics) in [
        (PlannerKind::Vrvo, DynamicsKind::Single),
        (PlannerKind::Vrvo, DynamicsKind::Double),
        (PlannerKind::Bvc, DynamicsKind::Single),
    ] {
        let r = measure(0..8, planner, dynamics, Some(Resolution::Default));
        assert_eq!(
            (r.collisions, r.at_fault),
            (0, 0),
            "{planner} {dynamics}: {r:?}"
        );
        let ended = r.resolved + r.cleared + r.unresolved;
        assert!(ended <= r.detected, "{r:?}");
        // An episode still open at the end is an agent in Deadlock mode, so short of its goal.
        assert!(r.detected - ended <= r.short, "{r:?}");
        assert_eq!(
            r.unresolved,
            r.no_swap + r.waited + r.pre_empted + r.stopped_swap,
            "{r:?}"
        );
        // Each detection and each ended episode is a mode change.
        assert!(r.mode_events >= r.detected + ended, "{r:?}");
        println!("{planner} {dynamics}, 8 scenes: {r:?}");
    }
}
