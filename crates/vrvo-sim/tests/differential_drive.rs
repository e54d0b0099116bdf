//! Differential drives (`dynamics = "differential-drive"`): V-RVO and BVC keep every arc of every
//! step inside the cell, so the paper's circles are collision-free as the continuous-time monitor
//! measures them on the true arcs; robots whose goals are behind them turn in place and arrive.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vrvo_scenario::{DynamicsKind, PlannerKind, Scenario};
use vrvo_sim::{Metrics, World};

fn paper(name: &str, planner: PlannerKind) -> Metrics {
    run(&format!("paper/{name}"), planner, true)
}

/// `scenarios/{name}.toml` with `planner`, every agent a differential drive when `all_drive`.
fn run(name: &str, planner: PlannerKind, all_drive: bool) -> Metrics {
    let path = format!("{}/../../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let mut s = Scenario::load(&path).unwrap();
    s.set_planner(planner);
    if all_drive {
        s.set_dynamics(DynamicsKind::DifferentialDrive);
    }
    let mut w = World::from_scenario(&s, 1).unwrap();
    w.run(s.max_steps).unwrap()
}

#[test]
fn vrvo_differential_drives_cross_the_paper_circles_without_a_collision() {
    // Measured: every agent home in 2.6, 4.9, 16.5 and 30.0 s (single integrators: 2.4, 4.4,
    // 10.3, 18.5 s).
    for n in [4, 10, 25, 70] {
        let m = paper(&format!("circle-{n}"), PlannerKind::Vrvo);
        assert_eq!(m.collisions, 0, "N = {n}: {m:?}");
        assert_eq!(m.obstacle_collisions, 0, "N = {n}");
        assert!(m.all_arrived, "N = {n}: {} of {n} home", m.arrived);
    }
}

#[test]
fn vrvo_differential_drives_get_through_the_formations_home_without_a_collision() {
    for name in [
        "formation-16",
        "formation-16-reversed",
        "head-on-4-pairs",
        "three-agents",
    ] {
        let m = paper(name, PlannerKind::Vrvo);
        assert_eq!(m.collisions, 0, "{name}: {m:?}");
        assert!(m.all_arrived, "{name}: {} of {} home", m.arrived, m.agents);
    }
}

#[test]
fn bvc_differential_drives_never_collide_on_the_paper_circles() {
    for n in [4, 10, 25] {
        let m = paper(&format!("circle-{n}"), PlannerKind::Bvc);
        assert_eq!(m.collisions, 0, "N = {n}: {m:?}");
    }
}

#[test]
fn turtlebots_with_their_published_limits_swap_across_a_circle_and_turn_back_to_goals_behind_them()
{
    for name in ["turtlebot3-burger-circle-12", "goals-behind-8"] {
        let m = run(&format!("robots/{name}"), PlannerKind::Vrvo, false);
        assert_eq!(m.dynamics, "differential-drive");
        assert_eq!(m.collisions, 0, "{name}: {m:?}");
        assert!(m.all_arrived, "{name}: {} of {} home", m.arrived, m.agents);
    }
}

#[test]
fn robots_whose_goals_are_behind_them_turn_in_place_and_arrive() {
    let s = Scenario::from_toml_str(
        r#"
name = "behind"
dt = 0.1
max_steps = 400
[defaults]
dynamics = "differential-drive"
max_angular_speed = 2.84
max_speed = 0.22
radius = 0.105
[[agents]]
position = [0.0, 0.0]
goal = [3.0, 0.0]
heading = 3.0
[[agents]]
position = [3.0, 1.0]
goal = [0.0, 1.0]
heading = 0.0
"#,
        "behind.toml",
    )
    .unwrap();
    assert_eq!(s.agents[0].heading, Some(3.0));
    let mut w = World::from_scenario(&s, 1).unwrap();
    w.step().unwrap();
    for a in w.agents() {
        // The first step turns in place: no motion, the heading moved by 0.284 rad.
        assert_eq!(a.position, a.spec.position, "agent {}", a.id.0);
        let turned = vrvo_planner::wrap_angle(a.heading - a.spec.heading.unwrap()).abs();
        assert!((turned - 0.284).abs() < 1e-9, "turned {turned}");
    }
    let m = w.run(400).unwrap();
    assert!(m.all_arrived, "{m:?}");
    assert_eq!(m.collisions, 0);
}

/// The paper's circle of `n` with every robot an acceleration-limited drive (the paper's 1 m/s²,
/// 2π rad/s²) under `planner`, run step by step: every step's speeds within the limits of the
/// last step's (the world's motion is the drive's), and the metrics at the end.
fn accelerated_circle(n: usize, planner: PlannerKind) -> Metrics {
    use vrvo_dynamics::StepMotion;
    let path = format!(
        "{}/../../scenarios/paper/circle-{n}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut s = Scenario::load(&path).unwrap();
    s.set_planner(planner);
    s.set_dynamics(DynamicsKind::DifferentialDrive);
    let angular = 2.0 * std::f64::consts::PI;
    for a in &mut s.agents {
        a.max_angular_accel = Some(angular);
    }
    let mut w = World::from_scenario(&s, 1).unwrap();
    let dt = w.config().dt;
    let mut last: Vec<(f64, f64)> = vec![(0.0, 0.0); n];
    for _ in 0..s.max_steps {
        w.step().unwrap();
        for (k, a) in w.agents().enumerate() {
            let StepMotion::Arc {
                speed,
                angular_speed,
                ..
            } = a.motion
            else {
                panic!("{:?}", a.motion)
            };
            let (v, omega) = last[k];
            assert!(
                (speed - v).abs() <= a.spec.max_accel * dt + 1e-12,
                "{k}: {v} -> {speed}"
            );
            assert!(
                (angular_speed - omega).abs() <= angular * dt + 1e-12,
                "{k}: {omega} -> {angular_speed}"
            );
            last[k] = (speed, angular_speed);
        }
        if w.all_arrived() {
            break;
        }
    }
    w.metrics()
}

#[test]
fn acceleration_limited_drives_keep_their_speed_changes_within_the_limits_never_collide_and_get_home_with_vrvo(
) {
    for planner in [PlannerKind::Vrvo, PlannerKind::Bvc] {
        for n in [4, 10, 25] {
            let m = accelerated_circle(n, planner);
            println!(
                "{planner} circle-{n}: {} of {n} home, makespan {:?} s",
                m.arrived, m.makespan_s
            );
            assert_eq!(m.collisions, 0, "{planner} N = {n}: {m:?}");
            assert_eq!(m.at_fault_collisions, 0, "{planner} N = {n}");
            assert_eq!(m.obstacle_collisions, 0, "{planner} N = {n}");
            // Measured: V-RVO's robots all home in 6.0, 11.8 and 60.1 s; BVC's, yielding only,
            // none within the scenarios' steps.
            if planner == PlannerKind::Vrvo {
                assert!(m.all_arrived, "N = {n}: {} of {n} home", m.arrived);
            }
        }
    }
}
