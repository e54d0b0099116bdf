//! Guidance on against guidance off: agents arrived and collisions, on the random suites of
//! `vrvo_sim::safety` or on scenario files.
//!
//! ```text
//! cargo run --release -p vrvo-sim --example guidance_report -- --seeds 0..200
//! cargo run --release -p vrvo-sim --example guidance_report -- scenarios/guidance/*.toml
//! ```
//!
//! Suites: each scene of seeds `A..B` of both suites runs twice with the same agents (V-RVO, the
//! suite's dynamics), guidance off then on, to the suite's step limit; the table sums agents
//! arrived, scenes where all arrived and collisions, and the scenes where guidance lost an
//! arrival or added a collision are listed. Files: each scenario runs with V-RVO single and
//! double integrators and ORCA, guidance off then on, to its own step limit. Options:
//! `--suite single|double` (default both), `--threads T` (scenes run in parallel; the figures do
//! not depend on it).

use std::process::ExitCode;

use rayon::prelude::*;
use vrvo_scenario::{DynamicsKind, PlannerKind, Scenario};
use vrvo_sim::safety::{random_scene, run_world, Scene, SceneOutcome, Suite};
use vrvo_sim::{SimError, World, WorldConfig};

/// One scene of a suite with guidance `on` or off; with the number of agents short of their goals
/// at the end and, of those, how many were planning towards the real goal itself (in sight: no
/// waypoint), not a waypoint.
fn run(scene: &Scene, on: bool) -> Result<(SceneOutcome, usize, usize), SimError> {
    let mut world = scene.world(WorldConfig {
        name: format!("guidance-{}", scene.seed),
        guidance: on,
        ..WorldConfig::default()
    })?;
    let outcome = run_world(&mut world, scene.seed, scene.steps)?;
    let short: Vec<_> = world.agents().filter(|a| !a.arrived).collect();
    let at_goal = short.iter().filter(|a| a.target == a.spec.goal).count();
    Ok((outcome, short.len(), at_goal))
}

#[derive(Default)]
struct Sum {
    agents: usize,
    arrived: usize,
    all: usize,
    collisions: u64,
    obstacle: u64,
    moving: u64,
    at_fault: u64,
    cell_violations: usize,
}

impl Sum {
    fn add(&mut self, o: &SceneOutcome) {
        let m = &o.metrics;
        self.agents += m.agents;
        self.arrived += m.arrived;
        self.all += usize::from(m.all_arrived);
        self.collisions += m.collisions;
        self.obstacle += m.obstacle_collisions;
        self.moving += m.moving_obstacle_collisions;
        self.at_fault += m.at_fault_collisions;
        self.cell_violations += o.cell_violations.len();
    }

    fn row(&self, label: &str, scenes: usize) -> String {
        format!(
            "| {label} | {} / {} ({:.1} %) | {} / {scenes} | {} | {} | {} | {} | {} |",
            self.arrived,
            self.agents,
            100.0 * self.arrived as f64 / self.agents.max(1) as f64,
            self.all,
            self.collisions,
            self.obstacle,
            self.moving,
            self.at_fault,
            self.cell_violations
        )
    }
}

