//! `vrvo agent` and `vrvo fleet`: a scenario run as a fleet of processes over Zenoh, one agent
//! node each, and the fleet process as their monitor.
//!
//! The fleet process draws the run's session, makes the run's certificates (unless `--insecure`),
//! picks free loopback ports, listens on the first as the monitor, and spawns one `vrvo agent`
//! per agent (the current executable, [`agent`]), each a Zenoh peer listening on its own port
//! and connecting to the monitor's and to every lower id's, over mutual TLS with access control,
//! with multicast scouting and gossip off. Every message either receives goes through its
//! receive path's checks (`vrvo_fleet::Gate`); the monitor tells the agents when one's process
//! has ended (`Control::Gone`).
//! Every agent says hello until it has heard all the others; the monitor then sends the start
//! time, and each agent ticks on the wall clock from there. The monitor checks each step once
//! every agent's state of it has arrived, writes `vrvo run`'s outputs and `fleet.json`, and stops
//! the agents. Children are killed and waited for on every way out of [`fleet`] (a guard's drop);
//! an agent started with `--watch-stdin` (as the fleet starts them) also exits when its standard
//! input closes, so none outlives a fleet process that was killed.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};

use vrvo_fleet::launch::{
    run_fleet, start_fleet, AgentEndpoints, FleetRunError, Launch, MonitorRun,
};
use vrvo_fleet::security::FleetCredentials;
use vrvo_fleet::wire::new_session;
use vrvo_fleet::{
    agent_seed, scenario_goals, scenario_moving_obstacles, scenario_obstacles, scenario_roster,
    Faults, FleetMonitor, Plausibility,
};
use vrvo_scenario::Scenario;

mod agent;
mod outputs;
mod report;

pub use agent::{agent, load_fleet_scenario, AgentOptions};
pub use report::{
    summary, AgentReport, FleetOutcome, FleetReport, NodeStatsSummary, RefusalCounts,
};
pub use vrvo_fleet::launch::Kill;

use crate::app::{create_dir, CliError, RunOptions};
use crate::write_json;
use outputs::FleetOutputs;

/// How long the fleet process waits for its `agents` agents to connect and hear each other before
/// it gives up (s): minutes, so that a loaded machine, slow to start processes, does not end a run
/// that would have started.
pub fn setup_limit_s(agents: usize) -> f64 {
    120.0 + agents as f64
}

/// How long an agent of a fleet of `agents` waits for the fleet's start before it gives up (s):
/// longer than the fleet process waits ([`setup_limit_s`]), which then reports the failure.
pub fn start_timeout_s(agents: usize) -> f64 {
    setup_limit_s(agents) + 60.0
}

/// How many times `vrvo fleet` starts its agents, on new ports each time, when an agent exits
/// before the start or the monitor cannot listen: a free port picked for a process can be taken
/// by another before the process listens on it.
pub const SETUP_ATTEMPTS: usize = 5;

/// The monitor checks a step without the state of an agent still running once the fleet clock is
/// this much wall time past it (s), by default (`--monitor-grace`).
pub const MONITOR_GRACE_S: f64 = 10.0;

/// How long the fleet process waits, after stopping the agents, for the figures of those still
/// running (s): they report as they exit, so the wait ends as soon as each has reported or exited,
/// and only an agent that neither reports nor exits makes it last.
pub const REPORT_WAIT_S: f64 = 60.0;

/// A neighbour is stale after this many steps without news, by default.
pub const DEFAULT_STALE_STEPS: u64 = 5;

fn fleet_error(e: impl std::fmt::Display) -> CliError {
    CliError::Fleet(e.to_string())
}

/// Options of `vrvo fleet`.
#[derive(Debug, Clone)]
pub struct FleetOptions {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Changes to the scenario (planner, dynamics, seed, max steps), the output directory
    /// (default `runs/<scenario>-fleet/`) and `quiet`.
    pub run: RunOptions,
    /// Faults of every agent's receive path (each agent's seed derived from this one).
    pub faults: Faults,
    /// Agents to kill.
    pub kills: Vec<Kill>,
    /// The clock's rate: 1 is real time (a tick every `dt`), `R` ticks `R` times faster.
    pub rate: f64,
    /// Neighbours are stale after this many steps without news.
    pub stale_steps: u64,
    /// Every agent's watchdog (s), replacing the scenario's (`--watchdog`).
    pub watchdog_s: Option<f64>,
    /// Plain TCP links without authentication (`--insecure`); by default every link is mutual
    /// TLS with certificates made for the run in the output directory's `tls/`.
    pub insecure: bool,
    /// The monitor checks a step without the state of an agent still running once the clock is
    /// this much wall time past it (s; [`MONITOR_GRACE_S`] by default).
    pub monitor_grace_s: f64,
    /// The fleet's name (default `vrvo-<pid>`).
    pub fleet: Option<String>,
    /// The agent executable (default: this one).
    pub executable: Option<PathBuf>,
}

