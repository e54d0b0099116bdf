//! The launcher: a fleet run on one machine, one process per agent and this process as their
//! monitor (what `vrvo fleet` does; the `launcher` feature).
//!
//! 1. [`start_fleet`]: the monitor listens on a free loopback port, one process per agent is
//!    started (the caller says how: [`AgentEndpoints`] to a [`Command`]), each listening on its
//!    own port and connecting to the monitor's and to every lower id's, and the monitor waits
//!    until every agent's hello says it has heard every other. An agent that exits before the
//!    start, or a monitor that cannot listen, starts the agents again on new ports (a port picked
//!    free can be taken before it is used), up to [`Launch::attempts`] times.
//! 2. [`run_fleet`]: the start (tick 0 a little ahead, so that every agent has it in time), then
//!    the monitor's loop: kills on schedule, `Gone` for every process that ended, the states
//!    checked step by step as they arrive ([`FleetMonitor`]), each checked step handed to the
//!    caller (its files), until `max_steps`, every survivor home, every process ended, or an
//!    interrupt; then the stop and the agents' reports.
//! 3. [`FleetRun::metrics`]: the run's figures, by the world's computation
//!    ([`vrvo_sim::Metrics::of_run`]) over the monitor's totals.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::security::{member_config, Links, Member};
use crate::supervisor::{free_ports, loopback_endpoint, Children};
use crate::wire::Control;
use crate::zenoh_net::{Role, ZenohNet};
use crate::{FleetMonitor, Refused, WIRE_VERSION};

mod figures;
mod run;

pub use run::{run_fleet, FleetRun, FleetRunError, Kill, MonitorRun};

/// How the launcher starts a fleet's agents.
#[derive(Debug, Clone, Copy)]
pub struct Launch<'a> {
    /// The run's credentials (`FleetCredentials::generate`'s directory) for mutual TLS, or
    /// `None` for plain TCP without authentication.
    pub tls_dir: Option<&'a Path>,
    /// How long to wait for every agent to hear every other (s).
    pub setup_limit_s: f64,
    /// How many times to start the agents, on new ports each time.
    pub attempts: usize,
}

/// Where one agent's process listens and what it connects to: the launcher's part of its
/// command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AgentEndpoints {
    /// The agent.
    pub id: u32,
    /// Its endpoint (`tls/127.0.0.1:PORT`, or `tcp/…` without TLS).
    pub listen: String,
    /// The monitor's endpoint, then every lower id's.
    pub connect: Vec<String>,
}

/// Why the agents of a fleet did not start.
#[derive(Debug, thiserror::Error)]
pub enum LaunchError {
    /// Interrupted before the start.
    #[error("interrupted before the fleet started")]
    Interrupted,
    /// No free loopback ports, or no monitor configuration.
    #[error("{0}")]
    Setup(String),
    /// An agent's process could not be started.
    #[error("starting agent {id}: {source}")]
    Spawn {
        /// The agent.
        id: u32,
        /// Why.
        source: std::io::Error,
    },
    /// Not every agent heard every other in time.
    #[error("the agents did not all connect within {limit_s:.0} s: not ready: {missing:?}")]
    NotConnected {
        /// The limit (s).
        limit_s: f64,
        /// The agents not ready.
        missing: Vec<u32>,
    },
    /// Every attempt failed in a way a new attempt might not.
    #[error("{why} (in each of {attempts} attempts)")]
    Attempts {
        /// The last attempt's failure.
        why: String,
        /// How many.
        attempts: usize,
    },
}

/// A failure of one attempt: `Ok` to try again (perhaps a port was taken), `Err` to give up.
type Attempt = Result<(ZenohNet, Children), Result<String, LaunchError>>;

/// Starts `monitor`'s fleet: see the module docs. `command` makes agent `id`'s command line
/// from its endpoints (the launcher sets its standard input, piped, and output, discarded);
/// `interrupt` is polled while waiting, `log` hears of each new attempt and of the first refusal
/// of each reason. On failure every process started is killed and waited for.
pub fn start_fleet(
    monitor: &mut FleetMonitor,
    launch: &Launch<'_>,
    command: &mut dyn FnMut(&AgentEndpoints) -> Command,
    interrupt: &dyn Fn() -> bool,
    log: &mut dyn FnMut(String),
) -> Result<(ZenohNet, Children), LaunchError> {
    let mut attempt = 1;
    loop {
        match start_once(monitor, launch, command, interrupt, log) {
            Ok(started) => return Ok(started),
            Err(Ok(why)) if attempt < launch.attempts => {
                attempt += 1;
                log(format!(
                    "{why}; starting the agents again on new ports (attempt {attempt} of {})",
                    launch.attempts
                ));
            }
            Err(Ok(why)) => {
                return Err(LaunchError::Attempts {
                    why,
                    attempts: launch.attempts,
                })
            }
            Err(Err(e)) => return Err(e),
        }
    }
}

