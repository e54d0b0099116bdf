//! `vrvo report`: every experiment of the paper's Section "Result", run with V-RVO, ORCA and BVC,
//! written to `results.md` and `performance.md` with figures, from one command.
//!
//! Nothing in the generated files is typed by hand: each number is measured by this module when
//! the command runs (or, for the criterion section, read from criterion's own output files), and
//! each file says which command and which commit produced it.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use glam::DVec2;
use vrvo_planner::{ConeSpeed, VRvo, VRvoConfig};
use vrvo_scenario::{DiCell, DynamicsKind, PlannerKind, Scenario, SpeedRuleKind};
use vrvo_sim::{Metrics, World, WorldConfig, CROWD_START_STEPS};

use crate::app::{create_dir, simulate, CliError, Simulated};
use crate::{write_line_chart, write_svg_plot, Series};

/// Options of `vrvo report`.
#[derive(Debug, Clone)]
pub struct ReportOptions {
    /// Where `results.md`, `performance.md` and `figures/` go (the repository's `docs/`).
    pub out: PathBuf,
    /// The scenario folder (the repository's `scenarios/`).
    pub scenarios: PathBuf,
    /// A short run (under 3 minutes): fewer steps, repeats and sizes. The tables keep their shape.
    pub quick: bool,
}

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
struct Row {
    metrics: Metrics,
    /// What the paper reports for this run, and whether the run shows it.
    claim: Option<(&'static str, bool)>,
    /// An extra column's value, for tables that have one.
    extra: Option<String>,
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
struct Experiment {
    title: String,
    paper: String,
    extra_column: Option<&'static str>,
    rows: Vec<Row>,
    notes: Vec<String>,
    figures: Vec<(String, String)>,
}

struct Ctx<'a> {
    opts: &'a ReportOptions,
    interrupt: &'a AtomicBool,
    figures: PathBuf,
    log: &'a mut dyn FnMut(&str),
    /// How many experiments have begun.
    begun: usize,
}

/// The experiments of a report, each one call of [`Ctx::begin`]: the nine of results.md, the
/// scalability runs and the large-crowd runs.
const EXPERIMENTS: usize = 11;

impl Ctx<'_> {
    /// Logs the start of the next experiment: `[3/11] four head-on pairs (8 more after it)`.
    fn begin(&mut self, name: &str) {
        self.begun += 1;
        let more = EXPERIMENTS.saturating_sub(self.begun);
        (self.log)(&format!(
            "[{}/{EXPERIMENTS}] {name} ({more} more after it)",
            self.begun
        ));
    }

    fn scenario(&self, name: &str) -> Result<Scenario, CliError> {
        Ok(Scenario::load(self.opts.scenarios.join(name))?)
    }

    fn max_steps(&self, s: &mut Scenario, quick: u64) -> Result<(), CliError> {
        if self.opts.quick {
            s.set_max_steps(s.max_steps.min(quick))?;
        }
        Ok(())
    }

    fn run(&mut self, s: &Scenario) -> Result<Simulated, CliError> {
        let t = Instant::now();
        let r = simulate(s, 1, false, self.interrupt)?;
        (self.log)(&format!(
            "  {} {} {}: {}/{} arrived, {} steps, {} collisions ({:.1} s)",
            s.name,
            r.metrics.planner,
            r.metrics.dynamics,
            r.metrics.arrived,
            r.metrics.agents,
            r.metrics.steps,
            r.metrics.collisions,
            t.elapsed().as_secs_f64()
        ));
        Ok(r)
    }

    fn figure(&self, run: &Simulated, name: &str) -> Result<(String, String), CliError> {
        let file = format!("{name}.svg");
        write_svg_plot(self.figures.join(&file), &run.recording)?;
        Ok((format!("figures/{file}"), name.to_owned()))
    }
}

fn with(s: &Scenario, planner: PlannerKind, dynamics: DynamicsKind) -> Scenario {
    let mut s = s.clone();
    s.set_planner(planner);
    s.set_dynamics(dynamics);
    s
}

const PLANNERS: [PlannerKind; 3] = [PlannerKind::Vrvo, PlannerKind::Orca, PlannerKind::Bvc];
const DYNAMICS: [DynamicsKind; 2] = [DynamicsKind::Single, DynamicsKind::Double];

