//! The paper's per-agent claims, pinned on hand-built situations.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vrvo_dynamics::{Command, KinematicState, Limits};

use vrvo_geometry::{bvc, Bounds, DVec2, Disc};
use vrvo_planner::{
    AgentState, BlockedFallback, Bvc, DiCell, DynamicsKind, Fallback, MovingObstacle, Neighbour,
    Orca, OrcaConfig, PlanError, Planner, StaticObstacles, VRvo, VRvoConfig, BVC_MARGIN,
};

const DT: f64 = 0.1;

fn agent(x: f64, y: f64, gx: f64, gy: f64) -> AgentState {
    AgentState {
        heading: 0.0,
        angular_speed: 0.0,
        position: DVec2::new(x, y),
        velocity: DVec2::ZERO,
        radius: 0.25,
        max_speed: 2.0,
        max_accel: 1.0,
        goal: DVec2::new(gx, gy),
    }
}

fn neighbour(x: f64, y: f64, vx: f64, vy: f64) -> Neighbour {
    Neighbour {
        position: DVec2::new(x, y),
        velocity: DVec2::new(vx, vy),
        radius: 0.25,
        max_accel: 1.0,
    }
}

fn vrvo(dynamics: DynamicsKind) -> VRvo {
    VRvo::new(VRvoConfig {
        dynamics,
        ..VRvoConfig::default()
    })
    .unwrap()
}

fn limits(a: &AgentState) -> Limits {
    Limits::new(a.max_speed, a.max_accel).unwrap()
}

fn step(a: &mut AgentState, cmd: &Command, dynamics: DynamicsKind) {
    let s = KinematicState::with_heading(a.position, a.velocity, a.heading);
    let next = dynamics
        .motion(&s, cmd, &limits(a), DT)
        .unwrap()
        .end_state();
    a.position = next.position;
    a.velocity = next.velocity;
    a.heading = next.heading;
}

#[test]
fn head_on_neighbour_makes_vrvo_deviate_while_staying_in_its_cell() {
    // Moving at full speed towards a neighbour 3 m ahead that comes straight at it.
    let mut a = agent(0.0, 0.0, 10.0, 0.0);
    a.velocity = DVec2::new(2.0, 0.0);
    let nbs = [neighbour(3.0, 0.0, -2.0, 0.0)];
    let (cmd, report) = vrvo(DynamicsKind::Single)
        .plan(&a, &nbs, &StaticObstacles::new(), &[], DT)
        .unwrap();
    let Command::Velocity(v) = cmd else {
        panic!("single integrator commands a velocity")
    };
    assert!(v.y < -0.1, "deviates to its right (negative y): {v:?}");
    assert!(report.p_rvo.is_some() && report.p_rvo != report.p_goal);
    let cell = bvc(
        &Disc::new(a.position, a.radius),
        &[Disc::new(nbs[0].position, 0.25)],
        &[],
        &Bounds::Local { half_extent: 5.0 },
    )
    .unwrap();
    assert!(cell.contains(a.position + v * DT, 0.0));
}

#[test]
fn without_neighbours_the_goal_direction_is_kept() {
    let a = agent(0.0, 0.0, 10.0, 0.0);
    let (cmd, report) = vrvo(DynamicsKind::Single)
        .plan(&a, &[], &StaticObstacles::new(), &[], DT)
        .unwrap();
    assert_eq!(cmd, Command::Velocity(DVec2::new(2.0, 0.0)));
    assert_eq!(report.p_rvo, report.p_goal);
    assert_eq!(report.fallback, None);
}

#[test]
fn goal_inside_the_cell_is_reached_exactly_without_overshoot() {
    let mut a = agent(0.0, 0.0, 1.05, 0.3);
    let mut planner = vrvo(DynamicsKind::Single);
    let goal = a.goal;
    let mut last = a.position.distance(goal);
    for _ in 0..20 {
        let (cmd, report) = planner
            .plan(&a, &[], &StaticObstacles::new(), &[], DT)
            .unwrap();
        assert!(report.goal_in_cell);
        step(&mut a, &cmd, DynamicsKind::Single);
        let d = a.position.distance(goal);
        assert!(d <= last + 1e-15, "never moves away from the goal");
        last = d;
    }
    assert_eq!(a.position, goal, "lands exactly on the goal");
}

#[test]
fn double_integrator_brakes_onto_a_goal_in_its_cell_without_passing_it() {
    let mut a = agent(0.0, 0.0, 2.0, 0.0);
    let mut planner = vrvo(DynamicsKind::Double);
    for _ in 0..300 {
        let (cmd, _) = planner
            .plan(&a, &[], &StaticObstacles::new(), &[], DT)
            .unwrap();
        step(&mut a, &cmd, DynamicsKind::Double);
        assert!(
            a.position.x <= 2.0 + 1e-9,
            "passed the goal: {:?}",
            a.position
        );
    }
    assert!(
        a.position.distance(a.goal) < 0.05,
        "arrived: {:?}",
        a.position
    );
    assert!(a.velocity.length() < 0.05);
}

