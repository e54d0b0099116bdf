#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Global guidance around static obstacles (`vrvo-guidance`) in the world: the scenes of
//! `scenarios/guidance/`, where local planning alone stalls, with V-RVO (single and double
//! integrators) and ORCA; and the switch, the target and the arrival rule.

use glam::DVec2;
use vrvo_scenario::{AgentSpec, DynamicsKind, PlannerKind, Scenario};
use vrvo_sim::{Metrics, World, WorldConfig};

fn scenario(name: &str) -> Scenario {
    let path = format!(
        "{}/../../scenarios/guidance/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    Scenario::load(&path).unwrap()
}

/// Runs `name` with every agent on `planner` and `dynamics`, guidance `on` or off, to the
/// scenario's step limit or until all arrive.
fn run(name: &str, planner: PlannerKind, dynamics: DynamicsKind, on: bool) -> Metrics {
    let mut s = scenario(name);
    assert!(s.guidance, "{name}: guidance is on by default");
    s.set_planner(planner);
    s.set_dynamics(dynamics);
    s.guidance = on;
    let mut w = World::from_scenario(&s, 1).unwrap();
    w.run(s.max_steps).unwrap()
}

const CONFIGS: [(PlannerKind, DynamicsKind); 3] = [
    (PlannerKind::Vrvo, DynamicsKind::Single),
    (PlannerKind::Vrvo, DynamicsKind::Double),
    (PlannerKind::Orca, DynamicsKind::Single),
];

/// Without guidance some agents of `name` never arrive; with it all do, with no collision with
/// each other or with the walls.
fn stalls_without_guidance_and_all_arrive_with_it(name: &str) {
    for (planner, dynamics) in CONFIGS {
        let off = run(name, planner, dynamics, false);
        assert!(
            off.arrived < off.agents,
            "{name} {planner} {dynamics}: all {} arrived without guidance",
            off.agents
        );
        let on = run(name, planner, dynamics, true);
        assert!(
            on.all_arrived,
            "{name} {planner} {dynamics}: {} of {} arrived with guidance in {} steps",
            on.arrived, on.agents, on.steps
        );
        assert_eq!(
            (on.collisions, on.obstacle_collisions),
            (0, 0),
            "{name} {planner} {dynamics}: agent and obstacle collisions with guidance"
        );
    }
}

#[test]
fn room_with_its_door_on_the_far_side_is_left_through_the_door_only_with_guidance() {
    stalls_without_guidance_and_all_arrive_with_it("room-door");
}

#[test]
fn hairpin_corridor_is_walked_round_its_bend_only_with_guidance() {
    stalls_without_guidance_and_all_arrive_with_it("corridor-bend");
}

#[test]
fn field_of_wall_segments_is_crossed_only_with_guidance() {
    stalls_without_guidance_and_all_arrive_with_it("wall-field");
}

/// One V-RVO agent behind a 4 m wall, its goal straight beyond it.
fn walled_world(guidance: bool) -> World {
    let mut w = World::new(WorldConfig {
        guidance,
        ..WorldConfig::default()
    })
    .unwrap();
    w.set_obstacles(vec![vec![
        DVec2::new(-0.1, -2.0),
        DVec2::new(0.1, -2.0),
        DVec2::new(0.1, 2.0),
        DVec2::new(-0.1, 2.0),
    ]])
    .unwrap();
    w.add_agent(AgentSpec {
        position: DVec2::new(-3.0, 0.3),
        goal: DVec2::new(3.0, 0.3),
        ..AgentSpec::default()
    })
    .unwrap();
    w
}

#[test]
fn guided_target_rounds_the_wall_and_arrival_is_judged_at_the_real_goal() {
    let mut w = walled_world(true);
    w.step().unwrap();
    let a = w.agents().next().unwrap();
    // The waypoint is the upper end of the wall (the nearer one), 0.3 m clear of it, and the
    // target lies on the line through it, beyond.
    assert!(a.target.y > 2.0, "target {}", a.target);
    assert!(!a.arrived);
    let m = w.run(300).unwrap();
    assert!(m.all_arrived, "{m:?}");
    let a = w.agents().next().unwrap();
    assert!(a.position.distance(a.spec.goal) <= w.config().goal_tolerance);
    assert_eq!(a.target, a.spec.goal, "the last target is the goal itself");
    assert!(w.guidance_queries() >= 1);
}

#[test]
fn guidance_off_leaves_the_goal_as_the_target() {
    let mut w = walled_world(false);
    for _ in 0..100 {
        w.step().unwrap();
        let a = w.agents().next().unwrap();
        assert_eq!(a.target, a.spec.goal);
    }
    assert!(!w.all_arrived());
    assert_eq!(w.guidance_queries(), 0);
}

#[test]
fn guidance_changes_nothing_without_static_obstacles() {
    let build = |guidance| {
        let mut w = World::new(WorldConfig {
            guidance,
            ..WorldConfig::default()
        })
        .unwrap();
        for k in 0..8 {
            let p = 3.0 * DVec2::from_angle(k as f64 * std::f64::consts::TAU / 8.0);
            w.add_agent(AgentSpec {
                position: p,
                goal: -p,
                ..AgentSpec::default()
            })
            .unwrap();
        }
        w
    };
    let (mut on, mut off) = (build(true), build(false));
    for _ in 0..60 {
        on.step().unwrap();
        off.step().unwrap();
        for (a, b) in on.agents().zip(off.agents()) {
            assert_eq!(a.position.to_array(), b.position.to_array());
        }
    }
}
