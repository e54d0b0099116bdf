//! Every planner of `vrvo-planner` (V-RVO SI and DI in both cells, BVC, ORCA) on arbitrary agent
//! states, neighbours, moving obstacles, static obstacles, time steps and horizons, finite or not.
//! It never panics; non-finite or out-of-range input is an error; a returned velocity or
//! acceleration is finite; for input in a sane range planning succeeds, within the agent's limits,
//! and V-RVO SI's next position is in its cell. The stable counterpart is
//! `crates/vrvo-planner/tests/fuzz_plan.rs`.
#![no_main]

use arbitrary::{Arbitrary, Unstructured};
use libfuzzer_sys::fuzz_target;
use vrvo_geometry::{Aabb, Bounds, DVec2};
use vrvo_planner::{
    AgentState, BlockedFallback, Bvc, Command, ConeSpeed, DiCell, DynamicsKind, Fallback, MovingObstacle,
    Neighbour, Orca, OrcaConfig, OrcaSolverKind, PlanError, Planner, SpeedRuleKind,
    StaticObstacles, VRvo, VRvoConfig, MAX_MAGNITUDE, MIN_POSITIVE,
};

/// A number: mostly a plausible one decoded from 16 bits, sometimes any `f64` bit pattern or a
/// value picked from the ones that break arithmetic.
#[derive(Debug, Clone, Copy)]
struct Num(f64);

// `NASTY`, shared with the stable counterpart `crates/vrvo-planner/tests/fuzz_plan.rs`.
include!("../../crates/vrvo-planner/tests/nasty/values.rs");

impl<'a> Arbitrary<'a> for Num {
    fn arbitrary(u: &mut Unstructured<'a>) -> arbitrary::Result<Self> {
        let tag: u8 = u.arbitrary()?;
        Ok(Num(match tag {
            0..=219 => {
                // [-10, 10) in steps of 20 / 65536.
                let k: u16 = u.arbitrary()?;
                f64::from(k) / 65536.0 * 20.0 - 10.0
            }
            220..=239 => NASTY[usize::from(tag - 220) % NASTY.len()],
            _ => f64::from_bits(u.arbitrary()?),
        }))
    }
}

/// A positive quantity: `|x| / 10 * scale` of a plausible number (so in `[0, scale]`), or nasty.
fn positive(n: Num, scale: f64) -> f64 {
    if (-10.0..10.0).contains(&n.0) {
        (n.0.abs() / 10.0 * scale).max(0.01)
    } else {
        n.0
    }
}

#[derive(Debug, Arbitrary)]
enum Placement {
    Anywhere(Num, Num),
    /// `radius_agent + radius + offset` from the agent, at an angle.
    Contact { angle: Num, offset: u8 },
    Coincident,
}

#[derive(Debug, Arbitrary)]
struct RawBody {
    placement: Placement,
    velocity: (Num, Num),
    radius: Num,
    max_accel: Num,
}

#[derive(Debug, Arbitrary)]
struct RawInput {
    position: (Num, Num),
    velocity: (Num, Num),
    radius: Num,
    max_speed: Num,
    max_accel: Num,
    goal: (Num, Num),
    neighbours: Vec<RawBody>,
    moving: Vec<RawBody>,
    polygons: Vec<Vec<(Num, Num)>>,
    dt: Num,
    horizon: Num,
    workspace: Option<((Num, Num), (Num, Num))>,
}

const OFFSETS: [f64; 10] = [0.0, 1e-15, -1e-15, 1e-10, -1e-10, 1e-9, -1e-9, 1e-6, -0.1, 0.5];

fn v((x, y): (Num, Num)) -> DVec2 {
    DVec2::new(x.0, y.0)
}

struct Input {
    agent: AgentState,
    neighbours: Vec<Neighbour>,
    moving: Vec<MovingObstacle>,
    polygons: Vec<Vec<DVec2>>,
    dt: f64,
    horizon: f64,
    workspace: Option<(DVec2, DVec2)>,
}