impl FleetOptions {
    /// `vrvo fleet`'s defaults for `scenario`: no faults or kills, real time, neighbours stale
    /// after [`DEFAULT_STALE_STEPS`], the scenario's watchdogs, mutual TLS, a grace of
    /// [`MONITOR_GRACE_S`], a fleet named after this process and this executable as the agents'.
    pub fn new(scenario: PathBuf) -> Self {
        Self {
            scenario,
            run: RunOptions::default(),
            faults: Faults::none(),
            kills: Vec::new(),
            rate: 1.0,
            stale_steps: DEFAULT_STALE_STEPS,
            watchdog_s: None,
            insecure: false,
            monitor_grace_s: MONITOR_GRACE_S,
            fleet: None,
            executable: None,
        }
    }
}

/// Runs a scenario as a fleet on this machine: one `vrvo agent` process per agent and this
/// process as the monitor ([`vrvo_fleet::launch`]). Writes `trajectory.csv`, `events.csv`,
/// `metrics.json`, `plot.svg`, `replay.html` (as `vrvo run`) and `fleet.json` ([`FleetReport`])
/// into the output directory. Stops at the scenario's `max_steps`, when every agent not killed
/// has arrived, when every process has ended, or on `interrupt` (then with `"interrupted": true`).
pub fn fleet(opts: &FleetOptions, interrupt: &AtomicBool) -> Result<FleetOutcome, CliError> {
    let scenario = load_fleet_scenario(&opts.scenario, &opts.run, opts.watchdog_s)?;
    check_options(opts, &scenario)?;
    let fleet_name = opts
        .fleet
        .clone()
        .unwrap_or_else(|| format!("vrvo-{}", std::process::id()));
    vrvo_fleet::wire::check_fleet_name(&fleet_name).map_err(CliError::Usage)?;
    let dir = opts
        .run
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-fleet", scenario.name)));
    create_dir(&dir)?;
    let exe = match &opts.executable {
        Some(p) => p.clone(),
        None => std::env::current_exe().map_err(|e| fleet_error(format!("own executable: {e}")))?,
    };
    let n = scenario.agents.len();
    // A new session for every run: states recorded in another are refused.
    let session = new_session().map_err(|e| fleet_error(format!("no session id: {e}")))?;
    let roster = scenario_roster(&scenario, &fleet_name, &session).map_err(fleet_error)?;
    let mut monitor = FleetMonitor::new(
        roster,
        scenario_goals(&scenario),
        scenario.goal_tolerance,
        scenario_obstacles(&scenario).map_err(fleet_error)?,
        Plausibility::default(),
    )
    .with_moving_obstacles(scenario_moving_obstacles(&scenario).map_err(fleet_error)?);
    // Mutual TLS by default: a throwaway authority and a certificate per member, for this run.
    let tls_dir = (!opts.insecure).then(|| dir.join("tls"));
    if let Some(d) = &tls_dir {
        FleetCredentials::generate(d, &fleet_name, n as u32, &[]).map_err(fleet_error)?;
    }
    let launch = Launch {
        tls_dir: tls_dir.as_deref(),
        setup_limit_s: setup_limit_s(n),
        attempts: SETUP_ATTEMPTS,
    };
    let interrupted = || interrupt.load(Ordering::SeqCst);
    let mut log = |m: String| eprintln!("vrvo fleet: {m}");
    let mut command = |at: &AgentEndpoints| {
        agent_command(opts, &exe, &fleet_name, &session, tls_dir.as_deref(), at)
    };
    let (net, children) = start_fleet(&mut monitor, &launch, &mut command, &interrupted, &mut log)
        .map_err(fleet_error)?;
    let mut outputs = FleetOutputs::create(&dir, &scenario)?;
    let monitor_run = MonitorRun {
        dt: scenario.dt,
        rate: opts.rate,
        max_steps: scenario.max_steps,
        grace_s: opts.monitor_grace_s,
        kills: opts.kills.clone(),
        report_wait_s: REPORT_WAIT_S,
    };
    let run = run_fleet(
        &mut monitor,
        net,
        children,
        &monitor_run,
        &interrupted,
        &mut |c| outputs.record_step(c),
        &mut log,
    )
    .map_err(|e| match e {
        FleetRunError::Net(e) => fleet_error(e),
        FleetRunError::Step(e) => e,
    })?;
    outputs.finish(&dir, run.last.as_ref())?;
    let totals = monitor.totals();
    let metrics = run.metrics(&scenario, &totals);
    let refusals = monitor.refusals().by_name();
    let report = FleetReport::new(opts, &scenario, &run, &totals, refusals, metrics);
    write_json(dir.join("metrics.json"), &report.metrics)?;
    write_json(dir.join("fleet.json"), &report)?;
    Ok(FleetOutcome { report, dir })
}

