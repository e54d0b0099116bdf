//! The commands of the `vrvo` binary, as functions (the binary only parses arguments and maps
//! errors to exit codes).

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use vrvo_scenario::{DynamicsKind, LoadOptions, PlannerKind, Scenario, ScenarioError};
use vrvo_sim::{one_label, Metrics, SimError};

use crate::trajectory::{unavailable, TrajectoryWriter};
use crate::{
    write_json, write_replay_html, write_svg_plot, EventsCsvWriter, FrameKeeper, OutputError,
    TrajectoryFormat, REPLAY_MAX_BYTES,
};

/// Why a command failed, and so its exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The scenario file is invalid (its message has `file:line:col`). Exit code 2.
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    /// Invalid command-line use. Exit code 2.
    #[error("{0}")]
    Usage(String),
    /// The simulation failed. Exit code 1.
    #[error("simulation: {0}")]
    Sim(#[from] SimError),
    /// An output could not be written. Exit code 1.
    #[error("{0}")]
    Output(#[from] OutputError),
    /// A fleet run (`vrvo agent`, `vrvo fleet`) failed: the network, a process. Exit code 1.
    #[error("fleet: {0}")]
    Fleet(String),
    /// A README's figures could not be spliced (`vrvo report`). Exit code 1.
    #[error("{0}")]
    Readme(#[from] crate::report::readme::ReadmeError),
    /// A directory could not be created. Exit code 1.
    #[error("cannot create {path}: {source}")]
    Io {
        /// The directory.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

impl CliError {
    /// The process exit code: 2 for invalid input or usage, 1 for other failures.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Scenario(_) | CliError::Usage(_) => 2,
            _ => 1,
        }
    }
}

/// Options of `vrvo run` (and of each run of `vrvo compare`): `None` keeps the file's value.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Planner for every agent.
    pub planner: Option<PlannerKind>,
    /// Dynamics for every agent.
    pub dynamics: Option<DynamicsKind>,
    /// Deadlock resolution for every agent.
    pub deadlock: Option<bool>,
    /// Step limit.
    pub max_steps: Option<u64>,
    /// Planning threads (default 1).
    pub threads: Option<usize>,
    /// Seed of the random generators.
    pub seed: Option<u64>,
    /// Output directory (default `runs/<scenario>-<planner>-<dynamics>/`).
    pub out: Option<PathBuf>,
    /// No progress bar and no summary.
    pub quiet: bool,
    /// Write only every N-th step (and the last) into `trajectory.csv` (`None` or 1: every step).
    pub record_every: Option<u64>,
    /// Do not write `replay.html` (an older one in the output directory is removed).
    pub no_replay: bool,
    /// Do not write `plot.svg` (an older one in the output directory is removed).
    pub no_plot: bool,
    /// The trajectory file's format (an older trajectory file of the other format is removed).
    pub format: TrajectoryFormat,
    /// Errors in what each agent observes of the others (`--position-error`,
    /// `--velocity-error`, `--no-sensing-margin`), replacing the file's `[sensing]`.
    pub sensing: Option<vrvo_scenario::Sensing>,
}

/// What `run` did.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// The metrics (as written to `metrics.json`).
    pub metrics: Metrics,
    /// Where the outputs are.
    pub dir: PathBuf,
}

/// Loads a scenario and applies the options that change it.
pub fn load(path: &Path, options: &RunOptions) -> Result<Scenario, CliError> {
    let mut s = Scenario::load_with(path, &LoadOptions { seed: options.seed })?;
    if let Some(p) = options.planner {
        s.set_planner(p);
    }
    if let Some(d) = options.dynamics {
        s.set_dynamics(d);
    }
    if let Some(d) = options.deadlock {
        s.set_deadlock(d);
    }
    if let Some(n) = options.max_steps {
        s.set_max_steps(n)?;
    }
    if let Some(sensing) = options.sensing {
        sensing_error(&sensing).map_err(CliError::Usage)?;
        s.sensing = sensing;
    }
    Ok(s)
}

