#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]

pub mod agent;
mod clock;
mod faults;
mod gate;
#[cfg(feature = "launcher")]
#[cfg_attr(docsrs, doc(cfg(feature = "launcher")))]
pub mod launch;
#[cfg(feature = "launcher")]
mod monitor;
mod node;
#[cfg(feature = "launcher")]
mod scenario;
#[cfg(feature = "launcher")]
mod scripted;
#[cfg(feature = "zenoh")]
#[cfg_attr(docsrs, doc(cfg(feature = "zenoh")))]
pub mod security;
#[cfg(feature = "launcher")]
#[cfg_attr(docsrs, doc(cfg(feature = "launcher")))]
pub mod supervisor;
mod transport;
pub mod watchdog;
pub mod wire;
#[cfg(feature = "zenoh")]
#[cfg_attr(docsrs, doc(cfg(feature = "zenoh")))]
pub mod zenoh_net;

pub use clock::{unix_ns, FleetClock};
pub use faults::{FaultError, FaultInjector, Faults, MAX_HELD};
pub use gate::{Admitted, Gate, Plausibility, Refusal, RefusalLog, Refused, Roster, RosterEntry};
#[cfg(feature = "launcher")]
#[cfg_attr(docsrs, doc(cfg(feature = "launcher")))]
pub use monitor::{AgentStep, CheckedStep, FleetCollision, FleetMonitor, MonitorTotals};
pub use node::{
    Drive, Measured, MovingObstacleSource, Node, NodeConfig, NodeError, NodeStats, SimulatedBody,
    Tick, HISTORY, MAX_LATENCY_SAMPLES,
};
#[cfg(feature = "launcher")]
#[cfg_attr(docsrs, doc(cfg(feature = "launcher")))]
pub use scenario::{
    agent_seed, check_fleet_scenario, scenario_goals, scenario_moving_obstacles, scenario_node,
    scenario_obstacles, scenario_roster, set_watchdog, FleetScenarioError,
};
#[cfg(feature = "launcher")]
#[cfg_attr(docsrs, doc(cfg(feature = "launcher")))]
pub use scripted::ScriptedObstacles;
pub use transport::{ControlLink, Inbound, MemoryBus, MemoryEndpoint, Transport, TransportError};
pub use watchdog::{watchdog_fires, WatchdogBody};
pub use wire::{StateMessage, WireError, WireYield, WIRE_VERSION};

/// The state and in-step motion types of `vrvo-dynamics`, re-exported for [`Drive`]rs.
pub use vrvo_dynamics::{KinematicState, StepMotion};

/// The sum of counts that came from the network (agents' reports), saturating at `u64::MAX`: a
/// hostile report of huge counts cannot make the sum overflow.
pub fn saturating_total(counts: impl IntoIterator<Item = u64>) -> u64 {
    counts.into_iter().fold(0, u64::saturating_add)
}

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

#[cfg(test)]
mod tests {
    #[test]
    fn reported_counts_sum_without_overflow() {
        assert_eq!(super::saturating_total([1, 2, 3]), 6);
        assert_eq!(super::saturating_total([u64::MAX, u64::MAX, 1]), u64::MAX);
    }
}
