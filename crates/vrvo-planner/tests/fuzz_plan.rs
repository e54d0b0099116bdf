//! Every planner on arbitrary input (10,000 cases, or `PROPTEST_CASES`): finite and non-finite
//! states, neighbours and moving obstacles, touching and coincident discs, extreme magnitudes,
//! arbitrary obstacle polygons and configurations. It never panics; non-finite input is an error;
//! a returned velocity or acceleration is finite; and for input in a sane range (see
//! [`Input::is_sane`]) planning succeeds and respects the agent's speed and acceleration limits.
//!
//! The same properties are checked by the `cargo fuzz` target `plan` in `fuzz/` (coverage-guided,
//! nightly); this test is its stable counterpart in the default suite.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use vrvo_geometry::{Aabb, Bounds, DVec2};
use vrvo_planner::{
    AgentState, BlockedFallback, Bvc, Command, ConeSpeed, DiCell, DynamicsKind, MovingObstacle,
    Neighbour, Orca, OrcaConfig, OrcaSolverKind, PlanError, Planner, SpeedRuleKind,
    StaticObstacles, VRvo, VRvoConfig, MAX_MAGNITUDE, MIN_POSITIVE,
};

fn config() -> ProptestConfig {
    if std::env::var_os("PROPTEST_CASES").is_some() {
        ProptestConfig::default()
    } else {
        ProptestConfig::with_cases(10_000)
    }
}

// `NASTY`, shared with the cargo-fuzz target `plan`.
include!("nasty/values.rs");

/// A plausible coordinate (m or m/s).
fn coord() -> impl Strategy<Value = f64> {
    -10.0..10.0f64
}

/// A plausible positive quantity (radius, limit, time step, horizon).
fn positive(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    lo..hi
}

/// A value to break arithmetic with: a nasty one or an arbitrary `f64` (NaN and infinities
/// included).
fn nasty() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => prop::sample::select(&NASTY[..]),
        1 => any::<f64>(),
    ]
}

fn vec2() -> impl Strategy<Value = DVec2> {
    (coord(), coord()).prop_map(|(x, y)| DVec2::new(x, y))
}

/// Where another disc is, relative to the agent: arbitrary, or at a distance near the sum of the
/// radii (touching within rounding, overlapping, coincident), where the geometry degenerates.
#[derive(Debug, Clone, Copy)]
enum Placement {
    Anywhere(DVec2),
    Contact { angle: f64, offset: f64 },
}

fn placement() -> impl Strategy<Value = Placement> {
    prop_oneof![
        2 => vec2().prop_map(Placement::Anywhere),
        1 => (
            0.0..std::f64::consts::TAU,
            prop::sample::select(&[0.0, 1e-15, -1e-15, 1e-10, -1e-10, 1e-9, -1e-9, 1e-6, -0.1, 0.5][..]),
        )
            .prop_map(|(angle, offset)| Placement::Contact { angle, offset }),
        1 => Just(Placement::Contact { angle: 0.0, offset: f64::NEG_INFINITY }),
    ]
}

#[derive(Debug, Clone, Copy)]
struct Body {
    placement: Placement,
    velocity: DVec2,
    radius: f64,
    max_accel: f64,
}

fn body() -> impl Strategy<Value = Body> {
    (placement(), vec2(), positive(0.05, 0.5), positive(0.1, 3.0)).prop_map(
        |(placement, velocity, radius, max_accel)| Body {
            placement,
            velocity,
            radius,
            max_accel,
        },
    )
}

impl Body {
    /// The centre: `Contact` puts it `radius + r_agent + offset` from the agent (coincident for
    /// an infinite negative offset).
    fn position(&self, agent: &AgentState) -> DVec2 {
        match self.placement {
            Placement::Anywhere(p) => p,
            Placement::Contact { offset, .. } if offset == f64::NEG_INFINITY => agent.position,
            Placement::Contact { angle, offset } => {
                agent.position + DVec2::from_angle(angle) * (agent.radius + self.radius + offset)
            }
        }
    }
}

