//! The experiments of `vrvo report`: each runs the paper's scenarios with the planners and
//! dynamics it compares and returns its table's rows, notes and figures.

use glam::DVec2;
use vrvo_planner::{ConeSpeed, VRvo, VRvoConfig};
use vrvo_scenario::{DiCell, DynamicsKind, PlannerKind, Scenario, SpeedRuleKind};
use vrvo_sim::{Metrics, World, WorldConfig};

use super::markdown::fmt_opt;
use super::Ctx;
use crate::app::{CliError, Simulated};

/// A claim of the paper about one run, and how to check it on the run's metrics.
struct Claim {
    text: &'static str,
    holds: fn(&Metrics) -> bool,
}

const COLLISION_FREE: Claim = Claim {
    text: "collision-free",
    holds: |m| m.collisions == 0 && m.obstacle_collisions == 0,
};
const COLLIDES: Claim = Claim {
    text: "collides",
    holds: |m| m.collisions > 0,
};
const SOME_SHORT: Claim = Claim {
    text: "some agents never arrive",
    holds: |m| !m.all_arrived,
};
const ALL_ARRIVE: Claim = Claim {
    text: "all arrive",
    holds: |m| m.all_arrived,
};

/// One row of a results table.
pub(super) struct Row {
    pub(super) metrics: Metrics,
    /// What the paper reports for this run, and whether the run shows it.
    pub(super) claim: Option<(&'static str, bool)>,
    /// An extra column's value, for tables that have one.
    pub(super) extra: Option<String>,
}

impl Row {
    fn new(metrics: Metrics, claim: Option<Claim>, extra: Option<String>) -> Self {
        let claim = claim.map(|c| (c.text, (c.holds)(&metrics)));
        Row {
            metrics,
            claim,
            extra,
        }
    }
}

/// Results of one experiment.
pub(super) struct Experiment {
    pub(super) title: String,
    pub(super) paper: String,
    pub(super) extra_column: Option<&'static str>,
    pub(super) rows: Vec<Row>,
    pub(super) notes: Vec<String>,
    pub(super) figures: Vec<(String, String)>,
}

fn with(s: &Scenario, planner: PlannerKind, dynamics: DynamicsKind) -> Scenario {
    let mut s = s.clone();
    s.set_planner(planner);
    s.set_dynamics(dynamics);
    s
}
const PLANNERS: [PlannerKind; 3] = [PlannerKind::Vrvo, PlannerKind::Orca, PlannerKind::Bvc];

/// The heading of the circles' extra column.
const MINIMUM_COLUMN: &str = "physical minimum (s), makespan / minimum";

/// The least time (s) in which every agent of `s` could reach its goal alone: straight, at top
/// speed, and for double integrators from rest to rest accelerating and braking at `max_accel`
/// (`d / v + v / a`, or `2 sqrt(d / a)` when it never reaches top speed), for differential drives
/// after turning in place to face it. The longest of them.
fn physical_minimum(s: &Scenario) -> f64 {
    s.agents
        .iter()
        .map(|a| {
            let (d, v, acc) = (a.position.distance(a.goal), a.max_speed, a.max_accel);
            match a.dynamics {
                DynamicsKind::Single => d / v,
                DynamicsKind::Double if d >= v * v / acc => d / v + v / acc,
                DynamicsKind::Double => 2.0 * (d / acc).sqrt(),
                // Turning to face the goal first, when it starts facing elsewhere.
                DynamicsKind::DifferentialDrive => {
                    let to = a.goal - a.position;
                    let turn = a.heading.map_or(0.0, |h| {
                        vrvo_planner::wrap_angle(to.y.atan2(to.x) - h).abs()
                    });
                    d / v + turn / a.max_angular_speed
                }
            }
        })
        .fold(0.0, f64::max)
}

/// The extra column of a circle's row: its physical minimum and the makespan's ratio to it.
fn against_minimum(s: &Scenario, m: &Metrics) -> String {
    let least = physical_minimum(s);
    match m.makespan_s {
        Some(t) => format!("{least:.1}, {:.1}×", t / least),
        None => format!("{least:.1}, -"),
    }
}
const DYNAMICS: [DynamicsKind; 2] = [DynamicsKind::Single, DynamicsKind::Double];

pub(super) fn circles(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("antipodal circles N = 4, 10, 25");
    let mut rows = Vec::new();
    let mut figures = Vec::new();
    let mut notes = Vec::new();
    for n in [4, 10, 25] {
        let mut base = ctx.scenario(&format!("paper/circle-{n}.toml"))?;
        ctx.max_steps(&mut base, 400)?;
        for dynamics in DYNAMICS {
            for planner in PLANNERS {
                let scene = with(&base, planner, dynamics);
                let r = ctx.run(&scene)?;
                let claim = match (planner, dynamics, n) {
                    (PlannerKind::Vrvo, _, _) => Some(COLLISION_FREE),
                    (PlannerKind::Orca, DynamicsKind::Double, 25) => Some(COLLIDES),
                    _ => None,
                };
                if planner == PlannerKind::Vrvo
                    || (planner == PlannerKind::Orca && dynamics == DynamicsKind::Double && n == 25)
                {
                    figures.push(ctx.figure(&r, &format!("circle-{n}-{planner}-{dynamics}"))?);
                }
                if planner == PlannerKind::Orca
                    && dynamics == DynamicsKind::Double
                    && n == 25
                    && r.metrics.collisions == 0
                {
                    notes.push(format!(
                        "ORCA-DI on the exactly symmetric 25-agent circle does not collide: it deadlocks ({} of 25 arrive in {} steps, minimum clearance {} m). Perturbed starts make it collide: see \"Jittered circle\" below.",
                        r.metrics.arrived, r.metrics.steps, fmt_opt(r.metrics.min_clearance_m, 4)
                    ));
                }
                let extra = against_minimum(&scene, &r.metrics);
                rows.push(Row::new(r.metrics, claim, Some(extra)));
            }
        }
    }
    Ok(Experiment {
        title: "Antipodal circle, N = 4, 10, 25 (paper Figs. SI and DI)".into(),
        paper: text!("circles").into(),
        extra_column: Some(MINIMUM_COLUMN),
        rows,
        notes,
        figures,
    })
}

pub(super) fn circle_70(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("antipodal circle N = 70");
    let mut base = ctx.scenario("paper/circle-70.toml")?;
    ctx.max_steps(&mut base, 300)?;
    let mut rows = Vec::new();
    let mut figures = Vec::new();
    for dynamics in DYNAMICS {
        for planner in PLANNERS {
            let scene = with(&base, planner, dynamics);
            let r = ctx.run(&scene)?;
            let claim = match planner {
                PlannerKind::Vrvo => Some(COLLISION_FREE),
                PlannerKind::Orca => Some(COLLIDES),
                _ => None,
            };
            if dynamics == DynamicsKind::Single && planner != PlannerKind::Bvc {
                figures.push(ctx.figure(&r, &format!("circle-70-{planner}-{dynamics}"))?);
            }
            let extra = against_minimum(&scene, &r.metrics);
            rows.push(Row::new(r.metrics, claim, Some(extra)));
        }
    }
    Ok(Experiment {
        title: "Antipodal circle, N = 70 (paper Fig. 70)".into(),
        paper: text!("circle-70").into(),
        extra_column: Some(MINIMUM_COLUMN),
        rows,
        notes: Vec::new(),
        figures,
    })
}

pub(super) fn head_on(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("four head-on pairs");
    let mut base = ctx.scenario("paper/head-on-4-pairs.toml")?;
    ctx.max_steps(&mut base, 300)?;
    let mut rows = Vec::new();
    let mut figures = Vec::new();
    for dynamics in DYNAMICS {
        for planner in PLANNERS {
            let r = ctx.run(&with(&base, planner, dynamics))?;
            if planner == PlannerKind::Vrvo && dynamics == DynamicsKind::Single {
                figures.push(ctx.figure(&r, "head-on-4-pairs-vrvo-single")?);
            }
            let claim = (planner == PlannerKind::Vrvo).then_some(COLLISION_FREE);
            rows.push(Row::new(r.metrics, claim, None));
        }
    }
    Ok(Experiment {
        title: "Four head-on pairs (paper, figure with BVCs)".into(),
        paper: text!("head-on").into(),
        extra_column: None,
        rows,
        notes: Vec::new(),
        figures,
    })
}

/// Seconds the agent with `id` spent slower than 10 % of its speed limit before it first
/// arrived, after its first second.
fn stall_seconds(run: &Simulated, id: usize, max_speed: f64, goal: DVec2, tol: f64) -> f64 {
    let mut stalled = 0;
    for f in &run.recording.frames {
        let Some(a) = f.agents.iter().find(|a| a.id == id) else {
            continue;
        };
        if a.position.distance(goal) <= tol {
            break;
        }
        if f.time > 1.0 && a.velocity.length() < 0.1 * max_speed {
            stalled += 1;
        }
    }
    stalled as f64 * run.recording.dt
}

pub(super) fn three_agents(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("three agents");
    let mut base = ctx.scenario("paper/three-agents.toml")?;
    ctx.max_steps(&mut base, 300)?;
    let lone = &base.agents[2];
    let (goal, vmax, tol) = (lone.goal, lone.max_speed, base.goal_tolerance);
    let mut rows = Vec::new();
    let mut figures = Vec::new();
    for dynamics in DYNAMICS {
        for planner in PLANNERS {
            let r = ctx.run(&with(&base, planner, dynamics))?;
            let stall = stall_seconds(&r, 2, vmax, goal, tol);
            if dynamics == DynamicsKind::Single && planner != PlannerKind::Bvc {
                figures.push(ctx.figure(&r, &format!("three-agents-{planner}-{dynamics}"))?);
            }
            let claim = match (planner, dynamics) {
                (PlannerKind::Orca, DynamicsKind::Single) => {
                    Some(("lone agent stalls for seconds", stall >= 2.0))
                }
                (PlannerKind::Vrvo, DynamicsKind::Single) => Some((
                    "lone agent deviates and passes",
                    r.metrics.all_arrived && r.metrics.collisions == 0 && stall < 1.0,
                )),
                _ => None,
            };
            rows.push(Row {
                metrics: r.metrics,
                claim,
                extra: Some(format!("{stall:.1}")),
            });
        }
    }
    Ok(Experiment {
        title: "Three agents (paper Fig. ORCA vs V-RVO, 2 against 1)".into(),
        paper: text!("three-agents").into(),
        extra_column: Some("lone agent stalled (s)"),
        rows,
        notes: Vec::new(),
        figures,
    })
}

pub(super) fn formation(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("formation");
    let mut rows = Vec::new();
    let mut figures = Vec::new();
    // The reversed variant deadlocks with single integrators under the paper's reading of V-RVO
    // (see the scenario file's comment); these runs use the defaults.
    let variants: [(&str, &[DynamicsKind], &str); 2] = [
        ("formation-16", &DYNAMICS, ""),
        (
            "formation-16-reversed",
            &[DynamicsKind::Single],
            " (reversed goals)",
        ),
    ];
    for (file, dynamics_kinds, label) in variants {
        let mut base = ctx.scenario(&format!("paper/{file}.toml"))?;
        ctx.max_steps(&mut base, 600)?;
        for &dynamics in dynamics_kinds {
            for deadlock in [false, true] {
                let mut s = with(&base, PlannerKind::Vrvo, dynamics);
                s.set_deadlock(deadlock);
                let r = ctx.run(&s)?;
                let name = if deadlock { "on" } else { "off" };
                if dynamics == DynamicsKind::Single {
                    figures.push(ctx.figure(&r, &format!("{file}-vrvo-single-deadlock-{name}"))?);
                }
                let claim = if deadlock { ALL_ARRIVE } else { SOME_SHORT };
                rows.push(Row::new(
                    r.metrics,
                    Some(claim),
                    Some(format!("{name}{label}")),
                ));
            }
        }
    }
    Ok(Experiment {
        title: "Formation with deadlock resolution (paper Fig. formation)".into(),
        paper: text!("formation").into(),
        extra_column: Some("deadlock resolution"),
        rows,
        notes: Vec::new(),
        figures,
    })
}

pub(super) fn jittered_circle(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("jittered circle");
    let mut base = ctx.scenario("paper/circle-25.toml")?;
    ctx.max_steps(&mut base, 400)?;
    let seeds = if ctx.opts.quick { 2 } else { 5 };
    let mut rows = Vec::new();
    for dynamics in DYNAMICS {
        for planner in [PlannerKind::Vrvo, PlannerKind::Orca] {
            for seed in 0..seeds {
                let mut s = with(&base, planner, dynamics);
                for (k, a) in s.agents.iter_mut().enumerate() {
                    // A fixed pattern within ±1 cm per coordinate.
                    let phase = (seed * 97 + k as u64 * 31) as f64;
                    a.position += 0.01 * DVec2::new(phase.sin(), (1.7 * phase).cos());
                }
                s.name = format!("circle-25, jitter seed {seed}");
                let r = ctx.run(&s)?;
                let claim = match (planner, dynamics) {
                    (PlannerKind::Vrvo, _) => Some(COLLISION_FREE),
                    (PlannerKind::Orca, DynamicsKind::Double) => Some(COLLIDES),
                    _ => None,
                };
                rows.push(Row::new(r.metrics, claim, None));
            }
        }
    }
    Ok(Experiment {
        title: "Jittered circle (beyond the paper)".into(),
        paper: text!("jittered-circle").into(),
        extra_column: None,
        rows,
        notes: Vec::new(),
        figures: Vec::new(),
    })
}

/// The paper's circles, for the ablations (shorter in quick mode).
fn ablation_circles(ctx: &Ctx<'_>) -> Result<Vec<Scenario>, CliError> {
    let sizes: &[usize] = if ctx.opts.quick {
        &[10, 25]
    } else {
        &[4, 10, 25, 70]
    };
    sizes
        .iter()
        .map(|n| {
            let mut s = ctx.scenario(&format!("paper/circle-{n}.toml"))?;
            ctx.max_steps(&mut s, 300)?;
            Ok(s)
        })
        .collect()
}

pub(super) fn speed_rules(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("speed rules");
    let mut rows = Vec::new();
    for base in ablation_circles(ctx)? {
        for rule in [SpeedRuleKind::Fast, SpeedRuleKind::Paper] {
            let mut s = with(&base, PlannerKind::Vrvo, DynamicsKind::Single);
            s.agents.iter_mut().for_each(|a| a.speed_rule = rule);
            let r = ctx.run(&s)?;
            rows.push(Row::new(
                r.metrics,
                Some(COLLISION_FREE),
                Some(rule.to_string()),
            ));
        }
    }
    Ok(Experiment {
        title: "Ablation: the single-integrator speed rule".into(),
        paper: text!("speed-rules").into(),
        extra_column: Some("speed rule"),
        rows,
        notes: Vec::new(),
        figures: Vec::new(),
    })
}

pub(super) fn cone_speeds(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("cone speeds");
    let mut rows = Vec::new();
    for base in ablation_circles(ctx)? {
        for cone_speed in [
            ConeSpeed::Preferred,
            ConeSpeed::Commanded,
            ConeSpeed::Overlay,
        ] {
            let s = with(&base, PlannerKind::Vrvo, DynamicsKind::Single);
            let mut w = World::new(WorldConfig {
                name: s.name.clone(),
                dt: s.dt,
                goal_tolerance: s.goal_tolerance,
                ..WorldConfig::default()
            })?;
            for a in &s.agents {
                let config = VRvoConfig {
                    cone_speed,
                    ..vrvo_sim::vrvo_config(a, None)
                };
                let planner = VRvo::new(config).map_err(|source| {
                    CliError::Sim(vrvo_sim::SimError::Plan { agent: 0, source })
                })?;
                w.add_agent_with(a.clone(), Box::new(planner))?;
            }
            let m = w.run(s.max_steps)?;
            (ctx.log)(&format!(
                "  {} {cone_speed:?}: {}/{} arrived, {} steps",
                s.name, m.arrived, m.agents, m.steps
            ));
            rows.push(Row::new(
                m,
                Some(COLLISION_FREE),
                Some(cone_speed.to_string()),
            ));
        }
    }
    Ok(Experiment {
        title: "Ablation: which velocity the RVO cones test".into(),
        paper: text!("cone-speeds").into(),
        extra_column: Some("cones test"),
        rows,
        notes: Vec::new(),
        figures: Vec::new(),
    })
}

pub(super) fn di_cells(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("double-integrator cells");
    let mut scenes = ablation_circles(ctx)?;
    for extra in ["paper/head-on-4-pairs.toml", "paper/three-agents.toml"] {
        let mut s = ctx.scenario(extra)?;
        ctx.max_steps(&mut s, 300)?;
        scenes.push(s);
    }
    let mut rows = Vec::new();
    for base in scenes {
        for cell in [DiCell::BrakingSegments, DiCell::Paper] {
            let mut s = with(&base, PlannerKind::Vrvo, DynamicsKind::Double);
            s.agents.iter_mut().for_each(|a| a.di_cell = cell);
            let r = ctx.run(&s)?;
            rows.push(Row::new(
                r.metrics,
                Some(COLLISION_FREE),
                Some(cell.to_string()),
            ));
        }
    }
    Ok(Experiment {
        title: "Ablation: the double-integrator cell".into(),
        paper: text!("di-cells").into(),
        extra_column: Some("cell"),
        rows,
        notes: Vec::new(),
        figures: Vec::new(),
    })
}

/// The paper's circles and formations with differential drives (issue 30; not in the paper), and
/// the two robot scenes of `scenarios/robots/`, which are differential drives already.
pub(super) fn differential_drives(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("differential drives");
    let dd = DynamicsKind::DifferentialDrive;
    let scenes = [
        "paper/circle-4",
        "paper/circle-10",
        "paper/circle-25",
        "paper/circle-70",
        "paper/formation-16",
        "paper/formation-16-reversed",
        "robots/turtlebot3-burger-circle-12",
        "robots/goals-behind-8",
    ];
    let mut rows = Vec::new();
    let mut figures = Vec::new();
    for file in scenes {
        let mut base = ctx.scenario(&format!("{file}.toml"))?;
        ctx.max_steps(&mut base, 300)?;
        for planner in PLANNERS {
            let scene = with(&base, planner, dd);
            let r = ctx.run(&scene)?;
            let name = file.rsplit('/').next().unwrap_or(file);
            if planner == PlannerKind::Vrvo && matches!(name, "circle-25" | "goals-behind-8") {
                figures.push(ctx.figure(&r, &format!("{name}-vrvo-{dd}"))?);
            }
            let extra = against_minimum(&scene, &r.metrics);
            rows.push(Row::new(r.metrics, None, Some(extra)));
        }
    }
    Ok(Experiment {
        title: "Differential drives (beyond the paper: its future work)".into(),
        paper: text!("differential-drives").into(),
        extra_column: Some(MINIMUM_COLUMN),
        rows,
        notes: Vec::new(),
        figures,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_25s_physical_minimum_is_5_s_for_single_and_7_s_for_double_integrators() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/paper/circle-25.toml"
        );
        let mut s = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
        // 10 m across at 2 m/s; with 1 m/s², 2 s to top speed and 2 s to stop, 4 m of the 10.
        assert!((physical_minimum(&s) - 5.0).abs() < 1e-9);
        s.set_dynamics(DynamicsKind::Double);
        assert!((physical_minimum(&s) - 7.0).abs() < 1e-9);
        // Shorter than the 4 m it takes to reach top speed and stop: 2 sqrt(d / a).
        for a in &mut s.agents {
            a.goal = a.position + (a.goal - a.position).normalize() * 1.0;
        }
        assert!((physical_minimum(&s) - 2.0).abs() < 1e-9);
    }
}
