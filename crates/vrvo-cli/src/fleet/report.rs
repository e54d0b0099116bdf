//! What `vrvo fleet` reports: `fleet.json`, its one-line summary, and the command that makes the
//! run again.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::Command;

use serde::Serialize;
use vrvo_fleet::launch::FleetRun;
use vrvo_fleet::{median_p99, saturating_total, Faults, MonitorTotals, NodeStats};
use vrvo_scenario::Scenario;
use vrvo_sim::Metrics;

use super::{FleetOptions, Kill, DEFAULT_STALE_STEPS, MONITOR_GRACE_S};

/// One agent's figures in `fleet.json`.
#[derive(Debug, Clone, Serialize)]
pub struct AgentReport {
    /// The agent.
    pub id: u32,
    /// Whether its process was killed (`--kill`).
    pub killed: bool,
    /// How its process ended, if it ended before the fleet stopped it (`"killed"`, an exit
    /// status), else `None`.
    pub exited_early: Option<String>,
    /// When it first reached its goal (s), per the monitor.
    pub arrived_at_s: Option<f64>,
    /// What it reported as it exited (`None` if it did not: killed, or its report was lost).
    pub stats: Option<NodeStatsSummary>,
}

/// [`NodeStats`] without the latency samples.
#[derive(Debug, Clone, Serialize)]
pub struct NodeStatsSummary {
    /// Ticks planned.
    pub ticks: u64,
    /// States received.
    pub received: u64,
    /// Dropped by the injected loss.
    pub dropped: u64,
    /// Neighbour-ticks fresh.
    pub fresh: u64,
    /// Neighbour-ticks stale.
    pub stale: u64,
    /// Planner errors.
    pub plan_errors: u64,
    /// Late ticks.
    pub late_ticks: u64,
    /// Longest lag of a tick (ms).
    pub max_lag_ms: f64,
    /// Messages its receive path refused, all reasons.
    pub refused: u64,
    /// Of those, by reason (`vrvo_fleet::Refusal::name`).
    pub refusals: BTreeMap<String, u64>,
}

impl From<&NodeStats> for NodeStatsSummary {
    fn from(s: &NodeStats) -> Self {
        Self {
            ticks: s.ticks,
            received: s.received,
            dropped: s.dropped,
            fresh: s.fresh,
            stale: s.stale,
            plan_errors: s.plan_errors,
            late_ticks: s.late_ticks,
            max_lag_ms: s.max_lag_ms,
            refused: s.refused,
            refusals: s.refusals.clone(),
        }
    }
}

/// What `vrvo fleet` measured: `fleet.json`.
#[derive(Debug, Clone, Serialize)]
pub struct FleetReport {
    /// The scenario's name.
    pub scenario: String,
    /// The command that makes this run again.
    pub command: String,
    /// The commit of the build (`git rev-parse --short=12 HEAD`, with `-dirty` for uncommitted
    /// changes), or `unknown`.
    pub commit: String,
    /// The world's figures of the run, as in `metrics.json` (from the monitor).
    pub metrics: Metrics,
    /// The scenario's step (s): a tick every `dt / rate` of wall time.
    pub dt: f64,
    /// The clock's rate (1 = real time).
    pub rate: f64,
    /// The injected faults.
    pub faults: Faults,
    /// The agents killed.
    pub kills: Vec<Kill>,
    /// Neighbours were stale after this long without news (s).
    pub stale_after_s: f64,
    /// Every agent's watchdog set by `--watchdog` (s), if any (else the scenario's apply).
    pub watchdog_s: Option<f64>,
    /// Whether the links were plain TCP without authentication (`--insecure`) rather than
    /// mutual TLS.
    pub insecure: bool,
    /// Messages refused by the receive paths' checks, by reason
    /// (`vrvo_fleet::Refusal::name`): the monitor's, and the agents' summed over those that
    /// reported. Each process logs the first of each reason on its standard error.
    pub refusals: RefusalCounts,
    /// The monitor checked a step without a running agent's state once the clock was this much
    /// wall time past it (s).
    pub monitor_grace_s: f64,
    /// Agents not killed.
    pub survivors: usize,
    /// Of those, how many reached their goals.
    pub survivors_arrived: usize,
    /// Latency from a state's publication to the first plan of a neighbour that used it (ms):
    /// how many samples, their median and 99th percentile (with the injected delay, if any).
    pub latency_samples: usize,
    /// Median latency (ms).
    pub latency_median_ms: Option<f64>,
    /// 99th percentile latency (ms).
    pub latency_p99_ms: Option<f64>,
    /// Latency from a state's publication to its arrival at the monitor (ms): the network alone,
    /// without waiting for a tick. Median.
    pub delivery_median_ms: Option<f64>,
    /// 99th percentile of the delivery latency (ms).
    pub delivery_p99_ms: Option<f64>,
    /// Agent-ticks planned, over the agents that reported.
    pub ticks: u64,
    /// Of those, ticks whose work started after the next tick was due.
    pub late_ticks: u64,
    /// The longest lag of a tick behind its due time (ms), over the agents that reported.
    pub max_lag_ms: f64,
    /// Neighbour-ticks in which a neighbour was stale.
    pub stale_neighbour_ticks: u64,
    /// Neighbour-ticks in which a neighbour was fresh.
    pub fresh_neighbour_ticks: u64,
    /// Agent-steps the monitor checked without the agent's state (not counting agents gone).
    pub missing_states: u64,
    /// States that reached the monitor after their step was checked.
    pub late_states: u64,
    /// Wall time from the start to the last step checked (s).
    pub wall_s: f64,
    /// Per agent.
    pub agents: Vec<AgentReport>,
}

