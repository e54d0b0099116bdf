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

use std::collections::BTreeSet;
use std::net::TcpListener;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use serde::Serialize;
use vrvo_fleet::security::{member_config, FleetCredentials, Links, Member};
use vrvo_fleet::wire::{new_session, Control};
use vrvo_fleet::zenoh_net::{Role, ZenohNet};
use vrvo_fleet::{
    agent_seed, median_p99, scenario_goals, scenario_moving_obstacles, scenario_obstacles,
    scenario_roster, CheckedStep, Faults, FleetMonitor, FleetOther, NodeStats, Plausibility,
    Transport, WIRE_VERSION,
};
use vrvo_sim::Metrics;

mod agent;
mod report;

use agent::log_refusals;
pub use agent::{agent, load_fleet_scenario, AgentOptions, START_WINDOW_S};
use report::{command_line, commit};
pub use report::{
    summary, AgentReport, FleetOutcome, FleetReport, NodeStatsSummary, RefusalCounts,
};

use crate::app::{create_dir, CliError, RunOptions};
use crate::trajectory::TrajectoryWriter;
use crate::{
    write_json, write_replay_html, write_svg_plot, AgentFrame, AgentInfo, Collider, Collision,
    Event, EventKind, EventsCsvWriter, Frame, FrameKeeper, MovingObstacleFrame, Recording,
    TrajectoryFormat, REPLAY_MAX_BYTES,
};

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

/// Nanoseconds since the Unix epoch now.
fn unix_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

/// The fleet clock on the wall: tick `k` is due at `epoch + k · period`.
#[derive(Debug, Clone, Copy)]
struct Clock {
    epoch_ns: u64,
    period_ns: f64,
}

impl Clock {
    fn due(&self, tick: u64) -> u64 {
        self.epoch_ns
            .saturating_add((tick as f64 * self.period_ns) as u64)
    }

    /// The newest tick due by `now` (`None` before tick 0).
    fn tick_at(&self, now: u64) -> Option<u64> {
        (now >= self.epoch_ns).then(|| ((now - self.epoch_ns) as f64 / self.period_ns) as u64)
    }

    fn sleep_until(&self, ns: u64) {
        let now = unix_ns();
        if ns > now {
            std::thread::sleep(Duration::from_nanos(ns - now));
        }
    }
}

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

/// The agents' processes; all killed and waited for when dropped.
struct Children {
    procs: Vec<Option<Child>>,
    exited: Vec<Option<String>>,
}

impl Children {
    /// Kills agent `id`'s process and waits for it.
    fn kill(&mut self, id: usize) {
        if let Some(mut c) = self.procs[id].take() {
            let _ = c.kill();
            let _ = c.wait();
            self.exited[id] = Some("killed".into());
        }
    }

    /// The ids of processes that ended since the last call.
    fn newly_exited(&mut self) -> Vec<usize> {
        let mut out = Vec::new();
        for (id, slot) in self.procs.iter_mut().enumerate() {
            if let Some(c) = slot {
                if let Ok(Some(status)) = c.try_wait() {
                    self.exited[id] = Some(status.to_string());
                    *slot = None;
                    out.push(id);
                }
            }
        }
        out
    }

