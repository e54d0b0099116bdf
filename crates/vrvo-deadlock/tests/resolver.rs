#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The resolver on its own, driven by a small loop: every agent's "planner" wants to stay where it
//! is (a blocked agent), the resolver decides, and the dynamics move them. Every step checks the
//! motions in continuous time.

use proptest::prelude::*;
use vrvo_deadlock::{
    AgentInput, Cause, DeadlockError, DeadlockParams, Directive, DynamicsKind, Environment, Mode,
    ModeChange, Resolver, SpeedTest,
};
use vrvo_dynamics::{Command, KinematicState, Limits, StepMotion};
use vrvo_geometry::{bvc, Aabb, Bounds, ConvexPolygon, DVec2, Disc};

const DT: f64 = 0.1;

#[derive(Clone)]
struct Body {
    state: KinematicState,
    goal: DVec2,
    radius: f64,
    takes_part: bool,
    /// Velocity the body's own "planner" asks for each step (a scripted body).
    script: Option<Vec<DVec2>>,
}

fn body(x: f64, y: f64, goal: DVec2) -> Body {
    Body {
        state: KinematicState::new(DVec2::new(x, y), DVec2::ZERO),
        goal,
        radius: 0.25,
        takes_part: true,
        script: None,
    }
}

/// A body at its goal.
fn arrived(x: f64, y: f64) -> Body {
    body(x, y, DVec2::new(x, y))
}

struct Loop {
    bodies: Vec<Body>,
    dynamics: DynamicsKind,
    limits: Limits,
    resolver: Resolver,
    walls: Option<Aabb>,
    step: u64,
    events: Vec<ModeChange>,
    min_clearance: f64,
    max_speed_seen: f64,
    max_accel_seen: f64,
}

impl Loop {
    fn new(bodies: Vec<Body>, dynamics: DynamicsKind, params: DeadlockParams) -> Self {
        Self {
            bodies,
            dynamics,
            limits: Limits::new(2.0, 1.0).unwrap(),
            resolver: Resolver::new(params).unwrap(),
            walls: None,
            step: 0,
            events: Vec::new(),
            min_clearance: f64::INFINITY,
            max_speed_seen: 0.0,
            max_accel_seen: 0.0,
        }
    }

    fn planned(&self, i: usize) -> Command {
        let b = &self.bodies[i];
        match &b.script {
            Some(v) => Command::Velocity(v[self.step as usize % v.len()]),
            None => match self.dynamics {
                DynamicsKind::Single => Command::Velocity(DVec2::ZERO),
                DynamicsKind::Double | DynamicsKind::DifferentialDrive => Command::Brake,
            },
        }
    }

    /// One step; returns the directives.
    fn step(&mut self) -> Vec<Directive> {
        let n = self.bodies.len();
        let bounds = match self.walls {
            Some(w) => Bounds::Workspace(w),
            None => Bounds::Local { half_extent: 5.0 },
        };
        let cells: Vec<ConvexPolygon> = (0..n)
            .map(|i| {
                let others: Vec<Disc> = (0..n)
                    .filter(|&j| j != i)
                    .map(|j| Disc::new(self.bodies[j].state.position, self.bodies[j].radius))
                    .collect();
                let me = Disc::new(self.bodies[i].state.position, self.bodies[i].radius);
                bvc(&me, &others, &[], &bounds).unwrap().polygon
            })
            .collect();
        let neighbours: Vec<Vec<usize>> = (0..n)
            .map(|i| (0..n).filter(|&j| j != i).collect())
            .collect();
        let planned: Vec<Command> = (0..n).map(|i| self.planned(i)).collect();
        let inputs: Vec<AgentInput<'_>> = (0..n)
            .map(|i| {
                let b = &self.bodies[i];
                AgentInput {
                    id: i as u64,
                    position: b.state.position,
                    velocity: b.state.velocity,
                    goal: b.goal,
                    radius: b.radius,
                    limits: self.limits,
                    dynamics: self.dynamics,
                    heading: b.state.heading,
                    max_angular_speed: std::f64::consts::PI,
                    takes_part: b.takes_part,
                    cell: &cells[i],
                    neighbours: &neighbours[i],
                    command: planned[i],
                }
            })
            .collect();
        let env = Environment {
            static_obstacles: &[],
            walls: self.walls,
            dt: DT,
        };
        let directives = self
            .resolver
            .step(self.step, &inputs, &[], &env)
            .unwrap()
            .to_vec();
        drop(inputs);
        self.events.extend(self.resolver.take_events());
        let motions: Vec<StepMotion> = (0..n)
            .map(|i| {
                let cmd = directives[i].apply(planned[i]);
                if let (Command::Acceleration(a), DynamicsKind::Double) = (cmd, self.dynamics) {
                    self.max_accel_seen = self.max_accel_seen.max(a.length());
                }
                self.dynamics
                    .motion(&self.bodies[i].state, &cmd, &self.limits, DT)
                    .unwrap()
            })
            .collect();
        for i in 0..n {
            for j in i + 1..n {
                let (d, _) = motions[i].closest_approach(&motions[j]);
                let c = d - self.bodies[i].radius - self.bodies[j].radius;
                self.min_clearance = self.min_clearance.min(c);
            }
        }
        for (b, m) in self.bodies.iter_mut().zip(&motions) {
            b.state = m.end_state();
            let top = m.velocity_at(0.0).length().max(m.velocity_at(DT).length());
            self.max_speed_seen = self.max_speed_seen.max(top);
        }
        self.step += 1;
        directives
    }

