//! Global guidance (`vrvo-guidance`) on the obstacles of `scenarios/guidance/wall-field.toml`
//! (seven walls): building the roadmap of one radius, a guide's Dijkstra from its goal, a fresh
//! query (the replan: every node tested for visibility), and the common step that keeps its
//! waypoint (a few segment tests).
//!
//! `cargo bench -p vrvo-benches --bench guidance`

#![allow(clippy::unwrap_used, clippy::expect_used)] // benchmark set-up, not library code

use std::sync::Arc;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use std::hint::black_box;
use vrvo_geometry::{DVec2, StaticObstacle};
use vrvo_guidance::{Guide, GuideParams, Roadmap, DEFAULT_MARGIN};
use vrvo_scenario::Scenario;

fn wall_field() -> (Vec<StaticObstacle>, DVec2, DVec2) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/guidance/wall-field.toml"
    );
    let s = Scenario::load(path).expect("the wall field loads");
    let obstacles = s
        .obstacles
        .iter()
        .map(|p| StaticObstacle::new(p).expect("a convex wall"))
        .collect();
    // Agent 0: its straight line meets the middle of the first column's upper wall.
    (obstacles, s.agents[0].position, s.agents[0].goal)
}

fn guidance(c: &mut Criterion) {
    let (obstacles, start, goal) = wall_field();
    let radius = 0.25;
    let mut group = c.benchmark_group("guidance");
    group.bench_function("roadmap_build", |b| {
        b.iter(|| Roadmap::new(black_box(&obstacles), radius, DEFAULT_MARGIN, None))
    });
    let map = Arc::new(Roadmap::new(&obstacles, radius, DEFAULT_MARGIN, None).expect("roadmap"));
    group.bench_function("guide_new", |b| {
        b.iter(|| Guide::new(map.clone(), black_box(goal), GuideParams::default()))
    });
    let fresh = Guide::new(map.clone(), goal, GuideParams::default());
    // The first call of a fresh guide queries (the goal is hidden from the start).
    assert!(!map.visible(start, goal));
    // Setup clones a guide outside the timing; the routine returns it, so that its drop is not
    // timed either.
    group.bench_function("query", |b| {
        b.iter_batched(
            || fresh.clone(),
            |mut g| {
                black_box(g.target(black_box(start)));
                g
            },
            BatchSize::SmallInput,
        )
    });
    let mut kept = fresh.clone();
    kept.target(start);
    let moved = start + DVec2::new(0.01, 0.0);
    let mut check = kept.clone();
    check.target(moved);
    assert_eq!(
        check.queries(),
        kept.queries(),
        "the second call keeps its waypoint"
    );
    group.bench_function("keep_waypoint", |b| {
        b.iter_batched(
            || kept.clone(),
            |mut g| {
                black_box(g.target(black_box(moved)));
                g
            },
            BatchSize::SmallInput,
        )
    });
    group.finish();
}

criterion_group!(benches, guidance);
criterion_main!(benches);
