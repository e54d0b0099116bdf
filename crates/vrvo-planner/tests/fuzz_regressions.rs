//! Inputs that the fuzzers (`tests/fuzz_plan.rs`, `fuzz/fuzz_targets/plan.rs`) found to break a
//! planner, each pinned by a test named after the bug.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vrvo_geometry::DVec2;
use vrvo_planner::{
    AgentState, Command, DynamicsKind, Neighbour, Orca, OrcaConfig, Planner, StaticObstacles,
};

fn still_agent() -> AgentState {
    AgentState {
        position: DVec2::ZERO,
        velocity: DVec2::ZERO,
        radius: 0.25,
        max_speed: 0.1,
        max_accel: 0.1,
        goal: DVec2::ZERO,
    }
}

fn finite(c: Command) -> bool {
    match c {
        Command::Velocity(v) | Command::Acceleration(v) => v.is_finite(),
        Command::Brake => true,
    }
}

/// ORCA's double-integrator tracking `clamp((v_orca - v)/dt, a_max)` divided by a time step of
/// 2.2e-308 s: the quotient overflowed to infinity and clamping it gave NaN.
#[test]
fn orca_double_integrator_with_a_tiny_time_step_returns_a_finite_acceleration() {
    let mut orca = Orca::new(OrcaConfig {
        dynamics: DynamicsKind::Double,
        ..OrcaConfig::default()
    })
    .unwrap();
    let agent = AgentState {
        goal: DVec2::new(0.0, 1.0),
        ..still_agent()
    };
    let neighbour = Neighbour {
        position: DVec2::new(0.0, 1.0),
        velocity: DVec2::new(0.0, -1.0),
        radius: 0.25,
        max_accel: 1.0,
    };
    let (command, _) = orca
        .plan(
            &agent,
            &[neighbour],
            &StaticObstacles::new(),
            &[],
            f64::MIN_POSITIVE,
        )
        .unwrap();
    assert!(finite(command), "{command:?}");
    let Command::Acceleration(u) = command else {
        panic!("ORCA DI commands an acceleration, got {command:?}")
    };
    // Any change of velocity within 2e-308 s needs more than a_max: full a_max.
    assert!((u.length() - agent.max_accel).abs() < 1e-12, "{u:?}");
}
