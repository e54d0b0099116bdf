//! One planning call of each planner on the same input: an agent of RVO2's circle-25 run at step
//! 25 (a dense crowd) with its 5, 10 and 20 nearest neighbours. Agent 16, because every planner
//! takes its main path there (checked before timing: no fallback); for several other agents of
//! that state (ORCA's velocities) the braking-segment cell is empty and V-RVO DI only brakes,
//! which would time an early exit. V-RVO (single integrator; double
//! integrator with braking-segment cells and with the paper's cells), ORCA (incremental LP and
//! clarabel) and BVC, and the three for a differential drive facing the way it moves, all in one run so that their ratios hold on a noisy machine. Each call is
//! `Planner::plan_into` with one reused report, as the simulator calls it.
//!
//! Run: `cargo bench -p vrvo-benches --bench planner` (add `-- --quick` for a short run).
#![allow(clippy::unwrap_used, clippy::expect_used)] // benchmark set-up, not library code

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use vrvo_benches::planner_input;
use vrvo_planner::{
    Bvc, DiCell, DynamicsKind, Orca, OrcaConfig, OrcaSolverKind, PlanReport, Planner,
    StaticObstacles, VRvo, VRvoConfig,
};

fn planners() -> Vec<(&'static str, Box<dyn Planner>)> {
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
    let orca = |dynamics, solver| -> Box<dyn Planner> {
        Box::new(
            Orca::new(OrcaConfig {
                dynamics,
                solver,
                ..OrcaConfig::default()
            })
            .unwrap(),
        )
    };
    vec![
        (
            "vrvo_si",
            vrvo(DynamicsKind::Single, DiCell::BrakingSegments),
        ),
        (
            "vrvo_di_segments",
            vrvo(DynamicsKind::Double, DiCell::BrakingSegments),
        ),
        ("vrvo_di_paper", vrvo(DynamicsKind::Double, DiCell::Paper)),
        (
            "orca_si_incremental",
            orca(DynamicsKind::Single, OrcaSolverKind::Incremental),
        ),
        (
            "orca_di_incremental",
            orca(DynamicsKind::Double, OrcaSolverKind::Incremental),
        ),
        (
            "orca_si_clarabel",
            orca(DynamicsKind::Single, OrcaSolverKind::Clarabel),
        ),
        ("bvc_si", Box::new(Bvc::new(VRvoConfig::default()).unwrap())),
        (
            "vrvo_dd",
            vrvo(DynamicsKind::DifferentialDrive, DiCell::BrakingSegments),
        ),
        (
            "orca_dd_incremental",
            orca(DynamicsKind::DifferentialDrive, OrcaSolverKind::Incremental),
        ),
        (
            "bvc_dd",
            Box::new(
                Bvc::new(VRvoConfig {
                    dynamics: DynamicsKind::DifferentialDrive,
                    ..VRvoConfig::default()
                })
                .unwrap(),
            ),
        ),
    ]
}

fn plan(c: &mut Criterion) {
    let obstacles = StaticObstacles::new();
    let mut group = c.benchmark_group("plan");
    for k in [5, 10, 20] {
        let (mut agent, neighbours) = planner_input(25, 16, k);
        // A differential drive faces the way it moves; the integrators ignore the heading.
        agent.heading = agent.velocity.y.atan2(agent.velocity.x);
        assert_eq!(neighbours.len(), k);
        for (name, mut planner) in planners() {
            let (_, report) = planner
                .plan(&agent, &neighbours, &obstacles, &[], 0.1)
                .unwrap();
            assert_eq!(report.fallback, None, "{name} with {k} neighbours");
            let mut report = PlanReport::default();
            group.bench_with_input(BenchmarkId::new(name, k), &k, |b, _| {
                b.iter(|| {
                    planner
                        .plan_into(
                            black_box(&agent),
                            black_box(&neighbours),
                            &obstacles,
                            &[],
                            0.1,
                            &mut report,
                        )
                        .unwrap()
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, plan);
criterion_main!(benches);
