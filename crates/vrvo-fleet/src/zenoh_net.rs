//! The fleet over Zenoh: a peer-mode session on explicit endpoints (no multicast, no gossip),
//! over mutual TLS with access control by default ([`crate::security`]), as a [`Transport`] for
//! states and a channel for the fleet's control messages.

use zenoh::handlers::FifoChannelHandler;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::sample::Locality;
use zenoh::sample::Sample;
use zenoh::{Session, Wait};

use crate::wire::{
    agent_control_key, agent_controls_key, control_key, state_key, states_key, Control,
    StateMessage,
};
use crate::{ControlLink, Inbound, Transport, TransportError};

/// Received samples a subscriber buffers before Zenoh waits for the node to take them: more than
/// a second of states of a 1,000-agent fleet at 10 Hz.
pub const CHANNEL_CAPACITY: usize = 16_384;

/// Who opens the session.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Agent `id`: publishes its state and hellos, hears every state and the fleet's control.
    Agent(u32),
    /// The monitor: hears every state and every agent's control, publishes the fleet's control.
    Monitor,
}

/// A Zenoh session of one fleet member.
pub struct ZenohNet {
    session: Session,
    fleet: String,
    role: Role,
    states: Subscriber<FifoChannelHandler<Sample>>,
    controls: Vec<Subscriber<FifoChannelHandler<Sample>>>,
    publisher: Option<Publisher<'static>>,
}

impl std::fmt::Debug for ZenohNet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ZenohNet")
            .field("fleet", &self.fleet)
            .field("role", &self.role)
            .finish_non_exhaustive()
    }
}

fn setup(e: impl std::fmt::Display) -> TransportError {
    TransportError::Setup(e.to_string())
}

/// A plain-TCP session's configuration (`--insecure`): peer mode, these endpoints, multicast
/// scouting and gossip off ([`crate::security::base_config`]), no authentication.
pub fn peer_config(listen: &[String], connect: &[String]) -> Result<zenoh::Config, TransportError> {
    crate::security::base_config(listen, connect)
}

/// Takes at most [`CHANNEL_CAPACITY`] samples from `sub` into `out`: a flood waits for the next
/// call instead of holding the caller.
fn drain(sub: &Subscriber<FifoChannelHandler<Sample>>, out: &mut Vec<Inbound>) {
    for _ in 0..CHANNEL_CAPACITY {
        match sub.try_recv() {
            Ok(Some(sample)) => out.push(Inbound {
                key: sample.key_expr().as_str().to_owned(),
                payload: sample.payload().to_bytes().into_owned(),
            }),
            _ => break,
        }
    }
}

impl ZenohNet {
    /// Opens a session with `config` (such as [`crate::security::tls_peer_config`] or
    /// [`peer_config`]), and declares the subscribers and publisher of `role`.
    pub fn open(fleet: &str, role: Role, config: zenoh::Config) -> Result<Self, TransportError> {
        crate::wire::check_fleet_name(fleet).map_err(TransportError::Setup)?;
        let session = zenoh::open(config).wait().map_err(setup)?;
        let channel = || zenoh::handlers::FifoChannel::new(CHANNEL_CAPACITY);
        // Only other processes' messages: this session's own states and announcements do not
        // come back to it (a state of its own id that does arrive is another process's, refused).
        let states = session
            .declare_subscriber(states_key(fleet))
            .allowed_origin(Locality::Remote)
            .with(channel())
            .wait()
            .map_err(setup)?;
        let mut control_keys = vec![agent_controls_key(fleet)];
        if let Role::Agent(_) = role {
            control_keys.push(control_key(fleet));
        }
        let controls = control_keys
            .into_iter()
            .map(|k| {
                session
                    .declare_subscriber(k)
                    .allowed_origin(Locality::Remote)
                    .with(channel())
                    .wait()
                    .map_err(setup)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let publisher = match role {
            Role::Agent(id) => Some(
                session
                    .declare_publisher(state_key(fleet, id))
                    .wait()
                    .map_err(setup)?,
            ),
            Role::Monitor => None,
        };
        Ok(Self {
            session,
            fleet: fleet.to_owned(),
            role,
            states,
            controls,
            publisher,
        })
    }

    /// Publishes a control message: the monitor's on the fleet's key, an agent's on its own.
    pub fn send_control(&self, c: &Control) -> Result<(), TransportError> {
        let key = match self.role {
            Role::Agent(id) => agent_control_key(&self.fleet, id),
            Role::Monitor => control_key(&self.fleet),
        };
        self.session
            .put(&key, c.encode())
            .wait()
            .map_err(|e| TransportError::Publish {
                key,
                message: e.to_string(),
            })
    }

    /// Appends the control messages received since the last call, as they arrived (undecoded:
    /// [`crate::Gate::admit_control`] checks them), at most [`CHANNEL_CAPACITY`] per subscriber.
    pub fn receive_controls(&self, out: &mut Vec<Inbound>) {
        for sub in &self.controls {
            drain(sub, out);
        }
    }

    /// Publishes `payload` on `key`, whatever they are: what a hostile process can do, for
    /// tests of the receive path (members publish with [`Transport::publish`] and
    /// [`ZenohNet::send_control`]).
    pub fn put_raw(&self, key: &str, payload: Vec<u8>) -> Result<(), TransportError> {
        self.session
            .put(key, payload)
            .wait()
            .map_err(|e| TransportError::Publish {
                key: key.to_owned(),
                message: e.to_string(),
            })
    }

    /// Closes the session.
    pub fn close(self) -> Result<(), TransportError> {
        self.session.close().wait().map_err(setup)
    }
}

impl Transport for ZenohNet {
    fn publish(&mut self, state: &StateMessage) -> Result<(), TransportError> {
        let Some(p) = &self.publisher else {
            return Err(TransportError::Publish {
                key: states_key(&self.fleet),
                message: "the monitor publishes no state".into(),
            });
        };
        p.put(state.encode())
            .wait()
            .map_err(|e| TransportError::Publish {
                key: p.key_expr().to_string(),
                message: e.to_string(),
            })
    }

    fn receive(&mut self, out: &mut Vec<Inbound>) -> Result<(), TransportError> {
        drain(&self.states, out);
        Ok(())
    }
}

impl ControlLink for ZenohNet {
    fn send_control(&mut self, control: &Control) -> Result<(), TransportError> {
        ZenohNet::send_control(self, control)
    }

    fn receive_controls(&mut self, out: &mut Vec<Inbound>) {
        ZenohNet::receive_controls(self, out);
    }
}
