//! The monitor's loop of a launched fleet run ([`run_fleet`]).

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use serde::Serialize;

use super::log_refusals;
use crate::clock::{unix_ns, FleetClock};
use crate::supervisor::Children;
use crate::wire::Control;
use crate::zenoh_net::ZenohNet;
use crate::{
    CheckedStep, FleetMonitor, Inbound, NodeStats, Transport, TransportError, WIRE_VERSION,
};

/// The monitor keeps at most this many delivery latencies.
const MAX_DELIVERY_SAMPLES: usize = 1_000_000;

/// The start's tick 0 is this far ahead of the moment it is sent (ns): every agent has the time
/// to receive it.
const START_AHEAD_NS: u64 = 300_000_000;

/// How many times the start is sent again in the first ticks, for agents that missed it.
const START_RESENDS: u64 = 3;

/// An agent to kill during a fleet run: `ID@STEP`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Kill {
    /// The agent.
    pub id: u32,
    /// The step at which its process is killed (SIGKILL), on the fleet clock.
    pub step: u64,
}

impl std::str::FromStr for Kill {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("--kill {s:?}: expected ID@STEP, such as 3@40");
        let (id, step) = s.split_once('@').ok_or_else(bad)?;
        Ok(Kill {
            id: id.trim().parse().map_err(|_| bad())?,
            step: step.trim().parse().map_err(|_| bad())?,
        })
    }
}

/// How the monitor runs a started fleet.
#[derive(Debug, Clone, PartialEq)]
pub struct MonitorRun {
    /// The planning step (s).
    pub dt: f64,
    /// The clock's rate: 1 is real time (a tick every `dt`), `R` ticks `R` times faster.
    pub rate: f64,
    /// The last step checked: the run's `max_steps`.
    pub max_steps: u64,
    /// A step is checked without the state of an agent still running once the clock is this
    /// much wall time past it (s).
    pub grace_s: f64,
    /// Agents to kill, and when.
    pub kills: Vec<Kill>,
    /// How long to wait for the agents' reports after the stop (s): the wait ends as soon as
    /// every agent has reported or exited.
    pub report_wait_s: f64,
}

/// What a launched fleet run did, beside the monitor's totals.
#[derive(Debug, Clone, Default)]
pub struct FleetRun {
    /// Whether the interrupt ended it.
    pub interrupted: bool,
    /// Wall time from tick 0 to the end of the loop (s).
    pub wall_s: f64,
    /// The agents killed.
    pub killed: BTreeSet<u32>,
    /// The agents whose processes ended (killed or not) before the stop, by id.
    pub gone: Vec<bool>,
    /// How each agent's process ended, if it did, by id.
    pub exited: Vec<Option<String>>,
    /// What each agent reported as it exited, by id.
    pub reports: Vec<Option<NodeStats>>,
    /// The wall time from each state's publication to the monitor (ms), at most a million.
    pub deliveries_ms: Vec<f64>,
    /// The last step checked.
    pub last: Option<CheckedStep>,
}

