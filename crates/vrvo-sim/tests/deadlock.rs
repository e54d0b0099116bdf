#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Deadlock resolution (the paper's Algorithm 2, `vrvo-deadlock`) in the world: the formation
//! benchmark, the paper's Fig. 4 situation, and the decisions on what the paper leaves open.
//!
//! Most tests pin Algorithm 2 as the paper has it: V-RVO with the paper's readings (`p_rvo` of
//! least angle, cones over the whole horizon, double integrators on the braking-aware plan of
//! Eq. 7) and swaps as the only resolution ([`paper`], [`swaps`]). The last ones pin what the
//! defaults (the nearest free point, cones up to the goal or half the way to it, double
//! integrators tracking the single integrator's velocity, yielding and swaps for single
//! integrators, yielding for double integrators) do on the same scenes.

use std::collections::{BTreeMap, BTreeSet};

use glam::DVec2;
use vrvo_deadlock::{Cause, DeadlockParams, Mode, ModeChange, Resolution};
use vrvo_geometry::Aabb;
use vrvo_scenario::{
    AgentSpec, ConeHorizon, DiControl, DynamicsKind, PlannerKind, Scenario, TargetRule,
};
use vrvo_sim::{AgentId, Metrics, SimEvent, World, WorldConfig};

/// The paper's V-RVO: `p_rvo` of least angle (Eq. 4), cones over the whole horizon, the
/// braking-aware plan of Eq. 7 for double integrators.
fn paper(a: AgentSpec) -> AgentSpec {
    AgentSpec {
        target_rule: TargetRule::LeastAngle,
        cone_horizon: ConeHorizon::Fixed,
        di_control: DiControl::BrakingPlan,
        ..a
    }
}

/// Swaps (Algorithm 2) as the only resolution, for both dynamics.
fn swaps(eps_p: f64) -> DeadlockParams {
    DeadlockParams {
        eps_p,
        single_integrator_resolution: Resolution::Swap,
        double_integrator_resolution: Resolution::Swap,
        ..DeadlockParams::default()
    }
}

/// A paper scenario as the file has it (the defaults).
fn shipped(name: &str) -> Scenario {
    let path = format!(
        "{}/../../scenarios/paper/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    Scenario::load(&path).unwrap()
}

/// A paper scenario with the paper's V-RVO.
fn scenario(name: &str) -> Scenario {
    let mut s = shipped(name);
    s.agents = s.agents.into_iter().map(paper).collect();
    s
}

/// The world of `s` on `threads` threads, with swaps as the only resolution.
fn world(s: &Scenario, threads: usize) -> World {
    let mut w = World::from_scenario(s, threads).unwrap();
    if s.agents.iter().any(|a| a.deadlock) {
        w.set_deadlock_params(swaps(s.goal_tolerance)).unwrap();
    }
    w
}

/// Runs `world` for at most `max_steps` (until all arrive); returns the metrics, the mode changes
/// and the number of steps in which two swaps under way shared an agent.
fn run(world: &mut World, max_steps: u64) -> (Metrics, Vec<ModeChange>, usize) {
    let mut changes = Vec::new();
    let mut shared = 0;
    while world.step_count() < max_steps && !world.all_arrived() {
        world.step().unwrap();
        for e in world.take_events() {
            if let SimEvent::Mode {
                step,
                agent,
                from,
                to,
                partner,
                cause,
            } = e
            {
                changes.push(ModeChange {
                    step,
                    agent: agent.0,
                    from,
                    to,
                    partner: partner.map(|p| p.0),
                    cause,
                });
            }
        }
        if let Some(r) = world.deadlock() {
            let mut seen = BTreeSet::new();
            for s in r.swaps() {
                let members: Vec<u64> = [s.initiator, s.partner]
                    .into_iter()
                    .chain(s.held.iter().copied())
                    .collect();
                if members.iter().any(|m| !seen.insert(*m)) {
                    shared += 1;
                }
            }
        }
    }
    (world.metrics(), changes, shared)
}

fn run_scenario(s: &Scenario) -> (Metrics, Vec<ModeChange>, usize) {
    run(&mut world(s, 1), s.max_steps)
}

/// For each agent, each change starts from the mode the previous one ended in (from `Default`).
fn assert_consistent(changes: &[ModeChange]) {
    let mut mode: BTreeMap<u64, Mode> = BTreeMap::new();
    for c in changes {
        let before = mode.get(&c.agent).copied().unwrap_or(Mode::Default);
        assert_eq!(c.from, before, "{c:?}");
        mode.insert(c.agent, c.to);
    }
}

#[test]
fn formation_16_double_integrator_without_resolution_leaves_agents_short_of_their_goals() {
    let mut s = scenario("formation-16");
    s.set_dynamics(DynamicsKind::Double);
    s.set_deadlock(false);
    let mut w = world(&s, 1);
    let (m, changes, _) = run(&mut w, s.max_steps);
    assert!(m.arrived < 16, "{m:?}");
    assert_eq!(m.collisions, 0);
    assert!(changes.is_empty());
    assert_eq!(m.deadlocks_detected, 0);
    // The agents left short are at rest a few centimetres inside their cells (the reason for the
    // 0.05 m default cell-boundary tolerance of detection).
    let short: Vec<(f64, f64)> = w
        .agents()
        .filter(|a| !a.arrived)
        .map(|a| {
            (
                a.velocity.length(),
                a.report.cell.boundary_distance(a.position),
            )
        })
        .collect();
    assert!(short.iter().all(|&(v, _)| v <= 0.05));
    let (lo, hi) = short
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &(_, d)| {
            (lo.min(d), hi.max(d))
        });
    assert!(hi <= DeadlockParams::default().boundary_tolerance);
    println!(
        "formation-16 DI without resolution: {} of 16 arrived in {} steps; the others at rest {lo:.4} to {hi:.4} m from their cell boundaries",
        m.arrived, m.steps
    );
}