    fn run(&mut self, steps: u64) {
        for _ in 0..steps {
            self.step();
        }
    }

    fn first(&self, agent: u64, cause: Cause) -> Option<&ModeChange> {
        self.events
            .iter()
            .find(|e| e.agent == agent && e.cause == cause)
    }
}

fn params_with(test: SpeedTest) -> DeadlockParams {
    DeadlockParams {
        single_integrator_test: test,
        double_integrator_test: test,
        ..DeadlockParams::default()
    }
}

/// Agent 0 touches an arrived agent 1 on the way to its goal beyond it.
fn blocked_pair() -> Vec<Body> {
    vec![body(0.0, 0.0, DVec2::new(3.0, 0.0)), arrived(0.5, 0.0)]
}

#[test]
fn stuck_agent_is_detected_when_its_window_is_full_and_not_before() {
    let p = DeadlockParams::default();
    for (test, window) in [
        (SpeedTest::Instantaneous, p.detect_steps),
        (SpeedTest::WindowMean, p.detect_steps + 1),
        (SpeedTest::NoProgress, p.progress_steps + 1),
    ] {
        let mut l = Loop::new(blocked_pair(), DynamicsKind::Single, params_with(test));
        l.run(u64::from(window) - 1);
        assert!(l.events.is_empty(), "{test:?}: {:?}", l.events);
        assert_eq!(l.resolver.mode(0), Mode::Default);
        l.run(1);
        let e = l.first(0, Cause::Detected).copied();
        assert_eq!(
            e.map(|e| (e.step, e.from, e.to)),
            Some((u64::from(window) - 1, Mode::Default, Mode::Deadlock)),
            "{test:?}"
        );
        assert_eq!(l.resolver.counts().detected, 1);
    }
}

#[test]
fn agent_within_eps_p_of_its_goal_is_never_detected() {
    let mut bodies = blocked_pair();
    bodies[0].goal = DVec2::new(-0.04, 0.0);
    let mut l = Loop::new(bodies, DynamicsKind::Single, DeadlockParams::default());
    l.run(100);
    assert!(l.events.is_empty(), "{:?}", l.events);
}

#[test]
fn agent_at_rest_inside_its_cell_is_never_detected() {
    // The neighbour is 2 m away: the agent is 0.75 m from its cell boundary.
    let bodies = vec![body(0.0, 0.0, DVec2::new(3.0, 0.0)), arrived(2.0, 0.0)];
    for dynamics in [DynamicsKind::Single, DynamicsKind::Double] {
        let mut l = Loop::new(bodies.clone(), dynamics, DeadlockParams::default());
        l.run(100);
        assert!(l.events.is_empty(), "{:?}", l.events);
    }
}

#[test]
fn oscillating_agent_is_seen_by_the_progress_test_only() {
    // The blocked agent's planner swings it back and forth as blocked single-integrator V-RVO
    // agents do (measured in the reversed formation): a jump of 0.2 m back at full speed, then
    // three steps creeping back into contact (0.9, 0.64, 0.46 m/s). Over any window of 10 steps it
    // moves 0.11 m or more, at no step slower than 0.46 m/s; its distance to the goal never gets
    // below the contact distance.
    let swing = vec![
        DVec2::new(-2.0, 0.0),
        DVec2::new(0.9, 0.0),
        DVec2::new(0.64, 0.0),
        DVec2::new(0.46, 0.0),
    ];
    for (test, detects) in [
        (SpeedTest::Instantaneous, false),
        (SpeedTest::WindowMean, false),
        (SpeedTest::NoProgress, true),
    ] {
        let mut bodies = blocked_pair();
        bodies[0].script = Some(swing.clone());
        let mut l = Loop::new(bodies, DynamicsKind::Single, params_with(test));
        // Until detection: after a swap the script would drive the agent into its partner.
        while l.step < 150 && l.first(0, Cause::Detected).is_none() {
            l.step();
        }
        assert_eq!(l.first(0, Cause::Detected).is_some(), detects, "{test:?}");
    }
}

