//! `vrvo`: run, compare and check V-RVO scenario files.
//!
//! Exit codes: 0 when the run finished (whatever the agents did), 2 for invalid input or usage
//! (message on stderr, `file:line:col: ...` for a scenario file), 1 for other errors, 130 when
//! interrupted by Ctrl-C (after writing everything recorded so far).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use clap::{Parser, Subcommand, ValueEnum};
use vrvo_cli::app::{self, CliError, RunOptions};
use vrvo_scenario::{DynamicsKind, PlannerKind};

#[derive(Parser)]
#[command(
    name = "vrvo",
    version,
    about = "V-RVO multi-agent collision avoidance: run, compare and check scenarios"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum OnOff {
    On,
    Off,
}

#[derive(Clone, Copy, ValueEnum)]
enum ResolutionArg {
    Off,
    Yield,
    Swap,
    YieldAndSwap,
}

impl From<ResolutionArg> for vrvo_sim::Resolution {
    fn from(r: ResolutionArg) -> Self {
        match r {
            ResolutionArg::Off => vrvo_sim::Resolution::Off,
            ResolutionArg::Yield => vrvo_sim::Resolution::Yield,
            ResolutionArg::Swap => vrvo_sim::Resolution::Swap,
            ResolutionArg::YieldAndSwap => vrvo_sim::Resolution::YieldAndSwap,
        }
    }
}