/// With the fast speed rule the reversed formation also leaves an agent short, but not at rest:
/// it swings back and forth in a fixed cycle, so the paper's speed test never fires.
#[test]
fn formation_16_reversed_with_the_fast_rule_leaves_an_agent_oscillating_not_at_rest() {
    let mut s = scenario("formation-16-reversed");
    for a in &mut s.agents {
        a.speed_rule = vrvo_scenario::SpeedRuleKind::Fast;
    }
    s.set_deadlock(false);
    let mut w = world(&s, 1);
    let mut trail: BTreeMap<u64, Vec<(DVec2, f64)>> = BTreeMap::new();
    while w.step_count() < s.max_steps {
        w.step().unwrap();
        if w.step_count() > s.max_steps - 40 {
            for a in w.agents() {
                trail
                    .entry(a.id.0)
                    .or_default()
                    .push((a.position, a.velocity.length()));
            }
        }
    }
    let short: Vec<u64> = w.agents().filter(|a| !a.arrived).map(|a| a.id.0).collect();
    assert!(!short.is_empty());
    for id in short {
        let t = &trail[&id];
        let slowest = t.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
        let fastest = t.iter().map(|x| x.1).fold(0.0, f64::max);
        let period = (1..20)
            .find(|&p| (p..t.len()).all(|k| t[k].0.distance(t[k - p].0) < 1e-9))
            .unwrap();
        let spread = t.iter().map(|x| x.0.distance(t[0].0)).fold(0.0, f64::max);
        assert!(slowest > DeadlockParams::default().eps_v);
        println!(
            "formation-16-reversed SI, fast rule, without resolution: agent {id} short of its goal, speed {slowest:.3} to {fastest:.3} m/s over the last 40 steps, period {period} steps, within {spread:.3} m"
        );
    }
}

#[test]
fn formation_16_double_integrator_with_resolution_all_arrive_without_collision() {
    let mut s = scenario("formation-16");
    s.set_dynamics(DynamicsKind::Double);
    let (m, changes, shared) = run_scenario(&s);
    assert!(m.all_arrived, "{m:?}");
    assert_eq!((m.collisions, m.at_fault_collisions), (0, 0), "{m:?}");
    assert_eq!(m.obstacle_collisions, 0);
    assert!(m.swaps_completed >= 1);
    assert_eq!(m.swaps_completed, m.swaps_started, "every swap finished");
    assert_eq!(shared, 0, "two swaps shared an agent");
    assert_consistent(&changes);
    println!(
        "formation-16 DI with resolution: all arrived in {} steps; {} deadlocks, {} swaps",
        m.steps, m.deadlocks_detected, m.swaps_completed
    );
}

