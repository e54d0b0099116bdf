//! Building and changing a world: adding and removing agents between steps, mixing planners,
//! moving obstacles, invalid input.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::DVec2;
use vrvo_scenario::{AgentSpec, Motion, MovingObstacleSpec, PlannerKind};
use vrvo_sim::{AgentId, SimError, SimEvent, World, WorldConfig};

fn agent(x: f64, y: f64, gx: f64, gy: f64) -> AgentSpec {
    AgentSpec {
        position: DVec2::new(x, y),
        goal: DVec2::new(gx, gy),
        ..AgentSpec::default()
    }
}

#[test]
fn agents_join_and_leave_between_steps_with_stable_ids() {
    let mut w = World::new(WorldConfig::default()).unwrap();
    let a = w.add_agent(agent(-3.0, 0.0, 3.0, 0.0)).unwrap();
    let b = w.add_agent(agent(3.0, 0.0, -3.0, 0.0)).unwrap();
    for _ in 0..5 {
        w.step().unwrap();
    }
    w.remove_agent(a).unwrap();
    let c = w.add_agent(agent(0.0, 3.0, 0.0, -3.0)).unwrap();
    assert_eq!((a, b, c), (AgentId(0), AgentId(1), AgentId(2)));
    assert_eq!(w.agents().map(|v| v.id).collect::<Vec<_>>(), vec![b, c]);
    assert!(matches!(w.remove_agent(a), Err(SimError::UnknownAgent(0))));
    let m = w.run(400).unwrap();
    assert!(m.all_arrived && m.agents == 2 && m.collisions == 0, "{m:?}");
}

#[test]
fn overlapping_or_invalid_agents_are_refused() {
    let mut w = World::new(WorldConfig::default()).unwrap();
    w.add_agent(agent(0.0, 0.0, 1.0, 0.0)).unwrap();
    assert!(matches!(
        w.add_agent(agent(0.3, 0.0, 1.0, 0.0)),
        Err(SimError::Overlap { existing: 0, .. })
    ));
    // Touching is fine.
    w.add_agent(agent(0.5, 0.0, 1.0, 1.0)).unwrap();
    let mut bad = agent(5.0, 0.0, 1.0, 0.0);
    bad.radius = -1.0;
    assert!(matches!(
        w.add_agent(bad),
        Err(SimError::BadParameter { .. })
    ));
    let mut bad = agent(5.0, 0.0, 1.0, 0.0);
    bad.goal.x = f64::NAN;
    assert!(matches!(w.add_agent(bad), Err(SimError::NonFinite { .. })));
    // In bulk: nothing is added when one overlaps.
    let before = w.agents().len();
    let err = w.add_agents(vec![agent(5.0, 5.0, 0.0, 0.0), agent(5.2, 5.0, 0.0, 0.0)]);
    assert!(matches!(err, Err(SimError::Overlap { .. })), "{err:?}");
    assert_eq!(w.agents().len(), before);
    assert!(World::new(WorldConfig {
        dt: 0.0,
        ..WorldConfig::default()
    })
    .is_err());
    assert!(World::new(WorldConfig {
        threads: 0,
        ..WorldConfig::default()
    })
    .is_err());
}

#[test]
fn bulk_add_checks_every_pair_as_single_adds_do() {
    let specs: Vec<AgentSpec> = (0..400)
        .map(|k| agent((k % 20) as f64 * 0.6, (k / 20) as f64 * 0.6, 0.0, 0.0))
        .collect();
    let mut w = World::new(WorldConfig::default()).unwrap();
    assert_eq!(w.add_agents(specs.clone()).unwrap().len(), 400);
    let mut crowded = specs;
    crowded.push(agent(11.5, 11.5, 0.0, 0.0));
    let mut w = World::new(WorldConfig::default()).unwrap();
    assert!(matches!(
        w.add_agents(crowded),
        Err(SimError::Overlap {
            new: 400,
            existing: 399,
            ..
        })
    ));
}

