//! One ORCA velocity computation (line construction + solve), as RVO2's
//! `Agent::computeNewVelocity`, on a dense crowd: an agent of RVO2's own circle-25 run at step 25
//! (all 24 others within 5 m, the nearest 0.56 m away), with its 10 or 20 nearest neighbours.
//!
//! A second group times a whole RVO2 agent-step on the same state (kd-tree build, neighbour query,
//! velocity), to compare with RVO2's `doStep` per agent.
//!
//! Run: `cargo bench -p vrvo-benches --bench orca` (add `-- --quick` for a short run).
#![allow(clippy::unwrap_used, clippy::expect_used)] // benchmark set-up, not library code

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use glam::DVec2;
use vrvo_vo::{
    compute_new_velocity, AgentKdTree, AgentNeighbors, AgentState, ClarabelSolver, IncrementalLp,
    Line, ObstacleSet, OrcaAgent, OrcaParams, VelocitySolver,
};

const STEP: usize = 25;
const N: usize = 25;

/// Positions and velocities of RVO2's circle-25 run at `STEP` (from the vrvo-vo test data).
fn crowd() -> (Vec<DVec2>, Vec<DVec2>) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../crates/vrvo-vo/tests/data/rvo2/circle_N25.csv"
    );
    let text = std::fs::read_to_string(path).expect("RVO2 test data");
    let (mut pos, mut vel) = (Vec::new(), Vec::new());
    for row in text.lines().skip(1) {
        let f: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        if f[0] as usize == STEP {
            pos.push(DVec2::new(f[3], f[4]));
            vel.push(DVec2::new(f[5], f[6]));
        }
    }
    assert_eq!(pos.len(), N);
    (pos, vel)
}

struct Input {
    agent: OrcaAgent,
    neighbors: Vec<AgentState>,
}

/// Agent `i` with its `k` nearest neighbours in RVO2's order, and its preferred velocity.
fn input(pos: &[DVec2], vel: &[DVec2], i: usize, k: usize) -> Input {
    let mut nb = AgentNeighbors::new(k);
    nb.query_brute_force(pos, i, 25.0);
    let goal = -DVec2::new(
        5.0 * (2.0 * std::f64::consts::PI * i as f64 / N as f64).cos(),
        5.0 * (2.0 * std::f64::consts::PI * i as f64 / N as f64).sin(),
    );
    let to_goal = goal - pos[i];
    let pref = if to_goal.length() > 0.2 {
        to_goal * (2.0 / to_goal.length())
    } else {
        to_goal / 0.1
    };
    Input {
        agent: OrcaAgent {
            position: pos[i],
            velocity: vel[i],
            radius: 0.25,
            max_speed: 2.0,
            pref_velocity: pref,
        },
        neighbors: nb
            .indices()
            .map(|j| AgentState {
                position: pos[j],
                velocity: vel[j],
                radius: 0.25,
            })
            .collect(),
    }
}

const PARAMS: OrcaParams = OrcaParams {
    time_horizon: 2.0,
    time_horizon_obst: 2.0,
    time_step: 0.1,
};

fn run<S: VelocitySolver>(input: &Input, lines: &mut Vec<Line>, solver: &mut S) -> bool {
    compute_new_velocity(
        &input.agent,
        input.neighbors.iter().copied(),
        &ObstacleSet::new(),
        &[],
        &PARAMS,
        lines,
        solver,
    )
    .unwrap()
    .feasible
}

fn orca(c: &mut Criterion) {
    let (pos, vel) = crowd();
    // The first agent (by index) whose 20-neighbour program is feasible, and the first whose
    // program is infeasible (RVO2's 3-D fallback), if the step has one.
    let mut lines = Vec::new();
    let mut lp = IncrementalLp::new();
    let feasible_agent = (0..N)
        .find(|&i| run(&input(&pos, &vel, i, 20), &mut lines, &mut lp))
        .expect("a feasible agent");
    let infeasible_agent = (0..N).find(|&i| !run(&input(&pos, &vel, i, 20), &mut lines, &mut lp));
    eprintln!("feasible agent {feasible_agent}, infeasible agent {infeasible_agent:?}");

    let mut group = c.benchmark_group("orca_velocity");
    for k in [10, 20] {
        let inp = input(&pos, &vel, feasible_agent, k);
        let mut lp = IncrementalLp::new();
        group.bench_function(BenchmarkId::new("incremental", k), |b| {
            b.iter(|| run(black_box(&inp), &mut lines, &mut lp))
        });
        let mut cl = ClarabelSolver::new();
        group.bench_function(BenchmarkId::new("clarabel", k), |b| {
            b.iter(|| run(black_box(&inp), &mut lines, &mut cl))
        });
    }
    if let Some(i) = infeasible_agent {
        let inp = input(&pos, &vel, i, 20);
        let mut lp = IncrementalLp::new();
        group.bench_function(BenchmarkId::new("incremental_fallback", 20), |b| {
            b.iter(|| run(black_box(&inp), &mut lines, &mut lp))
        });
        let mut cl = ClarabelSolver::new();
        group.bench_function(BenchmarkId::new("clarabel_fallback", 20), |b| {
            b.iter(|| run(black_box(&inp), &mut lines, &mut cl))
        });
    }
    group.finish();

    // A whole RVO2 agent-step for comparison with RVO2's `doStep` timings: kd-tree build, then
    // for every agent the neighbour query (20 within 5 m) and the velocity computation.
    let mut group = c.benchmark_group("orca_agent_step");
    group.throughput(Throughput::Elements(N as u64));
    let mut tree = AgentKdTree::new();
    let mut nb = AgentNeighbors::new(20);
    let mut out = vec![DVec2::ZERO; N];
    let prefs: Vec<DVec2> = (0..N)
        .map(|i| input(&pos, &vel, i, 1).agent.pref_velocity)
        .collect();
    group.bench_function("circle25_step25_all_agents", |b| {
        b.iter(|| {
            tree.build(black_box(&pos));
            for i in 0..N {
                tree.query(&pos, i, 25.0, &mut nb);
                let agent = OrcaAgent {
                    position: pos[i],
                    velocity: vel[i],
                    radius: 0.25,
                    max_speed: 2.0,
                    pref_velocity: prefs[i],
                };
                let others = nb.indices().map(|j| AgentState {
                    position: pos[j],
                    velocity: vel[j],
                    radius: 0.25,
                });
                out[i] = compute_new_velocity(
                    &agent,
                    others,
                    &ObstacleSet::new(),
                    &[],
                    &PARAMS,
                    &mut lines,
                    &mut lp,
                )
                .unwrap()
                .velocity;
            }
            black_box(&out);
        })
    });
    group.finish();
}

criterion_group!(benches, orca);
criterion_main!(benches);
