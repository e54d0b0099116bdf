//! Beside `dodgy_2d` 0.5 (a published Rust port of RVO2's per-agent ORCA, f32), on the same scenes.
//!
//! dodgy_2d is not RVO2-conformant (it gives an agent full responsibility when the relative
//! velocity is outside the velocity obstacle; see `crates/vrvo-vo/tests/data/dodgy_2d.md`), so its
//! trajectories differ from ours. Two kinds of measurement, named so:
//! - `velocity/*`: ONE velocity computation on identical inputs: an agent of RVO2's circle-25 run
//!   at step 25 with its 10 or 20 nearest neighbours (the same agent, neighbours and preferred
//!   velocity for all): our ORCA (`vrvo_vo::compute_new_velocity`), dodgy_2d's
//!   `compute_avoiding_velocity`, and our V-RVO planner.
//! - `run/*`: 100 steps of the antipodal circle with 25 agents from the start, each with its own
//!   trajectory: our world with ORCA and with V-RVO (kd-tree neighbours, continuous safety monitor
//!   included), a plain dodgy_2d loop (brute-force 20 nearest within 5 m, no monitor), as
//!   `dodgy_2d.md` measured it, and the same plain loop around our ORCA (`vrvo_orca_loop`: the
//!   same work as dodgy_2d's loop, in f64) and around our V-RVO (`vrvo_vrvo_loop`). Per
//!   agent-step: divide by 2,500.
//!
//! Run: `cargo bench -p vrvo-benches --bench dodgy -- --quick`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // benchmark set-up, not library code

use std::borrow::Cow;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion};
use dodgy_2d::{Agent, AvoidanceOptions, Vec2};
use glam::DVec2;
use vrvo_benches::planner_input;
use vrvo_planner::{
    preferred_velocity, Command, Neighbour, PlanReport, Planner, StaticObstacles, VRvo, VRvoConfig,
};
use vrvo_scenario::{PlannerKind, Scenario};
use vrvo_sim::World;
use vrvo_vo::{
    compute_new_velocity, AgentState, IncrementalLp, ObstacleSet, OrcaAgent, OrcaParams,
};

const PARAMS: OrcaParams = OrcaParams {
    time_horizon: 2.0,
    time_horizon_obst: 2.0,
    time_step: 0.1,
};
const OPTIONS: AvoidanceOptions = AvoidanceOptions {
    obstacle_margin: 0.0,
    time_horizon: 2.0,
    obstacle_time_horizon: 2.0,
};

fn f32v(v: DVec2) -> Vec2 {
    Vec2::new(v.x as f32, v.y as f32)
}

fn dodgy_agent(position: DVec2, velocity: DVec2) -> Agent {
    Agent {
        position: f32v(position),
        velocity: f32v(velocity),
        radius: 0.25,
        avoidance_responsibility: 1.0,
    }
}

fn velocity(c: &mut Criterion) {
    let mut group = c.benchmark_group("velocity");
    for k in [10, 20] {
        let (agent, neighbours) = planner_input(25, 4, k);
        let pref = preferred_velocity(agent.position, agent.goal, agent.max_speed, 0.1);
        let orca_agent = OrcaAgent {
            position: agent.position,
            velocity: agent.velocity,
            radius: agent.radius,
            max_speed: agent.max_speed,
            pref_velocity: pref,
        };
        let states: Vec<AgentState> = neighbours
            .iter()
            .map(|n| AgentState {
                position: n.position,
                velocity: n.velocity,
                radius: n.radius,
            })
            .collect();
        let (mut lines, mut lp, none) = (Vec::new(), IncrementalLp::new(), ObstacleSet::new());
        group.bench_function(BenchmarkId::new("vrvo_orca", k), |b| {
            b.iter(|| {
                compute_new_velocity(
                    black_box(&orca_agent),
                    states.iter().copied(),
                    &none,
                    &[],
                    &PARAMS,
                    &mut lines,
                    &mut lp,
                )
                .unwrap()
                .velocity
            })
        });
        let me = dodgy_agent(agent.position, agent.velocity);
        let others: Vec<Cow<'_, Agent>> = neighbours
            .iter()
            .map(|n| Cow::Owned(dodgy_agent(n.position, n.velocity)))
            .collect();
        group.bench_function(BenchmarkId::new("dodgy_2d", k), |b| {
            b.iter(|| {
                black_box(&me).compute_avoiding_velocity(
                    black_box(&others),
                    &[],
                    f32v(pref),
                    2.0,
                    0.1,
                    &OPTIONS,
                )
            })
        });
        let mut vrvo = VRvo::new(VRvoConfig::default()).unwrap();
        let obstacles = StaticObstacles::new();
        // V-RVO takes its main path on this input (no fallback), so the timing is the full plan.
        let (_, report) = vrvo
            .plan(&agent, &neighbours, &obstacles, &[], 0.1)
            .unwrap();
        assert_eq!(report.fallback, None);
        let mut report = PlanReport::default();
        group.bench_function(BenchmarkId::new("vrvo_vrvo", k), |b| {
            b.iter(|| {
                vrvo.plan_into(
                    black_box(&agent),
                    black_box(&neighbours),
                    &obstacles,
                    &[],
                    0.1,
                    &mut report,
                )
                .unwrap()
            })
        });
    }
    group.finish();
}

