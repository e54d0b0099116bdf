//! `vrvo agent`: one agent of a fleet, a Zenoh peer that says hello until it has heard the
//! others, ticks on the wall clock from the fleet's start, and reports its figures as it exits.

use std::io::Read;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use vrvo_fleet::agent::{run_agent, AgentRun};
use vrvo_fleet::security::{member_config, Links, Member};
use vrvo_fleet::wire::MAX_WATCHDOG_S;
use vrvo_fleet::zenoh_net::{Role, ZenohNet};
use vrvo_fleet::{
    check_fleet_scenario, scenario_node, scenario_roster, set_watchdog, Faults, NodeStats,
};
use vrvo_scenario::Scenario;

use super::{fleet_error, start_timeout_s};
use crate::app::{load, CliError, RunOptions};

/// Options of `vrvo agent`.
#[derive(Debug, Clone)]
pub struct AgentOptions {
    /// The fleet's name (part of every key expression).
    pub fleet: String,
    /// The agent's id: its index in the scenario.
    pub id: u32,
    /// The scenario file.
    pub scenario: PathBuf,
    /// Changes to the scenario (planner, dynamics, seed, max steps); the rest is unused.
    pub run: RunOptions,
    /// Zenoh endpoints to listen on (`tcp/127.0.0.1:7447`).
    pub listen: Vec<String>,
    /// Zenoh endpoints to connect to.
    pub connect: Vec<String>,
    /// The run's session (hex digits, from `vrvo fleet`): states of another session are refused.
    pub session: String,
    /// Every agent's watchdog (s), replacing the scenario's (`--watchdog`).
    pub watchdog_s: Option<f64>,
    /// The fleet's credentials (`--tls-dir`: the directory `vrvo fleet` writes them to).
    pub tls_dir: Option<PathBuf>,
    /// A Zenoh configuration file for the session (`--zenoh-config`).
    pub zenoh_config: Option<PathBuf>,
    /// Plain TCP without authentication (`--insecure`).
    pub insecure: bool,
    /// Faults of the receive path (the seed is this agent's own).
    pub faults: Faults,
    /// Neighbours are stale after this many steps without news.
    pub stale_steps: u64,
    /// Exit when standard input closes (the fleet process holds it open).
    pub watch_stdin: bool,
}

/// Loads the scenario of a fleet with `--watchdog` applied, checking it.
pub fn load_fleet_scenario(
    path: &std::path::Path,
    run: &RunOptions,
    watchdog_s: Option<f64>,
) -> Result<Scenario, CliError> {
    let mut scenario = load(path, run)?;
    if let Some(w) = watchdog_s {
        if !(w.is_finite() && w > 0.0 && w <= MAX_WATCHDOG_S) {
            return Err(CliError::Usage(format!(
                "--watchdog {w} must be a number of seconds in (0, {MAX_WATCHDOG_S}]"
            )));
        }
        set_watchdog(&mut scenario, w);
    }
    check_fleet_scenario(&scenario).map_err(|e| CliError::Usage(e.to_string()))?;
    Ok(scenario)
}

/// Runs one agent of a scenario as a Zenoh peer until the fleet stops it, the scenario's
/// `max_steps` have passed, `interrupt` is set, or (with `watch_stdin`) its standard input
/// closes. It publishes its figures ([`Control::Done`](vrvo_fleet::wire::Control::Done)) as it exits.
pub fn agent(opts: &AgentOptions, interrupt: &AtomicBool) -> Result<NodeStats, CliError> {
    let scenario = load_fleet_scenario(&opts.scenario, &opts.run, opts.watchdog_s)?;
    vrvo_fleet::wire::check_fleet_name(&opts.fleet).map_err(CliError::Usage)?;
    vrvo_fleet::wire::check_session(&opts.session)
        .map_err(|why| CliError::Usage(format!("--session {:?}: {why}", opts.session)))?;
    let stale_after = opts.stale_steps as f64 * scenario.dt;
    let roster = scenario_roster(&scenario, &opts.fleet, &opts.session).map_err(fleet_error)?;
    let (mut node, mut body) =
        scenario_node(&scenario, roster, opts.id, stale_after, opts.faults).map_err(fleet_error)?;
    let who = format!("vrvo agent {}", opts.id);
    let parent_gone = Arc::new(AtomicBool::new(false));
    if opts.watch_stdin {
        let flag = Arc::clone(&parent_gone);
        std::thread::spawn(move || {
            let mut sink = [0u8; 64];
            let mut stdin = std::io::stdin();
            while matches!(stdin.read(&mut sink), Ok(n) if n > 0) {}
            flag.store(true, Ordering::SeqCst);
        });
    }
    let stop = || interrupt.load(Ordering::SeqCst) || parent_gone.load(Ordering::SeqCst);
    let links = match (&opts.zenoh_config, &opts.tls_dir, opts.insecure) {
        (Some(path), _, insecure) => Links::File { path, insecure },
        (None, _, true) => Links::Insecure,
        (None, Some(dir), false) => Links::Tls(dir),
        (None, None, false) => {
            return Err(CliError::Usage(
                "vrvo agent needs the fleet's certificates (--tls-dir DIR), a Zenoh \
                 configuration (--zenoh-config FILE), or --insecure for plain TCP"
                    .into(),
            ))
        }
    };
    let agents = scenario.agents.len() as u32;
    let config = member_config(
        &opts.fleet,
        agents,
        Member::Agent(opts.id),
        links,
        &opts.listen,
        &opts.connect,
    )
    .map_err(fleet_error)?;
    let mut net = ZenohNet::open(&opts.fleet, Role::Agent(opts.id), config).map_err(fleet_error)?;
    let run = AgentRun {
        start_timeout_s: start_timeout_s(scenario.agents.len()),
        max_steps: scenario.max_steps,
        dt: scenario.dt,
    };
    let result = run_agent(&mut node, &mut body, &mut net, &run, &stop, &mut |m| {
        eprintln!("{who}: {m}")
    });
    // Zenoh sends in the background: give the report time to leave before the session closes.
    std::thread::sleep(Duration::from_millis(300));
    let _ = net.close();
    result.map_err(fleet_error)
}
