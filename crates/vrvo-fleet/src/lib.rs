#![doc = include_str!("../README.md")]

mod faults;
mod monitor;
mod node;
mod scenario;
mod transport;
pub mod wire;
#[cfg(feature = "zenoh")]
pub mod zenoh_net;

pub use faults::{FaultError, FaultInjector, Faults};
pub use monitor::{
    AgentStep, CheckedStep, FleetCollision, FleetMonitor, MonitorTotals, MonitoredAgent,
};
pub use node::{
    Drive, Measured, Node, NodeConfig, NodeError, NodeStats, SimulatedBody, Tick, HISTORY,
    MAX_LATENCY_SAMPLES,
};
pub use scenario::{
    agent_seed, check_fleet_scenario, monitored_agents, scenario_node, FleetScenarioError,
};
pub use transport::{MemoryBus, MemoryEndpoint, Transport, TransportError};
pub use wire::{StateMessage, WireError, WireYield, WIRE_VERSION};

/// The state and in-step motion types of `vrvo-dynamics`, re-exported for [`Drive`]rs.
pub use vrvo_dynamics::{KinematicState, StepMotion};

/// The median and the 99th percentile of `samples` (nearest rank), or `None` when empty.
pub fn median_p99(samples: &[f64]) -> Option<(f64, f64)> {
    if samples.is_empty() {
        return None;
    }
    let mut s: Vec<f64> = samples.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return None;
    }
    s.sort_by(f64::total_cmp);
    let rank = |q: f64| s[((q * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1];
    Some((rank(0.5), rank(0.99)))
}
