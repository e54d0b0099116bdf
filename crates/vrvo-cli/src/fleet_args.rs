//! The command lines of `vrvo agent` and `vrvo fleet` (the binary's; the library's fleet is
//! `vrvo_cli::fleet`).

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use vrvo_cli::app::{CliError, RunOptions};
use vrvo_scenario::{DynamicsKind, PlannerKind};

use crate::parse_kind;

/// The options of `vrvo agent`.
#[derive(clap::Args)]
pub(crate) struct AgentArgs {
    /// The fleet's name: part of every key expression (`vrvo/<fleet>/agent/<id>/state`).
    #[arg(long)]
    fleet: String,
    /// The agent: its index in the scenario.
    #[arg(long)]
    id: u32,
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// Zenoh endpoints to listen on, such as quic/127.0.0.1:7447 (vrvo fleet gives each agent
    /// its own; without any, the agent only connects out).
    #[arg(long)]
    listen: Vec<String>,
    /// Zenoh endpoints to connect to.
    #[arg(long)]
    connect: Vec<String>,
    /// The run's session, 1 to 64 hex digits (vrvo fleet draws one per run): states and
    /// control messages of another session are refused.
    #[arg(long)]
    session: String,
    /// The fleet's certificates: the directory with ca.pem, agent-ID.pem and
    /// agent-ID.key (vrvo fleet writes them to its output directory's tls/).
    #[arg(long, value_name = "DIR")]
    tls_dir: Option<std::path::PathBuf>,
    /// A Zenoh configuration file (JSON5) for a real deployment: it must enable mutual TLS
    /// and access control unless --insecure.
    #[arg(long, value_name = "FILE")]
    zenoh_config: Option<std::path::PathBuf>,
    /// Seed of the receive path's faults.
    #[arg(long, default_value_t = 0)]
    fault_seed: u64,
    /// Exit when standard input closes.
    #[arg(long)]
    watch_stdin: bool,
    #[command(flatten)]
    fleet_common: FleetCommon,
}

impl AgentArgs {
    pub(crate) fn run(self, interrupt: &AtomicBool) -> Result<(), CliError> {
        let AgentArgs {
            fleet,
            id,
            scenario,
            listen,
            connect,
            session,
            tls_dir,
            zenoh_config,
            fault_seed,
            watch_stdin,
            fleet_common,
        } = self;
        {
            let opts = vrvo_cli::fleet::AgentOptions {
                fleet,
                id,
                scenario,
                run: fleet_common.run_options(),
                listen,
                connect,
                session,
                watchdog_s: fleet_common.watchdog,
                tls_dir,
                zenoh_config,
                insecure: fleet_common.insecure,
                faults: fleet_common.faults(fault_seed),
                stale_steps: fleet_common.stale_steps,
                watch_stdin,
            };
            vrvo_cli::fleet::agent(&opts, interrupt).map(|_| ())
        }
    }
}

/// The options of `vrvo fleet`.
#[derive(clap::Args)]
pub(crate) struct FleetArgs {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// Kill agent ID's process at step STEP (ID@STEP; repeat for more).
    #[arg(long, value_name = "ID@STEP")]
    kill: Vec<vrvo_cli::fleet::Kill>,
    /// Seed of the faults (each agent's receive path draws from its own seed, derived from this).
    #[arg(long, default_value_t = 0)]
    fault_seed: u64,
    /// The clock's rate: 1 is real time (a tick every dt), 4 four times faster.
    #[arg(long, default_value_t = 1.0)]
    rate: f64,
    /// Output directory (default `runs/<scenario>-fleet/`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No summary.
    #[arg(long)]
    quiet: bool,
    /// The fleet's name in the key expressions (default `vrvo-<pid>`).
    #[arg(long)]
    fleet: Option<String>,
    /// The monitor checks a step without the state of an agent still running (holding it
    /// still where it was last heard) once the clock is this many seconds of wall time past it.
    #[arg(long, value_name = "SECONDS", default_value_t = vrvo_cli::fleet::MONITOR_GRACE_S)]
    monitor_grace: f64,
    #[command(flatten)]
    fleet_common: FleetCommon,
}

impl FleetArgs {
    pub(crate) fn run(self, interrupt: &AtomicBool) -> Result<(), CliError> {
        let FleetArgs {
            scenario,
            kill,
            fault_seed,
            rate,
            out,
            quiet,
            fleet,
            monitor_grace,
            fleet_common,
        } = self;
        {
            let opts = vrvo_cli::fleet::FleetOptions {
                scenario,
                run: RunOptions {
                    out,
                    quiet,
                    ..fleet_common.run_options()
                },
                faults: fleet_common.faults(fault_seed),
                kills: kill,
                rate,
                stale_steps: fleet_common.stale_steps,
                watchdog_s: fleet_common.watchdog,
                insecure: fleet_common.insecure,
                monitor_grace_s: monitor_grace,
                fleet,
                executable: None,
            };
            vrvo_cli::fleet::fleet(&opts, interrupt).map(|o| {
                if !quiet {
                    println!("{}", vrvo_cli::fleet::summary(&o.report));
                    println!("outputs in {}/", o.dir.display());
                }
            })
        }
    }
}

/// The options `vrvo agent` and `vrvo fleet` share.
#[derive(clap::Args)]
struct FleetCommon {
    /// Planner of every agent.
    #[arg(long, value_parser = parse_kind::<PlannerKind>)]
    planner: Option<PlannerKind>,
    /// Dynamics of every agent.
    #[arg(long, value_parser = parse_kind::<DynamicsKind>)]
    dynamics: Option<DynamicsKind>,
    /// Stop after this many steps.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    max_steps: Option<u64>,
    /// Seed of the scenario's random generators.
    #[arg(long)]
    seed: Option<u64>,
    /// Probability that an agent drops a received state, in [0, 1].
    #[arg(long, default_value_t = 0.0)]
    loss: f64,
    /// Steps by which an agent delays every received state.
    #[arg(long, default_value_t = 0)]
    delay: u64,
    /// Up to this many more steps of delay, drawn per message (reorders them).
    #[arg(long, default_value_t = 0)]
    jitter: u64,
    /// A neighbour is stale (planned around as a non-reactive body) after this many steps
    /// without news.
    #[arg(long, default_value_t = vrvo_cli::fleet::DEFAULT_STALE_STEPS)]
    stale_steps: u64,
    /// Every agent's base watchdog (s), replacing the scenario's `watchdog_s`: a base brakes at
    /// its limits after this long without a command, so a silent robot is bounded.
    #[arg(long, value_name = "SECONDS")]
    watchdog: Option<f64>,
    /// Plain TCP links without authentication, instead of mutual TLS (every message is still
    /// checked, but any process that reaches an endpoint can read and publish).
    #[arg(long)]
    insecure: bool,
}

impl FleetCommon {
    fn run_options(&self) -> RunOptions {
        RunOptions {
            planner: self.planner,
            dynamics: self.dynamics,
            max_steps: self.max_steps,
            seed: self.seed,
            ..RunOptions::default()
        }
    }

    fn faults(&self, seed: u64) -> vrvo_fleet::Faults {
        vrvo_fleet::Faults {
            loss: self.loss,
            delay: self.delay,
            jitter: self.jitter,
            seed,
        }
    }
}
