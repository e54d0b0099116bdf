//! The Fleet section of `results.md`: runs of `vrvo fleet` (real processes over Zenoh, in real
//! time), read from the `fleet.json` each run wrote, committed as `<docs>/fleet/*.json`.
//!
//! The report does not run the fleets itself: each takes wall time (a 10 Hz run lasts as long as
//! the scenario), spawns a process per agent, and measures the machine's scheduling as much as
//! the code, so the runs are made one at a time on a quiet machine with the command each file
//! names, and the report only renders them.

use std::fmt::Write as _;
use std::path::Path;

use serde::Deserialize;

use super::markdown::fmt_opt;
use crate::app::CliError;
use crate::OutputError;

/// What the section reads of a `fleet.json` ([`crate::fleet::FleetReport`]).
#[derive(Debug, Clone, Deserialize)]
struct Run {
    scenario: String,
    dt: f64,
    command: String,
    commit: String,
    rate: f64,
    faults: vrvo_fleet::Faults,
    kills: Vec<KillRow>,
    survivors: usize,
    survivors_arrived: usize,
    latency_median_ms: Option<f64>,
    latency_p99_ms: Option<f64>,
    delivery_median_ms: Option<f64>,
    delivery_p99_ms: Option<f64>,
    ticks: u64,
    late_ticks: u64,
    max_lag_ms: f64,
    missing_states: u64,
    metrics: Metrics,
}

#[derive(Debug, Clone, Deserialize)]
struct KillRow {
    id: u32,
    step: u64,
}

#[derive(Debug, Clone, Deserialize)]
struct Metrics {
    dynamics: String,
    agents: usize,
    steps: u64,
    collisions: u64,
    at_fault_collisions: u64,
    min_clearance_m: Option<f64>,
    makespan_s: Option<f64>,
}

/// The Fleet section, from its `## Fleet` heading, for the runs in `dir` (every `*.json`, in
/// the order of their names); without runs, the section says so.
pub(super) fn fleet_section(dir: &Path) -> Result<String, CliError> {
    let mut runs = Vec::new();
    let mut names: Vec<_> = match std::fs::read_dir(dir) {
        Ok(entries) => entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect(),
        Err(_) => Vec::new(),
    };
    names.sort();
    for path in &names {
        let text = std::fs::read_to_string(path).map_err(|source| {
            CliError::Output(OutputError::Io {
                path: path.clone(),
                source,
            })
        })?;
        let run: Run = serde_json::from_str(&text)
            .map_err(|e| CliError::Fleet(format!("{}: not a fleet.json: {e}", path.display())))?;
        runs.push((
            path.file_stem()
                .map_or(String::new(), |s| s.to_string_lossy().into_owned()),
            run,
        ));
    }
    Ok(section(&runs))
}

fn faults(r: &Run) -> String {
    let f = &r.faults;
    let mut parts = Vec::new();
    if f.loss > 0.0 {
        parts.push(format!("{:.0} % loss", f.loss * 100.0));
    }
    if f.delay > 0 {
        parts.push(format!("{}-step delay", f.delay));
    }
    if f.jitter > 0 {
        parts.push(format!("jitter {}", f.jitter));
    }
    for k in &r.kills {
        parts.push(format!("agent {} killed at step {}", k.id, k.step));
    }
    if parts.is_empty() {
        "none".into()
    } else {
        parts.join(", ")
    }
}

fn section(runs: &[(String, Run)]) -> String {
    let mut t = String::from("## Fleet\n\n");
    t.push_str(text!("fleet"));
    t.push_str("\n\n");
    if runs.is_empty() {
        t.push_str("No fleet runs are recorded yet.\n");
        return t;
    }
    t.push_str("| run | scenario | dynamics | processes | rate | faults | arrived (survivors) | makespan (s) | collisions | at fault | min clearance (m) | latency median / p99 (ms) | delivery median / p99 (ms) | late ticks | missing states |\n");
    t.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (name, r) in runs {
        let m = &r.metrics;
        let _ = writeln!(
            t,
            "| {name} | {} | {} | {} | {} | {} | {}/{} | {} | {} | {} | {} | {} / {} | {} / {} | {} of {} (max lag {:.0} ms) | {} |",
            r.scenario,
            m.dynamics,
            m.agents,
            r.rate,
            faults(r),
            r.survivors_arrived,
            r.survivors,
            fmt_opt(m.makespan_s, 1),
            m.collisions,
            m.at_fault_collisions,
            fmt_opt(m.min_clearance_m, 4),
            fmt_opt(r.latency_median_ms, 1),
            fmt_opt(r.latency_p99_ms, 1),
            fmt_opt(r.delivery_median_ms, 1),
            fmt_opt(r.delivery_p99_ms, 1),
            r.late_ticks,
            r.ticks,
            r.max_lag_ms,
            r.missing_states,
        );
    }
    let real_time = runs
        .iter()
        .filter(|(_, r)| r.rate == 1.0 && r.ticks > 0)
        .filter(|(_, r)| r.late_ticks == 0 && r.missing_states == 0)
        .max_by_key(|(_, r)| r.metrics.agents);
    match real_time {
        Some((name, r)) => {
            let _ = writeln!(
                t,
                "\n**Scale.** The largest of these fleets that ran in real time at {:.0} Hz (no agent-tick began after the next was due, no state missing at the monitor): {} processes ({name}).",
                1.0 / r.dt,
                r.metrics.agents
            );
        }
        None => t.push_str("\n**Scale.** None of these fleets ran in real time.\n"),
    }
    t.push_str("\nThe commands, each run's `fleet.json` committed as `docs/fleet/<run>.json`:\n\n");
    for (name, r) in runs {
        let _ = writeln!(
            t,
            "- {name}: `{}` ({} steps, at commit `{}`)",
            r.command, r.metrics.steps, r.commit
        );
    }
    t
}
