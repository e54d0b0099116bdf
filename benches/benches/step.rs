//! Whole simulation steps at scale, and the neighbour search behind them.
//!
//! - `step/{vrvo,orca}_{1,2}t/N`: one `World::step` of a crowd at constant density
//!   ([`vrvo_sim::crowd`]) with N = 100, 1,000, 10,000 and 100,000 agents, on 1 and 2 threads:
//!   its sixth step, each iteration on a fresh world ([`vrvo_sim::crowd_world`], untimed).
//!   Criterion reports the time per step; divide by N for the time per agent-step.
//! - `neighbours/*/10000`: building an index over 10,000 crowd positions and finding each agent's
//!   20 nearest within 5 m: the port of RVO2's kd-tree (what the world uses, for RVO2's order of
//!   ties), `kiddo`'s immutable kd-tree, and a uniform grid with a partial sort.
//!
//! Run: `cargo bench -p vrvo-benches --bench step -- --quick`.
#![allow(clippy::unwrap_used, clippy::expect_used)] // benchmark set-up, not library code

use std::hint::black_box;
use std::num::NonZero;

use criterion::{
    criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, SamplingMode, Throughput,
};
use glam::DVec2;
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use vrvo_scenario::PlannerKind;
use vrvo_sim::{crowd, crowd_world, World};
use vrvo_vo::{AgentKdTree, AgentNeighbors};

fn world(n: usize, planner: PlannerKind, threads: usize) -> World {
    crowd_world(n, planner, threads).unwrap()
}

fn steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.sampling_mode(SamplingMode::Flat).sample_size(10);
    for n in [100, 1_000, 10_000, 100_000] {
        group.throughput(Throughput::Elements(n as u64));
        for (name, planner) in [("vrvo", PlannerKind::Vrvo), ("orca", PlannerKind::Orca)] {
            for threads in [1, 2] {
                // A fresh world for every iteration, so that every sample times the same step:
                // stepping one world on would time later and later steps (as many as criterion
                // runs), and the load falls as agents arrive.
                group.bench_function(BenchmarkId::new(format!("{name}_{threads}t"), n), |b| {
                    b.iter_batched_ref(
                        || world(n, planner, threads),
                        |w| w.step().unwrap(),
                        BatchSize::PerIteration,
                    )
                });
            }
        }
    }
    group.finish();
}

fn neighbours(c: &mut Criterion) {
    let n = 10_000;
    let pos: Vec<DVec2> = crowd(n, 1).into_iter().map(|(p, _)| p).collect();
    let (k, range_sq) = (20, 25.0);
    let mut group = c.benchmark_group("neighbours");
    group.throughput(Throughput::Elements(n as u64));
    let mut tree = AgentKdTree::new();
    let mut nb = AgentNeighbors::new(k);
    group.bench_function(BenchmarkId::new("rvo2_kdtree", n), |b| {
        b.iter(|| {
            tree.build(&pos);
            let mut total = 0;
            for i in 0..n {
                tree.query(&pos, i, range_sq, &mut nb);
                total += nb.len();
            }
            black_box(total)
        })
    });
    let points: Vec<[f64; 2]> = pos.iter().map(|p| p.to_array()).collect();
    group.bench_function(BenchmarkId::new("kiddo", n), |b| {
        b.iter(|| {
            let tree: ImmutableKdTree<f64, 2> = ImmutableKdTree::new_from_slice(&points).unwrap();
            let mut total = 0;
            for p in &points {
                // k + 1: the agent itself is its own nearest.
                let found = tree
                    .query(p)
                    .nearest_n::<SquaredEuclidean<f64>>(NonZero::new(k + 1).unwrap())
                    .within(range_sq)
                    .execute();
                total += found.len() - 1;
            }
            black_box(total)
        })
    });
    group.bench_function(BenchmarkId::new("grid", n), |b| {
        let mut found: Vec<(f64, usize)> = Vec::new();
        b.iter(|| {
            let cell = 5.0;
            let lo = pos.iter().fold(DVec2::splat(f64::MAX), |m, p| m.min(*p));
            let hi = pos.iter().fold(DVec2::splat(f64::MIN), |m, p| m.max(*p));
            let (w, h) = (
                ((hi.x - lo.x) / cell) as usize + 1,
                ((hi.y - lo.y) / cell) as usize + 1,
            );
            let mut buckets: Vec<Vec<usize>> = vec![Vec::new(); w * h];
            let key =
                |p: DVec2| (((p.y - lo.y) / cell) as usize) * w + ((p.x - lo.x) / cell) as usize;
            for (i, p) in pos.iter().enumerate() {
                buckets[key(*p)].push(i);
            }
            let mut total = 0;
            for (i, p) in pos.iter().enumerate() {
                found.clear();
                let (cx, cy) = (
                    ((p.x - lo.x) / cell) as usize,
                    ((p.y - lo.y) / cell) as usize,
                );
                for y in cy.saturating_sub(1)..(cy + 2).min(h) {
                    for x in cx.saturating_sub(1)..(cx + 2).min(w) {
                        for &j in &buckets[y * w + x] {
                            let d = pos[j].distance_squared(*p);
                            if j != i && d < range_sq {
                                found.push((d, j));
                            }
                        }
                    }
                }
                let keep = found.len().min(k);
                if keep > 0 && keep < found.len() {
                    found.select_nth_unstable_by(keep - 1, |a, b| a.0.total_cmp(&b.0));
                }
                found.truncate(keep);
                found.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
                total += found.len();
            }
            black_box(total)
        })
    });
    group.finish();
}

criterion_group!(benches, steps, neighbours);
criterion_main!(benches);