/// Runs every experiment and writes `results.md`, `performance.md` and `figures/` into
/// `opts.out`. `log` receives a line per run.
pub fn report(
    opts: &ReportOptions,
    interrupt: &AtomicBool,
    log: &mut dyn FnMut(&str),
) -> Result<(), CliError> {
    let figures = opts.out.join("figures");
    create_dir(&figures)?;
    let mut ctx = Ctx {
        opts,
        interrupt,
        figures,
        log,
        begun: 0,
    };
    let experiments = vec![
        circles(&mut ctx)?,
        circle_70(&mut ctx)?,
        head_on(&mut ctx)?,
        three_agents(&mut ctx)?,
        formation(&mut ctx)?,
        jittered_circle(&mut ctx)?,
        speed_rules(&mut ctx)?,
        cone_speeds(&mut ctx)?,
        di_cells(&mut ctx)?,
    ];
    let header = header(opts);
    let results = opts.out.join("results.md");
    let old = std::fs::read_to_string(&results).unwrap_or_default();
    write_text(
        &results,
        &(results_md(&header, &experiments) + &kept_sections(&old, &KEPT_SECTIONS)),
    )?;
    let scalability = scalability(&mut ctx)?;
    let crowd = crowd_scaling(&mut ctx)?;
    let criterion = criterion_section(Path::new("target/criterion"));
    let performance = opts.out.join("performance.md");
    let old = std::fs::read_to_string(&performance).unwrap_or_default();
    write_text(
        &performance,
        &(performance_md(&header, &scalability, &crowd, &criterion)
            + &kept_sections(&old, &KEPT_PERFORMANCE_SECTIONS)),
    )?;
    Ok(())
}

fn write_text(path: &Path, text: &str) -> Result<(), CliError> {
    crate::atomic::write_atomically(path, |w| Ok(w.write_all(text.as_bytes())?))?;
    Ok(())
}

/// The command, commit and machine, for the top of each file.
fn header(opts: &ReportOptions) -> String {
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .unwrap_or_else(|| "unknown".into());
    let dirty = std::process::Command::new("git")
        .args(["status", "--porcelain", "--untracked-files=no"])
        .output()
        .ok()
        .is_some_and(|o| !o.stdout.is_empty());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_owned())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    format!(
        "Generated by `cargo run --release -p vrvo-cli -- report{}` at commit `{commit}`{}, on {cores} cores ({cpu}).\nDo not edit by hand: run the command again.\n",
        if opts.quick { " --quick" } else { "" },
        if dirty { " (with uncommitted changes)" } else { "" },
    )
}

fn fmt_opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".into(), |v| format!("{v:.digits$}"))
}

fn table(e: &Experiment) -> String {
    let mut t = String::from("| scenario | planner | dynamics | arrived | makespan (s) | collisions | at fault | min clearance (m) | deadlocks / swaps | path ratio |");
    if let Some(c) = e.extra_column {
        let _ = write!(t, " {c} |");
    }
    t.push_str(" paper | reproduced |\n|---|---|---|---|---|---|---|---|---|---|");
    if e.extra_column.is_some() {
        t.push_str("---|");
    }
    t.push_str("---|---|\n");
    for r in &e.rows {
        let m = &r.metrics;
        let _ = write!(
            t,
            "| {} | {} | {} | {}/{} | {} | {} | {} | {} | {} / {} | {} |",
            m.scenario,
            m.planner,
            m.dynamics,
            m.arrived,
            m.agents,
            fmt_opt(m.makespan_s, 1),
            m.collisions,
            m.at_fault_collisions,
            fmt_opt(m.min_clearance_m, 4),
            m.deadlocks_detected,
            m.swaps_completed,
            fmt_opt(m.path_length_ratio, 3),
        );
        if e.extra_column.is_some() {
            let _ = write!(t, " {} |", r.extra.as_deref().unwrap_or("-"));
        }
        match r.claim {
            Some((text, held)) => {
                let _ = writeln!(t, " {text} | {} |", if held { "yes" } else { "**no**" });
            }
            None => t.push_str(" - | - |\n"),
        }
    }
    t
}