/// Checks sensing bounds given on the command line: the planner's errors, or a message naming
/// the option.
pub fn sensing_error(s: &vrvo_scenario::Sensing) -> Result<vrvo_planner::SensingError, String> {
    let (p, v) = (s.position_error, s.velocity_error);
    let e = vrvo_planner::SensingError::new(p, v)
        .map_err(|e| format!("--position-error {p} / --velocity-error {v}: {e}"))?;
    Ok(vrvo_planner::SensingError {
        margin: s.margin,
        ..e
    })
}

/// Frames with more agent entries than this carry no cells in the replay (it stays small).
pub const MAX_CELL_ENTRIES: usize = 200_000;

/// `vrvo run` keeps at most this many collisions for the replay and the plot (the first ones);
/// `events.csv` and `metrics.json` count them all.
pub const MAX_SHOWN_COLLISIONS: usize = 10_000;

/// Runs a scenario file and writes `trajectory.csv`, `metrics.json`, `events.csv`, `plot.svg` and
/// `replay.html` into the output directory. Stops early, writes everything it has with
/// `"interrupted": true`, when `interrupt` becomes true (the binary sets it on Ctrl-C).
///
/// `trajectory.csv` becomes `trajectory.parquet` with [`RunOptions::format`] `Parquet` (cargo
/// feature `parquet`; without it that is a [`CliError::Usage`] saying how to build with it).
///
/// The trajectory and events files are written while the run goes (each into a temporary file
/// renamed into place at the end, so they appear complete or not at all); the replay and the plot are written at the end
/// from the frames a [`FrameKeeper`] kept within [`REPLAY_MAX_BYTES`], and each is then held to
/// its own cap ([`write_replay_html`], [`write_svg_plot`]). So the memory a run holds does not grow
/// with its number of steps.
pub fn run(
    path: &Path,
    options: &RunOptions,
    interrupt: &AtomicBool,
) -> Result<RunOutcome, CliError> {
    let scenario = load(path, options)?;
    if options.record_every == Some(0) {
        return Err(CliError::Usage("--record-every must be at least 1".into()));
    }
    if !options.format.is_available() {
        return Err(CliError::Usage(unavailable(options.format)));
    }
    let dir = options.out.clone().unwrap_or_else(|| {
        let planner = one_label(scenario.agents.iter().map(|a| a.planner));
        let dynamics = one_label(scenario.agents.iter().map(|a| a.dynamics));
        PathBuf::from("runs").join(format!("{}-{planner}-{dynamics}", scenario.name))
    });
    create_dir(&dir)?;
    // Without a replay or a plot the keeper holds the first and the newest frames alone.
    let budget = if options.no_replay && options.no_plot {
        0
    } else {
        REPLAY_MAX_BYTES
    };
    let mut sinks = Sinks {
        keeper: FrameKeeper::new(budget),
        max_collisions: MAX_SHOWN_COLLISIONS,
        trajectory: Some((
            TrajectoryWriter::create(&dir, options.format)?
                .ok_or_else(|| CliError::Usage(unavailable(options.format)))?,
            options.record_every.unwrap_or(1),
            None,
        )),
        events: EventSink::Csv(Box::new(EventsCsvWriter::create(dir.join("events.csv"))?)),
    };
    let (metrics, recording) = drive(
        &scenario,
        options.threads.unwrap_or(1),
        if options.quiet {
            Progress::Quiet
        } else {
            Progress::Bar
        },
        interrupt,
        &mut sinks,
    )?;
    write_json(dir.join("metrics.json"), &metrics)?;
    let Sinks {
        trajectory, events, ..
    } = sinks;
    if let Some((writer, _, _)) = trajectory {
        writer.finish()?;
    }
    for other in TrajectoryFormat::ALL
        .into_iter()
        .filter(|&f| f != options.format)
    {
        remove_stale(&dir.join(other.file_name()))?;
    }
    if let EventSink::Csv(writer) = events {
        writer.finish()?;
    }
    if options.no_plot {
        remove_stale(&dir.join("plot.svg"))?;
    } else {
        write_svg_plot(dir.join("plot.svg"), &recording)?;
    }
    if options.no_replay {
        remove_stale(&dir.join("replay.html"))?;
    } else {
        write_replay_html(dir.join("replay.html"), &recording)?;
    }
    Ok(RunOutcome { metrics, dir })
}

