//! The Liveness section of `results.md`: `vrvo suite` on the four randomised suites of
//! `vrvo_sim::safety` (single integrators, double integrators, differential drives without and
//! with acceleration limits), V-RVO with its defaults and with deadlock resolution off, ORCA and BVC, at
//! two step limits; the arrival plots of V-RVO; and what blocks the agents V-RVO leaves short.
//!
//! Every row, plot and table is what `vrvo suite` computes for the same configuration
//! ([`crate::suite::run_configs`], [`crate::suite::row`], [`crate::suite::why_short`]).

use std::fmt::Write as _;
use std::time::Instant;

use vrvo_scenario::PlannerKind;
use vrvo_sim::safety::{ShortAgent, Suite, SuiteConfig, PROGRESS, REACH};

use super::Ctx;
use crate::app::CliError;
use crate::suite::{
    resolution_label, row, run_configs, suite_title, write_arrival_plot, SuiteOptions, SuiteRun,
    HEADER,
};

/// Scenes of each suite: seeds `0..SEEDS`.
pub const SEEDS: u64 = 500;
/// Scenes of each suite in a quick report: seeds `0..QUICK_SEEDS`.
pub const QUICK_SEEDS: u64 = 3;
/// The suites, in the table's order.
const SUITES: [Suite; 4] = [
    Suite::SingleIntegrator,
    Suite::DoubleIntegrator,
    Suite::DifferentialDrive,
    Suite::AcceleratedDrive,
];
/// The two step limits (0.1 s each): the suites' own and a long one.
pub const STEPS: [u64; 2] = [400, 1500];

/// The rows of one step limit: V-RVO with its defaults, V-RVO with deadlock resolution off, ORCA
/// and BVC (both with the flag on, as `vrvo suite` runs them by default).
fn configs(steps: u64) -> [SuiteConfig; 4] {
    let config = |planner, deadlock| SuiteConfig {
        planner,
        deadlock,
        steps,
        resolution: None,
        sensing: None,
    };
    [
        config(PlannerKind::Vrvo, true),
        config(PlannerKind::Vrvo, false),
        config(PlannerKind::Orca, true),
        config(PlannerKind::Bvc, true),
    ]
}

/// The figure of a suite's arrival plot, under `figures/`.
fn figure(suite: Suite) -> &'static str {
    match suite {
        Suite::SingleIntegrator => "liveness-arrival-si.svg",
        Suite::DoubleIntegrator => "liveness-arrival-di.svg",
        Suite::DifferentialDrive => "liveness-arrival-dd.svg",
        Suite::AcceleratedDrive => "liveness-arrival-ad.svg",
    }
}

/// Runs the four suites with every configuration on every core (the figures do not depend on the
/// thread count), draws the arrival plots and returns the section, from its `## Liveness` heading.
pub(super) fn liveness(ctx: &mut Ctx<'_>) -> Result<String, CliError> {
    let seeds = if ctx.opts.quick { QUICK_SEEDS } else { SEEDS };
    ctx.begin(&format!("liveness suites, {seeds} scenes each"));
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut table = HEADER.to_string();
    let mut plots = String::new();
    let mut blockers = String::new();
    for suite in SUITES {
        let mut long_runs: Vec<SuiteRun> = Vec::new();
        for steps in STEPS {
            let opts = SuiteOptions {
                suite,
                configs: configs(steps).to_vec(),
                seeds: 0..seeds,
                threads,
                plot: None,
                why_short: None,
            };
            let start = Instant::now();
            let runs = run_configs(&opts)?;
            (ctx.log)(&format!(
                "  {suite:?}, {steps} steps: {} configurations ({:.1} s)",
                runs.len(),
                start.elapsed().as_secs_f64()
            ));
            for r in &runs {
                table.push_str(&row(&opts, &r.config, &r.summary));
            }
            long_runs = runs;
        }
        // The long runs of V-RVO, with its defaults and without resolution: the plot's lines.
        let vrvo: Vec<&SuiteRun> = long_runs
            .iter()
            .filter(|r| r.config.planner == PlannerKind::Vrvo)
            .collect();
        let series: Vec<_> = vrvo.iter().map(|r| r.arrival_series()).collect();
        write_arrival_plot(
            &ctx.figures.join(figure(suite)),
            suite,
            &(0..seeds),
            &series,
        )?;
        let _ = writeln!(
            plots,
            "![agents arrived against time, {} suite](figures/{})",
            suite_title(suite),
            figure(suite)
        );
        if let Some(defaults) = vrvo.iter().find(|r| r.config.deadlock) {
            let agents: Vec<&ShortAgent> = defaults.short.iter().collect();
            let label = format!(
                "V-RVO with its defaults, {} suite, {} steps",
                suite_title(suite),
                defaults.config.steps
            );
            blockers.push_str(&crate::suite::why_short(&label, &agents));
        }
    }
    let resolution =
        |suite| resolution_label(suite, &configs(STEPS[0])[0]).trim_start_matches("on: ");
    let fill = |text: &str| {
        text.replace("{seeds}", &seeds.to_string())
            .replace("{short}", &STEPS[0].to_string())
            .replace("{long}", &STEPS[1].to_string())
            .replace("{short_s}", &seconds(STEPS[0]))
            .replace("{long_s}", &seconds(STEPS[1]))
            .replace("{si}", resolution(Suite::SingleIntegrator))
            .replace("{di}", resolution(Suite::DoubleIntegrator))
            .replace("{dd}", resolution(Suite::DifferentialDrive))
            .replace("{ad}", resolution(Suite::AcceleratedDrive))
            .replace(
                "{ad_angular}",
                &format!("{:.2}", vrvo_sim::safety::ACCELERATED_DRIVE_ANGULAR_ACCEL),
            )
            .replace("{reach}", &REACH.to_string())
            .replace("{progress}", &PROGRESS.to_string())
    };
    Ok(format!(
        "## Liveness\n\n{}\n\n{table}\n{}\n\n{plots}\n### What blocks the agents V-RVO leaves short\n\n{}\n{blockers}",
        fill(text!("liveness")),
        fill(text!("liveness-figures")),
        fill(text!("why-short")),
    ))
}

/// `steps` steps of the suites' 0.1 s, in seconds.
fn seconds(steps: u64) -> String {
    let dt = vrvo_sim::WorldConfig::default().dt;
    // Rounded at a microsecond: 400 × 0.1 is not exactly 40 in floating point.
    format!("{}", (steps as f64 * dt * 1e6).round() / 1e6)
}
