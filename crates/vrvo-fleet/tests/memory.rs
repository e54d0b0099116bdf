#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The node logic over the in-memory bus: whole scenarios with loss, delay and reordering, and the
//! treatment of silent neighbours.

use std::path::PathBuf;

use vrvo_fleet::wire::state_key;
use vrvo_fleet::{
    agent_seed, scenario_goals, scenario_moving_obstacles, scenario_node, scenario_obstacles,
    scenario_roster, set_watchdog, Faults, FleetMonitor, KinematicState, MemoryBus, MemoryEndpoint,
    MonitorTotals, Node, Plausibility, Roster, SimulatedBody, StateMessage, Transport,
};
use vrvo_planner::{Command, Cooperation, DVec2, DynamicsKind};
use vrvo_scenario::Scenario;

/// A shipped scenario: `name` in `scenarios/paper/`, or a path under `scenarios/`.
fn scenario(name: &str, dynamics: DynamicsKind) -> Scenario {
    let file = if name.contains('/') {
        name.to_owned()
    } else {
        format!("paper/{name}")
    };
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(file);
    let mut s = Scenario::load(&path).expect("shipped scenario loads");
    s.set_dynamics(dynamics);
    s
}

const FLEET: &str = "test";
const SESSION: &str = "5e55";

fn roster(s: &Scenario) -> Roster {
    scenario_roster(s, FLEET, SESSION).expect("roster")
}

/// Sends `m` to `node` at `tick` on its own key, encoded.
fn send(node: &mut Node, tick: u64, m: &StateMessage) {
    node.receive(tick, &state_key(FLEET, m.id), &m.encode());
}

/// Runs every agent of `s` as a node on one bus whose links inject `faults` (seeded per agent),
/// with a fault-free monitor, for at most `steps` ticks or until all have arrived; agent `kill`
/// stops at its tick.
fn run(s: &Scenario, faults: Faults, steps: u64, kill: Option<(u32, u64)>) -> MonitorTotals {
    let bus = MemoryBus::new();
    let mut agents: Vec<(Node, MemoryEndpoint, SimulatedBody)> = (0..s.agents.len() as u32)
        .map(|id| {
            let (node, body) =
                scenario_node(s, roster(s), id, 3.0 * s.dt, Faults::none()).expect("node");
            let link = Faults {
                seed: agent_seed(faults.seed, id),
                ..faults
            };
            (node, bus.endpoint(FLEET, link).expect("faults"), body)
        })
        .collect();
    let mut watch = bus.endpoint(FLEET, Faults::none()).expect("no faults");
    let mut monitor = FleetMonitor::new(
        roster(s),
        scenario_goals(s),
        s.goal_tolerance,
        scenario_obstacles(s).expect("obstacles"),
        Plausibility::default(),
    )
    .with_moving_obstacles(scenario_moving_obstacles(s).expect("moving obstacles"));
    let mut heard = Vec::new();
    let mut gone = Vec::new();
    for tick in 0..steps {
        // The fleet tells every agent of one gone, with the newest state it took of it.
        for (id, last) in gone.drain(..) {
            for (node, _, _) in &mut agents {
                node.mark_gone(id, Clone::clone(&last));
            }
        }
        for (id, (node, link, body)) in agents.iter_mut().enumerate() {
            if kill.is_some_and(|(k, at)| k as usize == id && tick >= at) {
                if tick == kill.map_or(0, |k| k.1) {
                    monitor.mark_gone(id as u32);
                    gone.push((id as u32, monitor.newest_state(id as u32).cloned()));
                }
                continue;
            }
            node.step(tick, 0, link, body).expect("tick");
        }
        watch.receive(&mut heard).expect("receive");
        for m in heard.drain(..) {
            monitor.receive(&m.key, &m.payload, tick);
        }
        while monitor.ready() {
            monitor.check_next();
        }
        bus.advance();
        let t = monitor.totals();
        let all = t
            .arrived_at
            .iter()
            .enumerate()
            .all(|(i, a)| a.is_some() || kill.is_some_and(|k| k.0 as usize == i));
        if all {
            break;
        }
    }
    // Every state of an honest fleet passes the receive path's checks, whatever the faults.
    assert_eq!(
        monitor.new_refusals(),
        vec![],
        "the monitor refused honest states"
    );
    for (node, _, _) in &mut agents {
        assert_eq!(node.new_refusals(), vec![], "a node refused honest states");
    }
    monitor.totals()
}