fn results_md(header: &str, experiments: &[Experiment]) -> String {
    let mut s = format!("# Results\n\n{header}\nEvery experiment of the paper's Section \"Result\", with V-RVO, ORCA and BVC, single (SI) and double (DI) integrators, the paper's parameters (radius 0.25 m, 2 m/s, 1 m/s², dt 0.1 s) and the scenario files of `scenarios/paper/`. Collisions are agent–agent pair-steps whose clearance fell below −1e-9 m at any instant (continuous-time monitor); *at fault* counts those in which a planning agent moved towards the other at first contact. *Paper* is what the paper reports for the run, *reproduced* whether our run shows it.\n\n");
    let (mut checked, mut held) = (0, 0);
    for e in experiments {
        for r in &e.rows {
            if let Some((_, h)) = r.claim {
                checked += 1;
                held += usize::from(h);
            }
        }
    }
    let _ = writeln!(s, "**{held} of {checked} claims of the paper reproduced.** Where one is not, the notes under its table say what we measured instead.\n");
    for e in experiments {
        let _ = writeln!(s, "## {}\n\n{}\n\n{}", e.title, e.paper, table(e));
        for n in &e.notes {
            let _ = writeln!(s, "- {n}");
        }
        if !e.notes.is_empty() {
            s.push('\n');
        }
        for (path, name) in &e.figures {
            let _ = writeln!(s, "![{name}]({path})");
        }
        s.push('\n');
    }
    s
}

/// Sections of `results.md` that other commands write (each names its command): the report
/// keeps them as they are, after its own. Their runs take far longer than the report's.
const KEPT_SECTIONS: [&str; 3] = ["## Safety", "## Deadlock resolution", "## Liveness"];

/// Sections of `performance.md` written by hand from measurements of other commands (each gives
/// its commands): the report keeps them as they are, after its own.
const KEPT_PERFORMANCE_SECTIONS: [&str; 1] = ["## Outputs and memory"];

/// The sections of `old` headed by one of `headings`, each from its heading to the next `## `
/// heading, in the order they appear.
fn kept_sections(old: &str, headings: &[&str]) -> String {
    let mut kept = String::new();
    let mut keep = false;
    for line in old.lines() {
        if line.starts_with("## ") {
            keep = headings.contains(&line.trim_end());
        }
        if keep {
            kept.push_str(line);
            kept.push('\n');
        }
    }
    kept
}

fn circles(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("antipodal circles N = 4, 10, 25");
    let mut rows = Vec::new();
    let mut figures = Vec::new();
    let mut notes = Vec::new();
    for n in [4, 10, 25] {
        let mut base = ctx.scenario(&format!("paper/circle-{n}.toml"))?;
        ctx.max_steps(&mut base, 400)?;
        for dynamics in DYNAMICS {
            for planner in PLANNERS {
                let r = ctx.run(&with(&base, planner, dynamics))?;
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
                rows.push(Row::new(r.metrics, claim, None));
            }
        }
    }
    Ok(Experiment {
        title: "Antipodal circle, N = 4, 10, 25 (paper Figs. SI and DI)".into(),
        paper: "The paper: V-RVO computes collision-free trajectories for SI and DI with 4, 10 and 25 agents; \"ORCA cannot compute collision-free trajectories for the 25-agent scenario\" with DI. Circle radii 2, 3 and 5 m (the RVO2 reference data's).".into(),
        extra_column: None,
        rows,
        notes,
        figures,
    })
}

fn circle_70(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("antipodal circle N = 70");
    let mut base = ctx.scenario("paper/circle-70.toml")?;
    ctx.max_steps(&mut base, 300)?;
    let mut rows = Vec::new();
    let mut figures = Vec::new();
    for dynamics in DYNAMICS {
        for planner in PLANNERS {
            let r = ctx.run(&with(&base, planner, dynamics))?;
            let claim = match planner {
                PlannerKind::Vrvo => Some(COLLISION_FREE),
                PlannerKind::Orca => Some(COLLIDES),
                _ => None,
            };
            if dynamics == DynamicsKind::Single && planner != PlannerKind::Bvc {
                figures.push(ctx.figure(&r, &format!("circle-70-{planner}-{dynamics}"))?);
            }
            rows.push(Row::new(r.metrics, claim, None));
        }
    }
    Ok(Experiment {
        title: "Antipodal circle, N = 70 (paper Fig. 70)".into(),
        paper: "The paper: with 70 agents V-RVO is collision-free and ORCA collides (its constraints become infeasible). Circle radius 8 m.".into(),
        extra_column: None,
        rows,
        notes: Vec::new(),
        figures,
    })
}

