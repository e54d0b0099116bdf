//! Shared inputs for the criterion benchmarks under `benches/benches/`.
//!
//! Run them all with `cargo bench -p vrvo-benches`, one with `--bench NAME`, and add `-- --quick`
//! for a short run.

use glam::DVec2;
use vrvo_geometry::MovingDisc;

/// An agent at the origin in a hexagonal crowd (0.7 m spacing, radius 0.25 m, speeds up to 0.3 m/s
/// in a fixed pseudo-random pattern), with its `k` nearest neighbours, nearest first.
pub fn crowd_neighbours(k: usize) -> (MovingDisc, Vec<MovingDisc>) {
    let spacing = 0.7;
    let mut all = Vec::new();
    for row in -4i32..=4 {
        for col in -4i32..=4 {
            let x = spacing * (col as f64 + 0.5 * (row.rem_euclid(2)) as f64);
            let y = spacing * row as f64 * 3f64.sqrt() / 2.0;
            let phase = (row * 7 + col * 13) as f64;
            all.push(MovingDisc {
                center: DVec2::new(x, y),
                velocity: DVec2::new(phase.sin(), phase.cos())
                    * 0.15
                    * (1.0 + (phase * 0.37).sin()),
                radius: 0.25,
                max_accel: 1.0,
            });
        }
    }
    all.sort_by(|a, b| {
        a.center
            .length_squared()
            .total_cmp(&b.center.length_squared())
    });
    let agent = all.remove(0);
    let mut agent = agent;
    agent.velocity = DVec2::new(0.3, 0.05);
    all.truncate(k);
    (agent, all)
}