fn lossy(seed: u64) -> Faults {
    Faults {
        loss: 0.2,
        delay: 1,
        jitter: 0,
        seed,
    }
}

fn arrived(t: &MonitorTotals) -> usize {
    t.arrived_at.iter().filter(|a| a.is_some()).count()
}

#[test]
fn circle_of_ten_over_a_perfect_bus_arrives_without_collisions() {
    let t = run(
        &scenario("circle-10.toml", DynamicsKind::Single),
        Faults::none(),
        2000,
        None,
    );
    assert_eq!(t.collisions, 0, "{t:?}");
    assert_eq!(arrived(&t), 10, "{t:?}");
    assert_eq!(t.missing_states, 0);
}

#[test]
fn single_integrators_stay_collision_free_with_a_fifth_lost_and_a_tick_of_delay() {
    for name in ["circle-10.toml", "head-on-4-pairs.toml"] {
        let s = scenario(name, DynamicsKind::Single);
        let t = run(&s, lossy(7), 2000, None);
        assert_eq!(t.collisions, 0, "{name}: {t:?}");
    }
}

#[test]
fn double_integrators_are_never_at_fault_with_a_fifth_lost_and_a_tick_of_delay() {
    for name in ["circle-10.toml", "head-on-4-pairs.toml"] {
        let s = scenario(name, DynamicsKind::Double);
        let t = run(&s, lossy(11), 2000, None);
        assert_eq!(t.at_fault_collisions, 0, "{name}: {t:?}");
    }
}

/// The paper's reversed formation with double integrators over the bus: the nodes yield as the
/// world's agents do, from the yielding state in each other's messages, and every agent arrives
/// (without yielding, measured, two of the 16 stayed short in 2000 ticks).
#[test]
fn reversed_formation_of_double_integrators_all_arrive_over_the_bus_without_collision() {
    let s = scenario("formation-16-reversed.toml", DynamicsKind::Double);
    let t = run(&s, Faults::none(), 2000, None);
    assert_eq!(arrived(&t), 16, "{t:?}");
    assert_eq!(t.collisions, 0, "{t:?}");
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let s = scenario("head-on-4-pairs.toml", DynamicsKind::Single);
    let faults = Faults {
        jitter: 2,
        ..lossy(3)
    };
    assert_eq!(run(&s, faults, 300, None), run(&s, faults, 300, None));
}

#[test]
fn the_others_avoid_an_agent_that_stops_publishing() {
    let s = scenario("head-on-4-pairs.toml", DynamicsKind::Single);
    let t = run(&s, Faults::none(), 2000, Some((0, 15)));
    assert_eq!(t.collisions, 0, "{t:?}");
}

/// A node of the first head-on pair, and the state messages of its opposite agent.
fn pair() -> (Node, SimulatedBody, impl Fn(u64, DVec2) -> StateMessage) {
    let s = scenario("head-on-4-pairs.toml", DynamicsKind::Single);
    let (node, body) = scenario_node(&s, roster(&s), 0, 0.3, Faults::none()).expect("node");
    let (other, _) = scenario_node(&s, roster(&s), 4, 0.3, Faults::none()).expect("node");
    let msg = move |step: u64, position: DVec2| {
        let mut m = other.message(step, 0, None);
        m.position = position;
        m.velocity = DVec2::new(-1.0, 0.0);
        m
    };
    (node, body, msg)
}

#[test]
fn a_late_state_does_not_replace_a_newer_one() {
    let (mut node, _, msg) = pair();
    // Agent 4 starts at (4, -2.25) and moves at up to 2 m/s.
    send(&mut node, 0, &msg(5, DVec2::new(3.2, -2.25)));
    send(&mut node, 0, &msg(4, DVec2::new(3.4, -2.25)));
    node.plan(0, 0).expect("plan");
    assert_eq!(node.heard(4).map(|m| m.step), Some(5));
}