/// Measured: on the paper's formation, single-integrator V-RVO brings every agent to the grid
/// without resolution (no deadlock to show there; see `formation-16-reversed`). With resolution on
/// the no-progress test may still fire on an agent that waits in the crowd; all arrive all the
/// same.
#[test]
fn formation_16_single_integrator_arrives_with_and_without_resolution() {
    let mut s = scenario("formation-16");
    s.set_deadlock(false);
    let (off, changes, _) = run_scenario(&s);
    assert!(off.all_arrived, "{off:?}");
    assert_eq!(off.collisions, 0);
    assert!(changes.is_empty());
    s.set_deadlock(true);
    let (on, changes, _) = run_scenario(&s);
    assert!(on.all_arrived, "{on:?}");
    assert_eq!((on.collisions, on.at_fault_collisions), (0, 0));
    assert_consistent(&changes);
    // A shorter progress window fires on agents that wait a second in the crowd.
    let mut w = world(&s, 1);
    w.set_deadlock_params(DeadlockParams {
        progress_steps: 10,
        ..swaps(s.goal_tolerance)
    })
    .unwrap();
    let (short, _, _) = run(&mut w, s.max_steps);
    assert!(short.all_arrived);
    assert_eq!(short.collisions, 0);
    println!(
        "formation-16 SI: all arrived in {} steps without resolution, in {} with it ({} deadlocks, {} swaps); with a progress window of 10 steps in {} ({} deadlocks, {} swaps)",
        off.steps,
        on.steps,
        on.deadlocks_detected,
        on.swaps_completed,
        short.steps,
        short.deadlocks_detected,
        short.swaps_completed
    );
}

/// Measured: with single integrators (and the paper's speed rule, as in the file) one agent
/// comes to rest short of its goal; double integrators all arrive, slowly, without resolution.
#[test]
fn formation_16_reversed_without_resolution_leaves_a_single_integrator_stopped_short() {
    for dynamics in [DynamicsKind::Single, DynamicsKind::Double] {
        let mut s = scenario("formation-16-reversed");
        s.set_dynamics(dynamics);
        s.set_deadlock(false);
        let mut w = world(&s, 1);
        let (m, _, _) = run(&mut w, s.max_steps);
        assert_eq!(m.collisions, 0);
        // A deadlock in the paper's sense: short of its goal, and at rest.
        let stuck: Vec<AgentId> = w
            .agents()
            .filter(|a| !a.arrived && a.velocity.length() <= 0.05)
            .map(|a| a.id)
            .collect();
        if dynamics == DynamicsKind::Single {
            assert!(m.arrived < 16, "{m:?}");
            assert!(!stuck.is_empty());
        } else {
            assert!(m.all_arrived, "{m:?}");
        }
        println!(
            "formation-16-reversed {dynamics:?} without resolution: {} of 16 arrived in {} steps, at rest short of their goals: {stuck:?}",
            m.arrived, m.steps
        );
    }
}

#[test]
fn formation_16_reversed_with_resolution_all_arrive_without_collision_single_and_double() {
    for dynamics in [DynamicsKind::Single, DynamicsKind::Double] {
        let mut s = scenario("formation-16-reversed");
        s.set_dynamics(dynamics);
        let (m, changes, shared) = run_scenario(&s);
        assert!(m.all_arrived, "{dynamics:?}: {m:?}");
        assert_eq!(
            (m.collisions, m.at_fault_collisions),
            (0, 0),
            "{dynamics:?}"
        );
        assert!(m.swaps_completed >= 1);
        assert_eq!(shared, 0);
        assert_consistent(&changes);
        println!(
            "formation-16-reversed {dynamics:?} with resolution: all arrived in {} steps; {} deadlocks, {} swaps",
            m.steps, m.deadlocks_detected, m.swaps_completed
        );
    }
}

