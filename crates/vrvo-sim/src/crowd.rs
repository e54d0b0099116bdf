//! The scaling crowd: the scene of the step benchmarks (`benches/`) and of the crowd-scaling
//! section of `vrvo report`, so that both time the same agents.

use glam::DVec2;
use vrvo_scenario::{AgentSpec, PlannerKind};

use crate::{SimError, World, WorldConfig};

/// `n` agents of radius 0.25 m at constant density (one per 1.5 m², on a jittered square lattice),
/// each heading for a goal at most 8 m away, as `(start, goal)` pairs (m), deterministic for a
/// seed. Local traffic in every direction, the same density at any `n`.
pub fn crowd(n: usize, seed: u64) -> Vec<(DVec2, DVec2)> {
    let spacing = 1.5f64.sqrt();
    let side = (n as f64).sqrt().ceil() as usize;
    // A small deterministic generator (splitmix64), so that the scene needs no RNG crate.
    let mut state = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|k| {
            let base = DVec2::new((k % side) as f64, (k / side) as f64) * spacing;
            let p = base + DVec2::new(next() - 0.5, next() - 0.5) * (spacing - 0.6);
            let goal = p + DVec2::from_angle(next() * std::f64::consts::TAU) * (8.0 * next());
            (p, goal)
        })
        .collect()
}

/// How many steps [`crowd_world`] has run: past the start, so that agents move and meet.
pub const CROWD_START_STEPS: usize = 5;

/// A world of [`crowd`]`(n, 1)` with `planner` (default agents otherwise, but deadlock resolution
/// off: the crowd times planning and stepping, beside RVO2, which has none), planning on `threads`
/// threads, [`CROWD_START_STEPS`] steps in.
pub fn crowd_world(n: usize, planner: PlannerKind, threads: usize) -> Result<World, SimError> {
    let mut w = World::new(WorldConfig {
        threads,
        ..WorldConfig::default()
    })?;
    w.add_agents(
        crowd(n, 1)
            .into_iter()
            .map(|(position, goal)| AgentSpec {
                position,
                goal,
                planner,
                deadlock: false,
                ..AgentSpec::default()
            })
            .collect(),
    )?;
    for _ in 0..CROWD_START_STEPS {
        w.step()?;
    }
    Ok(w)
}