#[test]
fn a_fresh_neighbour_is_extrapolated_to_the_planning_time() {
    let (mut node, _, msg) = pair();
    send(&mut node, 2, &msg(1, DVec2::new(3.9, -2.25)));
    node.plan(2, 0).expect("plan");
    let (id, b) = node.bodies().next().expect("one body");
    assert_eq!(id, 4);
    assert_eq!(b.cooperation, Cooperation::Cell);
    // Its state is one step old, without its motion: the single integrator may be anywhere
    // within 2 m/s · 0.1 s of where it was, so it is kept there with that much more radius, and
    // more for the turn of the direction to it.
    assert_eq!(b.position, DVec2::new(3.9, -2.25));
    assert!(b.radius > 0.25 + 0.2, "{b:?}");
}

#[test]
fn a_silent_neighbour_is_planned_around_as_a_non_reactive_body_that_keeps_growing() {
    let (mut node, _, msg) = pair();
    send(&mut node, 0, &msg(0, DVec2::new(4.0, -2.25)));
    let mut radii = Vec::new();
    for tick in [2, 4, 10, 50] {
        node.plan(tick, 0).expect("plan");
        let (_, b) = node.bodies().next().expect("one body");
        if tick == 2 {
            // 0.2 s old: still fresh.
            assert_eq!(b.cooperation, Cooperation::Cell);
            continue;
        }
        assert_eq!(b.cooperation, Cooperation::None);
        // At its last position, its radius grown by 2 m/s over its age and the step ahead.
        assert_eq!(b.position, DVec2::new(4.0, -2.25));
        let age = tick as f64 * 0.1;
        assert!(
            (b.radius - (0.25 + 2.0 * (age + 0.1))).abs() < 1e-9,
            "{b:?}"
        );
        radii.push(b.radius);
    }
    assert!(radii.windows(2).all(|w| w[1] > w[0]));
}

#[test]
fn an_agent_never_steps_into_the_reach_of_a_silent_neighbour() {
    let (mut node, mut body, msg) = pair();
    send(&mut node, 0, &msg(0, DVec2::new(4.0, -2.25)));
    let mut link = MemoryBus::new()
        .endpoint(FLEET, Faults::none())
        .expect("endpoint");
    for tick in 0..40u64 {
        let t = node.step(tick, 0, &mut link, &mut body).expect("tick");
        let age = tick as f64 * 0.1;
        if age > 0.3 {
            let reach = 0.25 + 2.0 * (age + 0.1);
            let gap = node.state().position.distance(DVec2::new(4.0, -2.25)) - 0.25 - reach;
            // Either outside the grown disc, or braked to a stop once it arrived there.
            assert!(
                gap >= -1e-9 || t.command == Command::Brake || node.state().velocity == DVec2::ZERO,
                "tick {tick}: gap {gap}, {:?}",
                t.command
            );
        }
    }
    let _ = KinematicState::new(DVec2::ZERO, DVec2::ZERO);
}

#[test]
fn a_node_behind_its_neighbours_plans_from_the_state_of_its_own_tick() {
    let (mut node, _, msg) = pair();
    // States of ticks 2, 3 and 4 have arrived; the node plans tick 3.
    for step in [2, 3, 4] {
        send(
            &mut node,
            0,
            &msg(step, DVec2::new(4.0 - step as f64 * 0.1, -2.25)),
        );
    }
    node.plan(3, 0).expect("plan");
    let (_, b) = node.bodies().next().expect("one body");
    assert_eq!(b.position, DVec2::new(3.7, -2.25), "{b:?}");
    // Only a later state: kept where it was then, as uncertain back in time as forwards.
    let (mut node, _, msg) = pair();
    send(&mut node, 0, &msg(5, DVec2::new(3.5, -2.25)));
    node.plan(3, 0).expect("plan");
    let (_, b) = node.bodies().next().expect("one body");
    assert_eq!(b.position, DVec2::new(3.5, -2.25));
    assert!(b.radius >= 0.25 + 2.0 * 0.2 - 1e-9, "{b:?}");
}

