//! What a robot runs: a node's whole part in a fleet run, over any network that carries states
//! ([`Transport`]) and the fleet's control messages ([`ControlLink`]).
//!
//! 1. **Handshake** ([`wait_for_start`]): the node says hello (its state, not timed) until the
//!    monitor's start arrives; the first hello of each other agent that the checks take goes
//!    through the receive path as a state, and the hello says how many it has heard, so the
//!    monitor starts the run once every agent has heard every other. A start whose tick 0 is
//!    more than [`START_WINDOW_S`] from this robot's clock is refused (one far ahead would hold
//!    the robot, one far behind would make it skip its run).
//! 2. **Ticks** ([`run_ticks`]): from the start, one [`Node::step`] per tick of the
//!    [`FleetClock`], until the monitor's stop, `max_steps`, or the caller's stop; a `Gone`
//!    makes the node take that agent for dead ([`Node::mark_gone`]).
//! 3. **Report**: the node's figures as a `Done` message, as it exits.
//!
//! The caller owns the network, the planner and the body; `stop` is polled between messages
//! and ticks (a signal handler's flag, a closed pipe), and `log` is given what a person should
//! see: the first refusal of each reason and the first planner errors.

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use crate::clock::{unix_ns, FleetClock};
use crate::wire::{key_agent, Control};
use crate::{
    ControlLink, Drive, Node, NodeError, NodeStats, Refusal, Refused, Transport, TransportError,
    WIRE_VERSION,
};

/// How far from the robot's clock a start's tick 0 may be (s): further is refused.
pub const START_WINDOW_S: f64 = 60.0;

/// How many planner errors a run logs (each tick's error is counted in [`NodeStats`]).
const LOGGED_PLAN_ERRORS: u32 = 5;

/// How long a node waits between hellos (ms).
const HELLO_PERIOD_MS: u64 = 50;

/// How a robot takes part in a fleet run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentRun {
    /// How long to wait for the monitor's start before giving up (s).
    pub start_timeout_s: f64,
    /// The last tick: the run's `max_steps`.
    pub max_steps: u64,
    /// The planning step (s): the fleet clock's step.
    pub dt: f64,
}

