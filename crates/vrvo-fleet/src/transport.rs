//! How states travel: the [`Transport`] trait, and an in-memory bus for tests and examples.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

use crate::faults::{FaultError, FaultInjector, Faults};
use crate::wire::{state_key, StateMessage};

/// A message as it arrived: the key expression it was published on and its bytes, not yet
/// decoded or checked (the receive path does both: [`crate::Gate`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Inbound {
    /// The key expression (`vrvo/<fleet>/agent/<id>/state`).
    pub key: String,
    /// The payload.
    pub payload: Vec<u8>,
}

/// A transport failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TransportError {
    /// Publishing failed.
    #[error("publishing {key}: {message}")]
    Publish {
        /// The key expression.
        key: String,
        /// What the transport said.
        message: String,
    },
    /// Setting the transport up failed.
    #[error("network: {0}")]
    Setup(String),
}

/// Where a node's states go and its neighbours' come from. Both calls are non-blocking.
pub trait Transport {
    /// Sends this agent's state to every subscriber of the fleet.
    fn publish(&mut self, state: &StateMessage) -> Result<(), TransportError>;

    /// Appends the states that have arrived since the last call to `out`, in arrival order, as
    /// they arrived (undecoded); at most a bounded number per call (a flood waits for the next).
    fn receive(&mut self, out: &mut Vec<Inbound>) -> Result<(), TransportError>;
}

/// A member's control channel: the fleet's [`Control`](crate::wire::Control) messages (hello,
/// start, stop, gone, done), beside its states.
pub trait ControlLink {
    /// Publishes a control message: an agent's on its own key, the monitor's on the fleet's.
    fn send_control(&mut self, control: &crate::wire::Control) -> Result<(), TransportError>;
    /// Appends the control messages received since the last call, as they arrived (undecoded:
    /// [`crate::Gate::admit_control`] checks them).
    fn receive_controls(&mut self, out: &mut Vec<Inbound>);
}

/// An in-memory network between endpoints of one process: every published state goes, as encoded
/// bytes, to every other endpoint, through that endpoint's own [`FaultInjector`] on the bus's
/// clock ([`MemoryBus::advance`]), so messages can be dropped, delayed and reordered
/// deterministically.
#[derive(Debug, Clone, Default)]
pub struct MemoryBus {
    inner: Arc<Mutex<Bus>>,
}

#[derive(Debug, Default)]
struct Bus {
    tick: u64,
    links: Vec<Link>,
}

#[derive(Debug)]
struct Link {
    faults: FaultInjector<Inbound>,
    inbox: VecDeque<Inbound>,
}

impl MemoryBus {
    /// An empty bus at tick 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// A new endpoint of fleet `fleet` that receives through `faults` (seeded per endpoint by
    /// the caller).
    pub fn endpoint(&self, fleet: &str, faults: Faults) -> Result<MemoryEndpoint, FaultError> {
        let link = Link {
            faults: FaultInjector::new(faults)?,
            inbox: VecDeque::new(),
        };
        let mut bus = self.lock();
        bus.links.push(link);
        Ok(MemoryEndpoint {
            bus: self.clone(),
            index: bus.links.len() - 1,
            fleet: fleet.to_owned(),
        })
    }

    /// Moves the bus's clock on by one tick: messages whose delay has ended become receivable.
    pub fn advance(&self) {
        let mut bus = self.lock();
        bus.tick += 1;
        let tick = bus.tick;
        for link in &mut bus.links {
            let Link { faults, inbox } = link;
            faults.deliver(tick, |m| inbox.push_back(m));
        }
    }

    /// Messages dropped on all links so far.
    pub fn dropped(&self) -> u64 {
        self.lock().links.iter().map(|l| l.faults.dropped()).sum()
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Bus> {
        // A panic while holding the lock leaves plain queues behind, still usable.
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// One endpoint of a [`MemoryBus`]: it publishes states on the keys of fleet `fleet`.
#[derive(Debug, Clone)]
pub struct MemoryEndpoint {
    bus: MemoryBus,
    index: usize,
    fleet: String,
}

impl MemoryEndpoint {
    /// Sends `payload` on `key` to every other endpoint, whatever it is (a test's hostile
    /// sender).
    pub fn publish_raw(&mut self, key: &str, payload: Vec<u8>) {
        let mut bus = self.bus.lock();
        let tick = bus.tick;
        for (k, link) in bus.links.iter_mut().enumerate() {
            if k != self.index {
                let Link { faults, inbox } = link;
                let m = Inbound {
                    key: key.to_owned(),
                    payload: payload.clone(),
                };
                faults.offer(tick, m);
                faults.deliver(tick, |m| inbox.push_back(m));
            }
        }
    }
}

impl Transport for MemoryEndpoint {
    fn publish(&mut self, state: &StateMessage) -> Result<(), TransportError> {
        self.publish_raw(&state_key(&self.fleet, state.id), state.encode());
        Ok(())
    }

    fn receive(&mut self, out: &mut Vec<Inbound>) -> Result<(), TransportError> {
        let mut bus = self.bus.lock();
        out.extend(bus.links[self.index].inbox.drain(..));
        Ok(())
    }
}