#[test]
fn partner_is_the_voronoi_neighbour_closest_to_the_goal_direction() {
    // Goal straight up. Neighbours: touching at 20 degrees (70 off the goal direction), 0.6 m away
    // at 150 degrees (60 off), 0.8 m away straight down (180 off, never a partner).
    let at = |deg: f64, r: f64| {
        let a = deg.to_radians();
        arrived(r * a.cos(), r * a.sin())
    };
    let bodies = vec![
        body(0.0, 0.0, DVec2::new(0.0, 3.0)),
        at(20.0, 0.5),
        at(150.0, 0.6),
        at(270.0, 0.8),
    ];
    let mut l = Loop::new(bodies, DynamicsKind::Single, DeadlockParams::default());
    l.run(100);
    let started = l.first(0, Cause::SwapStarted).copied().unwrap();
    assert_eq!(started.partner, Some(2));
    // The others are held while it runs.
    for j in [1, 3] {
        let held = l.first(j, Cause::Held).unwrap();
        assert_eq!((held.to, held.partner), (Mode::Hold, Some(0)));
    }
}

#[test]
fn neighbour_that_does_not_take_part_is_never_partner_nor_held() {
    let mut bodies = blocked_pair();
    bodies[1].takes_part = false;
    let mut l = Loop::new(bodies, DynamicsKind::Single, DeadlockParams::default());
    l.run(400);
    assert!(l.events.iter().all(|e| e.agent == 0 && e.partner.is_none()));
    assert!(l.first(0, Cause::NoFeasibleSwap).is_some());
    // Five attempts, then it gives up; the attempts are the unresolved episodes.
    assert_eq!(l.resolver.counts().unresolved, 5);
    assert_eq!(l.resolver.counts().unresolved_no_feasible_swap, 5);
    assert_eq!(l.resolver.counts().gave_up, 1);
    assert_eq!(l.events.last().map(|e| e.cause), Some(Cause::GaveUp));
}

#[test]
fn free_pair_trades_places_within_speed_and_acceleration_limits() {
    for dynamics in [DynamicsKind::Single, DynamicsKind::Double] {
        let mut l = Loop::new(blocked_pair(), dynamics, DeadlockParams::default());
        while l.resolver.counts().swaps_completed == 0 && l.step < 500 {
            l.step();
        }
        assert_eq!(l.resolver.counts().swaps_completed, 1, "{dynamics:?}");
        assert!(l.bodies[0].state.position.distance(DVec2::new(0.5, 0.0)) < 1e-9);
        assert!(l.bodies[1].state.position.distance(DVec2::ZERO) < 1e-9);
        assert!(l.bodies.iter().all(|b| b.state.velocity.length() < 1e-9));
        assert!(
            l.min_clearance >= -1e-9,
            "{dynamics:?}: {}",
            l.min_clearance
        );
        assert!(l.max_speed_seen <= 2.0 + 1e-9);
        assert!(l.max_accel_seen <= 1.0 + 1e-9, "{}", l.max_accel_seen);
        let done = l.first(0, Cause::SwapCompleted).unwrap();
        assert_eq!(
            (done.from, done.to, done.partner),
            (Mode::Deadlock, Mode::Default, Some(1))
        );
        assert_eq!(l.resolver.mode(1), Mode::Default);
    }
}

#[test]
fn swap_in_a_corridor_between_walls_keeps_inside_them() {
    // Walls 1.2 m apart: the pair just has room to circle (the rotation sweeps 0.505 m either
    // side of its axis); every disc stays inside at every step.
    let mut l = Loop::new(
        blocked_pair(),
        DynamicsKind::Single,
        DeadlockParams::default(),
    );
    l.walls = Some(Aabb::new(DVec2::new(-3.0, -0.6), DVec2::new(3.0, 0.6)).unwrap());
    let mut lowest = f64::INFINITY;
    let mut kinds = Vec::new();
    while l.resolver.counts().swaps_completed == 0 && l.step < 500 {
        l.step();
        kinds.extend(l.resolver.swaps().map(|s| s.plan.kind));
        for b in &l.bodies {
            lowest = lowest.min(0.6 - b.state.position.y.abs() - b.radius);
        }
    }
    assert_eq!(l.resolver.counts().swaps_completed, 1);
    assert!(lowest >= -1e-9, "{lowest}");
    assert!(l.min_clearance >= -1e-9);
    assert!(!kinds.is_empty());
}

