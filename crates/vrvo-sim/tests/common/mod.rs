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

/// Which agent-steps of a safety suite must lie in the cell their planner reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellRule {
    /// Every step has a cell (without a collision none can be empty), and none leaves it but an
    /// agent holding still in a degenerate one, whose point the polygon places up to 2.3e-9 m
    /// beside it (`tests/safety_si.rs`): single integrators and differential drives.
    EveryStepInItsCell,
    /// No step leaves its cell; a step may have none (the agent brakes when its braking room is
    /// lost): double integrators.
    NoStepOutOfItsCell,
}

/// Asserts, scene by scene, what every safety suite pins: no collision between agents or with a
/// static obstacle, none at fault with anyone (moving obstacles included), and the cells of
/// `rule`; each failure names its seed.
pub fn assert_safety_guarantees(outcomes: &[vrvo_sim::safety::SceneOutcome], rule: CellRule) {
    for o in outcomes {
        let m = &o.metrics;
        assert_eq!(m.collisions, 0, "seed {}: {:?}", o.seed, o.collisions);
        assert_eq!(
            m.obstacle_collisions, 0,
            "seed {}: {:?}",
            o.seed, o.collisions
        );
        assert_eq!(
            m.at_fault_collisions, 0,
            "seed {}: {:?}",
            o.seed, o.at_fault
        );
        match rule {
            CellRule::EveryStepInItsCell => {
                for v in &o.cell_violations {
                    assert!(
                        v.held_still_in_a_degenerate_cell(),
                        "seed {}: a step left its cell: {v:?}",
                        o.seed
                    );
                }
                assert_eq!(o.cell_less_steps, 0, "seed {}", o.seed);
                assert_eq!(o.cell_checks, o.agent_steps, "seed {}", o.seed);
            }
            CellRule::NoStepOutOfItsCell => assert!(
                o.cell_violations.is_empty(),
                "seed {}: {} agent-steps left their cell, first {:?}",
                o.seed,
                o.cell_violations.len(),
                o.cell_violations[0]
            ),
        }
    }
}
