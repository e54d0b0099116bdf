//! Imperfect sensing (`World::set_sensing`): with bounded errors in what every agent observes of
//! the others, the margin of `vrvo_planner::Surroundings::observe` keeps the randomised suites
//! free of collisions (single integrators) and of at-fault collisions (double integrators), and
//! without it the same errors cause collisions. Figures over 200 seeds: `docs/results.md`,
//! section "Imperfect sensing".
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vrvo_planner::SensingError;
use vrvo_sim::safety::{run_suite_with, Suite, SuiteConfig};

/// Colliding pair-steps and at-fault ones over seeds 0..12 of `suite` with errors of 5 cm and
/// 0.1 m/s, with or without the margin.
fn collisions(suite: Suite, margin: bool) -> (u64, u64) {
    let error = SensingError {
        margin,
        ..SensingError::new(0.05, 0.1).unwrap()
    };
    let config = SuiteConfig {
        sensing: Some(error),
        ..SuiteConfig::of(suite)
    };
    let outcomes = run_suite_with(suite, &config, 0..12, 2).unwrap();
    let all = outcomes.iter().map(|o| o.metrics.collisions).sum();
    let at_fault = outcomes.iter().map(|o| o.metrics.at_fault_collisions).sum();
    (all, at_fault)
}

#[test]
fn single_integrators_with_the_margin_never_collide_under_sensing_errors() {
    assert_eq!(collisions(Suite::SingleIntegrator, true), (0, 0));
    let (all, at_fault) = collisions(Suite::SingleIntegrator, false);
    assert!(all > 0 && at_fault > 0, "{all} {at_fault}");
}

#[test]
fn double_integrators_with_the_margin_are_never_at_fault_under_sensing_errors() {
    assert_eq!(collisions(Suite::DoubleIntegrator, true).1, 0);
    let (_, at_fault) = collisions(Suite::DoubleIntegrator, false);
    assert!(at_fault > 0, "{at_fault}");
}