/// The paper's Fig. 4: an agent whose neighbours have all arrived and block it. A corridor 2.4 m
/// wide (walls at y = ±1.2 m) is closed by four agents at their goals (x = 0, y = ±0.3, ±0.9 m:
/// gaps of 0.1 m, and 0.05 m to the walls); five more agents stand at their goals elsewhere; agent
/// 9 starts at (-3.5, 0.1) and must get to (1.5, 0) behind the row. Ten agents, as in the figure.
fn fig4(dynamics: DynamicsKind, deadlock: bool, row: PlannerKind) -> World {
    let mut w = fig4_with(dynamics, deadlock, row, paper);
    if deadlock {
        w.set_deadlock_params(swaps(0.05)).unwrap();
    }
    w
}

/// The paper's Fig. 4 with every agent's description passed through `readings`: four agents in
/// a row closing a corridor between walls, five standing beyond it and on either side, and agent
/// 9 whose goal is beyond the row.
fn fig4_with(
    dynamics: DynamicsKind,
    deadlock: bool,
    row: PlannerKind,
    readings: fn(AgentSpec) -> AgentSpec,
) -> World {
    let walls = Aabb::new(DVec2::new(-5.0, -1.2), DVec2::new(5.0, 1.2)).unwrap();
    let mut w = World::new(WorldConfig {
        bounds: Some(walls),
        ..WorldConfig::default()
    })
    .unwrap();
    let row_y = [-0.9, -0.3, 0.3, 0.9];
    let others = [
        (2.5, 0.6),
        (2.5, -0.6),
        (3.5, 0.0),
        (-2.0, 0.8),
        (-2.0, -0.8),
    ];
    let spec = |p: DVec2, goal: DVec2, planner: PlannerKind| {
        readings(AgentSpec {
            position: p,
            goal,
            dynamics,
            deadlock,
            planner,
            ..AgentSpec::default()
        })
    };
    for y in row_y {
        let p = DVec2::new(0.0, y);
        w.add_agent(spec(p, p, row)).unwrap();
    }
    for (x, y) in others {
        let p = DVec2::new(x, y);
        w.add_agent(spec(p, p, PlannerKind::Vrvo)).unwrap();
    }
    w.add_agent(spec(
        DVec2::new(-3.5, 0.1),
        DVec2::new(1.5, 0.0),
        PlannerKind::Vrvo,
    ))
    .unwrap();
    w
}

#[test]
fn fig4_blocked_agent_never_arrives_without_resolution() {
    let mut w = fig4(DynamicsKind::Single, false, PlannerKind::Vrvo);
    let (m, changes, _) = run(&mut w, 1500);
    assert_eq!(m.arrived, 9, "{m:?}");
    assert!(!w.agents().last().unwrap().arrived);
    assert!(changes.is_empty());
    assert_eq!(m.collisions, 0);
}

#[test]
fn fig4_blocked_agent_swaps_with_the_row_agent_nearest_its_goal_direction_and_all_arrive() {
    let mut w = fig4(DynamicsKind::Single, true, PlannerKind::Vrvo);
    let mut changes = Vec::new();
    let mut at_start: Option<(Vec<DVec2>, u64)> = None;
    while w.step_count() < 1500 && !w.all_arrived() {
        let before: Vec<DVec2> = w.agents().map(|a| a.position).collect();
        w.step().unwrap();
        for e in w.take_events() {
            if let SimEvent::Mode {
                agent,
                to,
                partner,
                cause,
                ..
            } = e
            {
                if cause == Cause::SwapStarted && agent.0 == 9 && at_start.is_none() {
                    at_start = Some((before.clone(), partner.unwrap().0));
                }
                changes.push((agent.0, to, partner.map(|p| p.0), cause));
            }
        }
    }
    let m = w.metrics();
    assert!(m.all_arrived, "{m:?}");
    assert_eq!((m.collisions, m.obstacle_collisions), (0, 0), "{m:?}");
    assert_eq!(changes[0], (9, Mode::Deadlock, None, Cause::Detected));
    // The partner: of the four row agents, the one whose direction from the blocked agent is
    // closest to its goal direction (Algorithm 2, line 3, read as in the notes).
    let (pos, partner) = at_start.unwrap();
    let goal_dir = DVec2::new(1.5, 0.0) - pos[9];
    let nearest = (0..4)
        .min_by(|&a, &b| {
            let angle = |j: usize| goal_dir.angle_to(pos[j] - pos[9]).abs();
            angle(a).total_cmp(&angle(b))
        })
        .unwrap() as u64;
    assert_eq!(partner, nearest);
    // The other row agents next to the gap are held; nobody else is swapped.
    let held: BTreeSet<u64> = changes
        .iter()
        .filter(|c| c.3 == Cause::Held)
        .map(|c| c.0)
        .collect();
    for j in [1, 2] {
        assert!(j == partner || held.contains(&j), "{held:?}");
    }
    assert!(changes
        .iter()
        .filter(|c| c.3 == Cause::SwapStarted)
        .all(|c| [9, partner].contains(&c.0)));
    assert_eq!(m.swaps_completed, 1);
    assert!((0..10).all(|id| w.deadlock().unwrap().mode(id) == Mode::Default));
    println!(
        "Fig. 4 SI: all 10 arrived in {} steps, partner {partner}, held {held:?}",
        m.steps
    );
}

