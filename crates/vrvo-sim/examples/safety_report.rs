//! Runs the randomised safety suites (`vrvo_sim::safety`) and prints their figures as the
//! Markdown section "Safety" of `docs/results.md`; with `--write FILE` it also replaces that
//! section of FILE (creating the file if needed) and keeps every other section as it is.
//!
//! ```text
//! cargo run --release -p vrvo-sim --example safety_report -- --scenes 1000 --write docs/results.md
//! ```
//!
//! Options: `--scenes N` (default 1000; seeds 0..N in each suite), `--threads T` (default: all
//! cores; the figures do not depend on it), `--write FILE`.

use std::fmt::Write as _;
use std::process::ExitCode;
use std::time::Instant;

use vrvo_sim::safety::{run_suite, summarise, Suite, SuiteSummary, CELL_TOLERANCE};

struct Options {
    scenes: u64,
    threads: usize,
    write: Option<String>,
}

fn parse() -> Result<Options, String> {
    let mut o = Options {
        scenes: 1000,
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        write: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "--scenes" => {
                o.scenes = value("--scenes")?
                    .parse()
                    .map_err(|e| format!("--scenes: {e}"))?
            }
            "--threads" => {
                o.threads = value("--threads")?
                    .parse()
                    .map_err(|e| format!("--threads: {e}"))?
            }
            "--write" => o.write = Some(value("--write")?),
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(o)
}

/// A clearance (m): four decimals, or two significant digits when it is within 1 mm of zero (the
/// sign of a rounding-level overlap stays visible).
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

fn section(scenes: u64, si: &SuiteSummary, di: &SuiteSummary, command: &str) -> String {
    let mut t = String::from("## Safety\n\n");
    let _ = writeln!(
        t,
        "Written by `{command}` (do not edit by hand). Seeds 0..{scenes} of each suite \
         (`vrvo_sim::safety`): 2–100 V-RVO agents per scene, radii 0.15–0.4 m, 0.3–1 agent per m², \
         random starts and goals, static convex obstacles in about half of the scenes; the \
         double-integrator scenes (default braking-segment cells) also have non-reactive moving \
         obstacles at up to 1 m/s in about three of four. Every pair is checked over the whole \
         step by the world's continuous-time monitor; a collision is a clearance below −1e-9 m; \
         it is *at fault* when an agent of the pair moved towards the other faster than 1e-6 m/s \
         at the first instant of contact. Moving obstacles do not avoid anyone: their collisions \
         with agents that stand still are counted and allowed, only at-fault ones break passive \
         safety. Every agent-step checks that the agent's new position is in the cell its planner \
         reported, within {CELL_TOLERANCE:e} m; a *cell violation* is one beyond that, and in \
         parentheses are those in which the agent held still in a degenerate (point or segment) \
         cell whose polygon, snapped at 1e-9 m, lies beside it: the polygon misplaces the cell, no \
         command left it (`tests/safety_known_failures.rs`).\n"
    );
    t.push_str(
        "| suite | scenes | all arrived | agents | scenes with obstacles (static / moving) | agent-steps | agent collisions | at fault | static-obstacle collisions | moving-obstacle collisions (at fault) | min agent clearance (m) | min obstacle clearance (m) | cell checks | cell violations (holding still in a degenerate cell) | worst excess (m) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (name, s) in [("single integrator", si), ("double integrator", di)] {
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
    for (name, s) in [("Single integrator", si), ("Double integrator", di)] {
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
            "- {name}: {braking}Seeds with an at-fault collision: {}; with any collision: {}; \
             with a cell violation: {}. Agent-steps without a cell (the agent braked): {}. \
             Fallback agent-steps: {}.",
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

/// `text` with its `## Safety` section (up to the next `## ` heading) replaced by `new`, or `new`
/// appended when there is none.
fn replace_section(text: &str, new: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let start = lines.iter().position(|l| l.trim_end() == "## Safety");
    let Some(start) = start else {
        let mut out = if text.trim().is_empty() {
            "# Results\n\n".to_owned()
        } else {
            let mut t = text.trim_end().to_owned();
            t.push_str("\n\n");
            t
        };
        out.push_str(new);
        return out;
    };
    let end = lines[start + 1..]
        .iter()
        .position(|l| l.starts_with("## "))
        .map_or(lines.len(), |k| start + 1 + k);
    let mut out = lines[..start].join("\n");
    if !out.is_empty() {
        out.push('\n');
    }
    out.push_str(new);
    if end < lines.len() {
        out.push('\n');
        out.push_str(&lines[end..].join("\n"));
        out.push('\n');
    }
    out
}

fn main() -> ExitCode {
    let o = match parse() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("safety_report: {e}");
            return ExitCode::from(2);
        }
    };
    let mut summaries = Vec::new();
    for suite in [Suite::SingleIntegrator, Suite::DoubleIntegrator] {
        let start = Instant::now();
        match run_suite(suite, 0..o.scenes, o.threads) {
            Ok(outcomes) => {
                eprintln!(
                    "{suite:?}: {} scenes in {:.1} s",
                    outcomes.len(),
                    start.elapsed().as_secs_f64()
                );
                summaries.push(summarise(&outcomes));
            }
            Err(e) => {
                eprintln!("safety_report: {suite:?}: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    let command = format!(
        "cargo run --release -p vrvo-sim --example safety_report -- --scenes {}{}",
        o.scenes,
        o.write
            .as_ref()
            .map_or(String::new(), |w| format!(" --write {w}"))
    );
    let text = section(o.scenes, &summaries[0], &summaries[1], &command);
    print!("{text}");
    if let Some(path) = &o.write {
        let old = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(e) => {
                eprintln!("safety_report: cannot read {path}: {e}");
                return ExitCode::FAILURE;
            }
        };
        if let Err(e) = std::fs::write(path, replace_section(&old, &text)) {
            eprintln!("safety_report: cannot write {path}: {e}");
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}
