//! `vrvo compare`: one scenario with several planners, side by side.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;
use vrvo_scenario::PlannerKind;
use vrvo_sim::{one_label, Metrics};

use super::{create_dir, load, run, CliError, RunOptions};
use crate::write_json;

/// One row of `vrvo compare`.
#[derive(Debug, Clone, Serialize)]
pub struct CompareRow {
    /// The run's metrics.
    pub metrics: Metrics,
    /// Its output directory.
    pub dir: PathBuf,
}

/// Runs the scenario once per planner (same options otherwise), writes `compare.md` and
/// `compare.json` into `out` (default `runs/<scenario>-compare/`) and each run into a subdirectory,
/// and returns the rows and the Markdown table.
pub fn compare(
    path: &Path,
    planners: &[PlannerKind],
    options: &RunOptions,
    interrupt: &AtomicBool,
) -> Result<(Vec<CompareRow>, String), CliError> {
    if planners.is_empty() {
        return Err(CliError::Usage(
            "--planners needs at least one planner".into(),
        ));
    }
    let scenario = load(path, options)?;
    let out = options
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-compare", scenario.name)));
    let mut rows = Vec::new();
    for &planner in planners {
        let dynamics = one_label(
            scenario
                .agents
                .iter()
                .map(|a| options.dynamics.unwrap_or(a.dynamics)),
        );
        let opts = RunOptions {
            planner: Some(planner),
            out: Some(out.join(format!("{planner}-{dynamics}"))),
            ..options.clone()
        };
        let o = run(path, &opts, interrupt)?;
        rows.push(CompareRow {
            metrics: o.metrics,
            dir: o.dir,
        });
        if interrupt.load(Ordering::SeqCst) {
            break;
        }
    }
    let table = compare_table(&rows);
    create_dir(&out)?;
    crate::atomic::write_atomically(&out.join("compare.md"), |w| {
        Ok(w.write_all(table.as_bytes())?)
    })?;
    let json: BTreeMap<String, &Metrics> = rows
        .iter()
        .map(|r| {
            (
                format!("{}-{}", r.metrics.planner, r.metrics.dynamics),
                &r.metrics,
            )
        })
        .collect();
    write_json(out.join("compare.json"), &json)?;
    Ok((rows, table))
}

use std::io::Write as _;

/// The Markdown table of a comparison.
pub fn compare_table(rows: &[CompareRow]) -> String {
    let mut t = String::from(
        "| planner | dynamics | arrived | makespan (s) | collisions | at fault | min clearance (m) | µs/agent-step |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let m = &r.metrics;
        let _ = writeln!(
            t,
            "| {} | {} | {}/{} | {} | {} | {} | {} | {:.2} |",
            m.planner,
            m.dynamics,
            m.arrived,
            m.agents,
            m.makespan_s.map_or("-".into(), |x| format!("{x:.1}")),
            m.collisions,
            m.at_fault_collisions,
            m.min_clearance_m.map_or("-".into(), |x| format!("{x:.4}")),
            m.us_per_agent_step,
        );
    }
    t
}
