//! `vrvo suite`: the randomised suites of `vrvo_sim::safety` with any planner, deadlock flag and
//! step limit, as one row of the liveness table (arrival and collisions).

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use vrvo_sim::safety::{
    run_suite_with, summarise, Blocker, SceneOutcome, ShortAgent, Suite, SuiteConfig, SuiteSummary,
};
use vrvo_sim::{cooperation_of, Cooperation, Resolution};

use crate::app::CliError;
use crate::{write_line_chart, Series};

/// What `vrvo suite` runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteOptions {
    /// Which suite: single or double integrators.
    pub suite: Suite,
    /// One configuration per row: planner, deadlock flag, resolution and step limit.
    pub configs: Vec<SuiteConfig>,
    /// The seeds, `A..B` (B excluded).
    pub seeds: Range<u64>,
    /// Threads, one scene per thread at a time (the figures do not depend on it).
    pub threads: usize,
    /// Where to draw the fraction of agents arrived against time, one line per row (SVG).
    pub plot: Option<PathBuf>,
    /// Where to write the agents short of their goals, and why (JSON; [`why_short`]).
    pub why_short: Option<PathBuf>,
}

/// Steps between two points of the arrival plot.
pub const PLOT_EVERY_STEPS: usize = 10;

/// The fraction of all agents of `outcomes` within the goal tolerance after each step up to
/// `steps` (a scene that ended early, all arrived, keeps its last count).
pub fn arrival_curve(outcomes: &[SceneOutcome], steps: u64) -> Vec<f64> {
    let agents: usize = outcomes.iter().map(|o| o.counts.0).sum();
    (0..steps as usize)
        .map(|k| {
            let arrived: usize = outcomes
                .iter()
                .map(|o| match o.arrived_by_step.get(k) {
                    Some(&n) => n,
                    None => o
                        .arrived_by_step
                        .last()
                        .copied()
                        .unwrap_or(o.metrics.arrived),
                })
                .sum();
            arrived as f64 / agents.max(1) as f64
        })
        .collect()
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
    s.parse::<Suite>().map_err(|e| e.to_string())
}

/// The table's header: the columns of [`row`].
pub const HEADER: &str = "| planner | dynamics | deadlock resolution | steps | seeds | agents arrived | \
scenes where all arrived | collisions (pair-steps) | at fault with agents | at fault with moving obstacles |\n\
|---|---|---|---|---|---|---|---|---|---|\n";

/// The table's "deadlock resolution" cell for configuration `c` in `suite`: `off`, `on: ` and
/// what agents with the flag do (`nothing`, `yield`, `swap`, `yield and swap`), or `–` for
/// planners that never resolve deadlocks (ORCA, non-reactive agents).
pub fn resolution_label(suite: Suite, c: &SuiteConfig) -> &'static str {
    let how = match c.resolution_in(suite) {
        Resolution::Off => "on: nothing",
        Resolution::Yield => "on: yield",
        Resolution::Swap => "on: swap",
        Resolution::YieldAndSwap => "on: yield and swap",
    };
    match (cooperation_of(c.planner), c.deadlock) {
        (Cooperation::Cell, true) => how,
        (Cooperation::Cell, false) => "off",
        _ => "–",
    }
}

/// One row of the table for `summary`, run with `c` on the seeds of `opts`.
pub fn row(opts: &SuiteOptions, c: &SuiteConfig, summary: &SuiteSummary) -> String {
    let percent = if summary.agents == 0 {
        0.0
    } else {
        100.0 * summary.arrived as f64 / summary.agents as f64
    };
    let dynamics = opts.suite.as_str();
    let resolution = resolution_label(opts.suite, c);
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

/// One configuration's run of a suite: what its table row, its line of the arrival plot and its
/// table of blockers are made of.
#[derive(Debug, Clone)]
pub struct SuiteRun {
    /// The configuration.
    pub config: SuiteConfig,
    /// The summary over the seeds.
    pub summary: SuiteSummary,
    /// Every agent short of its goal at the end of its scene, scene by scene.
    pub short: Vec<ShortAgent>,
    /// The fraction of all agents arrived after each step, `config.steps` entries
    /// ([`arrival_curve`]).
    pub arrival: Vec<f64>,
}

impl SuiteRun {
    /// The arrival curve as a line of the plot: time (s) against agents arrived (%), a point
    /// every [`PLOT_EVERY_STEPS`] steps and at the last, named by the planner (and ", resolution
    /// off" without deadlock resolution).
    pub fn arrival_series(&self) -> Series {
        let dt = vrvo_sim::WorldConfig::default().dt;
        let curve = &self.arrival;
        let points = curve
            .iter()
            .enumerate()
            .filter(|(k, _)| (k + 1) % PLOT_EVERY_STEPS == 0 || k + 1 == curve.len())
            .map(|(k, &f)| ((k + 1) as f64 * dt, 100.0 * f))
            .collect();
        let resolution = if self.config.deadlock {
            ""
        } else {
            ", resolution off"
        };
        Series {
            name: format!("{}{resolution}", self.config.planner),
            points,
        }
    }
}

/// Runs the suite of `opts` once per configuration, on its seeds and threads (the plot and the
/// JSON of `opts` are not written: [`suite`] writes them).
///
/// # Errors
/// [`CliError::Sim`] when a scene fails to run.
pub fn run_configs(opts: &SuiteOptions) -> Result<Vec<SuiteRun>, CliError> {
    opts.configs
        .iter()
        .map(|c| {
            let outcomes = run_suite_with(opts.suite, c, opts.seeds.clone(), opts.threads)?;
            Ok(SuiteRun {
                config: *c,
                summary: summarise(&outcomes),
                arrival: arrival_curve(&outcomes, c.steps),
                short: outcomes.into_iter().flat_map(|o| o.short).collect(),
            })
        })
        .collect()
}

/// The suite's name in titles and prose: `single-integrator`, `double-integrator`,
/// `differential-drive` or `accelerated-drive`.
pub fn suite_title(suite: Suite) -> &'static str {
    match suite {
        Suite::SingleIntegrator => "single-integrator",
        Suite::DoubleIntegrator => "double-integrator",
        Suite::DifferentialDrive => "differential-drive",
        Suite::AcceleratedDrive => "accelerated-drive",
    }
}