/// An agent ringed by six neighbours rushing at it: every direction leads into some cone.
fn surrounded() -> (AgentState, Vec<Neighbour>) {
    let a = agent(0.0, 0.0, 5.0, 0.0);
    let nbs = (0..6)
        .map(|k| {
            let u = DVec2::from_angle(k as f64 * std::f64::consts::TAU / 6.0 + 0.3);
            neighbour(1.2 * u.x, 1.2 * u.y, -2.0 * u.x, -2.0 * u.y)
        })
        .collect();
    (a, nbs)
}

#[test]
fn all_blocked_falls_back_to_the_cell_point_nearest_the_goal() {
    let (a, nbs) = surrounded();
    let (cmd, report) = vrvo(DynamicsKind::Single)
        .plan(&a, &nbs, &StaticObstacles::new(), &[], DT)
        .unwrap();
    assert_eq!(report.fallback, Some(Fallback::AllBlocked));
    assert!(report.free_arcs.is_empty());
    let Command::Velocity(v) = cmd else { panic!() };
    assert!(
        report.cell.contains(a.position + v * DT, 0.0),
        "stays inside"
    );
    assert_eq!(report.target, report.cell.closest_point(a.goal));
}

#[test]
fn all_blocked_with_the_stop_rule_keeps_the_agent_still() {
    let (a, nbs) = surrounded();
    let mut planner = VRvo::new(VRvoConfig {
        blocked_fallback: BlockedFallback::Stop,
        ..VRvoConfig::default()
    })
    .unwrap();
    let (cmd, report) = planner
        .plan(&a, &nbs, &StaticObstacles::new(), &[], DT)
        .unwrap();
    assert_eq!(report.fallback, Some(Fallback::AllBlocked));
    assert_eq!(cmd, Command::Brake);
}

#[test]
fn squeezed_agent_with_a_degenerate_cell_holds_still() {
    let a = agent(0.0, 0.0, 0.0, 5.0);
    let nbs = [
        neighbour(0.5, 0.0, 0.0, 0.0),
        neighbour(-0.5, 0.0, 0.0, 0.0),
    ];
    let (cmd, report) = vrvo(DynamicsKind::Single)
        .plan(&a, &nbs, &StaticObstacles::new(), &[], DT)
        .unwrap();
    assert_eq!(report.fallback, Some(Fallback::DegenerateCell));
    assert_eq!(cmd, Command::Brake);
}

#[test]
fn overlapping_neighbour_gives_no_cell_and_a_brake() {
    let a = agent(0.0, 0.0, 5.0, 0.0);
    let nbs = [neighbour(0.3, 0.0, 0.0, 0.0)];
    for dynamics in [DynamicsKind::Single, DynamicsKind::Double] {
        let (cmd, report) = vrvo(dynamics)
            .plan(&a, &nbs, &StaticObstacles::new(), &[], DT)
            .unwrap();
        assert!(matches!(report.fallback, Some(Fallback::NoCell(_))));
        assert_eq!(cmd, Command::Brake);
    }
}

#[test]
fn invalid_input_is_an_error_not_a_panic() {
    let mut p = vrvo(DynamicsKind::Single);
    let none = StaticObstacles::new();
    let mut a = agent(0.0, 0.0, 5.0, 0.0);
    a.position.x = f64::NAN;
    assert!(matches!(
        p.plan(&a, &[], &none, &[], DT),
        Err(PlanError::NonFinite { .. })
    ));
    let mut a = agent(0.0, 0.0, 5.0, 0.0);
    a.radius = 0.0;
    assert!(matches!(
        p.plan(&a, &[], &none, &[], DT),
        Err(PlanError::BadParameter { .. })
    ));
    let a = agent(0.0, 0.0, 5.0, 0.0);
    assert!(p.plan(&a, &[], &none, &[], 0.0).is_err());
    assert!(p
        .plan(
            &a,
            &[neighbour(f64::INFINITY, 0.0, 0.0, 0.0)],
            &none,
            &[],
            DT
        )
        .is_err());
    let mut orca = Orca::new(OrcaConfig::default()).unwrap();
    assert!(orca.plan(&a, &[], &none, &[], f64::NAN).is_err());
    assert!(VRvo::new(VRvoConfig {
        time_horizon: -1.0,
        ..VRvoConfig::default()
    })
    .is_err());
}

#[test]
fn moving_obstacle_gets_a_plain_velocity_obstacle_and_its_stopping_room() {
    let a = agent(0.0, 0.0, 10.0, 0.0);
    // An obstacle 2 m ahead, coming at 1 m/s: it needs 0.5 m to stop at 1 m/s².
    let o = [MovingObstacle {
        position: DVec2::new(2.0, 0.0),
        velocity: DVec2::new(-1.0, 0.0),
        radius: 0.25,
        max_accel: 1.0,
    }];
    let (cmd, report) = vrvo(DynamicsKind::Single)
        .plan(&a, &[], &StaticObstacles::new(), &o, DT)
        .unwrap();
    let right = report
        .cell
        .vertices()
        .iter()
        .map(|v| v.x)
        .fold(f64::MIN, f64::max);
    assert!(
        (right - (0.75 - 0.5)).abs() < 1e-12,
        "half the gap minus the stopping distance"
    );
    let Command::Velocity(v) = cmd else { panic!() };
    assert!(v.y.abs() > 0.1, "steers out of the obstacle's cone: {v:?}");
}

