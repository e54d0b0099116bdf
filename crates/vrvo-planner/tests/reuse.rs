//! `Planner::plan_into` with one report reused across calls gives exactly what `Planner::plan`
//! gives with a new report each time: nothing of one call survives in the next.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vrvo_geometry::DVec2;
use vrvo_planner::{
    AgentState, Bvc, DiCell, DynamicsKind, Neighbour, Orca, OrcaConfig, PlanReport, Planner,
    StaticObstacles, VRvo, VRvoConfig,
};

fn agent(x: f64, goal: DVec2) -> AgentState {
    AgentState {
        heading: 0.0,
        angular_speed: 0.0,
        position: DVec2::new(x, 0.0),
        velocity: DVec2::new(1.0, 0.0),
        radius: 0.25,
        max_speed: 2.0,
        max_accel: 1.0,
        goal,
    }
}

fn neighbour(x: f64, y: f64) -> Neighbour {
    Neighbour {
        position: DVec2::new(x, y),
        velocity: DVec2::new(-1.0, 0.0),
        radius: 0.25,
        max_accel: 1.0,
    }
}

/// Calls that take different paths, in an order where each leaves something the next must
/// clear: a deviation around a head-on neighbour (free arcs, `p_goal`, `p_rvo`), a goal inside
/// the cell, an overlap (no cell: a fallback), and the deviation again.
fn calls() -> Vec<(AgentState, Vec<Neighbour>)> {
    let far = DVec2::new(10.0, 0.0);
    vec![
        (
            agent(0.0, far),
            vec![neighbour(3.0, 0.0), neighbour(2.0, 1.5)],
        ),
        (agent(0.0, DVec2::new(0.3, 0.1)), vec![neighbour(3.0, 0.0)]),
        (agent(0.0, far), vec![neighbour(0.3, 0.0)]),
        (
            agent(0.0, far),
            vec![neighbour(3.0, 0.0), neighbour(2.0, 1.5)],
        ),
    ]
}

fn planners() -> Vec<Box<dyn Planner>> {
    let vrvo = |dynamics, di_cell| -> Box<dyn Planner> {
        Box::new(
            VRvo::new(VRvoConfig {
                dynamics,
                di_cell,
                ..VRvoConfig::default()
            })
            .unwrap(),
        )
    };
    vec![
        vrvo(DynamicsKind::Single, DiCell::BrakingSegments),
        vrvo(DynamicsKind::Double, DiCell::BrakingSegments),
        vrvo(DynamicsKind::Double, DiCell::Paper),
        Box::new(Orca::new(OrcaConfig::default()).unwrap()), // index 3
        Box::new(Bvc::new(VRvoConfig::default()).unwrap()),
    ]
}

#[test]
fn a_reused_report_equals_a_fresh_one_on_every_planner_and_path() {
    let obstacles = StaticObstacles::new();
    for (k, (mut reusing, mut fresh)) in planners().into_iter().zip(planners()).enumerate() {
        let mut report = PlanReport::default();
        let mut fallbacks = 0;
        for (i, (a, nbs)) in calls().iter().enumerate() {
            let command = reusing
                .plan_into(a, nbs, &obstacles, &[], 0.1, &mut report)
                .unwrap();
            let (expected_command, expected) = fresh.plan(a, nbs, &obstacles, &[], 0.1).unwrap();
            assert_eq!(command, expected_command, "planner {k}, call {i}");
            assert_eq!(report, expected, "planner {k}, call {i}");
            fallbacks += usize::from(report.fallback.is_some());
        }
        // For the planners with cells the sequence visits a fallback and the main rule, so stale
        // fields would show (ORCA solves every one of these programs: it has no fallback here).
        let orca = k == 3;
        assert!(
            orca || (fallbacks >= 1 && fallbacks < calls().len()),
            "planner {k}"
        );
    }
}

#[test]
fn reset_gives_the_default_report() {
    let mut report = PlanReport::default();
    let (a, nbs) = &calls()[0];
    VRvo::new(VRvoConfig::default())
        .unwrap()
        .plan_into(a, nbs, &StaticObstacles::new(), &[], 0.1, &mut report)
        .unwrap();
    assert!(report.p_rvo.is_some() && !report.free_arcs.is_empty());
    report.reset();
    assert_eq!(report, PlanReport::default());
}
