#![allow(clippy::unwrap_used, clippy::too_many_lines)]

use super::*;
use vrvo_dynamics::StepMotion;

fn params() -> AgentParams {
    AgentParams {
        neighbor_dist: 5.0,
        max_neighbors: 10,
        time_horizon: 2.0,
        time_horizon_obst: 2.0,
        radius: 0.25,
        max_speed: 2.0,
        velocity: DVec2::ZERO,
    }
}

/// `n` agents on a circle of radius 3 m, each heading for its antipode at 1 m/s, the agents
/// with odd numbers planned by `odd` and the others by `even`.
fn circle(n: usize, even: Engine, odd: Engine) -> (Simulator, Vec<DVec2>) {
    let mut sim = Simulator::with_defaults(0.1, params()).unwrap();
    let mut goals = Vec::new();
    for i in 0..n {
        let angle = i as f64 * std::f64::consts::TAU / n as f64;
        let p = 3.0 * DVec2::from_angle(angle);
        let a = sim.add_agent(p).unwrap();
        sim.set_agent_planner(a, if i % 2 == 1 { odd } else { even })
            .unwrap();
        goals.push(-p);
    }
    (sim, goals)
}

/// Steps the circle `steps` times towards the goals; returns the least gap between two discs (m).
fn run(sim: &mut Simulator, goals: &[DVec2], steps: usize) -> f64 {
    let mut least = f64::INFINITY;
    for _ in 0..steps {
        for (i, g) in goals.iter().enumerate() {
            let to_goal = *g - sim.agent_position(i).unwrap();
            let pref = if to_goal.length() > 1.0 {
                to_goal.normalize()
            } else {
                to_goal
            };
            sim.set_agent_pref_velocity(i, pref).unwrap();
        }
        sim.do_step().unwrap();
        for i in 0..goals.len() {
            for j in i + 1..goals.len() {
                let d = sim
                    .agent_position(i)
                    .unwrap()
                    .distance(sim.agent_position(j).unwrap());
                least = least.min(d - 0.5);
            }
        }
    }
    least
}

#[test]
fn every_engine_crosses_the_circle_without_overlap() {
    let mixes = [
        (Engine::Orca, Engine::Orca),
        (Engine::Vrvo, Engine::Vrvo),
        (Engine::Bvc, Engine::Bvc),
    ];
    for (even, odd) in mixes {
        let (mut sim, goals) = circle(12, even, odd);
        let least = run(&mut sim, &goals, 150);
        // ORCA keeps its discs apart up to its linear program's slack (RVO2 allows the same).
        assert!(least > -1e-6, "{even:?}/{odd:?}: least gap {least} m");
        let moved = goals
            .iter()
            .enumerate()
            .map(|(i, g)| (-*g).distance(sim.agent_position(i).unwrap()))
            .fold(f64::INFINITY, f64::min);
        assert!(
            moved > 1.0,
            "{even:?}/{odd:?}: an agent moved only {moved} m"
        );
    }
}

#[test]
fn a_mix_of_orca_and_vrvo_agents_crosses_the_circle() {
    // No guarantee of clearance in a mix (module docs): this pins that it plans and moves.
    let (mut sim, goals) = circle(12, Engine::Orca, Engine::Vrvo);
    run(&mut sim, &goals, 150);
    for (i, g) in goals.iter().enumerate() {
        let travelled = (-*g).distance(sim.agent_position(i).unwrap());
        assert!(travelled > 1.0, "agent {i} moved only {travelled} m");
    }
}

#[test]
fn cell_agents_go_no_faster_than_their_preferred_velocity() {
    let mut sim = Simulator::with_defaults(0.1, params()).unwrap();
    sim.set_default_planner(Engine::Vrvo);
    let a = sim.add_agent(DVec2::ZERO).unwrap();
    sim.set_agent_pref_velocity(a, DVec2::new(0.5, 0.0))
        .unwrap();
    for _ in 0..10 {
        sim.do_step().unwrap();
        assert!(sim.agent_velocity(a).unwrap().length() <= 0.5 + 1e-12);
    }
    assert!(sim.agent_position(a).unwrap().x > 0.2);
}