#[test]
fn double_integrator_braking_segment_variant_brakes_before_a_wall_of_neighbours() {
    // Fast towards a standing line of agents 3 m ahead, goal behind them.
    let mut a = agent(0.0, 0.0, 6.0, 0.0);
    a.velocity = DVec2::new(2.0, 0.0);
    let wall: Vec<Neighbour> = (-6..=6)
        .map(|k| neighbour(3.0, 0.5 * k as f64, 0.0, 0.0))
        .collect();
    let mut planner = VRvo::new(VRvoConfig {
        dynamics: DynamicsKind::Double,
        di_cell: DiCell::BrakingSegments,
        ..VRvoConfig::default()
    })
    .unwrap();
    for _ in 0..100 {
        let (cmd, report) = planner
            .plan(&a, &wall, &StaticObstacles::new(), &[], DT)
            .unwrap();
        // Whatever it does, braking from the next state stays in the current cell.
        step(&mut a, &cmd, DynamicsKind::Double);
        let stop = vrvo_dynamics::stopping_point(&KinematicState::new(a.position, a.velocity), 1.0);
        assert!(report.cell.contains(a.position, 1e-9) && report.cell.contains(stop, 1e-9));
        // It may slide along the wall towards the gaps between its agents, never into one.
        let clearance = wall
            .iter()
            .map(|n| a.position.distance(n.position) - (a.radius + n.radius))
            .fold(f64::INFINITY, f64::min);
        assert!(
            clearance >= -1e-9,
            "never touches the wall: {:?}, clearance {clearance}",
            a.position
        );
    }
}

#[test]
fn orca_head_on_pair_swerves_right_and_double_integrator_tracks_with_bounded_acceleration() {
    let mut a = agent(0.0, 0.0, 10.0, 0.0);
    a.velocity = DVec2::new(1.0, 0.0);
    let nbs = [neighbour(2.0, 0.0, -1.0, 0.0)];
    let mut orca = Orca::new(OrcaConfig::default()).unwrap();
    let (cmd, report) = orca
        .plan(&a, &nbs, &StaticObstacles::new(), &[], DT)
        .unwrap();
    let Command::Velocity(v) = cmd else { panic!() };
    assert!(v.y < 0.0, "right-hand side: {v:?}");
    assert_eq!(report.fallback, None);
    let mut orca = Orca::new(OrcaConfig {
        dynamics: DynamicsKind::Double,
        ..OrcaConfig::default()
    })
    .unwrap();
    let (cmd, _) = orca
        .plan(&a, &nbs, &StaticObstacles::new(), &[], DT)
        .unwrap();
    let Command::Acceleration(u) = cmd else {
        panic!()
    };
    assert!(u.length() <= 1.0 + 1e-12);
    assert!((a.velocity + u * DT - v).length() <= (a.velocity - v).length());
}

#[test]
fn bvc_heads_for_the_cell_point_nearest_the_goal_inside_the_margin() {
    let a = agent(0.0, 0.0, 5.0, 0.0);
    let nbs = [neighbour(1.0, 0.0, 0.0, 0.0)];
    let mut p = Bvc::new(VRvoConfig::default()).unwrap();
    let (cmd, report) = p.plan(&a, &nbs, &StaticObstacles::new(), &[], DT).unwrap();
    // Half the free gap 1 - 0.25 - (0.25 + margin): the neighbour does the same on its side, so
    // the two cells stand the whole margin apart.
    let x = report.target.map(|t| t.x).unwrap();
    assert!((x - (0.25 - BVC_MARGIN / 2.0)).abs() <= 1e-15, "{x}");
    assert_eq!(cmd, Command::Velocity(DVec2::new(2.0, 0.0)));
}

#[test]
fn static_obstacle_bounds_the_cell() {
    let wall = StaticObstacles::from_polygons(&[vec![
        DVec2::new(1.0, -2.0),
        DVec2::new(2.0, -2.0),
        DVec2::new(2.0, 2.0),
        DVec2::new(1.0, 2.0),
    ]])
    .unwrap();
    let a = agent(0.0, 0.0, 5.0, 0.0);
    let (_, report) = vrvo(DynamicsKind::Single)
        .plan(&a, &[], &wall, &[], DT)
        .unwrap();
    let right = report
        .cell
        .vertices()
        .iter()
        .map(|v| v.x)
        .fold(f64::MIN, f64::max);
    assert!((right - 0.75).abs() < 1e-12);
    let mut orca = Orca::new(OrcaConfig::default()).unwrap();
    let (cmd, _) = orca
        .plan(&agent(0.5, 0.0, 5.0, 0.0), &[], &wall, &[], DT)
        .unwrap();
    let Command::Velocity(v) = cmd else { panic!() };
    assert!(
        0.5 + 0.25 + v.x * DT <= 1.0 + 1e-9,
        "ORCA keeps off the wall: {v:?}"
    );
}
