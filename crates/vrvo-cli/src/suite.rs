//! `vrvo suite`: the randomised suites of `vrvo_sim::safety` with any planner, deadlock flag and
//! step limit, as one row of the liveness table (arrival and collisions).

use std::ops::Range;
use std::str::FromStr;

use vrvo_scenario::PlannerKind;
use vrvo_sim::safety::{run_suite_with, summarise, Suite, SuiteConfig, SuiteSummary};

use crate::app::CliError;

/// What `vrvo suite` runs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SuiteOptions {
    /// Which suite: single or double integrators.
    pub suite: Suite,
    /// Planner, deadlock flag and step limit of every scene.
    pub config: SuiteConfig,
    /// The seeds, `A..B` (B excluded).
    pub seeds: Range<u64>,
    /// Threads, one scene per thread at a time (the figures do not depend on it).
    pub threads: usize,
}

/// Parses a range of seeds, `A..B` with `A < B` (B excluded).
///
/// # Errors
/// A message naming what is wrong, for the command line.
pub fn parse_seeds(s: &str) -> Result<Range<u64>, String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("seeds `{s}`: expected A..B, for example 0..200"))?;
    let number = |t: &str| {
        u64::from_str(t.trim()).map_err(|e| format!("seeds `{s}`: `{t}` is not a seed: {e}"))
    };
    let (a, b) = (number(a)?, number(b)?);
    if a >= b {
        return Err(format!("seeds `{s}`: the range is empty (B is excluded)"));
    }
    Ok(a..b)
}

/// Parses `single` or `double`.
///
/// # Errors
/// A message naming the accepted values.
pub fn parse_suite(s: &str) -> Result<Suite, String> {
    match s {
        "single" => Ok(Suite::SingleIntegrator),
        "double" => Ok(Suite::DoubleIntegrator),
        _ => Err(format!("suite `{s}`: expected single or double")),
    }
}

/// The table's header: the columns of [`row`].
pub const HEADER: &str = "| planner | dynamics | deadlock resolution | steps | seeds | agents arrived | \
scenes where all arrived | collisions (pair-steps) | at fault with agents | at fault with moving obstacles |\n\
|---|---|---|---|---|---|---|---|---|---|\n";

/// One row of the table for `summary`, run with `opts`.
pub fn row(opts: &SuiteOptions, summary: &SuiteSummary) -> String {
    let c = &opts.config;
    let percent = if summary.agents == 0 {
        0.0
    } else {
        100.0 * summary.arrived as f64 / summary.agents as f64
    };
    let resolution = match (c.planner, c.deadlock) {
        (PlannerKind::Vrvo | PlannerKind::Bvc, true) => "on",
        (PlannerKind::Vrvo | PlannerKind::Bvc, false) => "off",
        _ => "–",
    };
    let dynamics = match opts.suite {
        Suite::SingleIntegrator => "single",
        Suite::DoubleIntegrator => "double",
    };
    format!(
        "| {} | {dynamics} | {resolution} | {} | {}..{} | {percent:.1} % ({} / {}) | {} / {} | {} | {} | {} |\n",
        c.planner,
        c.steps,
        opts.seeds.start,
        opts.seeds.end,
        summary.arrived,
        summary.agents,
        summary.all_arrived,
        summary.scenes,
        summary.collisions,
        summary.at_fault_with_agents,
        summary.at_fault_with_moving,
    )
}

/// Runs the suite and returns the table (header and one row) and the summary.
///
/// # Errors
/// [`CliError::Sim`] when a scene fails to run.
pub fn suite(opts: &SuiteOptions) -> Result<(String, SuiteSummary), CliError> {
    let outcomes = run_suite_with(opts.suite, &opts.config, opts.seeds.clone(), opts.threads)?;
    let summary = summarise(&outcomes);
    Ok((format!("{HEADER}{}", row(opts, &summary)), summary))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_parse_as_a_half_open_range_and_bad_ones_say_why() {
        assert_eq!(parse_seeds("0..200"), Ok(0..200));
        assert_eq!(parse_seeds(" 5 .. 7"), Ok(5..7));
        let e = parse_seeds("7..7").err().unwrap_or_default();
        assert!(e.contains("empty"), "{e}");
        let e = parse_seeds("a..3").err().unwrap_or_default();
        assert!(e.contains("`a` is not a seed"), "{e}");
        let e = parse_seeds("12").err().unwrap_or_default();
        assert!(e.contains("expected A..B"), "{e}");
    }
}