#[test]
fn any_thread_count_gives_the_same_trajectories() {
    for engine in Engine::ALL {
        let (mut one, goals) = circle(16, engine, engine);
        let (mut two, _) = circle(16, engine, engine);
        two.set_threads(2).unwrap();
        run(&mut one, &goals, 30);
        run(&mut two, &goals, 30);
        for i in 0..goals.len() {
            assert_eq!(
                one.agent_position(i).unwrap(),
                two.agent_position(i).unwrap()
            );
        }
    }
}

#[test]
fn numbers_that_name_nothing_are_refused_with_a_message() {
    let mut sim = Simulator::with_defaults(0.1, params()).unwrap();
    let e = sim.agent_position(0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "agent 0 does not exist: the simulator has 0 agents"
    );
    sim.add_agent(DVec2::ZERO).unwrap();
    let e = sim.agent_agent_neighbor(0, 2).unwrap_err();
    assert_eq!(e.to_string(), "agent 0 had 0 agent neighbours, not 3");
    let e = sim.agent_orca_line(0, 0).unwrap_err();
    assert_eq!(e.to_string(), "agent 0 had 0 ORCA lines, not 1");
    let e = sim.obstacle_vertex(4).unwrap_err();
    assert_eq!(
        e.to_string(),
        "obstacle vertex 4 does not exist: the simulator has 0 vertices"
    );
    assert!(matches!(
        sim.set_agent_planner(7, Engine::Vrvo),
        Err(Rvo2Error::NoAgent { agent: 7, count: 1 })
    ));
}

#[test]
fn a_simulator_made_without_parameters_refuses_what_it_lacks() {
    let mut sim = Simulator::new();
    assert_eq!(sim.add_agent(DVec2::ZERO), Err(Rvo2Error::NoDefaults));
    sim.add_agent_with(DVec2::ZERO, params()).unwrap();
    let e = sim.do_step().unwrap_err();
    assert_eq!(e.to_string(), "timeStep must be finite and positive, got 0");
    assert_eq!(sim.global_time(), 0.0);
}

#[test]
fn bad_parameters_are_refused_and_change_nothing() {
    let mut sim = Simulator::with_defaults(0.1, params()).unwrap();
    let a = sim.add_agent(DVec2::ZERO).unwrap();
    let e = sim.update_agent_params(a, |p| p.radius = -1.0).unwrap_err();
    assert_eq!(e.to_string(), "radius must be finite and positive, got -1");
    assert_eq!(sim.agent_params(a).unwrap(), params());
    let e = sim
        .set_agent_pref_velocity(a, DVec2::new(f64::NAN, 0.0))
        .unwrap_err();
    assert_eq!(e.to_string(), "prefVelocity is not finite");
    let e = sim
        .query_visibility(DVec2::ZERO, DVec2::X, -1.0)
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "radius must be finite and not negative, got -1"
    );
    assert!(sim.add_obstacle(&[DVec2::ZERO]).is_err());
}