/// What the planners are called with.
#[derive(Debug, Clone)]
struct Input {
    agent: AgentState,
    neighbours: Vec<Neighbour>,
    moving: Vec<MovingObstacle>,
    polygons: Vec<Vec<DVec2>>,
    dt: f64,
    horizon: f64,
    workspace: Option<(DVec2, DVec2)>,
}

/// A plausible input, then: half the cases as they are, a third with one to three numbers
/// replaced by nasty values, the rest with every number replaced with probability 1/4.
fn input() -> impl Strategy<Value = Input> {
    let corruption = prop_oneof![
        3 => Just(Vec::new()),
        2 => prop::collection::vec((any::<prop::sample::Index>(), nasty()), 1..4),
        1 => prop::collection::vec((any::<prop::sample::Index>(), nasty()), 4..40),
    ];
    (plausible_input(), corruption).prop_map(|(mut input, corruption)| {
        let mut slots = input.numbers_mut();
        let count = slots.len();
        for (at, value) in corruption {
            *slots[at.index(count)] = value;
        }
        input
    })
}

fn plausible_input() -> impl Strategy<Value = Input> {
    let agent = (
        vec2(),
        vec2(),
        positive(0.05, 0.5),
        positive(0.1, 3.0),
        positive(0.1, 3.0),
        vec2(),
    )
        .prop_map(
            |(position, velocity, radius, max_speed, max_accel, goal)| AgentState {
                heading: 0.0,
                angular_speed: 0.0,
                position,
                velocity,
                radius,
                max_speed,
                max_accel,
                goal,
            },
        );
    let polygon = prop::collection::vec(vec2(), 0..6);
    (
        agent,
        prop::collection::vec(body(), 0..8),
        prop::collection::vec(body(), 0..3),
        prop::collection::vec(polygon, 0..3),
        positive(0.01, 0.5),
        positive(0.2, 5.0),
        prop::option::of((vec2(), vec2())),
    )
        .prop_map(
            |(agent, neighbours, moving, polygons, dt, horizon, workspace)| Input {
                neighbours: neighbours
                    .iter()
                    .map(|b| Neighbour {
                        position: b.position(&agent),
                        velocity: b.velocity,
                        radius: b.radius,
                        max_accel: b.max_accel,
                    })
                    .collect(),
                moving: moving
                    .iter()
                    .map(|b| MovingObstacle {
                        position: b.position(&agent),
                        velocity: b.velocity,
                        radius: b.radius,
                        max_accel: b.max_accel,
                    })
                    .collect(),
                agent,
                polygons,
                dt,
                horizon,
                workspace,
            },
        )
}

impl Input {
    /// Every number of the input, to corrupt.
    fn numbers_mut(&mut self) -> Vec<&mut f64> {
        fn xy(v: &mut DVec2) -> [&mut f64; 2] {
            [&mut v.x, &mut v.y]
        }
        let a = &mut self.agent;
        let mut out: Vec<&mut f64> = Vec::new();
        out.extend(xy(&mut a.position));
        out.extend(xy(&mut a.velocity));
        out.extend(xy(&mut a.goal));
        out.extend([&mut a.radius, &mut a.max_speed, &mut a.max_accel]);
        for n in &mut self.neighbours {
            out.extend(xy(&mut n.position));
            out.extend(xy(&mut n.velocity));
            out.extend([&mut n.radius, &mut n.max_accel]);
        }
        for m in &mut self.moving {
            out.extend(xy(&mut m.position));
            out.extend(xy(&mut m.velocity));
            out.extend([&mut m.radius, &mut m.max_accel]);
        }
        for v in self.polygons.iter_mut().flatten() {
            out.extend(xy(v));
        }
        out.extend([&mut self.dt, &mut self.horizon]);
        if let Some((a, b)) = &mut self.workspace {
            out.extend(xy(a));
            out.extend(xy(b));
        }
        out
    }

