//! Cell construction: `bvc` and `braking_cell` with 5, 10 and 20 neighbours, each rebuilt in
//! one reused [`Cell`] (`bvc_into`, `braking_cell_into`), as the planners do.
//!
//! `cargo bench -p vrvo-benches --bench geometry`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use vrvo_benches::crowd_neighbours;
use vrvo_geometry::{braking_cell, braking_cell_into, bvc_into, Bounds, Cell, Disc, MovingDisc};

fn cells(c: &mut Criterion) {
    let bounds = Bounds::Local { half_extent: 5.0 };
    let mut group = c.benchmark_group("cell");
    for k in [5, 10, 20] {
        let (agent, nbs) = crowd_neighbours(k);
        let discs: Vec<Disc> = nbs.iter().map(MovingDisc::disc).collect();
        // Time the full construction, not an early error exit.
        assert!(braking_cell(&agent, &nbs, &[], &[], 0.0, &bounds).is_ok());
        let mut cell = Cell::default();
        group.bench_with_input(BenchmarkId::new("bvc", k), &k, |b, _| {
            b.iter(|| {
                bvc_into(
                    black_box(&agent.disc()),
                    black_box(&discs),
                    &[],
                    &bounds,
                    &mut cell,
                )
            })
        });
        group.bench_with_input(BenchmarkId::new("braking_cell", k), &k, |b, _| {
            b.iter(|| {
                braking_cell_into(
                    black_box(&agent),
                    black_box(&nbs),
                    &[],
                    &[],
                    0.0,
                    &bounds,
                    &mut cell,
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, cells);
criterion_main!(benches);