#[test]
fn a_concave_obstacle_is_for_orca_only() {
    let mut sim = Simulator::with_defaults(0.1, params()).unwrap();
    let a = sim.add_agent(DVec2::new(-3.0, 0.0)).unwrap();
    let l_shape = [
        DVec2::new(0.0, 0.0),
        DVec2::new(2.0, 0.0),
        DVec2::new(2.0, 1.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(1.0, 2.0),
        DVec2::new(0.0, 2.0),
    ];
    sim.add_obstacle(&l_shape).unwrap();
    sim.process_obstacles().unwrap();
    let e = sim.set_agent_planner(a, Engine::Vrvo).unwrap_err();
    assert!(matches!(e, Rvo2Error::CellObstacle(_)), "{e}");
    assert_eq!(sim.agent_planner(a).unwrap(), Engine::Orca);
    sim.set_agent_pref_velocity(a, DVec2::X).unwrap();
    sim.do_step().unwrap();
    assert!(sim.agent_num_obstacle_neighbors(a).unwrap() > 0);
    sim.set_default_planner(Engine::Bvc);
    assert!(matches!(
        sim.process_obstacles(),
        Err(Rvo2Error::CellObstacle(_))
    ));
}

#[test]
fn visibility_is_blocked_by_processed_obstacles_only() {
    let mut sim = Simulator::with_defaults(0.1, params()).unwrap();
    let square = [
        DVec2::new(-1.0, -1.0),
        DVec2::new(1.0, -1.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(-1.0, 1.0),
    ];
    let first = sim.add_obstacle(&square).unwrap();
    let (a, b) = (DVec2::new(-5.0, 0.0), DVec2::new(5.0, 0.0));
    assert!(sim.query_visibility(a, b, 0.0).unwrap());
    sim.process_obstacles().unwrap();
    assert!(!sim.query_visibility(a, b, 0.0).unwrap());
    let above = (DVec2::new(-5.0, 1.5), DVec2::new(5.0, 1.5));
    assert!(sim.query_visibility(above.0, above.1, 0.4).unwrap());
    assert!(!sim.query_visibility(above.0, above.1, 0.6).unwrap());
    assert_eq!(sim.num_obstacle_vertices(), 4);
    assert_eq!(sim.next_obstacle_vertex_no(first).unwrap(), first + 1);
    assert_eq!(sim.prev_obstacle_vertex_no(first).unwrap(), first + 3);
}

/// Two agents head-on on the x axis, 4 m apart, at 1 m/s towards each other, both planned by
/// `engine`; agent 1 is a little off the axis so that the way round is decided.
fn head_on(engine: Engine) -> Simulator {
    let mut sim = Simulator::with_defaults(0.1, params()).unwrap();
    sim.set_default_planner(engine);
    let a = sim.add_agent(DVec2::new(0.0, 0.0)).unwrap();
    let b = sim.add_agent(DVec2::new(4.0, 0.05)).unwrap();
    for (i, v) in [(a, DVec2::X), (b, -DVec2::X)] {
        sim.set_agent_velocity(i, v).unwrap();
        sim.set_agent_pref_velocity(i, v).unwrap();
    }
    sim
}

#[test]
fn a_non_cooperating_agent_moves_at_its_preferred_velocity_through_the_others() {
    for engine in Engine::ALL {
        let mut sim = head_on(engine);
        sim.set_agent_cooperating(1, false).unwrap();
        assert!(!sim.agent_cooperating(1).unwrap() && sim.agent_cooperating(0).unwrap());
        for step in 1..=40 {
            sim.do_step().unwrap();
            let expected = DVec2::new(4.0 - 0.1 * step as f64, 0.05);
            let p = sim.agent_position(1).unwrap();
            assert!(
                (p - expected).length() < 1e-12,
                "{engine:?} step {step}: {p}"
            );
            assert_eq!(sim.agent_num_agent_neighbors(1).unwrap(), 0);
        }
    }
}

/// One step of `sim`, checked by the world's continuous monitor (`crate::check_pair`) for agent
/// 0 against agent 1: the least clearance over the step (m) and whether agent 0 was at fault
/// (moving towards the other at the first contact of a collision).
fn checked_step(sim: &mut Simulator) -> (f64, bool) {
    let start: Vec<DVec2> = (0..2).map(|i| sim.agent_position(i).unwrap()).collect();
    let dt = sim.do_step().unwrap();
    let motion = |i: usize| vrvo_dynamics::StepMotion::Linear {
        start: start[i],
        velocity: sim.agent_velocity(i).unwrap(),
        duration: dt,
    };
    let check = crate::check_pair(&motion(0), 0.25, &motion(1), 0.25);
    (check.clearance, check.is_collision() && check.towards[0])
}

#[test]
fn no_engine_runs_into_a_non_cooperating_agent_head_on() {
    for engine in Engine::ALL {
        let mut sim = head_on(engine);
        sim.set_agent_cooperating(1, false).unwrap();
        let mut least = f64::INFINITY;
        for step in 0..60 {
            let (clearance, at_fault) = checked_step(&mut sim);
            assert!(
                !at_fault,
                "{engine:?} ran into it at step {step}: {clearance} m"
            );
            least = least.min(clearance);
        }
        assert!(
            sim.agent_position(0).unwrap().y.abs() > 0.1,
            "{engine:?} stepped aside"
        );
        // ORCA, taking the whole avoidance, keeps clear. V-RVO's passive safety promises less:
        // here it stops 0.42 m off the other's line and the other, avoiding no one, runs into it
        // at rest (an overlap of 8 cm, not at V-RVO's fault).
        if engine == Engine::Orca {
            assert!(
                least >= -crate::COLLISION_TOLERANCE,
                "ORCA overlapped by {}",
                -least
            );
        }
    }
}

#[test]
fn orca_takes_the_whole_avoidance_against_a_non_cooperating_neighbour() {
    let offset = |cooperating: bool, share: Option<f64>| {
        let mut sim = head_on(Engine::Orca);
        sim.set_agent_cooperating(1, cooperating).unwrap();
        if let Some(share) = share {
            sim.set_agent_avoidance_share(0, share).unwrap();
        }
        sim.do_step().unwrap();
        let line = sim.agent_orca_line(0, 0).unwrap();
        (line.point - DVec2::X, line.direction)
    };
    let (half, direction) = offset(true, None);
    let (whole, same_direction) = offset(false, None);
    assert!(
        half.length() > 1e-3,
        "the head-on line asks for a change: {half}"
    );
    assert!(
        (whole - 2.0 * half).length() < 1e-12,
        "{whole} vs 2 x {half}"
    );
    assert_eq!(direction, same_direction);
    // A share of 1 against a cooperating neighbour gives the same line; the share does not apply
    // against a non-cooperating one, where it is always 1.
    assert!((offset(true, Some(1.0)).0 - whole).length() < 1e-12);
    assert!((offset(false, Some(0.2)).0 - whole).length() < 1e-12);
    assert!((offset(true, Some(0.2)).0 - 0.4 * half).length() < 1e-12);
}

#[test]
fn an_avoidance_share_outside_zero_to_one_is_refused_and_changes_nothing() {
    let mut sim = head_on(Engine::Orca);
    assert_eq!(
        sim.agent_avoidance_share(0).unwrap(),
        vrvo_vo::RESPONSIBILITY
    );
    for bad in [0.0, -0.5, 1.5, f64::NAN, f64::INFINITY] {
        let e = sim.set_agent_avoidance_share(0, bad).unwrap_err();
        assert!(
            e.to_string().contains("avoidanceShare must be in (0, 1]"),
            "{e}"
        );
        assert_eq!(
            sim.agent_avoidance_share(0).unwrap(),
            vrvo_vo::RESPONSIBILITY
        );
    }
    sim.set_agent_avoidance_share(0, 1.0).unwrap();
    assert_eq!(sim.agent_avoidance_share(0).unwrap(), 1.0);
    assert!(matches!(
        sim.set_agent_avoidance_share(2, 0.5),
        Err(Rvo2Error::NoAgent { agent: 2, count: 2 })
    ));
    assert!(sim.set_agent_cooperating(2, false).is_err());
    assert!(sim.agent_cooperating(2).is_err());
}

#[test]
fn removing_an_agent_moves_the_later_ones_down_by_one() {
    let mut sim = Simulator::with_defaults(0.1, params()).unwrap();
    for i in 0..4 {
        sim.add_agent(DVec2::new(i as f64, 0.0)).unwrap();
    }
    sim.set_agent_cooperating(3, false).unwrap();
    sim.do_step().unwrap();
    assert!(sim.agent_num_agent_neighbors(0).unwrap() > 0);
    sim.remove_agent(1).unwrap();
    assert_eq!(sim.num_agents(), 3);
    let xs: Vec<f64> = (0..3).map(|i| sim.agent_position(i).unwrap().x).collect();
    assert_eq!(xs, [0.0, 2.0, 3.0]);
    // The agent that was 3 keeps its role under its new number.
    assert!(!sim.agent_cooperating(2).unwrap());
    // The last step's neighbour numbers would be stale: the lists are empty until the next step.
    for i in 0..3 {
        assert_eq!(sim.agent_num_agent_neighbors(i).unwrap(), 0);
    }
    sim.do_step().unwrap();
    assert_eq!(sim.agent_agent_neighbor(0, 0).unwrap(), 1);
}

#[test]
fn removing_a_number_that_names_no_agent_is_refused_and_changes_nothing() {
    let mut sim = Simulator::with_defaults(0.1, params()).unwrap();
    assert_eq!(
        sim.remove_agent(0).unwrap_err(),
        Rvo2Error::NoAgent { agent: 0, count: 0 }
    );
    sim.add_agent(DVec2::ZERO).unwrap();
    let e = sim.remove_agent(usize::MAX).unwrap_err();
    assert!(e.to_string().contains("does not exist"), "{e}");
    assert_eq!(sim.num_agents(), 1);
    sim.remove_agent(0).unwrap();
    assert_eq!(sim.num_agents(), 0);
    assert_eq!(sim.do_step().unwrap(), 0.1);
}

#[test]
fn a_bounded_acceleration_bounds_the_velocity_change_and_keeps_the_discs_apart_between_steps() {
    let accel = 1.0;
    for engine in [Engine::Vrvo, Engine::Bvc] {
        let (mut sim, goals) = circle(10, engine, engine);
        for i in 0..goals.len() {
            sim.set_agent_max_acceleration(i, Some(accel)).unwrap();
        }
        let mut least = f64::INFINITY;
        for _ in 0..400 {
            let before: Vec<DVec2> = (0..goals.len())
                .map(|i| sim.agent_velocity(i).unwrap())
                .collect();
            for (i, g) in goals.iter().enumerate() {
                let to_goal = *g - sim.agent_position(i).unwrap();
                sim.set_agent_pref_velocity(i, to_goal.clamp_length_max(1.0))
                    .unwrap();
            }
            sim.do_step().unwrap();
            for (i, v) in before.iter().enumerate() {
                let change = sim.agent_velocity(i).unwrap().distance(*v);
                assert!(
                    change <= accel * 0.1 + 1e-12,
                    "{engine:?}: agent {i}'s velocity changed by {change} m/s in a step"
                );
            }
            // Every agent moved as a double integrator (none by RVO2's straight step).
            let motions: Vec<StepMotion> = sim.agents.iter().filter_map(|a| a.new_motion).collect();
            assert_eq!(motions.len(), goals.len());
            assert!(motions.iter().all(|m| matches!(
                m,
                StepMotion::ConstantAcceleration { .. } | StepMotion::Braking { .. }
            )));
            for i in 0..motions.len() {
                for j in i + 1..motions.len() {
                    least = least.min(motions[i].closest_approach(&motions[j]).0 - 0.5);
                }
            }
        }
        assert!(
            least > -1e-9,
            "{engine:?}: least gap over the steps {least} m"
        );
        if engine == Engine::Vrvo {
            for (i, g) in goals.iter().enumerate() {
                let off = g.distance(sim.agent_position(i).unwrap());
                assert!(
                    off < 0.05,
                    "{engine:?}: agent {i} ended {off} m from its goal"
                );
            }
        }
    }
}

#[test]
fn orca_agents_do_not_use_an_acceleration_bound() {
    let (mut bounded, goals) = circle(6, Engine::Orca, Engine::Orca);
    let (mut free, _) = circle(6, Engine::Orca, Engine::Orca);
    for i in 0..goals.len() {
        bounded.set_agent_max_acceleration(i, Some(0.5)).unwrap();
    }
    run(&mut bounded, &goals, 40);
    run(&mut free, &goals, 40);
    for i in 0..goals.len() {
        assert_eq!(
            bounded.agent_position(i).unwrap(),
            free.agent_position(i).unwrap()
        );
    }
    assert_eq!(bounded.agent_max_acceleration(0).unwrap(), Some(0.5));
}

#[test]
fn an_acceleration_bound_that_is_not_finite_and_positive_is_refused_and_changes_nothing() {
    let (mut sim, _) = circle(2, Engine::Vrvo, Engine::Vrvo);
    sim.set_agent_max_acceleration(1, Some(2.0)).unwrap();
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = sim.set_agent_max_acceleration(1, Some(bad)).unwrap_err();
        assert!(e
            .to_string()
            .starts_with("maxAcceleration must be finite and positive"));
        assert_eq!(sim.agent_max_acceleration(1).unwrap(), Some(2.0));
    }
    assert!(matches!(
        sim.set_agent_max_acceleration(5, Some(1.0)),
        Err(Rvo2Error::NoAgent { agent: 5, count: 2 })
    ));
    sim.set_agent_max_acceleration(1, None).unwrap();
    assert_eq!(sim.agent_max_acceleration(1).unwrap(), None);
}