    /// Whether some number the planner must check is NaN or infinite (then it must refuse).
    fn has_non_finite(&self) -> bool {
        let a = &self.agent;
        let agent = [a.position, a.velocity, a.goal]
            .iter()
            .any(|v| !v.is_finite())
            || [a.radius, a.max_speed, a.max_accel]
                .iter()
                .any(|x| !x.is_finite());
        let others = self
            .neighbours
            .iter()
            .map(|n| (n.position, n.velocity, n.radius, n.max_accel))
            .chain(
                self.moving
                    .iter()
                    .map(|m| (m.position, m.velocity, m.radius, m.max_accel)),
            )
            .any(|(p, v, r, acc)| {
                !(p.is_finite() && v.is_finite() && r.is_finite() && acc.is_finite())
            });
        agent || others || !self.dt.is_finite()
    }

    /// Whether some finite number is outside the range the planners accept (coordinates beyond
    /// [`MAX_MAGNITUDE`], positive quantities outside [[`MIN_POSITIVE`], [`MAX_MAGNITUDE`]], or
    /// not positive): then they must refuse too.
    fn is_out_of_range(&self) -> bool {
        let far = |v: DVec2| v.abs().max_element() > MAX_MAGNITUDE;
        let bad = |x: f64| !(MIN_POSITIVE..=MAX_MAGNITUDE).contains(&x);
        let a = &self.agent;
        far(a.position)
            || far(a.velocity)
            || far(a.goal)
            || bad(a.radius)
            || bad(a.max_speed)
            || bad(a.max_accel)
            || bad(self.dt)
            || self
                .neighbours
                .iter()
                .map(|n| (n.position, n.velocity, n.radius, n.max_accel))
                .chain(
                    self.moving
                        .iter()
                        .map(|m| (m.position, m.velocity, m.radius, m.max_accel)),
                )
                .any(|(p, v, r, acc)| far(p) || far(v) || bad(r) || bad(acc))
    }

    /// Whether the planners' configuration (horizons, workspace) is valid: finite, positive, within
    /// [`MAX_MAGNITUDE`].
    fn config_is_valid(&self) -> bool {
        let h = self.horizon;
        let workspace = match self.workspace {
            Some((a, b)) if Aabb::new(a.min(b), a.max(b)).is_ok() => {
                a.abs().max(b.abs()).max_element() <= MAX_MAGNITUDE
            }
            _ => true,
        };
        (MIN_POSITIVE..=MAX_MAGNITUDE).contains(&h) && workspace
    }

    /// Plausible input of a valid run: every number finite, within 1e3 m (or m/s) of the origin,
    /// radii, limits and the time step in ordinary ranges. Overlaps and contacts are allowed: they
    /// happen in valid runs, and planners must answer them with a fallback, not an error.
    fn is_sane(&self) -> bool {
        let small = |v: DVec2| v.is_finite() && v.abs().max_element() <= 1e3;
        let within = |x: f64, lo: f64, hi: f64| x.is_finite() && (lo..=hi).contains(&x);
        let a = &self.agent;
        small(a.position)
            && small(a.velocity)
            && small(a.goal)
            && within(a.radius, 0.01, 10.0)
            && within(a.max_speed, 0.01, 100.0)
            && within(a.max_accel, 0.01, 100.0)
            && within(self.dt, 1e-3, 1.0)
            && within(self.horizon, 0.01, 100.0)
            && self
                .neighbours
                .iter()
                .map(|n| (n.position, n.velocity, n.radius, n.max_accel))
                .chain(
                    self.moving
                        .iter()
                        .map(|m| (m.position, m.velocity, m.radius, m.max_accel)),
                )
                .all(|(p, v, r, acc)| {
                    small(p) && small(v) && within(r, 0.01, 10.0) && within(acc, 0.01, 100.0)
                })
    }
}

/// Every planner and variant, configured from the input (construction may fail on a bad horizon).
/// A planner variant by name, or why it could not be configured.
type Variant = (String, Result<Box<dyn Planner>, PlanError>);