#[test]
fn a_moving_obstacle_that_hits_a_standing_agent_is_not_the_agent_s_fault() {
    let mut w = World::new(WorldConfig::default()).unwrap();
    // The agent is at its goal and stays; the obstacle drives straight through it.
    w.add_agent(agent(0.0, 0.0, 0.0, 0.0)).unwrap();
    w.add_moving_obstacle(MovingObstacleSpec {
        position: DVec2::new(-4.0, 0.0),
        radius: 0.25,
        max_speed: 1.0,
        max_accel: 1.0,
        motion: Motion::Constant {
            velocity: DVec2::new(1.0, 0.0),
        },
    })
    .unwrap();
    // `run` would stop at once (the agent has arrived); step on.
    for _ in 0..80 {
        w.step().unwrap();
    }
    let m = w.metrics();
    assert!(m.moving_obstacle_collisions > 0, "{m:?}");
    assert_eq!(m.at_fault_collisions, 0);
    let events = w.take_events();
    assert!(events.iter().any(|e| matches!(
        e,
        SimEvent::Collision {
            at_fault: false,
            ..
        }
    )));
}

#[test]
fn mixed_planners_share_one_world() {
    let mut w = World::new(WorldConfig::default()).unwrap();
    for (k, planner) in [
        PlannerKind::Vrvo,
        PlannerKind::Orca,
        PlannerKind::Bvc,
        PlannerKind::None,
    ]
    .into_iter()
    .enumerate()
    {
        let a = std::f64::consts::TAU * k as f64 / 4.0 + 0.3;
        let p = 3.0 * DVec2::from_angle(a);
        let mut s = agent(p.x, p.y, -p.x, -p.y);
        s.planner = planner;
        w.add_agent(s).unwrap();
    }
    let m = w.run(600).unwrap();
    assert_eq!(m.planner, "mixed");
    assert_eq!(m.agents, 4);
    assert!(m.steps > 0);
}

#[test]
fn a_new_goal_sends_an_agent_there_and_restarts_its_arrival() {
    let mut w = World::new(WorldConfig::default()).unwrap();
    let a = w.add_agent(agent(0.0, 0.0, 2.0, 0.0)).unwrap();
    let m = w.run(100).unwrap();
    assert!(m.all_arrived);
    let first = m.makespan_s.unwrap();
    w.set_goal(a, DVec2::new(2.0, 3.0)).unwrap();
    assert!(!w.all_arrived());
    let m = w.run(200).unwrap();
    assert!(m.all_arrived);
    let view = w.agents().next().unwrap();
    assert!(view.position.distance(DVec2::new(2.0, 3.0)) <= 0.05);
    // The arrival time is that of the new goal, and the path goes on from the first.
    assert!(m.makespan_s.unwrap() > first + 1.0, "{m:?}");
    assert!(m.mean_path_length_m > 4.9, "{m:?}");
    assert!(matches!(
        w.set_goal(AgentId(7), DVec2::ZERO),
        Err(SimError::UnknownAgent(7))
    ));
    assert!(matches!(
        w.set_goal(a, DVec2::new(f64::NAN, 0.0)),
        Err(SimError::NonFinite { .. })
    ));
}

#[test]
fn monitor_off_moves_agents_alike_and_checks_nothing() {
    // Two non-reactive agents drive through each other, beside two ORCA agents that pass.
    let run = |monitor: bool| {
        let mut w = World::new(WorldConfig {
            monitor,
            ..WorldConfig::default()
        })
        .unwrap();
        for (x, gx, planner) in [
            (-2.0, 2.0, PlannerKind::None),
            (2.0, -2.0, PlannerKind::None),
            (-2.0, 2.0, PlannerKind::Orca),
            (2.0, -2.0, PlannerKind::Orca),
        ] {
            let y = if planner == PlannerKind::None {
                0.0
            } else {
                5.0
            };
            w.add_agent(AgentSpec {
                planner,
                ..agent(x, y, gx, y + 0.01)
            })
            .unwrap();
        }
        let mut states = Vec::new();
        for _ in 0..60 {
            w.step().unwrap();
            states.extend(w.agents().map(|a| (a.position, a.velocity)));
        }
        let collided = w
            .take_events()
            .iter()
            .any(|e| matches!(e, SimEvent::Collision { .. }));
        (states, w.metrics(), collided)
    };
    let (checked, on, events_on) = run(true);
    let (unchecked, off, events_off) = run(false);
    assert_eq!(checked, unchecked);
    assert!(on.collisions > 0 && events_on && on.min_clearance_m.is_some());
    assert_eq!((off.collisions, off.at_fault_collisions), (0, 0));
    assert_eq!((off.min_clearance_m, events_off), (None, false));
    assert_eq!(
        (on.arrived, on.mean_path_length_m),
        (off.arrived, off.mean_path_length_m)
    );
}