/// Draws `series` (agents arrived against time) as the arrival plot of `suite` on `seeds`, an SVG
/// file at `path`.
///
/// # Errors
/// [`CliError::Output`] when the file cannot be written.
pub fn write_arrival_plot(
    path: &Path,
    suite: Suite,
    seeds: &Range<u64>,
    series: &[Series],
) -> Result<(), CliError> {
    let title = format!(
        "Agents arrived, {} suite, seeds {}..{}",
        suite_title(suite),
        seeds.start,
        seeds.end
    );
    write_line_chart(path, &title, "time (s)", "agents arrived (%)", series)?;
    Ok(())
}

/// Runs the suite once per configuration and returns the table (header and one row each) and the
/// summaries; draws the arrival plot and writes the agents short of their goals when asked.
///
/// # Errors
/// [`CliError::Sim`] when a scene fails to run, [`CliError::Output`] when the plot or the JSON
/// cannot be written.
pub fn suite(opts: &SuiteOptions) -> Result<(String, Vec<SuiteSummary>), CliError> {
    let runs = run_configs(opts)?;
    let mut table = HEADER.to_string();
    for r in &runs {
        table.push_str(&row(opts, &r.config, &r.summary));
    }
    if let Some(path) = &opts.plot {
        let series: Vec<Series> = runs.iter().map(SuiteRun::arrival_series).collect();
        write_arrival_plot(path, opts.suite, &opts.seeds, &series)?;
    }
    if let Some(path) = &opts.why_short {
        let short: Vec<serde_json::Value> = runs
            .iter()
            .map(|r| {
                serde_json::json!({
                    "planner": r.config.planner.to_string(),
                    "deadlock": r.config.deadlock,
                    "steps": r.config.steps,
                    "short": r.short,
                })
            })
            .collect();
        crate::write_json(path, &short)?;
        for r in &runs {
            let agents: Vec<&ShortAgent> = r.short.iter().collect();
            table.push_str(&why_short(&r.config.planner.to_string(), &agents));
        }
    }
    Ok((table, runs.into_iter().map(|r| r.summary).collect()))
}

/// What blocks the agents short of their goals: one line per kind of blocker, with how many agents,
/// their median distance to the goal, speed and time stalled.
pub fn why_short(planner: &str, agents: &[&ShortAgent]) -> String {
    let kind = |b: &Blocker| match b {
        Blocker::Agent { parked: true, .. } => "an agent at its goal",
        Blocker::Agent { parked: false, .. } => "an agent short of its goal",
        Blocker::StaticObstacle { .. } => "a static obstacle",
        Blocker::MovingObstacle { .. } => "a moving obstacle",
        Blocker::Nothing => "nothing within reach",
    };
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let mut out = format!(
        "\n{planner}: {} agents short of their goals\n\n| in the way | agents | median distance to goal (m) | median speed (m/s) | median time stalled (s) |\n|---|---|---|---|---|\n",
        agents.len()
    );
    let mut kinds: Vec<&str> = agents.iter().map(|a| kind(&a.blocker)).collect();
    kinds.sort_unstable();
    kinds.dedup();
    for k in kinds {
        let these: Vec<&&ShortAgent> = agents.iter().filter(|a| kind(&a.blocker) == k).collect();
        out.push_str(&format!(
            "| {k} | {} | {:.2} | {:.3} | {:.1} |\n",
            these.len(),
            median(these.iter().map(|a| a.distance).collect()),
            median(these.iter().map(|a| a.speed).collect()),
            median(these.iter().map(|a| a.stalled_for).collect()),
        ));
    }
    out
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