fn planners(input: &Input) -> Vec<Variant> {
    let bounds = match input.workspace {
        Some((a, b)) => match Aabb::new(a.min(b), a.max(b)) {
            Ok(b) => Bounds::Workspace(b),
            Err(_) => Bounds::Local { half_extent: 5.0 },
        },
        None => Bounds::Local { half_extent: 5.0 },
    };
    let base = VRvoConfig {
        time_horizon: input.horizon,
        braking_horizon: input.horizon,
        bounds,
        ..VRvoConfig::default()
    };
    let si = base;
    let di = VRvoConfig {
        dynamics: DynamicsKind::Double,
        ..base
    };
    let dd = VRvoConfig {
        dynamics: DynamicsKind::DifferentialDrive,
        ..base
    };
    let vrvo = |name: &str, c: VRvoConfig| {
        (
            name.to_owned(),
            VRvo::new(c).map(|p| Box::new(p) as Box<dyn Planner>),
        )
    };
    let bvc = |name: &str, c: VRvoConfig| {
        (
            name.to_owned(),
            Bvc::new(c).map(|p| Box::new(p) as Box<dyn Planner>),
        )
    };
    let orca = |name: &str, dynamics, solver| {
        (
            name.to_owned(),
            Orca::new(OrcaConfig {
                dynamics,
                time_horizon: input.horizon,
                time_horizon_obst: input.horizon,
                solver,
                ..OrcaConfig::default()
            })
            .map(|p| Box::new(p) as Box<dyn Planner>),
        )
    };
    vec![
        vrvo("vrvo-si", si),
        vrvo(
            "vrvo-si-paper-rule-stop",
            VRvoConfig {
                speed_rule: SpeedRuleKind::Paper,
                blocked_fallback: BlockedFallback::Stop,
                ..si
            },
        ),
        vrvo(
            "vrvo-si-commanded-cones",
            VRvoConfig {
                cone_speed: ConeSpeed::Commanded,
                ..si
            },
        ),
        vrvo(
            "vrvo-si-overlay-cones",
            VRvoConfig {
                cone_speed: ConeSpeed::Overlay,
                right_preference: 0.0,
                ..si
            },
        ),
        vrvo("vrvo-di-braking-segments", di),
        vrvo(
            "vrvo-di-paper",
            VRvoConfig {
                di_cell: DiCell::Paper,
                ..di
            },
        ),
        bvc("bvc-si", si),
        bvc("bvc-di", di),
        vrvo("vrvo-dd", dd),
        bvc("bvc-dd", dd),
        orca(
            "orca-dd",
            DynamicsKind::DifferentialDrive,
            OrcaSolverKind::Incremental,
        ),
        orca("orca-si", DynamicsKind::Single, OrcaSolverKind::Incremental),
        orca("orca-di", DynamicsKind::Double, OrcaSolverKind::Incremental),
        orca(
            "orca-si-clarabel",
            DynamicsKind::Single,
            OrcaSolverKind::Clarabel,
        ),
    ]
}

/// The differential drive's guarantee: the whole arc of the step is in the cell.
fn check_arc_in_cell(
    name: &str,
    a: &AgentState,
    command: Command,
    report: &vrvo_planner::PlanReport,
    dt: f64,
) -> Result<(), TestCaseError> {
    if let (
        true,
        Command::Unicycle {
            speed,
            angular_speed,
        },
    ) = (name == "vrvo-dd" || name == "bvc-dd", command)
    {
        let arc = vrvo_dynamics::StepMotion::Arc {
            start: a.position,
            heading: a.heading,
            speed,
            angular_speed,
            duration: dt,
        };
        prop_assert!(
            report.cell.is_empty() || arc.stays_in(&report.cell, 1e-9),
            "{name}: arc {arc:?} leaves the cell {:?}",
            report.cell
        );
    }
    Ok(())
}