fn circle() -> Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/paper/circle-25.toml"
    );
    Scenario::load(path).unwrap()
}

/// 100 steps of a plain dodgy_2d loop on the circle: brute-force neighbours, new velocities for all,
/// then `p += v dt`.
fn dodgy_run(starts: &[(DVec2, DVec2)]) -> Vec<Vec2> {
    let mut pos: Vec<Vec2> = starts.iter().map(|s| f32v(s.0)).collect();
    let goals: Vec<Vec2> = starts.iter().map(|s| f32v(s.1)).collect();
    let mut vel = vec![Vec2::ZERO; pos.len()];
    let mut order: Vec<(f32, usize)> = Vec::with_capacity(pos.len());
    for _ in 0..100 {
        let mut next = vel.clone();
        for i in 0..pos.len() {
            order.clear();
            order.extend(
                (0..pos.len())
                    .filter(|&j| j != i)
                    .map(|j| (pos[i].distance_squared(pos[j]), j))
                    .filter(|&(d, _)| d < 25.0),
            );
            order.sort_by(|a, b| a.0.total_cmp(&b.0));
            order.truncate(20);
            let others: Vec<Cow<'_, Agent>> = order
                .iter()
                .map(|&(_, j)| {
                    Cow::Owned(Agent {
                        position: pos[j],
                        velocity: vel[j],
                        radius: 0.25,
                        avoidance_responsibility: 1.0,
                    })
                })
                .collect();
            let to_goal = goals[i] - pos[i];
            let pref = if to_goal.length() > 0.2 {
                to_goal * (2.0 / to_goal.length())
            } else {
                to_goal / 0.1
            };
            let me = Agent {
                position: pos[i],
                velocity: vel[i],
                radius: 0.25,
                avoidance_responsibility: 1.0,
            };
            next[i] = me.compute_avoiding_velocity(&others, &[], pref, 2.0, 0.1, &OPTIONS);
        }
        vel = next;
        for (p, v) in pos.iter_mut().zip(&vel) {
            *p += *v * 0.1;
        }
    }
    pos
}

/// The loop of [`dodgy_run`] around our ORCA (`compute_new_velocity`, f64): brute-force neighbours,
/// new velocities for all, then `p += v dt`.
fn orca_run(starts: &[(DVec2, DVec2)]) -> Vec<DVec2> {
    let mut pos: Vec<DVec2> = starts.iter().map(|s| s.0).collect();
    let goals: Vec<DVec2> = starts.iter().map(|s| s.1).collect();
    let mut vel = vec![DVec2::ZERO; pos.len()];
    let mut order: Vec<(f64, usize)> = Vec::with_capacity(pos.len());
    let (mut lines, mut lp, none) = (Vec::new(), IncrementalLp::new(), ObstacleSet::new());
    for _ in 0..100 {
        let mut next = vel.clone();
        for i in 0..pos.len() {
            nearest(&pos, i, &mut order);
            let me = OrcaAgent {
                position: pos[i],
                velocity: vel[i],
                radius: 0.25,
                max_speed: 2.0,
                pref_velocity: preferred_velocity(pos[i], goals[i], 2.0, 0.1),
            };
            let others = order.iter().map(|&(_, j)| AgentState {
                position: pos[j],
                velocity: vel[j],
                radius: 0.25,
            });
            next[i] = compute_new_velocity(&me, others, &none, &[], &PARAMS, &mut lines, &mut lp)
                .unwrap()
                .velocity;
        }
        vel = next;
        for (p, v) in pos.iter_mut().zip(&vel) {
            *p += *v * 0.1;
        }
    }
    pos
}