/// Why a robot's run ended in an error.
#[derive(Debug, thiserror::Error)]
pub enum AgentRunError {
    /// No start within [`AgentRun::start_timeout_s`].
    #[error("agent {id}: no start from the fleet within {waited_s} s (heard {heard} of {others} agents)")]
    NoStart {
        /// The agent.
        id: u32,
        /// How long it waited (s).
        waited_s: f64,
        /// How many other agents it had heard.
        heard: usize,
        /// How many there are.
        others: usize,
    },
    /// The network failed.
    #[error(transparent)]
    Transport(#[from] TransportError),
    /// The node failed (not a planner error: those brake and are counted).
    #[error(transparent)]
    Node(#[from] NodeError),
}

/// Runs `node`'s part in a fleet run over `net`, driving `body`: the handshake, the ticks and the
/// report (module docs). Returns the node's figures, which it has also published (`Done`); after
/// `stop`, as after the monitor's stop.
pub fn run_agent<N: Transport + ControlLink>(
    node: &mut Node,
    body: &mut dyn Drive,
    net: &mut N,
    run: &AgentRun,
    stop: &dyn Fn() -> bool,
    log: &mut dyn FnMut(String),
) -> Result<NodeStats, AgentRunError> {
    let result = match wait_for_start(node, net, run, stop, log) {
        Ok(Some(clock)) => run_ticks(node, body, net, &clock, run.max_steps, stop, log),
        Ok(None) => Ok(()),
        Err(e) => Err(e),
    };
    let stats = node.stats().clone();
    let sent = net.send_control(&Control::Done {
        v: WIRE_VERSION,
        session: node.roster().session.clone(),
        id: node.config().id,
        stats: stats.clone(),
    });
    result?;
    sent?;
    Ok(stats)
}

/// The handshake: hellos until the monitor's start (the fleet clock), `None` if stopped first
/// (by the monitor or by `stop`).
pub fn wait_for_start<N: Transport + ControlLink>(
    node: &mut Node,
    net: &mut N,
    run: &AgentRun,
    stop: &dyn Fn() -> bool,
    log: &mut dyn FnMut(String),
) -> Result<Option<FleetClock>, AgentRunError> {
    let me = node.config().id;
    let others = node.roster().len().saturating_sub(1);
    let fleet = node.roster().fleet.clone();
    let mut heard = BTreeSet::new();
    let mut controls = Vec::new();
    let since = Instant::now();
    loop {
        if stop() {
            return Ok(None);
        }
        if since.elapsed().as_secs_f64() > run.start_timeout_s {
            return Err(AgentRunError::NoStart {
                id: me,
                waited_s: run.start_timeout_s,
                heard: heard.len(),
                others,
            });
        }
        net.send_control(&Control::Hello {
            v: WIRE_VERSION,
            id: me,
            heard: heard.len(),
            // Not timed (0): it says where the agent stands, long before any plan uses it.
            state: Box::new(node.message(0, 0, None)),
        })?;
        std::thread::sleep(Duration::from_millis(HELLO_PERIOD_MS));
        net.receive_controls(&mut controls);
        for c in controls.drain(..) {
            match node.admit_control(&c.key, &c.payload) {
                // The first hello of each agent taken by the checks: its state goes through the
                // receive path, faults and all, as every state.
                Some(Control::Hello { id, state, .. }) => {
                    let first = id != me && !heard.contains(&id);
                    if first && node.receive_state(0, key_agent(&fleet, &c.key), *state) {
                        heard.insert(id);
                    }
                }
                Some(Control::Start {
                    epoch_unix_ns,
                    rate,
                    ..
                }) => {
                    let off_s = epoch_unix_ns.abs_diff(unix_ns()) as f64 * 1e-9;
                    if off_s <= START_WINDOW_S {
                        log_refusals(node, log);
                        return Ok(Some(FleetClock::new(epoch_unix_ns, run.dt, rate)));
                    }
                    node.refuse(Refused {
                        reason: Refusal::Control,
                        message: format!(
                            "on {}: a start {off_s:.0} s away from this agent's clock, more \
                             than {START_WINDOW_S} s",
                            c.key
                        ),
                    });
                }
                Some(Control::Stop { .. }) => return Ok(None),
                _ => {}
            }
        }
        log_refusals(node, log);
    }
}

/// The ticks of a started run: one [`Node::step`] per tick of `clock` up to `max_steps`, until
/// the monitor's stop or `stop`. Planner errors brake (the node's rule) and are logged.
pub fn run_ticks<N: Transport + ControlLink>(
    node: &mut Node,
    body: &mut dyn Drive,
    net: &mut N,
    clock: &FleetClock,
    max_steps: u64,
    stop: &dyn Fn() -> bool,
    log: &mut dyn FnMut(String),
) -> Result<(), AgentRunError> {
    let mut plan_errors_logged = 0;
    let mut controls = Vec::new();
    for tick in 0..=max_steps {
        let due = clock.due(tick);
        clock.sleep_until(due);
        let now = unix_ns();
        let stats = node.stats_mut();
        stats.max_lag_ms = stats.max_lag_ms.max(now.saturating_sub(due) as f64 * 1e-6);
        if now > due + clock.period_ns as u64 {
            stats.late_ticks += 1;
        }
        if let Some(e) = node.step(tick, now, net, body)?.plan_error {
            if plan_errors_logged < LOGGED_PLAN_ERRORS {
                log(format!("tick {tick}: {e}; braking"));
                plan_errors_logged += 1;
            }
        }
        net.receive_controls(&mut controls);
        let mut stopped = false;
        for c in controls.drain(..) {
            match node.admit_control(&c.key, &c.payload) {
                Some(Control::Stop { .. }) => stopped = true,
                Some(Control::Gone { id, last, .. }) => node.mark_gone(id, last.map(|b| *b)),
                _ => {}
            }
        }
        log_refusals(node, log);
        if stopped || stop() {
            break;
        }
    }
    Ok(())
}

/// Logs the first refusal of each reason that the node has not logged yet.
fn log_refusals(node: &mut Node, log: &mut dyn FnMut(String)) {
    for r in node.new_refusals() {
        log(format!(
            "{r} (the first of its reason; all are counted in the node's figures)"
        ));
    }
}
