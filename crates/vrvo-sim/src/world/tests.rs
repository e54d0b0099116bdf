//! Tests of the parent module.

use super::*;
use vrvo_scenario::PlannerKind;

/// After every step of `w`, each agent's neighbours are those of a search of the world's tree
/// over the whole range, from the positions the step planned from.
fn assert_neighbours_are_rvo2s(w: &mut World, steps: usize) {
    for step in 0..steps {
        let positions: Vec<DVec2> = w.agents.iter().map(|a| a.position).collect();
        w.step().unwrap();
        for (i, a) in w.agents.iter().enumerate() {
            let mut full = AgentNeighbors::new(a.spec.max_neighbors);
            let range_sq = a.spec.neighbor_dist * a.spec.neighbor_dist;
            w.index.tree().query(&positions, i, range_sq, &mut full);
            assert_eq!(a.nearest, full, "agent {i} at step {step}");
        }
    }
}

#[test]
fn neighbours_searched_near_last_steps_are_rvo2s_over_the_whole_range() {
    // A random crowd (no ties), and a square lattice at rest with every distance repeated
    // (the ties RVO2's tree order decides), with ORCA and V-RVO.
    for planner in [PlannerKind::Orca, PlannerKind::Vrvo] {
        let mut w = crate::crowd_world(400, planner, 1).unwrap();
        assert_neighbours_are_rvo2s(&mut w, 10);
        let mut w = World::new(WorldConfig::default()).unwrap();
        w.add_agents(
            (0..100)
                .map(|k| AgentSpec {
                    position: DVec2::new((k % 10) as f64, (k / 10) as f64),
                    goal: DVec2::new((k % 10) as f64, (k / 10) as f64),
                    planner,
                    ..AgentSpec::default()
                })
                .collect(),
        )
        .unwrap();
        assert_neighbours_are_rvo2s(&mut w, 3);
    }
}

#[test]
fn path_length_is_exact_for_straight_motions_and_close_for_curved_ones() {
    let start = DVec2::new(1.0, 2.0);
    let linear = StepMotion::Linear {
        start,
        velocity: DVec2::new(3.0, 4.0),
        duration: 0.1,
    };
    assert!((path_length(&linear) - 0.5).abs() < 1e-15);
    // 2 m/s braking at 4 m/s² stops after 0.5 m, within the 1 s step.
    let braking = StepMotion::Braking {
        start,
        velocity: DVec2::new(0.0, -2.0),
        decel: 4.0,
        duration: 1.0,
    };
    assert!((path_length(&braking) - 0.5).abs() < 1e-15);
    // Accelerating across the velocity: 16 chords fall short of the arc length (Simpson's
    // rule on 10,000 pieces) by less than 1e-3 m.
    let curved = StepMotion::ConstantAcceleration {
        start,
        velocity: DVec2::new(1.0, 0.0),
        accel: DVec2::new(0.0, 2.0),
        duration: 1.0,
    };
    let n = 10_000;
    let exact: f64 = (0..n)
        .map(|k| {
            let speed = |t: f64| DVec2::new(1.0, 2.0 * t).length();
            let (t0, t1) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
            (t1 - t0) / 6.0 * (speed(t0) + 4.0 * speed(0.5 * (t0 + t1)) + speed(t1))
        })
        .sum();
    let got = path_length(&curved);
    assert!(got <= exact && exact - got < 1e-3, "{got} against {exact}");
}
