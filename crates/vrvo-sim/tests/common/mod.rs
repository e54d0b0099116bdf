//! Scenes shared by the integration tests.
#![allow(dead_code)]

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vrvo_scenario::{AgentSpec, DynamicsKind, PlannerKind};
use vrvo_sim::{World, WorldConfig};

/// `n` discs with radii in `[0.15, 0.4]` m placed at random, non-overlapping, in a square sized for
/// about `density` agents per m²; starts and goals are both random.
pub fn random_scene(seed: u64, n: usize, density: f64) -> Vec<AgentSpec> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let half = 0.5 * (n as f64 / density).sqrt();
    let radii: Vec<f64> = (0..n).map(|_| rng.random_range(0.15..0.4)).collect();
    let place = |rng: &mut ChaCha8Rng| -> Vec<DVec2> {
        let mut pts: Vec<DVec2> = Vec::with_capacity(n);
        for r in &radii {
            for _ in 0..10_000 {
                let p = DVec2::new(rng.random_range(-half..half), rng.random_range(-half..half));
                if pts
                    .iter()
                    .zip(&radii)
                    .all(|(q, rq)| q.distance(p) >= r + rq + 0.02)
                {
                    pts.push(p);
                    break;
                }
            }
        }
        pts
    };
    let starts = place(&mut rng);
    let goals = place(&mut rng);
    starts
        .into_iter()
        .zip(goals)
        .zip(&radii)
        .map(|((position, goal), &radius)| AgentSpec {
            position,
            goal,
            radius,
            ..AgentSpec::default()
        })
        .collect()
}

/// A world of `specs` with `planner` and `dynamics` for all.
pub fn world(
    specs: &[AgentSpec],
    planner: PlannerKind,
    dynamics: DynamicsKind,
    threads: usize,
) -> World {
    let mut w = World::new(WorldConfig {
        threads,
        ..WorldConfig::default()
    })
    .unwrap();
    for s in specs {
        let mut s = s.clone();
        s.planner = planner;
        s.dynamics = dynamics;
        w.add_agent(s).unwrap();
    }
    w
}