impl FleetReport {
    /// The report of `run`, a fleet run of `scenario` with `opts`, whose monitor counted
    /// `totals` and refused `monitor_refusals` (by reason), and whose figures are `metrics`.
    pub(super) fn new(
        opts: &FleetOptions,
        scenario: &Scenario,
        run: &FleetRun,
        totals: &MonitorTotals,
        monitor_refusals: BTreeMap<String, u64>,
        metrics: Metrics,
    ) -> Self {
        let n = scenario.agents.len();
        let stats: Vec<&NodeStats> = run.reports.iter().flatten().collect();
        let latencies: Vec<f64> = stats
            .iter()
            .flat_map(|s| s.latencies_ms.iter().copied())
            .collect();
        let lat = median_p99(&latencies);
        let delivery = median_p99(&run.deliveries_ms);
        let killed = |i: usize| run.killed.contains(&(i as u32));
        Self {
            scenario: scenario.name.clone(),
            command: command_line(opts),
            commit: commit(),
            metrics,
            dt: scenario.dt,
            rate: opts.rate,
            faults: opts.faults,
            kills: opts.kills.clone(),
            stale_after_s: opts.stale_steps as f64 * scenario.dt,
            watchdog_s: opts.watchdog_s,
            insecure: opts.insecure,
            refusals: RefusalCounts::new(monitor_refusals, &stats),
            monitor_grace_s: opts.monitor_grace_s,
            survivors: n - run.killed.len(),
            survivors_arrived: (0..n)
                .filter(|&i| !killed(i) && totals.arrived_at[i].is_some())
                .count(),
            latency_samples: latencies.len(),
            latency_median_ms: lat.map(|l| l.0),
            latency_p99_ms: lat.map(|l| l.1),
            delivery_median_ms: delivery.map(|l| l.0),
            delivery_p99_ms: delivery.map(|l| l.1),
            ticks: saturating_total(stats.iter().map(|s| s.ticks)),
            late_ticks: saturating_total(stats.iter().map(|s| s.late_ticks)),
            max_lag_ms: stats.iter().map(|s| s.max_lag_ms).fold(0.0, f64::max),
            stale_neighbour_ticks: saturating_total(stats.iter().map(|s| s.stale)),
            fresh_neighbour_ticks: saturating_total(stats.iter().map(|s| s.fresh)),
            missing_states: totals.missing_states,
            late_states: totals.late_states,
            wall_s: run.wall_s,
            agents: (0..n)
                .map(|i| AgentReport {
                    id: i as u32,
                    killed: killed(i),
                    exited_early: run.exited[i].clone().filter(|_| run.gone[i]),
                    arrived_at_s: totals.arrived_at[i],
                    stats: run.reports[i].as_ref().map(NodeStatsSummary::from),
                })
                .collect(),
        }
    }
}

