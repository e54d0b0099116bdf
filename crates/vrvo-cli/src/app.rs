//! The commands of the `vrvo` binary, as functions (the binary only parses arguments and maps
//! errors to exit codes).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use vrvo_scenario::{DynamicsKind, LoadOptions, PlannerKind, Scenario, ScenarioError};
use vrvo_sim::{one_label, Metrics, SimError, SimEvent, World};

use crate::trajectory::{unavailable, TrajectoryWriter};
use crate::{
    write_json, write_replay_html, write_svg_plot, AgentFrame, Collision, Event, EventKind,
    EventsCsvWriter, Frame, FrameKeeper, MovingObstacleFrame, OutputError, Recording,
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

/// Whether a run shows its progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// A bar on standard error when it is a terminal: steps, agents arrived, elapsed time, ETA.
    Bar,
    /// Nothing.
    Quiet,
}

/// Everything one run produced.
#[derive(Debug, Clone)]
pub struct Simulated {
    /// The metrics (`interrupted` set when the run was stopped early).
    pub metrics: Metrics,
    /// Every frame, with the cells when the run is small enough (see [`MAX_CELL_ENTRIES`]).
    pub recording: Recording,
    /// Fallbacks, collisions and mode changes.
    pub events: Vec<Event>,
}

/// Runs a loaded scenario to its end (all arrived, or `max_steps`), recording every step in
/// memory, showing its `progress`. Stops early when `interrupt`
/// becomes true. ([`run`] streams its outputs instead.)
pub fn simulate(
    scenario: &Scenario,
    threads: usize,
    progress: Progress,
    interrupt: &AtomicBool,
) -> Result<Simulated, CliError> {
    let mut sinks = Sinks {
        keeper: FrameKeeper::new(usize::MAX),
        max_collisions: usize::MAX,
        trajectory: None,
        events: EventSink::Memory(Vec::new()),
    };
    let (metrics, recording) = drive(scenario, threads, progress, interrupt, &mut sinks)?;
    let events = match sinks.events {
        EventSink::Memory(events) => events,
        EventSink::Csv(_) => Vec::new(),
    };
    Ok(Simulated {
        metrics,
        recording,
        events,
    })
}

/// Where the events of a run go.
enum EventSink {
    Memory(Vec<Event>),
    Csv(Box<EventsCsvWriter>),
}

/// Where the per-step outputs of a run go while it runs.
struct Sinks {
    /// The frames for the replay and the plot.
    keeper: FrameKeeper,
    /// How many collisions the recording keeps.
    max_collisions: usize,
    /// The trajectory file, its stride in steps and the last step written.
    trajectory: Option<(TrajectoryWriter, u64, Option<u64>)>,
    events: EventSink,
}

impl Sinks {
    /// Takes the state after a step: the CSV row when on the stride, the keeper always.
    fn frame(&mut self, frame: Frame) -> Result<(), CliError> {
        if let Some((writer, every, written)) = &mut self.trajectory {
            if frame.step.is_multiple_of(*every) {
                writer.write_frame(&frame)?;
                *written = Some(frame.step);
            }
        }
        self.keeper.push(frame);
        Ok(())
    }

    /// Writes the run's last state into the trajectory CSV if the stride left it out.
    fn finish_trajectory(&mut self) -> Result<(), CliError> {
        if let (Some((writer, _, written)), Some(newest)) =
            (&mut self.trajectory, self.keeper.newest_mut())
        {
            if *written != Some(newest.step) {
                writer.write_frame(newest)?;
                *written = Some(newest.step);
            }
        }
        Ok(())
    }

    fn event(&mut self, event: Event) -> Result<(), CliError> {
        match &mut self.events {
            EventSink::Memory(events) => events.push(event),
            EventSink::Csv(writer) => writer.write_event(&event)?,
        }
        Ok(())
    }
}

