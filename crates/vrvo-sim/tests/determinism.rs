//! Parallel planning gives bit-for-bit the same run as serial planning.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use vrvo_scenario::{DynamicsKind, PlannerKind};
use vrvo_sim::World;

fn trace(mut w: World, steps: usize) -> Vec<[u64; 4]> {
    let mut out = Vec::new();
    for _ in 0..steps {
        w.step().unwrap();
        out.extend(w.agents().map(|a| {
            [
                a.position.x.to_bits(),
                a.position.y.to_bits(),
                a.velocity.x.to_bits(),
                a.velocity.y.to_bits(),
            ]
        }));
    }
    out
}

#[test]
fn one_and_two_threads_give_identical_positions_bit_for_bit() {
    let specs = common::random_scene(7, 60, 0.6);
    for (planner, dynamics) in [
        (PlannerKind::Vrvo, DynamicsKind::Single),
        (PlannerKind::Vrvo, DynamicsKind::Double),
        (PlannerKind::Orca, DynamicsKind::Single),
    ] {
        let serial = trace(common::world(&specs, planner, dynamics, 1), 120);
        let parallel = trace(common::world(&specs, planner, dynamics, 2), 120);
        assert_eq!(serial.len(), parallel.len());
        let first = serial.iter().zip(&parallel).position(|(a, b)| a != b);
        assert_eq!(
            first, None,
            "{planner} {dynamics}: first differing agent-step"
        );
    }
}

#[test]
fn sensing_errors_are_the_same_for_any_thread_count_bit_for_bit() {
    let specs = common::random_scene(7, 60, 0.6);
    let error = vrvo_planner::SensingError::new(0.05, 0.1).unwrap();
    for dynamics in [DynamicsKind::Single, DynamicsKind::Double] {
        let world = |threads| {
            let mut w = common::world(&specs, PlannerKind::Vrvo, dynamics, threads);
            w.set_sensing(error, 3);
            w
        };
        let (serial, parallel) = (trace(world(1), 120), trace(world(2), 120));
        let exact = trace(common::world(&specs, PlannerKind::Vrvo, dynamics, 1), 120);
        assert_ne!(serial, exact, "{dynamics}: the errors changed nothing");
        let first = serial.iter().zip(&parallel).position(|(a, b)| a != b);
        assert_eq!(first, None, "{dynamics}: first differing agent-step");
    }
}

#[test]
fn mixed_world_is_deterministic_across_thread_counts() {
    let mut specs = common::random_scene(11, 40, 0.5);
    for (k, s) in specs.iter_mut().enumerate() {
        s.planner = [
            PlannerKind::Vrvo,
            PlannerKind::Orca,
            PlannerKind::Bvc,
            PlannerKind::None,
        ][k % 4];
    }
    let build = |threads| {
        let mut w = World::new(vrvo_sim::WorldConfig {
            threads,
            ..Default::default()
        })
        .unwrap();
        for s in &specs {
            w.add_agent(s.clone()).unwrap();
        }
        w
    };
    assert_eq!(trace(build(1), 100), trace(build(2), 100));
}