/// Measured: with double integrators the blocked agent is detected once and swaps with the row
/// agent nearest its goal direction, and arrives. The partner is left 0.5 m before its slot in
/// the row: the RVO cones of the agents standing beyond the row (ids 4, 5, 6 and 9, 2 to 4 m
/// away, tested at full speed) block every direction towards the row, so it swings up and down
/// along its cell's boundary at up to about 0.09 m/s, faster than `eps_v`, and is never detected
/// (with only the two row agents beside the slot as neighbours its goal direction is free).
#[test]
fn fig4_double_integrator_swap_lets_the_blocked_agent_through_but_leaves_its_partner_short() {
    let mut w = fig4(DynamicsKind::Double, true, PlannerKind::Vrvo);
    let (m, changes, _) = run(&mut w, 1500);
    assert_eq!(m.collisions, 0);
    assert_eq!((m.deadlocks_detected, m.swaps_completed), (1, 1));
    assert_eq!(changes[0].agent, 9);
    assert_eq!(changes[0].cause, Cause::Detected);
    let partner = changes
        .iter()
        .find(|c| c.agent == 9 && c.cause == Cause::SwapStarted)
        .and_then(|c| c.partner)
        .unwrap();
    let agents: Vec<_> = w.agents().collect();
    assert!(agents[9].arrived);
    let short: Vec<u64> = agents
        .iter()
        .filter(|a| !a.arrived)
        .map(|a| a.id.0)
        .collect();
    assert_eq!(short, vec![partner]);
    let left = &agents[partner as usize];
    let gap = left.position.distance(left.spec.goal);
    assert!(left.velocity.length() > 0.0);
    println!(
        "Fig. 4 DI: the blocked agent arrives after 1 swap with agent {partner}, which ends {gap:.3} m from its goal at {:.3} m/s",
        left.velocity.length()
    );
    assert_consistent(&changes);
}

#[test]
fn non_reactive_and_orca_neighbours_are_never_swapped_or_held() {
    for row in [PlannerKind::None, PlannerKind::Orca] {
        let mut w = fig4(DynamicsKind::Single, true, row);
        let (m, changes, _) = run(&mut w, 600);
        for c in &changes {
            assert!(c.agent >= 4, "{row:?}: row agent {c:?}");
            assert!(c.partner.is_none_or(|p| p >= 4), "{row:?}: {c:?}");
        }
        println!(
            "row of {row:?} agents: {} arrived, {} deadlocks detected, {} swaps, {} collisions",
            m.arrived, m.deadlocks_detected, m.swaps_completed, m.collisions
        );
    }
}

