//! The criterion section of `performance.md`: criterion's own estimates, read from its files.

use std::fmt::Write as _;
use std::path::Path;

/// A table of criterion's estimates (mean, µs) found under `dir`, or a note that there are none.
pub(super) fn criterion_section(dir: &Path) -> String {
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
