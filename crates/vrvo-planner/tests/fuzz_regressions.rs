//! Inputs that the fuzzers (`tests/fuzz_plan.rs`, `fuzz/fuzz_targets/plan.rs`) found to break a
//! planner, each pinned by a test named after the bug.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vrvo_geometry::{Aabb, Bounds, DVec2};
use vrvo_planner::{
    AgentState, Bvc, Command, DynamicsKind, Neighbour, Orca, OrcaConfig, PlanError, Planner,
    StaticObstacles, VRvo, VRvoConfig, MIN_POSITIVE,
};

fn still_agent() -> AgentState {
    AgentState {
        heading: 0.0,
        angular_speed: 0.0,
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
        Command::Unicycle {
            speed,
            angular_speed,
        } => speed.is_finite() && angular_speed.is_finite(),
        Command::Brake => true,
    }
}

/// ORCA's double-integrator tracking `clamp((v_orca - v)/dt, a_max)` divided by a time step of
/// 2.2e-308 s: the quotient overflowed to infinity and clamping it gave NaN. Time steps below
/// `MIN_POSITIVE` are now refused, and at `MIN_POSITIVE` the acceleration is finite.
#[test]
fn orca_double_integrator_with_a_tiny_time_step_returns_a_finite_acceleration_or_an_error() {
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
    let obstacles = StaticObstacles::new();
    assert!(matches!(
        orca.plan(&agent, &[neighbour], &obstacles, &[], f64::MIN_POSITIVE),
        Err(PlanError::OutOfRange { .. })
    ));
    let (command, _) = orca
        .plan(&agent, &[neighbour], &obstacles, &[], MIN_POSITIVE)
        .unwrap();
    assert!(finite(command), "{command:?}");
    let Command::Acceleration(u) = command else {
        panic!("ORCA DI commands an acceleration, got {command:?}")
    };
    // Any change of velocity within 1e-6 s needs more than a_max: full a_max.
    assert!((u.length() - agent.max_accel).abs() < 1e-12, "{u:?}");
}

/// Found by `tests/fuzz_plan.rs`: a radius of `f64::MAX` (finite, so it passed validation) made
/// ORCA's squared combined radius infinite and its velocity NaN; a neighbour 1e300 m away, a
/// horizon of 1e300 s or a workspace corner at `f64::MAX` overflow the same way. Magnitudes
/// beyond `MAX_MAGNITUDE` are refused, by every planner.
#[test]
fn finite_but_huge_inputs_are_refused_with_out_of_range_not_planned_into_nan() {
    let obstacles = StaticObstacles::new();
    let huge_radius = AgentState {
        radius: f64::MAX,
        ..still_agent()
    };
    let far = Neighbour {
        position: DVec2::new(1e300, 0.0),
        velocity: DVec2::ZERO,
        radius: 0.25,
        max_accel: 1.0,
    };
    let mut planners: Vec<Box<dyn Planner>> = vec![
        Box::new(Orca::new(OrcaConfig::default()).unwrap()),
        Box::new(VRvo::new(VRvoConfig::default()).unwrap()),
        Box::new(Bvc::new(VRvoConfig::default()).unwrap()),
    ];
    for p in &mut planners {
        for (agent, neighbours) in [(huge_radius, vec![]), (still_agent(), vec![far])] {
            let result = p.plan(&agent, &neighbours, &obstacles, &[], 0.1);
            assert!(
                matches!(result, Err(PlanError::OutOfRange { .. })),
                "{result:?}"
            );
        }
    }
    assert!(matches!(
        Orca::new(OrcaConfig {
            time_horizon: 1e300,
            ..OrcaConfig::default()
        }),
        Err(PlanError::OutOfRange { .. })
    ));
    let corner = Aabb::new(DVec2::ZERO, DVec2::splat(f64::MAX)).unwrap();
    assert!(matches!(
        VRvo::new(VRvoConfig {
            bounds: Bounds::Workspace(corner),
            ..VRvoConfig::default()
        }),
        Err(PlanError::OutOfRange { .. })
    ));
    assert!(matches!(
        StaticObstacles::from_polygons(&[[DVec2::ZERO, DVec2::new(1e7, 0.0), DVec2::ONE]]),
        Err(PlanError::OutOfRange { .. })
    ));
    let message = huge_radius.validate().unwrap_err().to_string();
    assert!(message.contains("agent radius"), "{message}");
}