/// Two agents blocked by the same row: each swap holds the row agents next to its partner, so the
/// two claims overlap; the second waits until the first has finished.
#[test]
fn two_swaps_never_share_an_agent_and_lower_ids_go_first() {
    let walls = Aabb::new(DVec2::new(-5.0, -1.2), DVec2::new(5.0, 1.2)).unwrap();
    let mut w = World::new(WorldConfig {
        bounds: Some(walls),
        ..WorldConfig::default()
    })
    .unwrap();
    let spec = |p: DVec2, goal: DVec2| {
        paper(AgentSpec {
            position: p,
            goal,
            deadlock: true,
            ..AgentSpec::default()
        })
    };
    for y in [-0.9, -0.3, 0.3, 0.9] {
        w.add_agent(spec(DVec2::new(0.0, y), DVec2::new(0.0, y)))
            .unwrap();
    }
    w.add_agent(spec(DVec2::new(-3.0, 0.6), DVec2::new(1.5, 0.6)))
        .unwrap();
    w.add_agent(spec(DVec2::new(-3.0, -0.6), DVec2::new(1.5, -0.6)))
        .unwrap();
    w.set_deadlock_params(swaps(0.05)).unwrap();
    let (m, changes, shared) = run(&mut w, 1500);
    assert_eq!(shared, 0, "two swaps under way shared an agent");
    assert_eq!(m.collisions, 0);
    assert_consistent(&changes);
    // When both are in Deadlock mode at the same step and want overlapping agents, the lower id
    // starts and the other waits.
    let started: Vec<(u64, u64)> = changes
        .iter()
        .filter(|c| c.cause == Cause::SwapStarted && c.from == Mode::Deadlock && c.agent >= 4)
        .map(|c| (c.step, c.agent))
        .collect();
    for pair in started.windows(2) {
        if pair[0].0 == pair[1].0 {
            assert!(pair[0].1 < pair[1].1, "{started:?}");
        }
    }
    assert!(m.swaps_completed >= 1, "{m:?}");
    println!(
        "two blocked agents: {} arrived of 6, {} swaps in order {started:?}",
        m.arrived, m.swaps_completed
    );
}

#[test]
fn swap_that_runs_out_of_time_is_stopped_and_reported() {
    let mut w = fig4(DynamicsKind::Single, true, PlannerKind::Vrvo);
    w.set_deadlock_params(DeadlockParams {
        timeout_factor: 0.3,
        timeout_margin: 0.0,
        ..swaps(0.05)
    })
    .unwrap();
    let (m, changes, _) = run(&mut w, 1500);
    assert_eq!(m.collisions, 0, "{m:?}");
    assert_eq!(m.swaps_completed, 0);
    assert!(m.swaps_started >= 1);
    let timed_out: Vec<&ModeChange> = changes
        .iter()
        .filter(|c| c.cause == Cause::TimedOut)
        .collect();
    assert!(!timed_out.is_empty());
    assert!(timed_out.iter().all(|c| c.to == Mode::Default));
    // The swap stops where it is; its agents and held neighbours return to `Default` in the step
    // of the time-out, and the episode counts as unresolved.
    let first = timed_out[0].step;
    let released: BTreeSet<u64> = timed_out
        .iter()
        .filter(|c| c.step == first)
        .map(|c| c.agent)
        .collect();
    assert!(released.contains(&9));
    assert!(m.deadlocks_unresolved >= 1);
    assert_consistent(&changes);
}

#[test]
fn agent_that_reached_max_swaps_initiates_no_more() {
    let mut s = scenario("formation-16");
    s.set_dynamics(DynamicsKind::Double);
    let mut w = world(&s, 1);
    w.set_deadlock_params(DeadlockParams {
        max_swaps: 1,
        ..swaps(s.goal_tolerance)
    })
    .unwrap();
    let (m, changes, _) = run(&mut w, s.max_steps);
    let mut initiated: BTreeMap<u64, usize> = BTreeMap::new();
    let starts: Vec<&ModeChange> = changes
        .iter()
        .filter(|c| c.cause == Cause::SwapStarted)
        .collect();
    // Starts come in pairs: initiator first, then partner.
    for pair in starts.chunks(2) {
        *initiated.entry(pair[0].agent).or_default() += 1;
    }
    assert!(initiated.values().all(|&n| n <= 1), "{initiated:?}");
    let gave_up: BTreeSet<u64> = changes
        .iter()
        .filter(|c| c.cause == Cause::GaveUp)
        .map(|c| c.agent)
        .collect();
    assert!(!gave_up.is_empty());
    assert!(
        initiated.keys().all(|a| gave_up.contains(a)),
        "{initiated:?} {gave_up:?}"
    );
    assert_eq!(m.collisions, 0);
}

#[test]
fn resolution_gives_the_same_run_on_one_and_two_threads() {
    let mut s = scenario("formation-16");
    s.set_dynamics(DynamicsKind::Double);
    let mut one = world(&s, 1);
    let mut two = world(&s, 2);
    let (m1, c1, _) = run(&mut one, s.max_steps);
    let (m2, c2, _) = run(&mut two, s.max_steps);
    assert_eq!(c1, c2);
    assert_eq!(
        (
            m1.steps,
            m1.arrived,
            m1.swaps_completed,
            m1.mean_path_length_m
        ),
        (
            m2.steps,
            m2.arrived,
            m2.swaps_completed,
            m2.mean_path_length_m
        )
    );
    let p1: Vec<DVec2> = one.agents().map(|a| a.position).collect();
    let p2: Vec<DVec2> = two.agents().map(|a| a.position).collect();
    assert_eq!(p1, p2);
}