/// Refused messages in `fleet.json`, by reason.
#[derive(Debug, Clone, Default, Serialize)]
pub struct RefusalCounts {
    /// All refusals: the monitor's and the agents'.
    pub total: u64,
    /// The monitor's, by reason.
    pub monitor: BTreeMap<String, u64>,
    /// The agents' (as they reported them), summed by reason.
    pub agents: BTreeMap<String, u64>,
}

impl RefusalCounts {
    pub(super) fn new(monitor: BTreeMap<String, u64>, agents: &[&NodeStats]) -> Self {
        let mut summed = BTreeMap::new();
        for s in agents {
            for (k, n) in &s.refusals {
                let total: &mut u64 = summed.entry(k.clone()).or_insert(0);
                *total = total.saturating_add(*n);
            }
        }
        let total = saturating_total(monitor.values().chain(summed.values()).copied());
        Self {
            total,
            monitor,
            agents: summed,
        }
    }
}

/// What `vrvo fleet` did.
#[derive(Debug, Clone)]
pub struct FleetOutcome {
    /// `fleet.json`.
    pub report: FleetReport,
    /// Where the outputs are.
    pub dir: PathBuf,
}

/// The `vrvo fleet` command of `opts` (the options that differ from the defaults).
pub(super) fn command_line(opts: &FleetOptions) -> String {
    let mut c = format!("vrvo fleet {}", opts.scenario.display());
    let r = &opts.run;
    if let Some(p) = r.planner {
        let _ = write!(c, " --planner {p}");
    }
    if let Some(d) = r.dynamics {
        let _ = write!(c, " --dynamics {d}");
    }
    if let Some(m) = r.max_steps {
        let _ = write!(c, " --max-steps {m}");
    }
    if let Some(s) = r.seed {
        let _ = write!(c, " --seed {s}");
    }
    let f = &opts.faults;
    if f.loss > 0.0 {
        let _ = write!(c, " --loss {}", f.loss);
    }
    if f.delay > 0 {
        let _ = write!(c, " --delay {}", f.delay);
    }
    if f.jitter > 0 {
        let _ = write!(c, " --jitter {}", f.jitter);
    }
    if f.seed != 0 {
        let _ = write!(c, " --fault-seed {}", f.seed);
    }
    for k in &opts.kills {
        let _ = write!(c, " --kill {}@{}", k.id, k.step);
    }
    if opts.rate != 1.0 {
        let _ = write!(c, " --rate {}", opts.rate);
    }
    if opts.stale_steps != DEFAULT_STALE_STEPS {
        let _ = write!(c, " --stale-steps {}", opts.stale_steps);
    }
    if opts.monitor_grace_s != MONITOR_GRACE_S {
        let _ = write!(c, " --monitor-grace {}", opts.monitor_grace_s);
    }
    if let Some(w) = opts.watchdog_s {
        let _ = write!(c, " --watchdog {w}");
    }
    if opts.insecure {
        c.push_str(" --insecure");
    }
    c
}

/// The commit checked out in the current directory, `-dirty` with uncommitted changes to tracked
/// files, or `unknown`.
pub(super) fn commit() -> String {
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
    };
    match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(c) => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{c}-dirty")
            } else {
                c
            }
        }
        None => "unknown".into(),
    }
}

/// The one-line summary `vrvo fleet` prints.
pub fn summary(r: &FleetReport) -> String {
    let lat = match (r.latency_median_ms, r.latency_p99_ms) {
        (Some(m), Some(p)) => format!("latency median {m:.1} ms, p99 {p:.1} ms"),
        _ => "no latency samples".into(),
    };
    format!(
        "{} ({} processes, rate {}): {}; {}/{} survivors arrived; {} late ticks of {}; {}",
        r.scenario,
        r.metrics.agents,
        r.rate,
        crate::app::summary(&r.metrics),
        r.survivors_arrived,
        r.survivors,
        r.late_ticks,
        r.ticks,
        lat
    )
}