#[test]
fn a_node_does_not_move_before_it_has_heard_from_every_agent() {
    let s = scenario("head-on-4-pairs.toml", DynamicsKind::Single);
    let (mut node, _) = scenario_node(&s, roster(&s), 0, 0.3, Faults::none()).expect("node");
    assert_eq!(node.plan(0, 0).expect("plan"), Command::Brake);
    for id in 1..8 {
        let (other, _) = scenario_node(&s, roster(&s), id, 0.3, Faults::none()).expect("node");
        send(&mut node, 1, &other.message(0, 0, None));
    }
    assert_ne!(node.plan(1, 0).expect("plan"), Command::Brake);
    assert_eq!(node.stats().waiting, 1);
}

/// The first head-on pair with every agent's watchdog at `watchdog_s`.
fn pair_with_watchdog(watchdog_s: f64) -> (Node, impl Fn(u64, DVec2) -> StateMessage) {
    let mut s = scenario("head-on-4-pairs.toml", DynamicsKind::Single);
    set_watchdog(&mut s, watchdog_s);
    let (node, _) = scenario_node(&s, roster(&s), 0, 0.3, Faults::none()).expect("node");
    let (other, _) = scenario_node(&s, roster(&s), 4, 0.3, Faults::none()).expect("node");
    let msg = move |step: u64, position: DVec2| {
        let mut m = other.message(step, 0, None);
        m.position = position;
        m.velocity = DVec2::new(-1.0, 0.0);
        m
    };
    (node, msg)
}

#[test]
fn a_silent_neighbour_with_a_watchdog_cooperates_within_its_reach_and_once_gone_is_where_its_base_stops_it(
) {
    let (mut node, msg) = pair_with_watchdog(0.5);
    // Heard once, at step 0, moving at 1 m/s towards -x (its command: that velocity).
    send(&mut node, 0, &msg(0, DVec2::new(4.0, -2.25)));
    // 0.2 s old, within the 0.3 s after which it is stale: it cooperates, within its reach over
    // its age and the 0.4 s its base keeps the command beyond its step if it died (2 m/s over
    // 0.6 s, and more for the turn of the direction to it).
    node.plan(2, 0).expect("plan");
    let (_, b) = node.bodies().next().expect("one body");
    assert_eq!(b.cooperation, Cooperation::Cell);
    assert_eq!(b.position, DVec2::new(4.0, -2.25));
    assert!((0.0..0.1).contains(&(b.radius - 0.25 - 2.0 * 0.6)), "{b:?}");
    // Stale (0.4 s old): not known to be dead, so a non-reactive disc of its reach over its age
    // and the step ahead, as without a watchdog.
    node.plan(4, 0).expect("plan");
    let (_, b) = node.bodies().next().expect("one body");
    assert_eq!(b.cooperation, Cooperation::None);
    assert!((b.radius - (0.25 + 2.0 * 0.5)).abs() < 1e-9, "{b:?}");
    // The fleet says it is gone: its base follows the command until the watchdog fires at
    // 0.5 s, then stops (a single integrator at once): exactly where that takes it, at its radius.
    node.mark_gone(4, None);
    for (tick, x, vx) in [
        (4, 3.6, -1.0),
        (5, 3.5, 0.0),
        (10, 3.5, 0.0),
        (500, 3.5, 0.0),
    ] {
        node.plan(tick, 0).expect("plan");
        let (_, b) = node.bodies().next().expect("one body");
        assert_eq!(b.cooperation, Cooperation::None, "tick {tick}");
        assert!(
            b.position.distance(DVec2::new(x, -2.25)) < 1e-9,
            "tick {tick}: {b:?}"
        );
        assert_eq!(b.velocity, DVec2::new(vx, 0.0), "tick {tick}");
        assert!((b.radius - 0.25).abs() < 1e-12, "tick {tick}: {b:?}");
    }
}