#[derive(clap::Args)]
struct Common {
    /// Dynamics of every agent.
    #[arg(long, value_parser = parse_kind::<DynamicsKind>)]
    dynamics: Option<DynamicsKind>,
    /// Deadlock resolution for every agent.
    #[arg(long, value_enum)]
    deadlock: Option<OnOff>,
    /// Stop after this many steps.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    max_steps: Option<u64>,
    /// Planning threads.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..1025))]
    threads: Option<u64>,
    /// Seed of the scenario's random generators.
    #[arg(long)]
    seed: Option<u64>,
    /// Output directory.
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar and no summary.
    #[arg(long)]
    quiet: bool,
    /// Write every N-th step (and the last) into trajectory.csv.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    record_every: Option<u64>,
    /// Do not write replay.html.
    #[arg(long)]
    no_replay: bool,
    /// Do not write plot.svg.
    #[arg(long)]
    no_plot: bool,
    /// The trajectory file: trajectory.csv, or trajectory.parquet (needs the cargo feature
    /// `parquet`).
    #[arg(long, default_value = "csv", value_parser = parse_kind::<vrvo_cli::TrajectoryFormat>)]
    format: vrvo_cli::TrajectoryFormat,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario and write trajectory.csv, metrics.json, events.csv, plot.svg and replay.html.
    Run {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Planner of every agent.
        #[arg(long, value_parser = parse_kind::<PlannerKind>)]
        planner: Option<PlannerKind>,
        #[command(flatten)]
        common: Common,
    },
    /// Run a scenario with several planners and print a table (also compare.md, compare.json).
    Compare {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Planners to compare, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "vrvo,orca", value_parser = parse_kind::<PlannerKind>)]
        planners: Vec<PlannerKind>,
        #[command(flatten)]
        common: Common,
    },
    /// Run every experiment of the paper and write results.md, performance.md and figures/.
    Report {
        /// Where to write (the repository's docs/).
        #[arg(long, default_value = "docs")]
        out: PathBuf,
        /// The scenario folder.
        #[arg(long, default_value = "scenarios")]
        scenarios: PathBuf,
        /// A short run (under 3 minutes) with fewer steps, repeats and sizes.
        #[arg(long)]
        quick: bool,
        /// No progress lines.
        #[arg(long)]
        quiet: bool,
    },
    /// Run a randomised suite (`vrvo_sim::safety`) with one configuration: arrival and collisions.
    Suite {
        /// Which suite: single or double integrators.
        #[arg(long, value_parser = vrvo_cli::suite::parse_suite)]
        suite: vrvo_sim::safety::Suite,
        /// Planners, comma-separated: one row each.
        #[arg(long, value_delimiter = ',', default_value = "vrvo", value_parser = parse_kind::<PlannerKind>)]
        planner: Vec<PlannerKind>,
        /// Deadlock resolution for every agent (V-RVO and BVC only; on by default, as in `vrvo run`).
        #[arg(long, value_enum, default_value = "on")]
        deadlock: OnOff,
        /// How agents with resolution on resolve deadlocks, for both dynamics (default: yield for
        /// single integrators, nothing for double integrators).
        #[arg(long, value_enum)]
        resolution: Option<ResolutionArg>,
        /// Seeds of the scenes, A..B (B excluded).
        #[arg(long, default_value = "0..200", value_parser = vrvo_cli::suite::parse_seeds)]
        seeds: std::ops::Range<u64>,
        /// Steps each scene runs at most (0.1 s each).
        #[arg(long, default_value_t = 400, value_parser = clap::value_parser!(u64).range(1..))]
        steps: u64,
        /// Threads (one scene per thread at a time; the figures do not depend on it).
        #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..1025))]
        threads: u64,
        /// Draw the fraction of agents arrived against time, one line per planner (SVG).
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Validate scenario files without running them.
    Check {
        /// The scenario files.
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
}

fn parse_kind<T: std::str::FromStr>(s: &str) -> Result<T, String>
where
    T::Err: std::fmt::Display,
{
    s.parse().map_err(|e: T::Err| e.to_string())
}

fn options(common: Common, planner: Option<PlannerKind>) -> RunOptions {
    RunOptions {
        planner,
        dynamics: common.dynamics,
        deadlock: common.deadlock.map(|d| matches!(d, OnOff::On)),
        max_steps: common.max_steps,
        threads: common.threads.map(|t| t as usize),
        seed: common.seed,
        out: common.out,
        quiet: common.quiet,
        record_every: common.record_every,
        no_replay: common.no_replay,
        no_plot: common.no_plot,
        format: common.format,
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = Arc::clone(&interrupt);
        // Without a handler Ctrl-C still ends the process, only without the outputs.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    }
    let result = match cli.command {
        Command::Run {
            scenario,
            planner,
            common,
        } => {
            let opts = options(common, planner);
            app::run(&scenario, &opts, &interrupt).map(|o| {
                if !opts.quiet {
                    println!("{}", app::summary(&o.metrics));
                    println!("outputs in {}/", o.dir.display());
                    if let Some(bytes) = app::peak_resident_bytes() {
                        println!("peak memory {:.1} MB", bytes as f64 / 1e6);
                    }
                }
            })
        }
        Command::Compare {
            scenario,
            planners,
            common,
        } => {
            let opts = options(common, None);
            app::compare(&scenario, &planners, &opts, &interrupt).map(|(rows, table)| {
                print!("{table}");
                if let Some(first) = rows.first() {
                    if let Some(parent) = first.dir.parent() {
                        println!("outputs in {}/", parent.display());
                    }
                }
            })
        }
        Command::Report {
            out,
            scenarios,
            quick,
            quiet,
        } => {
            let opts = vrvo_cli::report::ReportOptions {
                out,
                scenarios,
                quick,
            };
            let mut log = |line: &str| {
                if !quiet {
                    eprintln!("{line}");
                }
            };
            vrvo_cli::report::report(&opts, &interrupt, &mut log).map(|()| {
                if !quiet {
                    println!(
                        "wrote {0}/results.md, {0}/performance.md and {0}/figures/",
                        opts.out.display()
                    );
                }
            })
        }
        Command::Suite {
            suite,
            planner,
            deadlock,
            resolution,
            seeds,
            steps,
            threads,
            plot,
        } => {
            let configs = planner
                .into_iter()
                .map(|planner| vrvo_sim::safety::SuiteConfig {
                    planner,
                    deadlock: matches!(deadlock, OnOff::On),
                    steps,
                    resolution: resolution.map(Into::into),
                })
                .collect();
            let opts = vrvo_cli::suite::SuiteOptions {
                suite,
                configs,
                seeds,
                threads: threads as usize,
                plot,
            };
            vrvo_cli::suite::suite(&opts).map(|(table, _)| print!("{table}"))
        }
        Command::Check { scenarios } => app::check(&scenarios).map(|lines| {
            for l in lines {
                println!("{l}");
            }
        }),
    };
    match result {
        Ok(()) if interrupt.load(Ordering::SeqCst) => ExitCode::from(130),
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // A scenario error starts with `file:line:col:`, as a compiler's does.
            match e {
                CliError::Scenario(_) => eprintln!("{e}"),
                _ => eprintln!("vrvo: {e}"),
            }
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