/// A V-RVO circle in which one agent stops cooperating at step 3 and drives straight through
/// the others to its goal: whichever agent it is, it runs into some that stand still, none of the
/// V-RVO agents is ever at fault (they plan around it as a moving obstacle from then on), and it
/// gets home.
#[test]
fn an_agent_declared_non_cooperating_mid_run_is_avoided_and_never_run_into() {
    let n = 10;
    for intruder in 0..n {
        let mut w = World::new(WorldConfig::default()).unwrap();
        let ids: Vec<AgentId> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                let p = DVec2::from_angle(a) * 4.0;
                w.add_agent(agent(p.x, p.y, -p.x, -p.y)).unwrap()
            })
            .collect();
        for _ in 0..3 {
            w.step().unwrap();
        }
        w.set_planner(ids[intruder], PlannerKind::None).unwrap();
        let m = w.run(1500).unwrap();
        assert_eq!(m.at_fault_collisions, 0, "intruder {intruder}: {m:?}");
        // It avoids no one: it runs into agents that stand still in its way, never the reverse.
        assert!(m.collisions > 0, "intruder {intruder} met no one: {m:?}");
        let home = w.agents().find(|v| v.id == ids[intruder]).unwrap();
        assert!(home.arrived, "intruder {intruder} did not arrive");
    }
    let mut w = World::new(WorldConfig::default()).unwrap();
    assert!(matches!(
        w.set_planner(AgentId(7), PlannerKind::Orca),
        Err(SimError::UnknownAgent(7))
    ));
}

/// Two ORCA agents head on, 0.1 m off the line: the largest sideways offset (m) of each over the
/// run, with agent 0's avoidance share `share` (agent 1 takes `1 - share`); and the metrics.
fn head_on_offsets(share: f64) -> ([f64; 2], vrvo_sim::Metrics) {
    let mut w = World::new(WorldConfig::default()).unwrap();
    let orca = |x: f64, y: f64, gx: f64| AgentSpec {
        planner: PlannerKind::Orca,
        ..agent(x, y, gx, y)
    };
    let a = w.add_agent(orca(-4.0, 0.05, 4.0)).unwrap();
    let b = w.add_agent(orca(4.0, -0.05, -4.0)).unwrap();
    w.set_avoidance_share(a, share).unwrap();
    w.set_avoidance_share(b, 1.0 - share).unwrap();
    let mut offsets = [0.0_f64; 2];
    for _ in 0..200 {
        w.step().unwrap();
        for v in w.agents() {
            let k = usize::from(v.id == b);
            let start = if k == 0 { 0.05 } else { -0.05 };
            offsets[k] = offsets[k].max((v.position.y - start).abs());
        }
    }
    (offsets, w.metrics())
}

#[test]
fn an_orca_agent_with_the_smaller_avoidance_share_gives_way_less() {
    let ([even_a, even_b], _) = head_on_offsets(0.5);
    assert!(
        (even_a - even_b).abs() < 1e-9,
        "equal shares: {even_a} and {even_b} m"
    );
    let ([a, b], m) = head_on_offsets(0.2);
    assert!(
        a < 0.5 * b,
        "a share of 0.2 against 0.8 moved aside {a} m against {b} m"
    );
    assert!(m.all_arrived && m.collisions == 0, "{m:?}");
}

#[test]
fn an_avoidance_share_outside_zero_to_one_is_refused_and_changes_nothing() {
    let mut w = World::new(WorldConfig::default()).unwrap();
    let a = w.add_agent(agent(0.0, 0.0, 1.0, 0.0)).unwrap();
    for bad in [0.0, -0.5, 1.5, f64::NAN] {
        let e = w.set_avoidance_share(a, bad).unwrap_err();
        assert!(
            e.to_string().contains("avoidance_share must be in (0, 1]"),
            "{e}"
        );
    }
    assert_eq!(w.agents().next().unwrap().spec.avoidance_share, 0.5);
    assert!(matches!(
        w.set_avoidance_share(AgentId(3), 0.5),
        Err(SimError::UnknownAgent(3))
    ));
}