impl RawInput {
    fn build(self) -> Input {
        let agent = AgentState {
            position: v(self.position),
            velocity: v(self.velocity),
            radius: positive(self.radius, 0.5),
            max_speed: positive(self.max_speed, 3.0),
            max_accel: positive(self.max_accel, 3.0),
            goal: v(self.goal),
        };
        let body = |b: &RawBody| {
            let radius = positive(b.radius, 0.5);
            let position = match b.placement {
                Placement::Anywhere(x, y) => DVec2::new(x.0, y.0),
                Placement::Contact { angle, offset } => {
                    let d = agent.radius + radius + OFFSETS[usize::from(offset) % OFFSETS.len()];
                    agent.position + DVec2::from_angle(angle.0) * d
                }
                Placement::Coincident => agent.position,
            };
            (position, v(b.velocity), radius, positive(b.max_accel, 3.0))
        };
        Input {
            neighbours: self
                .neighbours
                .iter()
                .take(24)
                .map(body)
                .map(|(position, velocity, radius, max_accel)| Neighbour {
                    position,
                    velocity,
                    radius,
                    max_accel,
                })
                .collect(),
            moving: self
                .moving
                .iter()
                .take(6)
                .map(body)
                .map(|(position, velocity, radius, max_accel)| MovingObstacle {
                    position,
                    velocity,
                    radius,
                    max_accel,
                })
                .collect(),
            polygons: self
                .polygons
                .iter()
                .take(4)
                .map(|p| p.iter().take(8).map(|&q| v(q)).collect())
                .collect(),
            agent,
            dt: positive(self.dt, 0.5),
            horizon: positive(self.horizon, 5.0),
            workspace: self.workspace.map(|(a, b)| (v(a), v(b))),
        }
    }
}

fn bodies(input: &Input) -> impl Iterator<Item = (DVec2, DVec2, f64, f64)> + '_ {
    input
        .neighbours
        .iter()
        .map(|n| (n.position, n.velocity, n.radius, n.max_accel))
        .chain(
            input
                .moving
                .iter()
                .map(|m| (m.position, m.velocity, m.radius, m.max_accel)),
        )
}

impl Input {
    fn must_be_refused(&self) -> bool {
        let far = |v: DVec2| !v.is_finite() || v.abs().max_element() > MAX_MAGNITUDE;
        let bad = |x: f64| !(MIN_POSITIVE..=MAX_MAGNITUDE).contains(&x);
        let a = &self.agent;
        far(a.position)
            || far(a.velocity)
            || far(a.goal)
            || bad(a.radius)
            || bad(a.max_speed)
            || bad(a.max_accel)
            || bad(self.dt)
            || bodies(self).any(|(p, v, r, acc)| far(p) || far(v) || bad(r) || bad(acc))
    }

    fn is_sane(&self) -> bool {
        let small = |v: DVec2| v.is_finite() && v.abs().max_element() <= 1e3;
        let within = |x: f64, lo: f64, hi: f64| (lo..=hi).contains(&x);
        let a = &self.agent;
        small(a.position)
            && small(a.velocity)
            && small(a.goal)
            && within(a.radius, 0.01, 10.0)
            && within(a.max_speed, 0.01, 100.0)
            && within(a.max_accel, 0.01, 100.0)
            && within(self.dt, 1e-3, 1.0)
            && within(self.horizon, 0.01, 100.0)
            && bodies(self).all(|(p, v, r, acc)| {
                small(p) && small(v) && within(r, 0.01, 10.0) && within(acc, 0.01, 100.0)
            })
    }

    fn config_is_valid(&self) -> bool {
        let workspace = match self.workspace {
            Some((a, b)) if Aabb::new(a.min(b), a.max(b)).is_ok() => {
                a.abs().max(b.abs()).max_element() <= MAX_MAGNITUDE
            }
            _ => true,
        };
        (MIN_POSITIVE..=MAX_MAGNITUDE).contains(&self.horizon) && workspace
    }
}