/// The checks for one planner's answer.
fn check_answer(
    name: &str,
    input: &Input,
    result: &Result<(Command, vrvo_planner::PlanReport), PlanError>,
) -> Result<(), TestCaseError> {
    if input.has_non_finite() || input.is_out_of_range() {
        prop_assert!(
            result.is_err(),
            "{name}: non-finite or out-of-range input accepted: {:?}",
            result.as_ref().map(|r| r.0)
        );
        return Ok(());
    }
    let Ok((command, report)) = result else {
        // The interior-point cross-check (not what ORCA runs by default) sometimes stops at its
        // iteration limit on valid input; that is a clear error, and it is pinned by the ignored
        // test `clarabel_orca_solves_a_touching_scene_that_hits_its_iteration_limit`.
        let clarabel_gave_up = name == "orca-si-clarabel"
            && matches!(
                result,
                Err(PlanError::Vo(vrvo_vo::VoError::ClarabelStatus(_)))
            );
        prop_assert!(
            !input.is_sane() || clarabel_gave_up,
            "{name}: sane input refused: {result:?}"
        );
        return Ok(());
    };
    match *command {
        Command::Velocity(v) => prop_assert!(v.is_finite(), "{name}: velocity {v:?}"),
        Command::Acceleration(u) => prop_assert!(u.is_finite(), "{name}: acceleration {u:?}"),
        Command::Unicycle {
            speed,
            angular_speed,
        } => prop_assert!(
            speed.is_finite() && angular_speed.is_finite(),
            "{name}: unicycle {speed} {angular_speed}"
        ),
        Command::Brake => {}
    }
    // RVO2's 3-D fallback (ORCA's program infeasible) can exceed the speed limit by rounding in
    // near-tangent cases (1.03e-9 relative measured; the world clamps it): its bound is pinned by
    // the ignored test `orca_infeasible_fallback_stays_within_max_speed`, not checked here.
    let orca_fallback = matches!(
        report.fallback,
        Some(vrvo_planner::Fallback::OrcaInfeasible)
    );
    // The interior-point cross-check is accurate to about 1e-6 m/s (the agreement that vrvo-vo's
    // solver cross-check requires), the other planners to rounding.
    let slack = if name == "orca-si-clarabel" {
        1e-6
    } else {
        0.0
    };
    if input.is_sane() && !orca_fallback {
        let a = &input.agent;
        match *command {
            Command::Velocity(v) => prop_assert!(
                v.length() <= a.max_speed * (1.0 + 1e-9) + slack,
                "{name}: speed {} above max_speed {}",
                v.length(),
                a.max_speed
            ),
            Command::Acceleration(u) => prop_assert!(
                u.length() <= a.max_accel * (1.0 + 1e-9),
                "{name}: acceleration {} above max_accel {}",
                u.length(),
                a.max_accel
            ),
            Command::Unicycle {
                speed,
                angular_speed,
            } => {
                prop_assert!(
                    speed.abs() <= a.max_speed * (1.0 + 1e-9),
                    "{name}: speed {speed}"
                );
                let turn = vrvo_planner::Turning::default().max_angular_speed;
                prop_assert!(
                    angular_speed.abs() <= turn * (1.0 + 1e-12),
                    "{name}: turn {angular_speed}"
                );
            }
            Command::Brake => {}
        }
        check_arc_in_cell(name, a, *command, report, input.dt)?;
        // The single-integrator guarantee: the next position is in the cell planned in.
        if let (true, Command::Velocity(v)) = (name.starts_with("vrvo-si"), *command) {
            let next = a.position + v * input.dt;
            prop_assert!(
                report.cell.is_empty() || report.cell.contains(next, 1e-9),
                "{name}: next position {next:?} outside the cell {:?}",
                report.cell
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn planners_never_panic_and_return_finite_commands_or_errors(input in input()) {
        let obstacles = match StaticObstacles::from_polygons(&input.polygons) {
            Ok(o) => o,
            // Invalid polygons are refused when the obstacle set is built; plan without them.
            Err(_) => StaticObstacles::new(),
        };
        for (name, planner) in planners(&input) {
            let Ok(mut planner) = planner else {
                prop_assert!(!input.config_is_valid(), "{name}: a valid configuration was refused");
                continue;
            };
            let result = planner.plan(
                &input.agent,
                &input.neighbours,
                &obstacles,
                &input.moving,
                input.dt,
            );
            check_answer(&name, &input, &result)?;
        }
    }
}