#[test]
fn invalid_input_is_an_error_not_a_panic() {
    let mut r = Resolver::new(DeadlockParams::default()).unwrap();
    let cell = ConvexPolygon::empty();
    let limits = Limits::new(2.0, 1.0).unwrap();
    let good = AgentInput {
        id: 0,
        position: DVec2::ZERO,
        velocity: DVec2::ZERO,
        goal: DVec2::X,
        radius: 0.25,
        limits,
        dynamics: DynamicsKind::Single,
        heading: 0.0,
        max_angular_speed: std::f64::consts::PI,
        takes_part: true,
        cell: &cell,
        neighbours: &[],
        command: Command::Brake,
    };
    let env = Environment {
        static_obstacles: &[],
        walls: None,
        dt: 0.1,
    };
    let nan = AgentInput {
        position: DVec2::new(f64::NAN, 0.0),
        ..good
    };
    assert!(matches!(
        r.step(0, &[nan], &[], &env),
        Err(DeadlockError::NonFinite { .. })
    ));
    let bad_nb = AgentInput {
        neighbours: &[3],
        ..good
    };
    assert!(matches!(
        r.step(0, &[bad_nb], &[], &env),
        Err(DeadlockError::BadNeighbour { index: 3, .. })
    ));
    assert_eq!(
        r.step(0, &[good, good], &[], &env).err(),
        Some(DeadlockError::DuplicateId(0))
    );
    let bad_dt = Environment { dt: 0.0, ..env };
    assert!(r.step(0, &[good], &[], &bad_dt).is_err());
    assert!(r.step(0, &[good], &[], &env).is_ok());
    for bad in [
        DeadlockParams {
            eps_v: -1.0,
            ..DeadlockParams::default()
        },
        DeadlockParams {
            detect_steps: 0,
            ..DeadlockParams::default()
        },
        DeadlockParams {
            max_goal_angle: 4.0,
            ..DeadlockParams::default()
        },
        DeadlockParams {
            rotation_vertices: 1,
            ..DeadlockParams::default()
        },
    ] {
        assert!(matches!(
            Resolver::new(bad),
            Err(DeadlockError::BadParameter { .. })
        ));
    }
}

/// Random neighbourhoods around a blocked agent: one to six arrived agents placed at random
/// (not overlapping, some touching), both dynamics. Whatever the resolver does (swap, wait, give
/// up), no two discs ever come closer than their radii, at any instant of any step, and limits
/// hold.
fn neighbourhood() -> impl Strategy<Value = (Vec<(f64, f64)>, f64, bool)> {
    (
        prop::collection::vec((0.0..std::f64::consts::TAU, 0.5..1.4f64), 1..7),
        0.0..std::f64::consts::TAU,
        any::<bool>(),
    )
        .prop_map(|(polar, goal_angle, double)| {
            (
                polar
                    .into_iter()
                    .map(|(a, r)| (r * a.cos(), r * a.sin()))
                    .collect(),
                goal_angle,
                double,
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn swaps_never_bring_two_discs_closer_than_their_radii((points, goal_angle, double) in neighbourhood()) {
        let mut bodies = vec![body(0.0, 0.0, 3.0 * DVec2::from_angle(goal_angle))];
        for (x, y) in points {
            let p = DVec2::new(x, y);
            // Snap the first neighbour onto contact, so the agent is on its cell boundary.
            let p = if bodies.len() == 1 { 0.5 * p.normalize() } else { p };
            if bodies.iter().all(|b| b.state.position.distance(p) >= 0.5) {
                bodies.push(arrived(p.x, p.y));
            }
        }
        let dynamics = if double { DynamicsKind::Double } else { DynamicsKind::Single };
        let mut l = Loop::new(bodies, dynamics, DeadlockParams::default());
        l.run(250);
        prop_assert!(l.min_clearance >= -1e-9, "clearance {}", l.min_clearance);
        prop_assert!(l.max_speed_seen <= 2.0 + 1e-9);
        prop_assert!(l.max_accel_seen <= 1.0 + 1e-9);
        let c = l.resolver.counts();
        prop_assert!(c.resolved + c.cleared + c.unresolved <= c.detected);
        prop_assert_eq!(
            c.unresolved,
            c.unresolved_no_feasible_swap
                + c.unresolved_waited_too_long
                + c.unresolved_pre_empted
                + c.unresolved_swap_stopped
        );
    }
}