/// Why a fleet run failed.
#[derive(Debug, thiserror::Error)]
pub enum FleetRunError<E> {
    /// The network failed.
    #[error(transparent)]
    Net(#[from] TransportError),
    /// The caller's handling of a checked step failed.
    #[error(transparent)]
    Step(E),
}

/// Runs a started fleet to its end (module docs of [`crate::launch`]), handing each checked step
/// to `on_step`; the agents are stopped, their reports collected and their processes ended before
/// it returns, and the network closed.
pub fn run_fleet<E>(
    monitor: &mut FleetMonitor,
    mut net: ZenohNet,
    mut children: Children,
    run: &MonitorRun,
    interrupt: &dyn Fn() -> bool,
    on_step: &mut dyn FnMut(&CheckedStep) -> Result<(), E>,
    log: &mut dyn FnMut(String),
) -> Result<FleetRun, FleetRunError<E>> {
    let n = monitor.roster().len();
    let session = monitor.roster().session.clone();
    let clock = FleetClock::new(unix_ns() + START_AHEAD_NS, run.dt, run.rate);
    let start = Control::Start {
        v: WIRE_VERSION,
        session: session.clone(),
        epoch_unix_ns: clock.epoch_ns,
        rate: run.rate,
    };
    net.send_control(&start)?;
    let mut out = FleetRun {
        gone: vec![false; n],
        reports: vec![None; n],
        ..FleetRun::default()
    };
    let mut controls = Vec::new();
    let mut states = Vec::new();
    let mut start_resends = 0;
    // A step is checked without the state of an agent still running only once the clock is the
    // grace of wall time past it (a late state would otherwise make a held body collide).
    let grace_ticks = (run.grace_s * run.rate / run.dt).ceil() as u64;
    loop {
        if interrupt() {
            out.interrupted = true;
            break;
        }
        let clock_tick = clock.tick_at(unix_ns());
        if start_resends < START_RESENDS && clock_tick.is_some_and(|t| t > 2 * start_resends) {
            // Late joiners: the start again, harmless to those who have it.
            let _ = net.send_control(&start);
            start_resends += 1;
        }
        end_processes(monitor, &net, &mut children, run, clock_tick, &mut out);
        net.receive(&mut states)?;
        let arrival = unix_ns();
        for m in states.drain(..) {
            let sent = monitor.receive(&m.key, &m.payload, clock_tick.unwrap_or(0));
            if let Some(sent) = sent.filter(|&s| s > 0) {
                if out.deliveries_ms.len() < MAX_DELIVERY_SAMPLES {
                    out.deliveries_ms
                        .push(arrival.saturating_sub(sent) as f64 * 1e-6);
                }
            }
        }
        take_reports(&net, monitor, &mut controls, &mut out.reports, log);
        while monitor.next_step() < run.max_steps
            && (monitor.ready()
                || clock_tick.is_some_and(|t| t > monitor.next_step() + grace_ticks))
        {
            let checked = monitor.check_next();
            on_step(&checked).map_err(FleetRunError::Step)?;
            out.last = Some(checked);
        }
        let totals = monitor.totals();
        let survivors_home = (0..n).all(|i| out.gone[i] || totals.arrived_at[i].is_some());
        if monitor.next_step() >= run.max_steps || survivors_home || out.gone.iter().all(|&g| g) {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    out.wall_s = unix_ns().saturating_sub(clock.epoch_ns) as f64 * 1e-9;
    let _ = net.send_control(&Control::Stop {
        v: WIRE_VERSION,
        session,
    });
    collect_reports(
        monitor,
        &net,
        &mut children,
        run,
        &mut controls,
        &mut out,
        log,
    );
    children.finish(Duration::from_secs(2));
    out.exited = (0..n)
        .map(|i| children.exited(i).map(str::to_owned))
        .collect();
    let _ = net.close();
    Ok(out)
}

/// Kills the agents due, and tells every agent of each process that ended (`Gone`, with the
/// newest state the monitor took of it, from which each projects its body).
fn end_processes(
    monitor: &mut FleetMonitor,
    net: &ZenohNet,
    children: &mut Children,
    run: &MonitorRun,
    clock_tick: Option<u64>,
    out: &mut FleetRun,
) {
    let mut ended = Vec::new();
    for k in &run.kills {
        if clock_tick.is_some_and(|t| t >= k.step) && out.killed.insert(k.id) {
            children.kill(k.id as usize);
            ended.push(k.id as usize);
        }
    }
    ended.extend(children.newly_exited());
    for id in ended {
        monitor.mark_gone(id as u32);
        out.gone[id] = true;
        let _ = net.send_control(&Control::Gone {
            v: WIRE_VERSION,
            session: monitor.roster().session.clone(),
            id: id as u32,
            last: monitor.newest_state(id as u32).cloned().map(Box::new),
        });
    }
}

/// Waits for the reports of the agents still running, until each has reported or exited, or
/// [`MonitorRun::report_wait_s`] has passed.
fn collect_reports(
    monitor: &mut FleetMonitor,
    net: &ZenohNet,
    children: &mut Children,
    run: &MonitorRun,
    controls: &mut Vec<Inbound>,
    out: &mut FleetRun,
    log: &mut dyn FnMut(String),
) {
    let n = out.reports.len();
    let until = Instant::now() + Duration::from_secs_f64(run.report_wait_s);
    while Instant::now() < until
        && (0..n).any(|i| {
            out.reports[i].is_none()
                && !out.killed.contains(&(i as u32))
                && children.exited(i).is_none()
        })
    {
        take_reports(net, monitor, controls, &mut out.reports, log);
        children.newly_exited();
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Takes the agents' reports among the control messages received, through the monitor's checks.
fn take_reports(
    net: &ZenohNet,
    monitor: &mut FleetMonitor,
    controls: &mut Vec<Inbound>,
    reports: &mut [Option<NodeStats>],
    log: &mut dyn FnMut(String),
) {
    net.receive_controls(controls);
    for c in controls.drain(..) {
        if let Some(Control::Done { id, stats, .. }) = monitor.admit_control(&c.key, &c.payload) {
            if let Some(r) = reports.get_mut(id as usize) {
                *r = Some(stats);
            }
        }
    }
    log_refusals(monitor.new_refusals(), log);
}
