//! The Markdown of `results.md` and `performance.md`: tables from the experiments' rows, and the
//! prose, kept in `text/*.md` beside this file.

use std::fmt::Write as _;

use vrvo_scenario::PlannerKind;
use vrvo_sim::CROWD_START_STEPS;

use super::experiments::Experiment;
use super::performance::{CrowdRow, ScalingRow, CROWD_STEPS};

pub(super) fn fmt_opt(x: Option<f64>, digits: usize) -> String {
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

pub(super) fn results_md(header: &str, experiments: &[Experiment]) -> String {
    let mut s = format!("# Results\n\n{header}\n{}\n\n", text!("results-intro"));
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

pub(super) fn performance_md(
    header: &str,
    scaling: &[ScalingRow],
    crowd: &[CrowdRow],
    criterion: &str,
) -> String {
    let mut s = format!(
        "# Performance\n\n{header}\n{}\n\n",
        text!("performance-intro")
    );
    let _ = write!(
        s,
        "## The paper's scalability experiment: 5 to 70 agents\n\n{}\n\n| agents | V-RVO (µs) | ORCA (µs) | V-RVO / ORCA |\n|---|---|---|---|\n",
        text!("scalability")
    );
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
        "## Large crowds: 100 to 100,000 agents\n\n{}\n\n| agents | planner | threads | step (µs per agent) | planning (µs per agent) |\n|---|---|---|---|---|\n",
        text!("large-crowds")
            .replace("{first}", &(CROWD_START_STEPS + 1).to_string())
            .replace("{last}", &(CROWD_START_STEPS + CROWD_STEPS).to_string())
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
    let _ = write!(
        s,
        "\n## Criterion benchmarks\n\n{}\n\n{criterion}",
        text!("criterion")
    );
    s
}