fn head_on(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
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
        paper:
            "The paper: V-RVO's trajectories for four pairs approaching head-on are collision-free."
                .into(),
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

fn three_agents(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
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
        paper: "The paper: two agents travel right to left and one left to right; with ORCA the lone agent \"stays at the same position for several time steps\", with V-RVO it deviates and passes. *Lone agent stalled* is the time (s) agent 2 spent below 10 % of its speed limit, after its first second and before it arrived; the ORCA claim counts as reproduced at 2 s or more, V-RVO's when all arrive without collision and the lone agent stalled less than 1 s.".into(),
        extra_column: Some("lone agent stalled (s)"),
        rows,
        notes: Vec::new(),
        figures,
    })
}

fn formation(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
    ctx.begin("formation");
    let mut rows = Vec::new();
    let mut figures = Vec::new();
    // The reversed variant deadlocks with single integrators (see the scenario file's comment).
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
        paper: "The paper: 16 agents on a circle go to a 4 × 4 grid with 1.25 m spacing; without deadlock resolution some agents never arrive, with it all arrive. Circle radius 5 m (our choice; the paper gives none). Our single-integrator V-RVO brings all 16 to the grid without any deadlock, so the rows *reversed goals* run `formation-16-reversed.toml` (agent k to grid cell 15 − k, the paper's speed rule), where one agent stops short without resolution.".into(),
        extra_column: Some("deadlock resolution"),
        rows,
        notes: Vec::new(),
        figures,
    })
}

fn jittered_circle(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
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
        paper: "The 25-agent circle with every start moved by a fixed pattern of at most 1 cm per coordinate, so that the exact mirror symmetry is gone. The claims checked are the paper's for the exact circle.".into(),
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

fn speed_rules(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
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
        paper: "V-RVO SI with the paper's Eq. 9 (`v_max` beyond 1 m, speed equal to the distance within it) and with the fast rule `min(v_max, |p_rvo - p_i| / dt)` (the default). Both keep the next position in the cell; the paper's rule slows agents near the boundary. The claim checked is the paper's collision-free one.".into(),
        extra_column: Some("speed rule"),
        rows,
        notes: Vec::new(),
        figures: Vec::new(),
    })
}

fn cone_speeds(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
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
                Some(format!("{cone_speed:?}").to_lowercase()),
            ));
        }
    }
    Ok(Experiment {
        title: "Ablation: which velocity the RVO cones test".into(),
        paper: "The paper superimposes the cones on the cell with the agent as the origin of velocity space, and leaves open which velocity a boundary point stands for. *preferred*: full speed in the point's direction (the default); *commanded*: the velocity the speed rule commands towards the point; *overlay*: the offset `p - p_i` read as a velocity (1 m ↔ 1 m/s). V-RVO SI, fast speed rule.".into(),
        extra_column: Some("cones test"),
        rows,
        notes: Vec::new(),
        figures: Vec::new(),
    })
}

fn di_cells(ctx: &mut Ctx<'_>) -> Result<Experiment, CliError> {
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
        paper: "V-RVO DI in the paper's cells (cells from positions, the braking-aware cell of Eq. 8, Eq. 7 plans checked in today's cell) and in the braking-segment cells (separating lines between the agents' braking segments, every step checked so that braking from its end stays in the cell: passive safety by construction). The default is the one that measures safer without stalling more.".into(),
        extra_column: Some("cell"),
        rows,
        notes: Vec::new(),
        figures: Vec::new(),
    })
}

/// The circle radius for `n` agents: the paper data's radii at 4, 10, 25 and 70 agents, linear in
/// between (m).
pub fn circle_radius(n: usize) -> f64 {
    let known = [(4.0, 2.0), (10.0, 3.0), (25.0, 5.0), (70.0, 8.0)];
    let x = n as f64;
    if x <= known[0].0 {
        return known[0].1;
    }
    for w in known.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if x <= x1 {
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
        }
    }
    8.0 * x / 70.0
}

fn circle_scenario(n: usize, planner: PlannerKind, steps: u64) -> Result<Scenario, CliError> {
    let text = format!(
        "name = \"circle-{n}\"\ndt = 0.1\nmax_steps = {steps}\n[defaults]\nplanner = \"{planner}\"\n[[generators]]\nkind = \"circle\"\ncount = {n}\ncircle_radius = {}\n",
        circle_radius(n)
    );
    Ok(Scenario::from_toml_str(&text, "report")?)
}