type Variant = (&'static str, Result<Box<dyn Planner>, PlanError>);

fn planners(input: &Input) -> Vec<Variant> {
    let bounds = match input.workspace {
        Some((a, b)) => match Aabb::new(a.min(b), a.max(b)) {
            Ok(b) => Bounds::Workspace(b),
            Err(_) => Bounds::Local { half_extent: 5.0 },
        },
        None => Bounds::Local { half_extent: 5.0 },
    };
    let si = VRvoConfig {
        time_horizon: input.horizon,
        braking_horizon: input.horizon,
        bounds,
        ..VRvoConfig::default()
    };
    let di = VRvoConfig {
        dynamics: DynamicsKind::Double,
        ..si
    };
    let vrvo = |c: VRvoConfig| VRvo::new(c).map(|p| Box::new(p) as Box<dyn Planner>);
    let bvc = |c: VRvoConfig| Bvc::new(c).map(|p| Box::new(p) as Box<dyn Planner>);
    let orca = |dynamics, solver| {
        Orca::new(OrcaConfig {
            dynamics,
            time_horizon: input.horizon,
            time_horizon_obst: input.horizon,
            solver,
        })
        .map(|p| Box::new(p) as Box<dyn Planner>)
    };
    vec![
        ("vrvo-si", vrvo(si)),
        (
            "vrvo-si-paper-rule-stop",
            vrvo(VRvoConfig {
                speed_rule: SpeedRuleKind::Paper,
                blocked_fallback: BlockedFallback::Stop,
                ..si
            }),
        ),
        (
            "vrvo-si-commanded-cones",
            vrvo(VRvoConfig {
                cone_speed: ConeSpeed::Commanded,
                ..si
            }),
        ),
        (
            "vrvo-si-overlay-cones",
            vrvo(VRvoConfig {
                cone_speed: ConeSpeed::Overlay,
                right_preference: 0.0,
                ..si
            }),
        ),
        ("vrvo-di-braking-segments", vrvo(di)),
        (
            "vrvo-di-paper",
            vrvo(VRvoConfig {
                di_cell: DiCell::Paper,
                ..di
            }),
        ),
        ("bvc-si", bvc(si)),
        ("bvc-di", bvc(di)),
        ("orca-si", orca(DynamicsKind::Single, OrcaSolverKind::Incremental)),
        ("orca-di", orca(DynamicsKind::Double, OrcaSolverKind::Incremental)),
    ]
}

fuzz_target!(|raw: RawInput| {
    let input = raw.build();
    let obstacles = StaticObstacles::from_polygons(&input.polygons).unwrap_or_default();
    for (name, planner) in planners(&input) {
        let Ok(mut planner) = planner else {
            assert!(!input.config_is_valid(), "{name}: a valid configuration was refused");
            continue;
        };
        let result = planner.plan(
            &input.agent,
            &input.neighbours,
            &obstacles,
            &input.moving,
            input.dt,
        );
        if input.must_be_refused() {
            assert!(result.is_err(), "{name}: accepted {:?}", result.map(|r| r.0));
            continue;
        }
        let (command, report) = match result {
            Ok(r) => r,
            Err(e) => {
                assert!(!input.is_sane(), "{name}: sane input refused: {e}");
                continue;
            }
        };
        match command {
            Command::Velocity(v) | Command::Acceleration(v) => {
                assert!(v.is_finite(), "{name}: {command:?}")
            }
            Command::Brake => {}
        }
        // RVO2's infeasible 3-D fallback may exceed max_speed by rounding (pinned by the ignored
        // test orca_infeasible_fallback_stays_within_max_speed in vrvo-planner).
        let orca_fallback = matches!(report.fallback, Some(Fallback::OrcaInfeasible));
        if input.is_sane() {
            let a = &input.agent;
            match command {
                Command::Velocity(v) => {
                    assert!(
                        orca_fallback || v.length() <= a.max_speed * (1.0 + 1e-9),
                        "{name}: speed {} above max_speed {} ({:?})",
                        v.length(),
                        a.max_speed,
                        report.fallback
                    );
                    if name.starts_with("vrvo-si") && !report.cell.is_empty() {
                        let next = a.position + v * input.dt;
                        assert!(report.cell.contains(next, 1e-9), "{name}: {next:?} left the cell");
                    }
                }
                Command::Acceleration(u) => {
                    assert!(u.length() <= a.max_accel * (1.0 + 1e-9), "{name}: {u:?}")
                }
                Command::Brake => {}
            }
        }
    }
});