#[test]
fn a_neighbour_known_exactly_cooperates_covering_where_its_base_may_take_it_before_its_watchdog() {
    // (watchdog, where the body is given, how much it grows beyond its radius).
    for (watchdog_s, x, spread) in [(0.1, 3.9, 0.0), (0.5, 3.7, 0.2)] {
        let (mut node, msg) = pair_with_watchdog(watchdog_s);
        // Its state of step 0 with the motion of that step (1 m/s towards -x): known exactly at
        // 0.1 s, at x = 3.9 (the age comes out a few 1e-17 s in floating point). It may have
        // died since, its base then keeping that command until the watchdog fires: for 0.4 s
        // after its step with 0.5 s, to x = 3.5. It cooperates, given at the middle of that
        // segment with half its length more radius (and a little more for the turn of the
        // direction to it); with 0.1 s the base stops after the step: exactly as it is.
        let mut m = msg(0, DVec2::new(4.0, -2.25));
        m.motion = Some(vrvo_fleet::StepMotion::Linear {
            start: m.position,
            velocity: m.velocity,
            duration: 0.1,
        });
        send(&mut node, 1, &m);
        node.plan(1, 0).expect("plan");
        let (_, b) = node.bodies().next().expect("one body");
        assert_eq!(b.cooperation, Cooperation::Cell);
        assert!(b.position.distance(DVec2::new(x, -2.25)) < 1e-12, "{b:?}");
        let turn = b.radius - 0.25 - spread;
        assert!((0.0..0.05).contains(&turn), "{watchdog_s} s: {b:?}");
        if spread == 0.0 {
            assert_eq!(b.radius, 0.25);
        }
    }
}

#[test]
fn a_dead_neighbour_at_rest_after_its_watchdog_is_a_static_disc() {
    let (mut node, msg) = pair_with_watchdog(0.5);
    send(&mut node, 0, &msg(0, DVec2::new(4.0, -2.25)));
    node.mark_gone(4, None);
    // Moving until the watchdog fires at 0.5 s, it keeps its base's acceleration bound; at rest
    // from then on, the least the planner accepts (it cannot start again).
    node.plan(4, 0).expect("plan");
    assert_eq!(node.bodies().next().expect("one body").1.max_accel, 1.0);
    node.plan(5, 0).expect("plan");
    let (_, b) = node.bodies().next().expect("one body");
    assert_eq!(b.velocity, DVec2::ZERO);
    assert_eq!(b.max_accel, vrvo_planner::MIN_POSITIVE);
}

/// Circle-10 with agent 3 killed at step 20, every agent's base with a watchdog of `watchdog_s`,
/// over a perfect bus and over links losing a fifth with a tick of delay (fault seeds `seeds`):
/// the number of the nine others that arrive within 200 s of each run.
fn killed_circle(
    watchdog_s: f64,
    dynamics: DynamicsKind,
    seeds: std::ops::Range<u64>,
) -> Vec<usize> {
    let mut s = scenario("circle-10.toml", dynamics);
    set_watchdog(&mut s, watchdog_s);
    let faults = std::iter::once(Faults::none()).chain(seeds.map(lossy));
    faults
        .map(|f| {
            let t = run(&s, f, 2000, Some((3, 20)));
            assert_eq!(
                t.at_fault_collisions, 0,
                "{watchdog_s} s {dynamics:?} {f:?}: {t:?}"
            );
            (0..10)
                .filter(|&i| i != 3 && t.arrived_at[i].is_some())
                .count()
        })
        .collect()
}

#[test]
fn the_others_arrive_past_a_killed_agent_whose_watchdog_stops_it_after_a_step() {
    // A base that brakes at the first step without a command keeps its robot in the cell of its
    // last plan (its step and the braking after it): the others need no wariness.
    for dynamics in [DynamicsKind::Single, DynamicsKind::Double] {
        assert_eq!(
            killed_circle(0.1, dynamics, 0..6),
            vec![9; 7],
            "{dynamics:?}"
        );
    }
}

#[test]
fn the_others_arrive_past_a_killed_agent_whose_watchdog_fires_after_five_steps() {
    // The base keeps the last command for 0.4 s beyond its step, so every neighbour with that
    // watchdog is planned with that much more uncertainty (a single integrator's along the
    // segment of its command): none at fault (asserted in `killed_circle`), and all arrive.
    for dynamics in [DynamicsKind::Single, DynamicsKind::Double] {
        assert_eq!(
            killed_circle(0.5, dynamics, 0..6),
            vec![9; 7],
            "{dynamics:?}"
        );
    }
}