/// The neighbours of the plain f64 loops: the 20 agents nearest to agent `i` within 5 m (brute
/// force), as `(squared distance, index)`, nearest first.
fn nearest(pos: &[DVec2], i: usize, order: &mut Vec<(f64, usize)>) {
    order.clear();
    order.extend(
        (0..pos.len())
            .filter(|&j| j != i)
            .map(|j| (pos[i].distance_squared(pos[j]), j))
            .filter(|&(d, _)| d < 25.0),
    );
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    order.truncate(20);
}

/// The loop of [`orca_run`] around our V-RVO (`VRvo::plan_into`, single integrator, the default
/// configuration, one planner per agent): brute-force neighbours, new velocities for all, then
/// `p += v dt`. Like the other plain loops it has no safety monitor, and unlike the world it does
/// not add the agents beyond the 20 nearest that could reach a cell.
fn vrvo_run(starts: &[(DVec2, DVec2)]) -> Vec<DVec2> {
    let mut pos: Vec<DVec2> = starts.iter().map(|s| s.0).collect();
    let goals: Vec<DVec2> = starts.iter().map(|s| s.1).collect();
    let mut vel = vec![DVec2::ZERO; pos.len()];
    let mut planners: Vec<VRvo> = (0..pos.len())
        .map(|_| VRvo::new(VRvoConfig::default()).unwrap())
        .collect();
    let (mut order, mut neighbours) = (Vec::with_capacity(pos.len()), Vec::new());
    let (mut report, obstacles) = (PlanReport::default(), StaticObstacles::new());
    for _ in 0..100 {
        let mut next = vel.clone();
        for i in 0..pos.len() {
            nearest(&pos, i, &mut order);
            neighbours.clear();
            neighbours.extend(order.iter().map(|&(_, j)| Neighbour {
                position: pos[j],
                velocity: vel[j],
                radius: 0.25,
                max_accel: 1.0,
            }));
            let me = vrvo_planner::AgentState {
                heading: 0.0,
                angular_speed: 0.0,
                position: pos[i],
                velocity: vel[i],
                radius: 0.25,
                max_speed: 2.0,
                max_accel: 1.0,
                goal: goals[i],
            };
            let command = planners[i]
                .plan_into(&me, &neighbours, &obstacles, &[], 0.1, &mut report)
                .unwrap();
            next[i] = match command {
                Command::Velocity(v) => v,
                _ => DVec2::ZERO,
            };
        }
        vel = next;
        for (p, v) in pos.iter_mut().zip(&vel) {
            *p += *v * 0.1;
        }
    }
    pos
}

fn runs(c: &mut Criterion) {
    let s = circle();
    let mut group = c.benchmark_group("run");
    group.sample_size(10);
    for (name, planner) in [
        ("vrvo_orca", PlannerKind::Orca),
        ("vrvo_vrvo", PlannerKind::Vrvo),
    ] {
        let mut sp = s.clone();
        sp.set_planner(planner);
        group.bench_function(BenchmarkId::new(name, "circle25x100"), |b| {
            b.iter_batched_ref(
                || World::from_scenario(&sp, 1).unwrap(),
                |w| {
                    for _ in 0..100 {
                        w.step().unwrap();
                    }
                },
                BatchSize::PerIteration,
            )
        });
    }
    let starts: Vec<(DVec2, DVec2)> = s.agents.iter().map(|a| (a.position, a.goal)).collect();
    group.bench_function(BenchmarkId::new("dodgy_2d", "circle25x100"), |b| {
        b.iter(|| dodgy_run(black_box(&starts)))
    });
    group.bench_function(BenchmarkId::new("vrvo_orca_loop", "circle25x100"), |b| {
        b.iter(|| orca_run(black_box(&starts)))
    });
    // Checked before timing: the V-RVO loop moves the agents most of the way (it does not time a
    // loop of agents that only stop).
    let end = vrvo_run(&starts);
    let left: f64 = end.iter().zip(&starts).map(|(p, s)| p.distance(s.1)).sum();
    assert!(
        left < 0.25 * 10.0 * starts.len() as f64,
        "{left} m left in all"
    );
    group.bench_function(BenchmarkId::new("vrvo_vrvo_loop", "circle25x100"), |b| {
        b.iter(|| vrvo_run(black_box(&starts)))
    });
    group.finish();
}

criterion_group!(benches, velocity, runs);
criterion_main!(benches);