fn suites(seeds: std::ops::Range<u64>, which: &[Suite]) -> Result<(), SimError> {
    println!(
        "| suite, guidance | agents arrived | scenes all arrived | agent–agent collisions | static-obstacle collisions | moving-obstacle collisions | at fault | cell violations |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut notes = Vec::new();
    for &suite in which {
        let name = suite.as_str();
        let runs: Vec<(Scene, SceneOutcome, (SceneOutcome, usize, usize))> = seeds
            .clone()
            .into_par_iter()
            .map(|seed| {
                let scene = random_scene(seed, suite);
                let off = run(&scene, false)?.0;
                let on = run(&scene, true)?;
                Ok((scene, off, on))
            })
            .collect::<Result<_, SimError>>()?;
        let (mut off, mut on) = (Sum::default(), Sum::default());
        let (mut obst_off, mut obst_on) = (Sum::default(), Sum::default());
        let mut with_obstacles = 0;
        let (mut short, mut short_on_goal) = (0, 0);
        for (scene, a, (b, b_short, b_on_goal)) in &runs {
            short += b_short;
            short_on_goal += b_on_goal;
            off.add(a);
            on.add(b);
            if !scene.obstacles.is_empty() {
                with_obstacles += 1;
                obst_off.add(a);
                obst_on.add(b);
            }
            let (ma, mb) = (&a.metrics, &b.metrics);
            if mb.arrived < ma.arrived
                || mb.collisions > ma.collisions
                || mb.obstacle_collisions > ma.obstacle_collisions
                || mb.at_fault_collisions > ma.at_fault_collisions
            {
                notes.push(format!(
                    "{name} seed {}: {} agents, {} obstacles: arrived {} -> {} ({b_on_goal} of the {b_short} short aim at their real goal at the end), collisions {} -> {}, static {} -> {}, at fault {} -> {}",
                    scene.seed,
                    ma.agents,
                    scene.obstacles.len(),
                    ma.arrived,
                    mb.arrived,
                    ma.collisions,
                    mb.collisions,
                    ma.obstacle_collisions,
                    mb.obstacle_collisions,
                    ma.at_fault_collisions,
                    mb.at_fault_collisions
                ));
            }
        }
        let n = runs.len();
        notes.push(format!(
            "{name}: with guidance, {short_on_goal} of the {short} agents short of their goals at the end aim at the real goal (in sight), the others at a waypoint"
        ));
        println!("{}", off.row(&format!("{name}, off"), n));
        println!("{}", on.row(&format!("{name}, on"), n));
        println!(
            "{}",
            obst_off.row(
                &format!("{name}, off, scenes with obstacles"),
                with_obstacles
            )
        );
        println!(
            "{}",
            obst_on.row(
                &format!("{name}, on, scenes with obstacles"),
                with_obstacles
            )
        );
    }
    println!();
    if notes.is_empty() {
        println!("No scene lost an arrival or gained a collision with guidance on.");
    }
    for n in notes {
        println!("- {n}");
    }
    Ok(())
}

fn files(paths: &[String]) -> Result<(), Box<dyn std::error::Error>> {
    println!("| scenario | planner | dynamics | guidance | arrived | steps | agent collisions | obstacle collisions | replans |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for path in paths {
        let text = std::fs::read_to_string(path)?;
        let base = Scenario::from_toml_str(&text, path)?;
        for (planner, dynamics) in [
            (PlannerKind::Vrvo, DynamicsKind::Single),
            (PlannerKind::Vrvo, DynamicsKind::Double),
            (PlannerKind::Orca, DynamicsKind::Single),
        ] {
            for on in [false, true] {
                let mut s = base.clone();
                s.set_planner(planner);
                s.set_dynamics(dynamics);
                s.guidance = on;
                let mut w = World::from_scenario(&s, 1)?;
                let m = w.run(s.max_steps)?;
                println!(
                    "| {} | {planner} | {dynamics} | {} | {} / {} | {} | {} | {} | {} |",
                    s.name,
                    if on { "on" } else { "off" },
                    m.arrived,
                    m.agents,
                    m.steps,
                    m.collisions,
                    m.obstacle_collisions,
                    w.guidance_queries()
                );
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let mut seeds = 0..200;
    let mut threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut paths = Vec::new();
    let mut which = vec![Suite::SingleIntegrator, Suite::DoubleIntegrator];
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--seeds" => {
                let parsed = args.next().and_then(|v| {
                    let (a, b) = v.split_once("..")?;
                    Some(a.parse().ok()?..b.parse().ok()?)
                });
                match parsed {
                    Some(r) => seeds = r,
                    None => {
                        eprintln!("--seeds needs A..B");
                        return ExitCode::from(2);
                    }
                }
            }
            "--suite" => match args.next().map(|s| s.parse::<Suite>()) {
                Some(Ok(suite)) => which = vec![suite],
                Some(Err(e)) => {
                    eprintln!("--suite: {e}");
                    return ExitCode::from(2);
                }
                None => {
                    eprintln!("--suite needs {}", Suite::SPELLINGS.join(" or "));
                    return ExitCode::from(2);
                }
            },
            "--threads" => match args.next().and_then(|v| v.parse().ok()) {
                Some(t) if t > 0 => threads = t,
                _ => {
                    eprintln!("--threads needs a positive integer");
                    return ExitCode::from(2);
                }
            },
            _ => paths.push(a),
        }
    }
    if let Err(e) = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
    {
        eprintln!("cannot start {threads} threads: {e}");
        return ExitCode::FAILURE;
    }
    let result = if paths.is_empty() {
        suites(seeds, &which).map_err(Into::into)
    } else {
        files(&paths)
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