struct ScalingRow {
    n: usize,
    vrvo: f64,
    orca: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The paper's scalability experiment: planning time per agent-step on circles of 5 to 70 agents,
/// V-RVO and ORCA alternating in the same run, median of the repeats.
fn scalability(ctx: &mut Ctx<'_>) -> Result<Vec<ScalingRow>, CliError> {
    ctx.begin("scalability, 5 to 70 agents");
    let sizes: Vec<usize> = if ctx.opts.quick {
        vec![5, 25, 70]
    } else {
        (1..=14).map(|k| 5 * k).collect()
    };
    let (repeats, steps) = if ctx.opts.quick { (1, 100) } else { (3, 300) };
    let mut rows = Vec::new();
    for n in sizes {
        let (mut v, mut o) = (Vec::new(), Vec::new());
        for _ in 0..repeats {
            for (planner, out) in [(PlannerKind::Vrvo, &mut v), (PlannerKind::Orca, &mut o)] {
                let s = circle_scenario(n, planner, steps)?;
                let mut w = World::from_scenario(&s, 1)?;
                out.push(w.run(steps)?.us_per_agent_step);
            }
        }
        rows.push(ScalingRow {
            n,
            vrvo: median(v),
            orca: median(o),
        });
    }
    let chart = |f: fn(&ScalingRow) -> f64| rows.iter().map(|r| (r.n as f64, f(r))).collect();
    write_line_chart(
        ctx.figures.join("scalability.svg"),
        "Planning time per agent, antipodal circles",
        "agents",
        "µs per agent-step",
        &[
            Series {
                name: "V-RVO".into(),
                points: chart(|r| r.vrvo),
            },
            Series {
                name: "ORCA".into(),
                points: chart(|r| r.orca),
            },
        ],
    )?;
    Ok(rows)
}

/// The scaling crowd and its world (defined in `vrvo-sim`, shared with the benches).
pub use vrvo_sim::{crowd, crowd_world};

struct CrowdRow {
    n: usize,
    planner: PlannerKind,
    threads: usize,
    step_us: f64,
    plan_us: f64,
}

/// How many steps of the scaling crowd are timed, after its first [`CROWD_START_STEPS`].
const CROWD_STEPS: usize = 5;

fn crowd_scaling(ctx: &mut Ctx<'_>) -> Result<Vec<CrowdRow>, CliError> {
    ctx.begin("large-crowd scaling");
    let sizes: &[usize] = if ctx.opts.quick {
        &[100, 1_000]
    } else {
        &[100, 1_000, 10_000, 100_000]
    };
    let mut rows = Vec::new();
    for &n in sizes {
        for planner in [PlannerKind::Vrvo, PlannerKind::Orca] {
            for threads in [1, 2] {
                // The same steps at every size: the crowd's load changes as agents arrive, so
                // per-agent costs compare only over the same steps.
                let mut w = crowd_world(n, planner, threads)?;
                let before = w.metrics();
                let t = Instant::now();
                for _ in 0..CROWD_STEPS {
                    w.step()?;
                }
                let step_us = t.elapsed().as_secs_f64() * 1e6 / (n * CROWD_STEPS) as f64;
                let after = w.metrics();
                // Planning time of the timed steps only.
                let plan_us = (after.us_per_agent_step * (after.steps as f64)
                    - before.us_per_agent_step * (before.steps as f64))
                    / CROWD_STEPS as f64;
                rows.push(CrowdRow {
                    n,
                    planner,
                    threads,
                    step_us,
                    plan_us,
                });
                (ctx.log)(&format!(
                    "  {n} {planner} {threads}t: {step_us:.2} µs per agent-step"
                ));
            }
        }
    }
    Ok(rows)
}

/// A table of criterion's estimates (mean, µs) found under `dir`, or a note that there are none.
fn criterion_section(dir: &Path) -> String {
    let mut rows: Vec<(String, f64)> = Vec::new();
    for group in [
        "plan",
        "orca_velocity",
        "orca_agent_step",
        "cell",
        "neighbours",
        "step",
        "velocity",
        "run",
    ] {
        let mut benches = Vec::new();
        collect_estimates(&dir.join(group), group, &mut benches);
        rows.extend(benches);
    }
    if rows.is_empty() {
        return "No criterion results found under `target/criterion`: run `cargo bench -p vrvo-benches -- --quick` first, then this report.\n".into();
    }
    rows.sort_by(|a, b| a.0.cmp(&b.0));
    let mut t = String::from("| benchmark | mean (µs) |\n|---|---|\n");
    for (name, us) in rows {
        let _ = writeln!(t, "| `{name}` | {us:.3} |");
    }
    t
}

fn collect_estimates(dir: &Path, prefix: &str, out: &mut Vec<(String, f64)>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let path = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        if name == "report" || !path.is_dir() {
            continue;
        }
        let est = path.join("new/estimates.json");
        if let Some(ns) = std::fs::read_to_string(&est)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["mean"]["point_estimate"].as_f64())
        {
            out.push((format!("{prefix}/{name}"), ns / 1e3));
        } else {
            collect_estimates(&path, &format!("{prefix}/{name}"), out);
        }
    }
}