#[test]
fn a_robot_whose_states_are_lost_is_not_taken_for_dead() {
    // Fault seeds 18 and 28 lose three states in a row of some agents: taken for dead once
    // stale, stopped where their watchdog would leave them, they were run into (two and one
    // at-fault pair-steps). Silence is no proof of death: only the fleet's `Gone` is.
    let mut s = scenario("circle-10.toml", DynamicsKind::Single);
    set_watchdog(&mut s, 0.1);
    for seed in [18, 28] {
        let t = run(&s, lossy(seed), 2000, None);
        assert_eq!(t.at_fault_collisions, 0, "seed {seed}: {t:?}");
        assert_eq!(arrived(&t), 10, "seed {seed}: {t:?}");
    }
}

#[test]
fn without_a_watchdog_a_killed_agent_still_freezes_its_neighbours() {
    // Today's rule without a declared watchdog: the silent disc grows for ever, so at least one
    // neighbour cannot get home (the cost that the watchdog removes).
    let s = scenario("circle-10.toml", DynamicsKind::Single);
    let t = run(&s, Faults::none(), 600, Some((3, 20)));
    assert_eq!(t.at_fault_collisions, 0, "{t:?}");
    let others = (0..10).filter(|&i| i != 3 && t.arrived_at[i].is_some());
    assert!(others.count() < 9, "{t:?}");
}

#[test]
fn the_fleet_gives_way_to_a_scripted_moving_obstacle() {
    for dynamics in [DynamicsKind::Single, DynamicsKind::Double] {
        for faults in [Faults::none(), lossy(9)] {
            let s = scenario("crowd/moving-obstacle.toml", dynamics);
            let t = run(&s, faults, 3000, None);
            // The world's rule: the obstacle avoids nothing, so it may run into agents (the world
            // itself has 13 such agent-steps for single integrators, 19 for double ones), but no
            // agent moves into it.
            assert_eq!(t.at_fault_collisions, 0, "{dynamics:?} {faults:?}: {t:?}");
            if faults == Faults::none() {
                assert_eq!(arrived(&t), 9, "{dynamics:?}: {t:?}");
            }
            // With a fifth lost and a tick of delay, two single integrators of seed 9 flee ahead
            // of the obstacle and never arrive (a liveness cost, not a safety one).
        }
    }
}

#[test]
fn the_monitor_finds_an_agent_driven_into_a_moving_obstacle_at_fault() {
    let text = r#"
name = "into-the-obstacle"
dt = 0.1
duration = 10.0
[[agents]]
position = [0.0, 0.0]
goal = [10.0, 0.0]
radius = 0.25
max_speed = 2.0
max_accel = 1.0
[[moving_obstacles]]
position = [3.0, 0.0]
radius = 0.5
max_speed = 1.0
max_accel = 1.0
velocity = [-1.0, 0.0]
"#;
    let s = Scenario::from_toml_str(text, "into.toml").expect("scenario");
    let (node, _) = scenario_node(&s, roster(&s), 0, 0.3, Faults::none()).expect("node");
    let mut monitor = FleetMonitor::new(
        roster(&s),
        scenario_goals(&s),
        s.goal_tolerance,
        scenario_obstacles(&s).expect("obstacles"),
        Plausibility::default(),
    )
    .with_moving_obstacles(scenario_moving_obstacles(&s).expect("moving obstacles"));
    // The agent drives straight at 1 m/s into the obstacle coming the other way at 1 m/s: they
    // touch when 0.75 m apart, 2.25 m closer than at the start, after 1.125 s.
    let mut first = None;
    for step in 0..20u64 {
        let position = DVec2::new(0.1 * step as f64, 0.0);
        let velocity = DVec2::new(1.0, 0.0);
        let mut m = node.message(step, 0, None);
        m.position = position;
        m.velocity = velocity;
        m.motion = Some(vrvo_fleet::StepMotion::Linear {
            start: position,
            velocity,
            duration: 0.1,
        });
        monitor.receive(&state_key(FLEET, 0), &m.encode(), step);
        assert!(monitor.ready(), "step {step}: {:?}", monitor.refusals());
        let c = monitor.check_next();
        if first.is_none() {
            first = c.collisions.first().copied();
        }
    }
    let c = first.expect("a collision");
    assert_eq!(c.other, vrvo_sim::Other::MovingObstacle(0));
    assert!(c.at_fault, "{c:?}");
    // First in contact at 1.125 s, in step 11 (from 1.1 s to 1.2 s); the time reported is that of
    // the least clearance, at the step's end.
    assert_eq!(c.step, 11, "{c:?}");
    let t = monitor.totals();
    assert!(
        t.moving_obstacle_collisions > 0 && t.at_fault_collisions > 0,
        "{t:?}"
    );
    assert_eq!(t.collisions, 0, "no agent pair: {t:?}");
}

