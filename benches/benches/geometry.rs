//! Cell construction: `bvc` and `braking_cell` with 5, 10 and 20 neighbours.
//!
//! `cargo bench -p vrvo-benches --bench geometry`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use vrvo_benches::crowd_neighbours;
use vrvo_geometry::{braking_cell, bvc, Bounds, Disc, MovingDisc};

fn cells(c: &mut Criterion) {
    let bounds = Bounds::Local { half_extent: 5.0 };
    let mut group = c.benchmark_group("cell");
    for k in [5, 10, 20] {
        let (agent, nbs) = crowd_neighbours(k);
        let discs: Vec<Disc> = nbs.iter().map(MovingDisc::disc).collect();
        // Time the full construction, not an early error exit.
        assert!(braking_cell(&agent, &nbs, &[], &[], 0.0, &bounds).is_ok());
        group.bench_with_input(BenchmarkId::new("bvc", k), &k, |b, _| {
            b.iter(|| bvc(black_box(&agent.disc()), black_box(&discs), &[], &bounds))
        });
        group.bench_with_input(BenchmarkId::new("braking_cell", k), &k, |b, _| {
            b.iter(|| braking_cell(black_box(&agent), black_box(&nbs), &[], &[], 0.0, &bounds))
        });
    }
    group.finish();
}

criterion_group!(benches, cells);
criterion_main!(benches);
