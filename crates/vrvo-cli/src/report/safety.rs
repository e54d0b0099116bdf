//! The Safety section of `results.md`: the randomised safety suites of `vrvo_sim::safety` (V-RVO;
//! single integrators, double integrators, differential drives without and with acceleration
//! limits), every agent-step checked for collisions and cell violations.

use std::fmt::Write as _;
use std::time::Instant;

use vrvo_sim::safety::{run_suite, summarise, Suite, SuiteSummary, CELL_TOLERANCE};

use super::Ctx;
use crate::app::CliError;
use crate::suite::suite_title;

/// Scenes of each suite: seeds `0..SCENES` (`0..QUICK_SCENES` with `--quick`).
const SCENES: u64 = 1000;
/// Scenes of each suite in a quick report.
const QUICK_SCENES: u64 = 10;

/// Runs the four suites on every core (the figures do not depend on the thread count) and returns the
/// section, from its `## Safety` heading.
pub(super) fn safety(ctx: &mut Ctx<'_>) -> Result<String, CliError> {
    let scenes = if ctx.opts.quick { QUICK_SCENES } else { SCENES };
    ctx.begin(&format!("safety suites, {scenes} scenes each"));
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut summaries = Vec::new();
    for suite in [
        Suite::SingleIntegrator,
        Suite::DoubleIntegrator,
        Suite::DifferentialDrive,
        Suite::AcceleratedDrive,
    ] {
        let start = Instant::now();
        let outcomes = run_suite(suite, 0..scenes, threads)?;
        (ctx.log)(&format!(
            "  {suite:?}: {} scenes ({:.1} s)",
            outcomes.len(),
            start.elapsed().as_secs_f64()
        ));
        // The rows' names: `single integrator`, `double integrator`, `differential drive`,
        // `accelerated drive`.
        summaries.push((suite_title(suite).replace('-', " "), summarise(&outcomes)));
    }
    Ok(section(scenes, &summaries))
}

/// A clearance (m): four decimals, or two significant digits when it is within 1 mm of zero (the
/// sign of a rounding-level overlap stays visible).
/// `name` with its first letter upper case.
fn capitalised(name: &str) -> String {
    let mut c = name.chars();
    c.next()
        .map_or_else(String::new, |f| f.to_uppercase().chain(c).collect())
}

fn metres(x: Option<f64>) -> String {
    match x {
        None => "-".into(),
        Some(c) if c != 0.0 && c.abs() < 1e-3 => format!("{c:.1e}"),
        Some(c) => format!("{c:.4}"),
    }
}

/// A list of seeds, or its length and first ten when it is long.
fn seeds(s: &[u64]) -> String {
    let list = |s: &[u64]| s.iter().map(u64::to_string).collect::<Vec<_>>().join(", ");
    match s.len() {
        0 => "none".into(),
        1..=20 => list(s),
        n => format!("{n} scenes (the first ten: {})", list(&s[..10])),
    }
}

/// The section, from the suites' names and summaries.
fn section(scenes: u64, suites: &[(String, SuiteSummary)]) -> String {
    let mut t = String::from("## Safety\n\n");
    // The paragraph, then a blank line before the table.
    let _ = writeln!(
        t,
        "{}\n",
        text!("safety")
            .replace("{scenes}", &scenes.to_string())
            .replace("{cell_tolerance}", &format!("{CELL_TOLERANCE:e}"))
    );
    t.push_str(
        "| suite | scenes | all arrived | agents | scenes with obstacles (static / moving) | agent-steps | agent collisions | at fault | static-obstacle collisions | moving-obstacle collisions (at fault) | min agent clearance (m) | min obstacle clearance (m) | cell checks | cell violations (holding still in a degenerate cell) | worst excess (m) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (name, s) in suites {
        let _ = writeln!(
            t,
            "| {name} | {} | {} | {} | {} / {} | {} | {} | {} | {} | {} ({}) | {} | {} | {} | {} ({}) | {:.1e} |",
            s.scenes,
            s.all_arrived,
            s.agents,
            s.scenes_with_obstacles.0,
            s.scenes_with_obstacles.1,
            s.agent_steps,
            s.collisions,
            s.at_fault,
            s.obstacle_collisions,
            s.moving_obstacle_collisions,
            s.at_fault_with_moving,
            metres(s.min_clearance),
            metres(s.min_obstacle_clearance),
            s.cell_checks,
            s.cell_violations,
            s.cell_violations_holding_still,
            s.worst_cell_excess,
        );
    }
    t.push('\n');
    for (name, s) in suites {
        let fallbacks: Vec<String> = s
            .fallbacks
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        let braking = if s.at_fault > 0 {
            format!(
                "At-fault collisions in which the agent was braking because its braking path came \
                 too close to a moving obstacle's: {} of {}. ",
                s.at_fault_braking_for_moving, s.at_fault
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            t,
            "- {}: {braking}Seeds with an at-fault collision: {}; with any collision: {}; \
             with a cell violation: {}. Agent-steps without a cell (the agent braked): {}. \
             Fallback agent-steps: {}.",
            capitalised(name),
            seeds(&s.at_fault_seeds),
            seeds(&s.collision_seeds),
            seeds(&s.cell_violation_seeds),
            s.cell_less_steps,
            if fallbacks.is_empty() {
                "none".into()
            } else {
                fallbacks.join(", ")
            },
        );
    }
    t
}