    /// Waits up to `grace` for every process to end by itself, then kills the rest.
    fn finish(&mut self, grace: Duration) {
        let until = Instant::now() + grace;
        while self.procs.iter().any(Option::is_some) && Instant::now() < until {
            for slot in &mut self.procs {
                if let Some(c) = slot {
                    if let Ok(Some(_)) = c.try_wait() {
                        *slot = None;
                    }
                }
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        for id in 0..self.procs.len() {
            if let Some(mut c) = self.procs[id].take() {
                let _ = c.kill();
                let _ = c.wait();
            }
        }
    }
}

impl Drop for Children {
    fn drop(&mut self) {
        for c in self.procs.iter_mut().filter_map(Option::take) {
            let mut c = c;
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// `count` free TCP ports on the loopback interface (bound together, then released).
fn free_ports(count: usize) -> Result<Vec<u16>, CliError> {
    let listeners = (0..count)
        .map(|_| TcpListener::bind("127.0.0.1:0"))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| CliError::Fleet(format!("no free loopback port: {e}")))?;
    listeners
        .iter()
        .map(|l| l.local_addr().map(|a| a.port()))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| CliError::Fleet(format!("no free loopback port: {e}")))
}

/// A loopback endpoint: TLS, or plain TCP with `--insecure`.
fn endpoint(tls: bool, port: u16) -> String {
    let scheme = if tls { "tls" } else { "tcp" };
    format!("{scheme}/127.0.0.1:{port}")
}

/// Why the agents of a fleet did not start.
enum SetupFailure {
    /// An agent exited before the start, or the monitor could not listen: perhaps a port picked
    /// free was taken by another process meanwhile, so starting again on new ports may succeed.
    Retry(String),
    /// Interrupted, an agent that cannot be spawned, or agents that did not connect in time.
    Fatal(CliError),
}

/// Starts the monitor's session and `n` agents on free loopback ports, and waits until every
/// agent has heard every other ([`setup_limit_s`] at most). On failure the agents started are
/// killed and waited for.
fn start_agents(
    opts: &FleetOptions,
    monitor: &mut FleetMonitor,
    tls_dir: Option<&std::path::Path>,
    exe: &std::path::Path,
    interrupt: &AtomicBool,
) -> Result<(ZenohNet, Children), SetupFailure> {
    let n = monitor.roster().len();
    let fleet_name = monitor.roster().fleet.clone();
    let session = monitor.roster().session.clone();
    let ports = free_ports(n + 1).map_err(SetupFailure::Fatal)?;
    let tls = tls_dir.is_some();
    let endpoint = |port| endpoint(tls, port);
    let links = tls_dir.map_or(Links::Insecure, Links::Tls);
    let config = member_config(
        &fleet_name,
        n as u32,
        Member::Monitor,
        links,
        &[endpoint(ports[0])],
        &[],
    )
    .map_err(|e| SetupFailure::Fatal(fleet_error(e)))?;
    let net = ZenohNet::open(&fleet_name, Role::Monitor, config).map_err(|e| {
        SetupFailure::Retry(format!(
            "the monitor cannot listen on port {}: {e}",
            ports[0]
        ))
    })?;
    let mut children = Children {
        procs: Vec::with_capacity(n),
        exited: vec![None; n],
    };
    for id in 0..n {
        let mut cmd = Command::new(exe);
        cmd.arg("agent")
            .arg("--fleet")
            .arg(&fleet_name)
            .arg("--session")
            .arg(&session)
            .arg("--id")
            .arg(id.to_string())
            .arg("--listen")
            .arg(endpoint(ports[id + 1]))
            .arg("--connect")
            .arg(endpoint(ports[0]));
        for j in 0..id {
            cmd.arg("--connect").arg(endpoint(ports[j + 1]));
        }
        let f = &opts.faults;
        cmd.arg("--loss")
            .arg(f.loss.to_string())
            .arg("--delay")
            .arg(f.delay.to_string())
            .arg("--jitter")
            .arg(f.jitter.to_string())
            .arg("--fault-seed")
            .arg(agent_seed(f.seed, id as u32).to_string())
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
        cmd.arg(&opts.scenario)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit());
        let child = cmd.spawn().map_err(|e| {
            SetupFailure::Fatal(fleet_error(format!(
                "starting agent {id} ({}): {e}",
                exe.display()
            )))
        })?;
        children.procs.push(Some(child));
    }

    let mut controls = Vec::new();
    let mut ready = vec![false; n];
    let setup_limit = Duration::from_secs_f64(setup_limit_s(n));
    let since = Instant::now();
    while !ready.iter().all(|&r| r) {
        if interrupt.load(Ordering::SeqCst) {
            let _ = net.send_control(&Control::Stop {
                v: WIRE_VERSION,
                session,
            });
            children.finish(Duration::from_secs(2));
            return Err(SetupFailure::Fatal(CliError::Fleet(
                "interrupted before the fleet started".into(),
            )));
        }
        if let Some(&id) = children.newly_exited().first() {
            let why = format!(
                "agent {id} exited before the fleet started ({})",
                children.exited[id].clone().unwrap_or_default()
            );
            drop(children);
            let _ = net.close();
            return Err(SetupFailure::Retry(why));
        }
        if since.elapsed() > setup_limit {
            let missing: Vec<usize> = (0..n).filter(|&i| !ready[i]).collect();
            return Err(SetupFailure::Fatal(CliError::Fleet(format!(
                "the agents did not all connect within {:.0} s: not ready: {missing:?}",
                setup_limit.as_secs_f64()
            ))));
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
        log_refusals("vrvo fleet: monitor", monitor.new_refusals());
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok((net, children))
}

/// Runs a scenario as a fleet on this machine: one `vrvo agent` process per agent and this
/// process as the monitor. Writes `trajectory.csv`, `events.csv`, `metrics.json`, `plot.svg`,
/// `replay.html` (as `vrvo run`) and `fleet.json` ([`FleetReport`]) into the output directory.
/// Stops at the scenario's `max_steps`, when every agent not killed has arrived, when every
/// process has ended, or on `interrupt` (then with `"interrupted": true`).
pub fn fleet(opts: &FleetOptions, interrupt: &AtomicBool) -> Result<FleetOutcome, CliError> {
    let scenario = load_fleet_scenario(&opts.scenario, &opts.run, opts.watchdog_s)?;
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
    let mut attempt = 1;
    let (mut net, mut children) = loop {
        match start_agents(opts, &mut monitor, tls_dir.as_deref(), &exe, interrupt) {
            Ok(started) => break started,
            Err(SetupFailure::Retry(why)) if attempt < SETUP_ATTEMPTS => {
                attempt += 1;
                eprintln!(
                    "vrvo fleet: {why}; starting the agents again on new ports (attempt \
                     {attempt} of {SETUP_ATTEMPTS})"
                );
            }
            Err(SetupFailure::Retry(why)) => {
                return Err(CliError::Fleet(format!(
                    "{why} (in each of {SETUP_ATTEMPTS} attempts)"
                )))
            }
            Err(SetupFailure::Fatal(e)) => return Err(e),
        }
    };
    let mut controls = Vec::new();
    let mut reports: Vec<Option<NodeStats>> = vec![None; n];

    // Every agent has heard every other: start a little ahead, so that all have the time.
    let clock = Clock {
        epoch_ns: unix_ns() + 300_000_000,
        period_ns: scenario.dt * 1e9 / opts.rate,
    };
    let start = Control::Start {
        v: WIRE_VERSION,
        session: session.clone(),
        epoch_unix_ns: clock.epoch_ns,
        rate: opts.rate,
    };
    net.send_control(&start).map_err(fleet_error)?;

    let mut trajectory = TrajectoryWriter::create(&dir, TrajectoryFormat::Csv)?
        .ok_or_else(|| fleet_error("no CSV writer"))?;
    let mut events = EventsCsvWriter::create(dir.join("events.csv"))?;
    let mut keeper = FrameKeeper::new(REPLAY_MAX_BYTES);
    let mut recording = Recording {
        scenario: scenario.name.clone(),
        planner: crate::app::label(scenario.agents.iter().map(|a| a.planner)),
        dynamics: crate::app::label(scenario.agents.iter().map(|a| a.dynamics)),
        dt: scenario.dt,
        obstacles: scenario.obstacles.clone(),
        agents: scenario
            .agents
            .iter()
            .enumerate()
            .map(|(k, a)| AgentInfo {
                id: k,
                radius: a.radius,
                start: a.position,
                goal: a.goal,
                colour: k,
            })
            .collect(),
        frames: Vec::new(),
        collisions: Vec::new(),
    };
    let mut killed: BTreeSet<u32> = BTreeSet::new();
    let mut gone = vec![false; n];
    let mut states = Vec::new();
    let mut deliveries = Vec::new();
    let mut last: Option<CheckedStep> = None;
    let mut interrupted = false;
    let mut start_resends = 0;
    // A step is checked without the state of an agent still running only once the clock is the
    // grace (10 s by default) of wall time past it (a late state would otherwise make a held body
    // collide).
    let grace_ticks = (opts.monitor_grace_s * opts.rate / scenario.dt).ceil() as u64;
    loop {
        if interrupt.load(Ordering::SeqCst) {
            interrupted = true;
            break;
        }
        let now = unix_ns();
        let clock_tick = clock.tick_at(now);
        if start_resends < 3 && clock_tick.is_some_and(|t| t > 2 * start_resends) {
            // Late joiners: the start again, harmless to those who have it.
            let _ = net.send_control(&start);
            start_resends += 1;
        }
        let mut ended = Vec::new();
        for k in &opts.kills {
            if clock_tick.is_some_and(|t| t >= k.step) && killed.insert(k.id) {
                children.kill(k.id as usize);
                ended.push(k.id as usize);
            }
        }
        ended.extend(children.newly_exited());
        for id in ended {
            monitor.mark_gone(id as u32);
            gone[id] = true;
            // Every agent projects its body from the newest state the monitor took.
            let _ = net.send_control(&Control::Gone {
                v: WIRE_VERSION,
                session: session.clone(),
                id: id as u32,
                last: monitor.newest_state(id as u32).cloned().map(Box::new),
            });
        }
        net.receive(&mut states).map_err(fleet_error)?;
        let arrival = unix_ns();
        for m in states.drain(..) {
            let sent = monitor.receive(&m.key, &m.payload, clock_tick.unwrap_or(0));
            if let Some(sent) = sent.filter(|&s| s > 0) {
                if deliveries.len() < MAX_DELIVERY_SAMPLES {
                    deliveries.push(arrival.saturating_sub(sent) as f64 * 1e-6);
                }
            }
        }
        take_reports(&net, &mut monitor, &mut controls, &mut reports);
        while monitor.next_step() < scenario.max_steps
            && (monitor.ready()
                || clock_tick.is_some_and(|t| t > monitor.next_step() + grace_ticks))
        {
            let checked = monitor.check_next();
            record_step(
                &checked,
                scenario.dt,
                &mut trajectory,
                &mut events,
                &mut keeper,
                &mut recording,
            )?;
            last = Some(checked);
        }
        let totals = monitor.totals();
        let survivors_home = (0..n).all(|i| gone[i] || totals.arrived_at[i].is_some());
        if monitor.next_step() >= scenario.max_steps || survivors_home || gone.iter().all(|&g| g) {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let wall_s = unix_ns().saturating_sub(clock.epoch_ns) as f64 * 1e-9;
    let _ = net.send_control(&Control::Stop {
        v: WIRE_VERSION,
        session: session.clone(),
    });
    // Collect the agents' reports.
    let until = Instant::now() + Duration::from_secs_f64(REPORT_WAIT_S);
    while Instant::now() < until
        && (0..n).any(|i| {
            reports[i].is_none() && !killed.contains(&(i as u32)) && children.exited[i].is_none()
        })
    {
        take_reports(&net, &mut monitor, &mut controls, &mut reports);
        children.newly_exited();
        std::thread::sleep(Duration::from_millis(10));
    }
    children.finish(Duration::from_secs(2));
    let _ = net.close();

    // The last frame: where the last step ended.
    if let Some(c) = &last {
        let frame = Frame {
            step: c.step + 1,
            time: (c.step + 1) as f64 * scenario.dt,
            agents: c
                .agents
                .iter()
                .enumerate()
                .map(|(id, a)| AgentFrame {
                    id,
                    position: a.end_position,
                    velocity: a.end_velocity,
                    cell: None,
                    mode: None,
                })
                .collect(),
            moving_obstacles: c
                .moving_obstacles
                .iter()
                .map(|(m, radius)| MovingObstacleFrame {
                    position: m.end_state().position,
                    radius: *radius,
                })
                .collect(),
        };
        trajectory.write_frame(&frame)?;
        keeper.push(frame);
    }
    trajectory.finish()?;
    events.finish()?;
    let totals = monitor.totals();
    let ends: Vec<_> = last
        .as_ref()
        .map(|c| c.agents.iter().map(|a| a.end_position).collect())
        .unwrap_or_else(|| scenario.agents.iter().map(|a| a.position).collect());
    let arrived_now = scenario
        .agents
        .iter()
        .zip(&ends)
        .filter(|(a, p)| p.distance(a.goal) <= scenario.goal_tolerance)
        .count();
    let stats: Vec<&NodeStats> = reports.iter().flatten().collect();
    let plan_ns: u64 = stats.iter().map(|s| s.plan_ns).sum();
    let ticks: u64 = stats.iter().map(|s| s.ticks).sum();
    let path_total: f64 = totals.path_length_m.iter().sum();
    let sim_time = totals.steps as f64 * scenario.dt;
    let ratios: Vec<f64> = scenario
        .agents
        .iter()
        .zip(&totals.path_length_m)
        .filter(|(a, _)| a.position.distance(a.goal) > 0.0)
        .map(|(a, l)| l / a.position.distance(a.goal))
        .collect();
    let metrics = Metrics {
        scenario: scenario.name.clone(),
        planner: recording.planner.clone(),
        dynamics: recording.dynamics.clone(),
        agents: n,
        steps: totals.steps,
        sim_time_s: sim_time,
        all_arrived: arrived_now == n,
        arrived: arrived_now,
        makespan_s: totals
            .arrived_at
            .iter()
            .copied()
            .collect::<Option<Vec<f64>>>()
            .map(|v| v.into_iter().fold(0.0, f64::max)),
        collisions: totals.collisions,
        colliding_pairs: totals.colliding_pairs,
        at_fault_collisions: totals.at_fault_collisions,
        obstacle_collisions: totals.obstacle_collisions,
        moving_obstacle_collisions: totals.moving_obstacle_collisions,
        min_clearance_m: totals.min_clearance_m,
        min_obstacle_clearance_m: totals.min_obstacle_clearance_m,
        deadlocks_detected: 0,
        deadlocks_resolved: 0,
        deadlocks_cleared: 0,
        deadlocks_unresolved: 0,
        swaps_started: 0,
        swaps_completed: 0,
        fallbacks: stats.iter().map(|s| s.fallbacks).sum(),
        fallbacks_by_kind: Default::default(),
        mean_path_length_m: path_total / n as f64,
        mean_speed_mps: if sim_time > 0.0 {
            path_total / (n as f64 * sim_time)
        } else {
            0.0
        },
        path_length_ratio: (!ratios.is_empty())
            .then(|| ratios.iter().sum::<f64>() / ratios.len() as f64),
        us_per_agent_step: if ticks > 0 {
            plan_ns as f64 * 1e-3 / ticks as f64
        } else {
            0.0
        },
        threads: 1,
        interrupted,
    };
    let latencies: Vec<f64> = stats
        .iter()
        .flat_map(|s| s.latencies_ms.iter().copied())
        .collect();
    let lat = median_p99(&latencies);
    let survivors = n - killed.len();
    let delivery = median_p99(&deliveries);
    let report = FleetReport {
        scenario: scenario.name.clone(),
        command: command_line(opts),
        commit: commit(),
        metrics: metrics.clone(),
        dt: scenario.dt,
        rate: opts.rate,
        faults: opts.faults,
        kills: opts.kills.clone(),
        stale_after_s: opts.stale_steps as f64 * scenario.dt,
        watchdog_s: opts.watchdog_s,
        insecure: opts.insecure,
        refusals: RefusalCounts::new(monitor.refusals().by_name(), &stats),
        monitor_grace_s: opts.monitor_grace_s,
        survivors,
        survivors_arrived: (0..n)
            .filter(|&i| !killed.contains(&(i as u32)) && totals.arrived_at[i].is_some())
            .count(),
        latency_samples: latencies.len(),
        latency_median_ms: lat.map(|l| l.0),
        latency_p99_ms: lat.map(|l| l.1),
        delivery_median_ms: delivery.map(|l| l.0),
        delivery_p99_ms: delivery.map(|l| l.1),
        ticks,
        late_ticks: stats.iter().map(|s| s.late_ticks).sum(),
        max_lag_ms: stats.iter().map(|s| s.max_lag_ms).fold(0.0, f64::max),
        stale_neighbour_ticks: stats.iter().map(|s| s.stale).sum(),
        fresh_neighbour_ticks: stats.iter().map(|s| s.fresh).sum(),
        missing_states: totals.missing_states,
        late_states: totals.late_states,
        wall_s,
        agents: (0..n)
            .map(|i| AgentReport {
                id: i as u32,
                killed: killed.contains(&(i as u32)),
                exited_early: children.exited[i].clone().filter(|_| gone[i]),
                arrived_at_s: totals.arrived_at[i],
                stats: reports[i].as_ref().map(NodeStatsSummary::from),
            })
            .collect(),
    };
    write_json(dir.join("metrics.json"), &metrics)?;
    write_json(dir.join("fleet.json"), &report)?;
    recording.frames = keeper.into_frames();
    write_svg_plot(dir.join("plot.svg"), &recording)?;
    write_replay_html(dir.join("replay.html"), &recording)?;
    Ok(FleetOutcome { report, dir })
}

/// Takes the agents' reports among the control messages received, through the monitor's checks.
fn take_reports(
    net: &ZenohNet,
    monitor: &mut FleetMonitor,
    controls: &mut Vec<vrvo_fleet::Inbound>,
    reports: &mut [Option<NodeStats>],
) {
    net.receive_controls(controls);
    for c in controls.drain(..) {
        if let Some(Control::Done { id, stats, .. }) = monitor.admit_control(&c.key, &c.payload) {
            if let Some(r) = reports.get_mut(id as usize) {
                *r = Some(stats);
            }
        }
    }
    log_refusals("vrvo fleet: monitor", monitor.new_refusals());
}

/// The monitor keeps at most this many delivery latencies.
const MAX_DELIVERY_SAMPLES: usize = 1_000_000;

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

/// Writes one checked step: its frame (the state at its start) and its collisions.
fn record_step(
    c: &CheckedStep,
    dt: f64,
    trajectory: &mut TrajectoryWriter,
    events: &mut EventsCsvWriter,
    keeper: &mut FrameKeeper,
    recording: &mut Recording,
) -> Result<(), CliError> {
    let frame = Frame {
        step: c.step,
        time: c.step as f64 * dt,
        agents: c
            .agents
            .iter()
            .enumerate()
            .map(|(id, a)| AgentFrame {
                id,
                position: a.position,
                velocity: a.velocity,
                cell: None,
                mode: None,
            })
            .collect(),
        moving_obstacles: c
            .moving_obstacles
            .iter()
            .map(|(m, radius)| MovingObstacleFrame {
                position: m.position_at(0.0),
                radius: *radius,
            })
            .collect(),
    };
    trajectory.write_frame(&frame)?;
    keeper.push(frame);
    for k in &c.collisions {
        let a = k.agent as usize;
        let b = match k.other {
            FleetOther::Agent(j) => Collider::Agent(j as usize),
            FleetOther::StaticObstacle(o) => Collider::StaticObstacle(o),
            FleetOther::MovingObstacle(o) => Collider::MovingObstacle(o),
        };
        events.write_event(&Event {
            step: k.step,
            time: k.time,
            kind: EventKind::Collision {
                a,
                b,
                clearance: k.clearance,
                at_fault: k.at_fault,
            },
        })?;
        if recording.collisions.len() < crate::app::MAX_SHOWN_COLLISIONS {
            recording.collisions.push(Collision {
                step: k.step,
                time: k.time,
                agent: a,
                other: b,
                position: k.point,
                clearance: k.clearance,
            });
        }
    }
    Ok(())
}
