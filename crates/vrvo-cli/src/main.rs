//! `vrvo`: run, compare and check V-RVO scenario files.
//!
//! Exit codes: 0 when the run finished (whatever the agents did), 2 for invalid input or usage
//! (message on stderr, `file:line:col: ...` for a scenario file), 1 for other errors, 130 when
//! interrupted by Ctrl-C (after writing everything recorded so far).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use clap::{Parser, Subcommand, ValueEnum};
use vrvo_cli::app::{self, CliError, RunOptions};
use vrvo_scenario::{DynamicsKind, PlannerKind};

mod fleet_args;
use fleet_args::{AgentArgs, FleetArgs};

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
    #[command(flatten)]
    sensing: SensingArgs,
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
    Report(ReportArgs),
    /// Run a randomised suite (`vrvo_sim::safety`) with one configuration: arrival and collisions.
    Suite(SuiteArgs),
    /// Run one agent of a scenario as a Zenoh peer (as `vrvo fleet` starts them).
    Agent(AgentArgs),
    /// Run a scenario as a fleet of processes over Zenoh on this machine, one per agent, with
    /// this process as the monitor; writes vrvo run's outputs and fleet.json.
    Fleet(FleetArgs),
    /// Validate scenario files without running them.
    Check {
        /// The scenario files.
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
}

/// The options of `vrvo report`.
#[derive(clap::Args)]
struct ReportArgs {
    /// Where to write (the repository's docs/).
    #[arg(long, default_value = "docs")]
    out: PathBuf,
    /// The scenario folder.
    #[arg(long, default_value = "scenarios")]
    scenarios: PathBuf,
    /// A short run (under 3 minutes) with fewer steps, repeats, seeds and sizes.
    #[arg(long)]
    quick: bool,
    /// No progress lines.
    #[arg(long)]
    quiet: bool,
    /// The repository whose README.md and crate READMEs get the figures of the files written,
    /// between their `<!-- vrvo report: NAME -->` markers (default: the directory that holds
    /// --out; READMEs that are not there are skipped).
    #[arg(long)]
    readmes: Option<PathBuf>,
    /// Run nothing: splice the figures of the results.md and performance.md already in --out
    /// into the READMEs (after a change to the text around a README's blocks).
    #[arg(long)]
    splice_only: bool,
}

impl ReportArgs {
    fn run(self, interrupt: &AtomicBool) -> Result<(), CliError> {
        let ReportArgs {
            out,
            scenarios,
            quick,
            quiet,
            readmes,
            splice_only,
        } = self;
        {
            let readmes = readmes.or_else(|| out.parent().map(Path::to_path_buf));
            if splice_only {
                vrvo_cli::report::splice_only(&out, readmes.as_deref()).map(|files| {
                    if !quiet {
                        for f in files {
                            println!("spliced {}", f.display());
                        }
                    }
                })
            } else {
                let opts = vrvo_cli::report::ReportOptions {
                    out,
                    scenarios,
                    quick,
                    readmes,
                };
                let mut log = |line: &str| {
                    if !quiet {
                        eprintln!("{line}");
                    }
                };
                vrvo_cli::report::report(&opts, interrupt, &mut log).map(|()| {
                    if !quiet {
                        println!(
                            "wrote {0}/results.md, {0}/performance.md and {0}/figures/",
                            opts.out.display()
                        );
                    }
                })
            }
        }
    }
}

/// The options of `vrvo suite`.
#[derive(clap::Args)]
struct SuiteArgs {
    /// Which suite: single or double integrators.
    #[arg(long, value_parser = vrvo_cli::suite::parse_suite)]
    suite: vrvo_sim::safety::Suite,
    /// Planners, comma-separated: one row each.
    #[arg(long, value_delimiter = ',', default_value = "vrvo", value_parser = parse_kind::<PlannerKind>)]
    planner: Vec<PlannerKind>,
    /// Deadlock resolution for every agent (V-RVO and BVC only; on by default, as in `vrvo run`).
    #[arg(long, value_enum, default_value = "on")]
    deadlock: OnOff,
    /// How agents with resolution on resolve deadlocks, for both dynamics (default: yield and
    /// swap for single integrators, yield for double integrators).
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
    /// Write every agent short of its goal at the end, with its distance, speed, time since
    /// it last got closer and what blocks it (JSON), and print a table of the blockers.
    #[arg(long)]
    why_short: Option<PathBuf>,
    #[command(flatten)]
    sensing: SensingArgs,
}

impl SuiteArgs {
    fn run(self) -> Result<(), CliError> {
        let SuiteArgs {
            suite,
            planner,
            deadlock,
            resolution,
            seeds,
            steps,
            threads,
            plot,
            why_short,
            sensing,
        } = self;
        sensing
            .error()
            .map_err(CliError::Usage)
            .and_then(|sensing| {
                let configs = planner
                    .into_iter()
                    .map(|planner| vrvo_sim::safety::SuiteConfig {
                        planner,
                        deadlock: matches!(deadlock, OnOff::On),
                        steps,
                        resolution: resolution.map(Into::into),
                        sensing,
                    })
                    .collect();
                let opts = vrvo_cli::suite::SuiteOptions {
                    suite,
                    configs,
                    seeds,
                    threads: threads as usize,
                    plot,
                    why_short,
                };
                vrvo_cli::suite::suite(&opts).map(|(table, _)| print!("{table}"))
            })
    }
}

/// Bounded errors in what each agent observes of the others (`vrvo run`, `vrvo suite`).
#[derive(clap::Args)]
struct SensingArgs {
    /// Every agent sees each other body's position off by up to this much (m), drawn per
    /// observer, body and step from the seed; replaces the scenario's `[sensing]`.
    #[arg(long, value_name = "M")]
    position_error: Option<f64>,
    /// Every agent sees each other body's velocity off by up to this much (m/s).
    #[arg(long, value_name = "MPS")]
    velocity_error: Option<f64>,
    /// Plan with the observations as they are, without the margin that keeps the guarantee.
    #[arg(long)]
    no_sensing_margin: bool,
}

impl SensingArgs {
    /// The options as the scenario's `[sensing]` (checked when the scenario is loaded), or `None`
    /// when no option is given.
    fn sensing(&self) -> Option<vrvo_scenario::Sensing> {
        let given = self.position_error.is_some()
            || self.velocity_error.is_some()
            || self.no_sensing_margin;
        given.then(|| vrvo_scenario::Sensing {
            position_error: self.position_error.unwrap_or(0.0),
            velocity_error: self.velocity_error.unwrap_or(0.0),
            margin: !self.no_sensing_margin,
        })
    }

    /// The errors given, or `None` when no option is; a message naming a bad bound.
    fn error(&self) -> Result<Option<vrvo_planner::SensingError>, String> {
        self.sensing()
            .map(|s| vrvo_cli::app::sensing_error(&s))
            .transpose()
    }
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
        sensing: common.sensing.sensing(),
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
        Command::Report(args) => args.run(&interrupt),
        Command::Suite(args) => args.run(),
        Command::Agent(args) => args.run(&interrupt),
        Command::Fleet(args) => args.run(&interrupt),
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