#[test]
fn resolver_exists_only_when_an_agent_asks_for_it() {
    let mut s = scenario("formation-16");
    s.set_deadlock(false);
    assert!(World::from_scenario(&s, 1).unwrap().deadlock().is_none());
    s.agents[3].deadlock = true;
    let w = World::from_scenario(&s, 1).unwrap();
    assert_eq!(w.deadlock().unwrap().params().eps_p, s.goal_tolerance);
}

/// The defaults on the same scenes, without a collision: every agent of both formations arrives,
/// with both dynamics (the reversed formation with double integrators left one short before they
/// tracked the single integrator's velocity and yielded, and swaps took it home), and the blocked
/// agent of Fig. 4 gets through with single integrators.
#[test]
fn with_the_defaults_every_agent_of_the_formations_and_fig4_arrives() {
    for name in ["formation-16", "formation-16-reversed"] {
        for dynamics in [DynamicsKind::Single, DynamicsKind::Double] {
            let mut s = shipped(name);
            s.set_dynamics(dynamics);
            let mut w = World::from_scenario(&s, 1).unwrap();
            let (m, changes, _) = run(&mut w, s.max_steps);
            assert_eq!(m.arrived, 16, "{name} {dynamics:?}: {m:?}");
            assert_eq!((m.collisions, m.at_fault_collisions), (0, 0), "{name}");
            assert_consistent(&changes);
            println!(
                "{name} {dynamics:?} with the defaults: {} of 16 arrived in {} steps, {} swaps",
                m.arrived, m.steps, m.swaps_completed
            );
        }
    }
    let walls = Aabb::new(DVec2::new(-5.0, -1.2), DVec2::new(5.0, 1.2)).unwrap();
    let mut w = World::new(WorldConfig {
        bounds: Some(walls),
        ..WorldConfig::default()
    })
    .unwrap();
    let paper_w = fig4(DynamicsKind::Single, true, PlannerKind::Vrvo);
    for a in paper_w.agents() {
        w.add_agent(AgentSpec {
            target_rule: TargetRule::default(),
            cone_horizon: ConeHorizon::default(),
            ..a.spec.clone()
        })
        .unwrap();
    }
    let (m, _, _) = run(&mut w, 1500);
    assert!(m.all_arrived, "Fig. 4: {m:?}");
    assert_eq!(m.collisions, 0);
    println!(
        "Fig. 4 SI with the defaults: all arrived in {} steps",
        m.steps
    );
}

/// Differential drives take part in deadlock resolution as single integrators do (a robot of a
/// swap turns in place to face each leg first). In Fig. 4, with the defaults (yielding and
/// swaps, the nearest free point), the blocked robot (agent 9) starts a swap, the row opens
/// before the swap ends (the deadlock clears), and every robot arrives in 17.3 s, without a
/// collision on the true arcs. (With the paper's readings it stops in a corner of the corridor
/// where no swap is feasible.) Before the walls tolerated a rounding error, the two row robots
/// beside the walls ended their steps 1e-16 m beyond them and held still for good; before a
/// robot 1e-16 m beyond its cell's edge could leave it inwards (`4fdb411`), the row stayed shut
/// and the swap ran to its end.
#[test]
fn fig4_differential_drives_get_through_the_row_and_all_arrive() {
    let mut w = fig4_with(
        DynamicsKind::DifferentialDrive,
        true,
        PlannerKind::Vrvo,
        |a| a,
    );
    let (m, changes, _) = run(&mut w, 3000);
    assert!(m.all_arrived, "{m:?}");
    assert_eq!((m.collisions, m.obstacle_collisions), (0, 0), "{m:?}");
    assert!(m.swaps_started >= 1, "{m:?}");
    assert!(changes
        .iter()
        .any(|c| c.agent == 9 && c.cause == Cause::SwapStarted));
}