/// Runs a loaded scenario to its end (all arrived, or `max_steps`, or `interrupt`), passing every
/// state and event to `sinks`; returns the metrics and the recording of the frames the keeper
/// kept.
fn drive(
    scenario: &Scenario,
    threads: usize,
    progress: Progress,
    interrupt: &AtomicBool,
    sinks: &mut Sinks,
) -> Result<(Metrics, Recording), CliError> {
    let mut world = World::from_scenario(scenario, threads)?;
    let with_cells =
        scenario.agents.len() as u64 * (scenario.max_steps + 1) <= MAX_CELL_ENTRIES as u64;
    let mut recording = Recording::of_scenario(scenario);
    sinks.frame(frame(&world))?;
    let bar = progress_bar(scenario.max_steps, world.agents().count(), progress);
    let mut interrupted = false;
    while world.step_count() < scenario.max_steps && !world.all_arrived() {
        if interrupt.load(Ordering::SeqCst) {
            interrupted = true;
            break;
        }
        world.step()?;
        if with_cells {
            // The cell an agent planned in belongs to the state it planned from.
            if let Some(last) = sinks.keeper.newest_mut() {
                for (f, a) in last.agents.iter_mut().zip(world.agents()) {
                    f.cell = (!a.report.cell.is_empty()).then(|| a.report.cell.vertices().to_vec());
                }
            }
        }
        sinks.frame(frame(&world))?;
        for e in world.take_events() {
            let (event, collision) = convert_event(e, world.config().dt);
            if let Some(c) = collision {
                if recording.collisions.len() < sinks.max_collisions {
                    recording.collisions.push(c);
                }
            }
            sinks.event(event)?;
        }
        if !bar.is_hidden() {
            bar.set_message(format!(
                "{} arrived",
                world.agents().filter(|a| a.arrived).count()
            ));
            bar.set_position(world.step_count());
        }
    }
    bar.finish_and_clear();
    sinks.finish_trajectory()?;
    let mut metrics = world.metrics();
    metrics.interrupted = interrupted;
    recording.frames = std::mem::replace(&mut sinks.keeper, FrameKeeper::new(0)).into_frames();
    Ok((metrics, recording))
}

/// The bar of a run of `steps` steps and `agents` agents showing its `progress`: hidden when
/// quiet or when standard error is not a terminal.
fn progress_bar(steps: u64, agents: usize, progress: Progress) -> ProgressBar {
    if progress == Progress::Quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::stderr());
    let template = format!(
        "{{bar:30}} {{pos}}/{{len}} steps, {{msg}} of {agents}, {{elapsed_precise}} elapsed, ETA {{eta}}"
    );
    if let Ok(style) = ProgressStyle::with_template(&template) {
        bar.set_style(style);
    }
    bar.set_message("0 arrived");
    bar
}

fn frame(world: &World) -> Frame {
    Frame {
        step: world.step_count(),
        time: world.time(),
        agents: world
            .agents()
            .map(|a| AgentFrame {
                id: a.id.0 as usize,
                position: a.position,
                velocity: a.velocity,
                cell: None,
                mode: world.deadlock().map(|r| r.mode(a.id.0)),
            })
            .collect(),
        moving_obstacles: world
            .moving_obstacles()
            .iter()
            .map(|m| MovingObstacleFrame {
                position: m.position,
                radius: m.spec.radius,
            })
            .collect(),
    }
}

/// The event of the world's event, and the collision it is, if it is one.
fn convert_event(e: SimEvent, dt: f64) -> (Event, Option<Collision>) {
    match e {
        SimEvent::Collision {
            step,
            time,
            agent,
            other,
            clearance,
            point,
            at_fault,
        } => (
            Event {
                step,
                time,
                kind: EventKind::Collision {
                    a: agent.0 as usize,
                    b: other,
                    clearance,
                    at_fault,
                },
            },
            Some(Collision {
                step,
                time,
                agent: agent.0 as usize,
                other,
                position: point,
                clearance,
            }),
        ),
        SimEvent::Mode {
            step,
            agent,
            from,
            to,
            partner,
            ..
        } => (
            Event {
                step,
                time: step as f64 * dt,
                kind: EventKind::ModeChange {
                    agent: agent.0 as usize,
                    from,
                    to,
                    partner: partner.map(|p| p.0 as usize),
                },
            },
            None,
        ),
        SimEvent::Fallback { step, agent, kind } => (
            Event {
                step,
                time: step as f64 * dt,
                kind: EventKind::Fallback {
                    agent: agent.0 as usize,
                    kind,
                },
            },
            None,
        ),
    }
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

#[cfg(test)]
mod tests;