/// Checks `vrvo fleet`'s options against themselves and `scenario`.
fn check_options(opts: &FleetOptions, scenario: &Scenario) -> Result<(), CliError> {
    opts.faults
        .validate()
        .map_err(|e| CliError::Usage(format!("--loss: {e}")))?;
    if !(opts.rate.is_finite() && opts.rate > 0.0) {
        return Err(CliError::Usage(format!(
            "--rate {} must be a positive number",
            opts.rate
        )));
    }
    if !(opts.monitor_grace_s.is_finite() && opts.monitor_grace_s > 0.0) {
        return Err(CliError::Usage(format!(
            "--monitor-grace {} must be a positive number of seconds",
            opts.monitor_grace_s
        )));
    }
    let n = scenario.agents.len();
    for k in &opts.kills {
        if k.id as usize >= n {
            return Err(CliError::Usage(format!(
                "--kill {}@{}: the scenario has {n} agents, ids 0 to {}",
                k.id,
                k.step,
                n - 1
            )));
        }
    }
    Ok(())
}

/// The `vrvo agent` command line of one agent of `opts`'s fleet, at its endpoints `at`.
fn agent_command(
    opts: &FleetOptions,
    exe: &Path,
    fleet: &str,
    session: &str,
    tls_dir: Option<&Path>,
    at: &AgentEndpoints,
) -> Command {
    let mut cmd = Command::new(exe);
    cmd.arg("agent")
        .arg("--fleet")
        .arg(fleet)
        .arg("--session")
        .arg(session)
        .arg("--id")
        .arg(at.id.to_string())
        .arg("--listen")
        .arg(&at.listen);
    for c in &at.connect {
        cmd.arg("--connect").arg(c);
    }
    let f = &opts.faults;
    cmd.arg("--loss")
        .arg(f.loss.to_string())
        .arg("--delay")
        .arg(f.delay.to_string())
        .arg("--jitter")
        .arg(f.jitter.to_string())
        .arg("--fault-seed")
        .arg(agent_seed(f.seed, at.id).to_string())
        .arg("--stale-steps")
        .arg(opts.stale_steps.to_string())
        .arg("--watch-stdin");
    if let Some(w) = opts.watchdog_s {
        cmd.arg("--watchdog").arg(w.to_string());
    }
    match tls_dir {
        Some(dir) => cmd.arg("--tls-dir").arg(dir),
        None => cmd.arg("--insecure"),
    };
    forward_run_options(&mut cmd, &opts.run);
    cmd.arg(&opts.scenario);
    cmd
}

/// Passes `vrvo fleet`'s scenario changes on to an agent.
fn forward_run_options(cmd: &mut Command, run: &RunOptions) {
    if let Some(p) = run.planner {
        cmd.arg("--planner").arg(p.to_string());
    }
    if let Some(d) = run.dynamics {
        cmd.arg("--dynamics").arg(d.to_string());
    }
    if let Some(s) = run.seed {
        cmd.arg("--seed").arg(s.to_string());
    }
    if let Some(m) = run.max_steps {
        cmd.arg("--max-steps").arg(m.to_string());
    }
}
