//! Planning is allocation-free in the steady state: after a first pass over a sequence of inputs
//! has sized the planner's buffers, a second pass over the same inputs allocates nothing (counted
//! on the test's own thread only, by `vrvo_testkit`'s allocator: the harness's other threads, which
//! print and allocate when a loaded machine makes a test slow, are not charged to the planner).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vrvo_geometry::DVec2;
use vrvo_planner::{
    AgentState, DynamicsKind, Neighbour, Orca, OrcaConfig, PlanReport, Planner, StaticObstacles,
    VRvo, VRvoConfig,
};
use vrvo_testkit::{CountingAllocator, Meter};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// An agent in a crowd: 20 neighbours on two rings, moving.
fn crowd() -> (AgentState, Vec<Neighbour>) {
    let agent = AgentState {
        heading: 0.0,
        angular_speed: 0.0,
        position: DVec2::ZERO,
        velocity: DVec2::new(1.0, 0.2),
        radius: 0.25,
        max_speed: 2.0,
        max_accel: 1.0,
        goal: DVec2::new(8.0, 1.0),
    };
    let nbs = (0..20)
        .map(|k| {
            let ring = if k % 2 == 0 { 0.9 } else { 1.7 };
            let u = DVec2::from_angle(k as f64 * 0.7);
            Neighbour {
                position: ring * u,
                velocity: -0.8 * u.perp(),
                radius: 0.25,
                max_accel: 1.0,
            }
        })
        .collect();
    (agent, nbs)
}

fn allocations_of(planner: &mut dyn Planner) -> usize {
    let (agent, nbs) = crowd();
    let obstacles = StaticObstacles::from_polygons(&[vec![
        DVec2::new(3.0, -1.0),
        DVec2::new(4.0, -1.0),
        DVec2::new(4.0, 1.0),
        DVec2::new(3.0, 1.0),
    ]])
    .unwrap();
    // Both ways of calling: a new report each time, and one report reused (the simulator's).
    let mut kept = PlanReport::default();
    let mut pass = |planner: &mut dyn Planner| {
        for k in 0..100 {
            let mut a = agent;
            a.velocity = DVec2::from_angle(k as f64 * 0.1) * 1.2;
            let (_, report) = planner.plan(&a, &nbs, &obstacles, &[], 0.1).unwrap();
            std::hint::black_box(report);
            planner
                .plan_into(&a, &nbs, &obstacles, &[], 0.1, &mut kept)
                .unwrap();
        }
    };
    pass(planner);
    let meter = Meter::start();
    meter.count(|| pass(planner)).0
}

#[test]
fn vrvo_and_orca_plan_without_allocating_in_the_steady_state() {
    for dynamics in [DynamicsKind::Single, DynamicsKind::Double] {
        let mut v = VRvo::new(VRvoConfig {
            dynamics,
            ..VRvoConfig::default()
        })
        .unwrap();
        assert_eq!(allocations_of(&mut v), 0, "V-RVO {dynamics:?}");
        let mut o = Orca::new(OrcaConfig {
            dynamics,
            ..OrcaConfig::default()
        })
        .unwrap();
        assert_eq!(allocations_of(&mut o), 0, "ORCA {dynamics:?}");
    }
}