fn performance_md(
    header: &str,
    scaling: &[ScalingRow],
    crowd: &[CrowdRow],
    criterion: &str,
) -> String {
    let mut s = format!("# Performance\n\n{header}\nTimes are wall-clock, of the workspace's release profile (fat LTO, one codegen unit; the benches inherit it). *Planning* is the time of the planner calls alone (µs per agent-step); *step* is a whole `World::step` (neighbour search, planning, motion, continuous safety monitor) per agent.\n\n");
    s.push_str("## The paper's scalability experiment: 5 to 70 agents\n\nAntipodal circles (radii as the paper data's at 4, 10, 25, 70 agents, linear in between), single integrators, planning time per agent-step. V-RVO and ORCA alternate in the same run; each figure is the median of the repeats. The paper reports 1–2 ms per agent for V-RVO, about 3× ORCA.\n\n| agents | V-RVO (µs) | ORCA (µs) | V-RVO / ORCA |\n|---|---|---|---|\n");
    for r in scaling {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {:.2} | {:.1} |",
            r.n,
            r.vrvo,
            r.orca,
            r.vrvo / r.orca
        );
    }
    s.push_str("\n![Planning time per agent](figures/scalability.svg)\n\n");
    let _ = write!(
        s,
        "## Large crowds: 100 to 100,000 agents\n\nThe crowd of `vrvo_cli::report::crowd`: agents at one per 1.5 m², each going to a goal at most 8 m away, timed over steps {} to {} (the same steps at every size: the load falls as agents arrive).\n\n| agents | planner | threads | step (µs per agent) | planning (µs per agent) |\n|---|---|---|---|---|\n",
        CROWD_START_STEPS + 1,
        CROWD_START_STEPS + CROWD_STEPS
    );
    for r in crowd {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.2} | {:.2} |",
            r.n, r.planner, r.threads, r.step_us, r.plan_us
        );
    }
    let per_agent = |n: usize, p: PlannerKind, t: usize| {
        crowd
            .iter()
            .find(|r| r.n == n && r.planner == p && r.threads == t)
            .map(|r| r.step_us)
    };
    if let (Some(a), Some(b)) = (
        per_agent(1_000, PlannerKind::Vrvo, 1),
        per_agent(100_000, PlannerKind::Vrvo, 1),
    ) {
        let _ = writeln!(s, "\nLinear scaling: V-RVO's cost per agent at 100,000 agents is {:.2}× its cost at 1,000 (target: within 1.5×).", b / a);
    }
    if let Some(a) = per_agent(10_000, PlannerKind::Vrvo, 2) {
        let _ = writeln!(
            s,
            "A V-RVO step of 10,000 agents on 2 threads takes {:.1} ms (target: under 50 ms).",
            a * 10_000.0 / 1e3
        );
    }
    let _ = write!(s, "\n## Criterion benchmarks\n\nRead from criterion's files (`target/criterion/*/new/estimates.json`), produced by `cargo bench -p vrvo-benches -- --quick`; each is the mean time of one iteration: a planner call (`plan/<planner>/<neighbours>`, one agent of RVO2's circle-25 run at step 25), an ORCA velocity (`orca_velocity`), a cell (`cell`), a neighbour search over 10,000 agents (`neighbours`), the sixth step of the crowd above, each on a fresh world (`step/<planner>_<threads>t/<agents>`), and, beside the Rust port `dodgy_2d` 0.5 (not RVO2-conformant, f32): one velocity on identical inputs (`velocity/<who>/<neighbours>`, agent 4 of the same state) and 100 whole steps of the 25-agent circle, each with its own trajectories (`run/<who>/circle25x100`, our world including its neighbour search and continuous safety monitor; a plain brute-force loop for dodgy_2d, and the same plain loop around our ORCA, `vrvo_orca_loop`, and around our V-RVO, `vrvo_vrvo_loop`).\n\n{criterion}");
    s
}