/// One attempt of [`start_fleet`].
fn start_once(
    monitor: &mut FleetMonitor,
    launch: &Launch<'_>,
    command: &mut dyn FnMut(&AgentEndpoints) -> Command,
    interrupt: &dyn Fn() -> bool,
    log: &mut dyn FnMut(String),
) -> Attempt {
    let n = monitor.roster().len();
    let fleet = monitor.roster().fleet.clone();
    let ports = free_ports(n + 1)
        .map_err(|e| Err(LaunchError::Setup(format!("no free loopback port: {e}"))))?;
    let endpoint = |port| loopback_endpoint(launch.tls_dir.is_some(), port);
    let links = launch.tls_dir.map_or(Links::Insecure, Links::Tls);
    let config = member_config(
        &fleet,
        n as u32,
        Member::Monitor,
        links,
        &[endpoint(ports[0])],
        &[],
    )
    .map_err(|e| Err(LaunchError::Setup(e.to_string())))?;
    let net = ZenohNet::open(&fleet, Role::Monitor, config).map_err(|e| {
        Ok(format!(
            "the monitor cannot listen on port {}: {e}",
            ports[0]
        ))
    })?;
    let mut children = Children::new();
    for id in 0..n as u32 {
        let at = AgentEndpoints {
            id,
            listen: endpoint(ports[id as usize + 1]),
            connect: std::iter::once(ports[0])
                .chain(ports[1..=id as usize].iter().copied())
                .map(endpoint)
                .collect(),
        };
        let mut cmd = command(&at);
        cmd.stdin(Stdio::piped()).stdout(Stdio::null());
        children
            .spawn(&mut cmd)
            .map_err(|source| Err(LaunchError::Spawn { id, source }))?;
    }
    if let Err(failed) = wait_until_all_heard(monitor, &net, &mut children, launch, interrupt, log)
    {
        drop(children);
        let _ = net.close();
        return Err(failed);
    }
    Ok((net, children))
}

/// Waits until every agent's hello says it has heard all the others.
fn wait_until_all_heard(
    monitor: &mut FleetMonitor,
    net: &ZenohNet,
    children: &mut Children,
    launch: &Launch<'_>,
    interrupt: &dyn Fn() -> bool,
    log: &mut dyn FnMut(String),
) -> Result<(), Result<String, LaunchError>> {
    let n = monitor.roster().len();
    let mut controls = Vec::new();
    let mut ready = vec![false; n];
    let since = Instant::now();
    while !ready.iter().all(|&r| r) {
        if interrupt() {
            let _ = net.send_control(&Control::Stop {
                v: WIRE_VERSION,
                session: monitor.roster().session.clone(),
            });
            children.finish(Duration::from_secs(2));
            return Err(Err(LaunchError::Interrupted));
        }
        if let Some(&id) = children.newly_exited().first() {
            return Err(Ok(format!(
                "agent {id} exited before the fleet started ({})",
                children.exited(id).unwrap_or_default()
            )));
        }
        if since.elapsed().as_secs_f64() > launch.setup_limit_s {
            return Err(Err(LaunchError::NotConnected {
                limit_s: launch.setup_limit_s,
                missing: (0..n as u32).filter(|&i| !ready[i as usize]).collect(),
            }));
        }
        net.receive_controls(&mut controls);
        for c in controls.drain(..) {
            if let Some(Control::Hello { id, heard, .. }) =
                monitor.admit_control(&c.key, &c.payload)
            {
                if let Some(r) = ready.get_mut(id as usize) {
                    *r = heard + 1 >= n;
                }
            }
        }
        log_refusals(monitor.new_refusals(), log);
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(())
}

/// Logs each refusal given: the first of its reason.
fn log_refusals(firsts: Vec<Refused>, log: &mut dyn FnMut(String)) {
    for r in firsts {
        log(format!(
            "{r} (the first of its reason; all are counted in the run's refusals)"
        ));
    }
}