/// Removes an output of an earlier run that this run does not write, so that it cannot be taken
/// for this run's.
fn remove_stale(path: &Path) -> Result<(), CliError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(CliError::Output(OutputError::Io {
                path: path.to_owned(),
                source: e,
            }))
        }
        _ => Ok(()),
    }
}

/// Creates a directory and its parents.
pub(crate) fn create_dir(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|source| CliError::Io {
        path: dir.to_owned(),
        source,
    })
}

/// The least clearance of a run (m) as the summary prints it. A collision is a clearance below
/// `-vrvo_sim::COLLISION_TOLERANCE` (1e-9 m); a clearance within that tolerance of zero is two
/// discs touching, printed as `0.0000 m` with the tolerance named, never as `-0.0000 m`. Within
/// 1 mm of zero the figure has two significant digits, so that it does not read as zero.
pub fn clearance_text(c: f64) -> String {
    let tolerance = vrvo_sim::COLLISION_TOLERANCE;
    let value = if c.abs() < 1e-3 {
        format!("{c:.1e} m")
    } else {
        format!("{c:.4} m")
    };
    if c < -tolerance {
        format!("{value} (overlapping: a collision)")
    } else if c <= tolerance {
        format!("0.0000 m (touching, within the monitor's {tolerance:e} m tolerance)")
    } else {
        value
    }
}

/// The one-line summary `vrvo run` prints. Fallbacks are agent-steps in which a planner could
/// not use its main rule and took its safe fallback (`vrvo_planner::Fallback`), listed by kind.
pub fn summary(m: &Metrics) -> String {
    let clearance = m.min_clearance_m.map_or("-".to_owned(), clearance_text);
    let makespan = m
        .makespan_s
        .map_or(String::new(), |t| format!(" in {t:.1} s"));
    let kinds: Vec<String> = m
        .fallbacks_by_kind
        .iter()
        .map(|(k, n)| format!("{k} {n}"))
        .collect();
    let fallbacks = if kinds.is_empty() {
        format!("{} fallback agent-steps", m.fallbacks)
    } else {
        format!(
            "{} fallback agent-steps ({}: the planner's safe substitute where its main rule has no answer)",
            m.fallbacks,
            kinds.join(", ")
        )
    };
    format!(
        "{} ({}, {}): {}/{} arrived{makespan}, {} steps, {} collisions ({} at fault, {} with obstacles), min clearance {clearance}, {fallbacks}, {:.2} µs/agent-step{}",
        m.scenario,
        m.planner,
        m.dynamics,
        m.arrived,
        m.agents,
        m.steps,
        m.collisions,
        m.at_fault_collisions,
        m.obstacle_collisions + m.moving_obstacle_collisions,
        m.us_per_agent_step,
        if m.interrupted { " (interrupted)" } else { "" },
    )
}

/// The process's peak resident memory so far (bytes), from `VmHWM` in `/proc/self/status`; `None`
/// where that file is missing (systems other than Linux) or unreadable.
pub fn peak_resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line
        .trim_start_matches("VmHWM:")
        .trim()
        .strip_suffix("kB")?
        .trim()
        .parse()
        .ok()?;
    Some(kib * 1024)
}

/// Validates scenario files without running them; returns one line per valid file, or the first
/// error.
pub fn check(paths: &[PathBuf]) -> Result<Vec<String>, CliError> {
    if paths.is_empty() {
        return Err(CliError::Usage(
            "check needs at least one scenario file".into(),
        ));
    }
    paths
        .iter()
        .map(|p| {
            let s = Scenario::load(p)?;
            Ok(format!(
                "{}: ok ({} agents, {} obstacles, {} moving obstacles, {} steps of {} s)",
                p.display(),
                s.agents.len(),
                s.obstacles.len(),
                s.moving_obstacles.len(),
                s.max_steps,
                s.dt
            ))
        })
        .collect()
}

mod compare;
mod drive;

pub use compare::{compare, compare_table, CompareRow};
use drive::{drive, EventSink, Sinks};
pub use drive::{simulate, Progress, Simulated};

#[cfg(test)]
mod tests;