/// Found by `tests/fuzz_plan.rs`: ORCA with the clarabel cross-check solver (not the default
/// incremental LP, which solves this scene) stops with `MaxIterations` on a valid scene in which
/// the agent touches a moving obstacle next to a static triangle. The planner returns a clear
/// error (`VoError::ClarabelStatus`), not a panic or a NaN, but a valid scene should be solved.
/// Ignored until the solver is tuned (its owner decides); run with `--ignored`.
#[test]
#[ignore = "known limitation of the clarabel cross-check: MaxIterations on a valid scene"]
fn clarabel_orca_solves_a_touching_scene_that_hits_its_iteration_limit() {
    use vrvo_planner::{MovingObstacle, OrcaSolverKind};
    let agent = AgentState {
        heading: 0.0,
        angular_speed: 0.0,
        position: DVec2::new(4.576233878622262, 3.8475939379364847),
        velocity: DVec2::new(0.0, 5.145227630769714),
        radius: 0.40265016789893227,
        max_speed: 1.0162461847995257,
        max_accel: 0.1,
        goal: DVec2::new(2.33663494874306, 6.599369124565328),
    };
    let neighbour = Neighbour {
        position: DVec2::new(0.0, 8.376018262765177),
        velocity: DVec2::new(-7.464684441402138, 9.455481481191466),
        radius: 0.05,
        max_accel: 0.1,
    };
    let moving = MovingObstacle {
        position: DVec2::new(4.060977724892625, 3.8183332390610096),
        velocity: DVec2::new(0.0, -6.721850657652028),
        radius: 0.1134361557787184,
        max_accel: 0.1,
    };
    let obstacles = StaticObstacles::from_polygons(&[[
        DVec2::new(0.0, 0.0),
        DVec2::new(0.0, 2.530259447418626),
        DVec2::new(5.714042546577891, 7.146018561867517),
    ]])
    .unwrap();
    let config = OrcaConfig {
        time_horizon: 2.4045454925894894,
        time_horizon_obst: 2.4045454925894894,
        ..OrcaConfig::default()
    };
    let dt = 0.390233891649194;
    let mut lp = Orca::new(config).unwrap();
    assert!(lp
        .plan(&agent, &[neighbour], &obstacles, &[moving], dt)
        .is_ok());
    let mut clarabel = Orca::new(OrcaConfig {
        solver: OrcaSolverKind::Clarabel,
        ..config
    })
    .unwrap();
    let result = clarabel.plan(&agent, &[neighbour], &obstacles, &[moving], dt);
    assert!(result.is_ok(), "{result:?}");
}

/// Found by `tests/fuzz_plan.rs` (300,000 cases): when ORCA's program is infeasible, RVO2's 3-D
/// fallback (`linearProgram3`, ported exactly) returns a velocity 1.03e-9 times faster than
/// `max_speed` here: the agent slightly overlaps a neighbour, the 0.01 s step makes the collision
/// lines' points tens of m/s long, and the disc intersection of a near-tangent line rounds
/// outwards. The simulator's single integrator clamps the speed, so it is harmless there, but a
/// robot taking the command as is would exceed its limit by that much. Ignored (a deviation of
/// the RVO2 port, its owner decides); run with `--ignored`.
#[test]
#[ignore = "known: RVO2's infeasible fallback exceeds max_speed by 1e-9 relative"]
fn orca_infeasible_fallback_stays_within_max_speed() {
    use vrvo_planner::{Fallback, MovingObstacle};
    let agent = AgentState {
        heading: 0.0,
        angular_speed: 0.0,
        position: DVec2::new(-0.07244048437458166, 2.7384249749296514),
        velocity: DVec2::new(2.149721221736635, -7.659388407628053),
        radius: 0.22036435272805704,
        max_speed: 1.6425387672907652,
        max_accel: 0.1,
        goal: DVec2::ZERO,
    };
    let neighbour = Neighbour {
        position: DVec2::new(0.389903721318342, 2.8544066592158095),
        velocity: DVec2::new(-2.023638582144441, -5.558278466745325),
        radius: 0.25630425573012294,
        max_accel: 0.1,
    };
    let moving = MovingObstacle {
        position: DVec2::new(-0.3410222459202631, 2.495573655203202),
        velocity: DVec2::new(3.4303899829312385, 0.0),
        radius: 0.0995020009564166,
        max_accel: 0.1,
    };
    let mut orca = Orca::new(OrcaConfig {
        time_horizon: 0.2,
        time_horizon_obst: 0.2,
        ..OrcaConfig::default()
    })
    .unwrap();
    let (command, report) = orca
        .plan(
            &agent,
            &[neighbour],
            &StaticObstacles::new(),
            &[moving],
            0.01,
        )
        .unwrap();
    assert_eq!(report.fallback, Some(Fallback::OrcaInfeasible));
    let Command::Velocity(v) = command else {
        panic!("ORCA SI commands a velocity, got {command:?}")
    };
    assert!(
        v.length() <= agent.max_speed * (1.0 + 1e-12),
        "speed {} exceeds max_speed {} by {:e} relative",
        v.length(),
        agent.max_speed,
        v.length() / agent.max_speed - 1.0
    );
}
