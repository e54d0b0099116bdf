//! `vrvo agent`: one agent of a fleet, a Zenoh peer that says hello until it has heard the
//! others, ticks on the wall clock from the fleet's start, and reports its figures as it exits.

use std::collections::BTreeSet;
use std::io::Read;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use vrvo_fleet::security::{member_config, Links, Member};
use vrvo_fleet::wire::{key_agent, Control, MAX_WATCHDOG_S};
use vrvo_fleet::zenoh_net::{Role, ZenohNet};
use vrvo_fleet::{
    check_fleet_scenario, scenario_node, scenario_roster, set_watchdog, Faults, NodeStats, Refused,
    WIRE_VERSION,
};
use vrvo_scenario::Scenario;

use super::{fleet_error, start_timeout_s, unix_ns, Clock};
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

/// How far from the agent's clock a start's tick 0 may be (s): further is refused (a start far in
/// the future would hold the agent, one far in the past would make it skip its run).
pub const START_WINDOW_S: f64 = 60.0;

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

/// Prints the first refusal of each reason that `who` has not printed yet.
pub(super) fn log_refusals(who: &str, firsts: Vec<Refused>) {
    for r in firsts {
        eprintln!("{who}: {r} (the first of its reason; all are counted in fleet.json)");
    }
}

/// Runs one agent of a scenario as a Zenoh peer until the fleet stops it, the scenario's
/// `max_steps` have passed, `interrupt` is set, or (with `watch_stdin`) its standard input
/// closes. It publishes its figures ([`Control::Done`]) as it exits.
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
    let others = scenario.agents.len() - 1;
    let start_timeout = start_timeout_s(scenario.agents.len());
    let mut heard = BTreeSet::new();
    let mut controls = Vec::new();
    let waiting_since = Instant::now();
    let mut clock = None;
    let mut stopped = false;
    while clock.is_none() && !stopped {
        if stop() {
            stopped = true;
            break;
        }
        if waiting_since.elapsed().as_secs_f64() > start_timeout {
            let _ = net.close();
            return Err(CliError::Fleet(format!(
                "agent {}: no start from the fleet within {start_timeout} s (heard {} of {others} agents)",
                opts.id,
                heard.len()
            )));
        }
        net.send_control(&Control::Hello {
            v: WIRE_VERSION,
            id: opts.id,
            heard: heard.len(),
            // Not timed (0): it says where the agent stands, long before any plan uses it.
            state: Box::new(node.message(0, 0, None)),
        })
        .map_err(fleet_error)?;
        std::thread::sleep(Duration::from_millis(50));
        net.receive_controls(&mut controls);
        for c in controls.drain(..) {
            let Some(control) = node.admit_control(&c.key, &c.payload) else {
                continue;
            };
            match control {
                // The first hello of each agent taken by the checks: its state goes through the
                // receive path, faults and all, as every state.
                Control::Hello { id, state, .. } => {
                    let first = id != opts.id && !heard.contains(&id);
                    if first && node.receive_state(0, key_agent(&opts.fleet, &c.key), *state) {
                        heard.insert(id);
                    }
                }
                Control::Start {
                    epoch_unix_ns,
                    rate,
                    ..
                } => {
                    let off_s = epoch_unix_ns.abs_diff(unix_ns()) as f64 * 1e-9;
                    if off_s <= START_WINDOW_S {
                        clock = Some(Clock {
                            epoch_ns: epoch_unix_ns,
                            period_ns: scenario.dt * 1e9 / rate,
                        });
                    } else {
                        node.refuse(Refused {
                            reason: vrvo_fleet::Refusal::Control,
                            message: format!(
                                "on {}: a start {off_s:.0} s away from this agent's clock, more \
                                 than {START_WINDOW_S} s",
                                c.key
                            ),
                        });
                    }
                }
                Control::Stop { .. } => stopped = true,
                _ => {}
            }
        }
        log_refusals(&who, node.new_refusals());
    }
    let mut result = Ok(());
    if let (Some(clock), false) = (clock, stopped) {
        let mut plan_errors_shown = 0;
        for tick in 0..=scenario.max_steps {
            let due = clock.due(tick);
            clock.sleep_until(due);
            let now = unix_ns();
            let lag_ms = now.saturating_sub(due) as f64 * 1e-6;
            let stats = node.stats_mut();
            stats.max_lag_ms = stats.max_lag_ms.max(lag_ms);
            if now > due + clock.period_ns as u64 {
                stats.late_ticks += 1;
            }
            match node.step(tick, now, &mut net, &mut body) {
                Ok(t) => {
                    if let Some(e) = t.plan_error {
                        if plan_errors_shown < 5 {
                            eprintln!("vrvo agent {}: tick {tick}: {e}; braking", opts.id);
                            plan_errors_shown += 1;
                        }
                    }
                }
                Err(e) => {
                    result = Err(fleet_error(e));
                    break;
                }
            }
            net.receive_controls(&mut controls);
            let mut stop_sent = false;
            for c in controls.drain(..) {
                match node.admit_control(&c.key, &c.payload) {
                    Some(Control::Stop { .. }) => stop_sent = true,
                    Some(Control::Gone { id, last, .. }) => node.mark_gone(id, last.map(|b| *b)),
                    _ => {}
                }
            }
            log_refusals(&who, node.new_refusals());
            if stop_sent || stop() {
                break;
            }
        }
    }
    let stats = node.stats().clone();
    let done = Control::Done {
        v: WIRE_VERSION,
        session: opts.session.clone(),
        id: opts.id,
        stats: stats.clone(),
    };
    let sent = net.send_control(&done);
    // Zenoh sends in the background: give the report time to leave before the session closes.
    std::thread::sleep(Duration::from_millis(300));
    let _ = net.close();
    result?;
    sent.map_err(fleet_error)?;
    Ok(stats)
}