#[test]
fn differential_drives_of_the_circle_of_ten_all_arrive_over_a_perfect_bus_with_none_at_fault() {
    let s = scenario("circle-10.toml", DynamicsKind::DifferentialDrive);
    let t = run(&s, Faults::none(), 2000, None);
    assert_eq!(arrived(&t), 10, "{t:?}");
    assert_eq!(t.collisions, 0, "{t:?}");
    assert_eq!(t.at_fault_collisions, 0, "{t:?}");
    assert_eq!(t.missing_states, 0);
}

#[test]
fn differential_drives_are_never_at_fault_with_a_fifth_lost_and_a_tick_of_delay() {
    let s = scenario("circle-10.toml", DynamicsKind::DifferentialDrive);
    let t = run(&s, lossy(13), 2000, None);
    assert_eq!(t.at_fault_collisions, 0, "{t:?}");
}

/// The monitor records each differential drive's heading along its arcs: from its start (facing
/// its goal, as the world starts it) through every step, each step starting where the last
/// turned it.
#[test]
fn the_monitor_records_each_differential_drives_heading_step_by_step() {
    let s = scenario("circle-4.toml", DynamicsKind::DifferentialDrive);
    let bus = MemoryBus::new();
    let mut agents: Vec<(Node, MemoryEndpoint, SimulatedBody)> = (0..s.agents.len() as u32)
        .map(|id| {
            let (node, body) =
                scenario_node(&s, roster(&s), id, 3.0 * s.dt, Faults::none()).expect("node");
            (
                node,
                bus.endpoint(FLEET, Faults::none()).expect("faults"),
                body,
            )
        })
        .collect();
    let mut watch = bus.endpoint(FLEET, Faults::none()).expect("no faults");
    let mut monitor = FleetMonitor::new(
        roster(&s),
        scenario_goals(&s),
        s.goal_tolerance,
        scenario_obstacles(&s).expect("obstacles"),
        Plausibility::default(),
    );
    let (mut heard, mut steps) = (Vec::new(), Vec::new());
    for tick in 0..40 {
        for (node, link, body) in &mut agents {
            node.step(tick, 0, link, body).expect("tick");
        }
        watch.receive(&mut heard).expect("receive");
        for m in heard.drain(..) {
            monitor.receive(&m.key, &m.payload, tick);
        }
        while monitor.ready() {
            steps.push(monitor.check_next());
        }
        bus.advance();
    }
    assert!(steps.len() > 30, "{} steps checked", steps.len());
    for (a, spec) in steps[0].agents.iter().zip(&s.agents) {
        let d = spec.goal - spec.position;
        let facing = d.y.atan2(d.x);
        assert!(
            vrvo_dynamics::wrap_angle(a.heading - facing).abs() < 1e-9,
            "{a:?}"
        );
    }
    for w in steps.windows(2) {
        for (a, b) in w[0].agents.iter().zip(&w[1].agents) {
            assert!(vrvo_dynamics::wrap_angle(b.heading - a.end_heading).abs() < 1e-9);
        }
    }
    // They turn to avoid each other at the centre: the headings are the arcs', not the starts'.
    let turned = steps
        .iter()
        .flat_map(|c| &c.agents)
        .zip(steps[0].agents.iter().cycle());
    let most = turned
        .map(|(a, first)| vrvo_dynamics::wrap_angle(a.end_heading - first.heading).abs())
        .fold(0.0, f64::max);
    assert!(most > 0.1, "no agent turned by more than {most} rad");
}

#[test]
fn a_fleet_refuses_acceleration_limited_drives_naming_the_agent() {
    let mut s = scenario("circle-4.toml", DynamicsKind::DifferentialDrive);
    assert!(vrvo_fleet::check_fleet_scenario(&s).is_ok());
    s.agents[2].max_angular_accel = Some(3.0);
    let e = vrvo_fleet::check_fleet_scenario(&s)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("agent 2 is an acceleration-limited differential drive"),
        "{e}"
    );
}
