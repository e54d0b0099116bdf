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

/// Positions and velocities (m, m/s) of RVO2's circle-25 run at `step` (vrvo-vo's test data):
/// a dense crowd in the middle of the antipodal swap.
pub fn rvo2_circle25(step: usize) -> (Vec<DVec2>, Vec<DVec2>) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../crates/vrvo-vo/tests/data/rvo2/circle_N25.csv"
    );
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let (mut pos, mut vel) = (Vec::new(), Vec::new());
    for row in text.lines().skip(1) {
        let f: Vec<f64> = row.split(',').filter_map(|x| x.parse().ok()).collect();
        if f.len() == 7 && f[0] as usize == step {
            pos.push(DVec2::new(f[3], f[4]));
            vel.push(DVec2::new(f[5], f[6]));
        }
    }
    (pos, vel)
}

/// Agent `i` of [`rvo2_circle25`] at `step` as a planner input (goal: its antipode on the 5 m
/// circle), with its `k` nearest neighbours, nearest first.
pub fn planner_input(
    step: usize,
    i: usize,
    k: usize,
) -> (vrvo_planner::AgentState, Vec<vrvo_planner::Neighbour>) {
    let (pos, vel) = rvo2_circle25(step);
    let n = pos.len();
    let angle = std::f64::consts::TAU * i as f64 / n as f64;
    let agent = vrvo_planner::AgentState {
        heading: 0.0,
        angular_speed: 0.0,
        position: pos[i],
        velocity: vel[i],
        radius: 0.25,
        max_speed: 2.0,
        max_accel: 1.0,
        goal: -5.0 * DVec2::from_angle(angle),
    };
    let mut order: Vec<usize> = (0..n).filter(|&j| j != i).collect();
    order.sort_by(|&a, &b| {
        pos[a]
            .distance_squared(pos[i])
            .total_cmp(&pos[b].distance_squared(pos[i]))
    });
    let neighbours = order
        .into_iter()
        .take(k)
        .map(|j| vrvo_planner::Neighbour {
            position: pos[j],
            velocity: vel[j],
            radius: 0.25,
            max_accel: 1.0,
        })
        .collect();
    (agent, neighbours)
}
