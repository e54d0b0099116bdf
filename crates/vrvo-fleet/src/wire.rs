//! What goes over the network: an agent's state, the fleet's control messages, and their key
//! expressions. JSON, with a version number in every message.
//!
//! Everything here is input from the network: [`StateMessage::decode`] and [`Control::decode`]
//! refuse oversized payloads before parsing them, and the decoded state is checked field by field
//! ([`StateMessage::validate`]) before any arithmetic sees it. What a message can only be checked
//! against (the fleet's roster, the receiver's clock, the sender's last state) is checked by
//! [`crate::Gate`].
//!
//! **Extending the encoding.** A new field that older senders do not send is added with
//! `#[serde(default)]` (its default meaning "not said") and checked in `validate`; receivers of
//! this version ignore fields they do not know, so a newer sender's extra fields do not break
//! them. [`WIRE_VERSION`] goes up when the meaning of an existing field changes or a new field
//! must be present: then every receiver refuses the other version, naming both.

use serde::{Deserialize, Serialize};
use vrvo_deadlock::Mode;
use vrvo_dynamics::StepMotion;
use vrvo_planner::{Cooperation, DVec2, DynamicsKind, Limits, MAX_MAGNITUDE, MIN_POSITIVE};

/// The version of the encoding, carried in every message as `"v"`. A receiver refuses any other.
/// Version 2 added the run's session and the watchdog; version 3 spells the deadlock mode in
/// lowercase (`default`, `hold`, `deadlock`), as every other output does; version 4 adds the
/// state's `heading` (rad, required) and differential drives' arcs (`StepMotion::Arc`).
pub const WIRE_VERSION: u32 = 4;

/// The largest state message a receiver decodes (bytes): an encoded state is a few hundred bytes.
pub const MAX_STATE_BYTES: usize = 4096;

/// The largest control message a receiver decodes (bytes): an agent's final report carries up to
/// [`crate::MAX_LATENCY_SAMPLES`] latencies.
pub const MAX_CONTROL_BYTES: usize = 1 << 20;

/// The longest watchdog a state may declare (s): the scenario's bound.
pub use vrvo_dynamics::MAX_WATCHDOG_S;

/// Relative tolerance of the checks that compare numbers computed by the sender with the limits
/// they must respect (speeds, accelerations, a motion's start): rounding, not slack.
pub const WIRE_TOLERANCE: f64 = 1e-6;

/// One agent's state at one planning tick, published on [`state_key`] every tick.
///
/// Times are on the fleet clock: seconds since the fleet's start, `step · dt` at tick `step`.
/// Lengths in m, velocities in m/s, accelerations in m/s².
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateMessage {
    /// [`WIRE_VERSION`].
    pub v: u32,
    /// The run's session: a random id the fleet draws for each run (hex digits), so that states
    /// recorded in another run are refused ([`check_session`]).
    pub session: String,
    /// The agent's id (its index in the scenario).
    pub id: u32,
    /// The tick this state belongs to; increases by one every tick, so a receiver keeps the
    /// newest and drops older ones that arrive late.
    pub step: u64,
    /// Fleet time of the state (s): `step · dt`.
    pub time: f64,
    /// When it was published, in nanoseconds since the Unix epoch (the latency measurement); 0
    /// for a state sent before the fleet's start, which is not timed.
    pub sent_unix_ns: u64,
    /// Position of the centre (m).
    pub position: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Heading (rad, counter-clockwise from +x; any finite angle up to 1e6 rad in magnitude,
    /// taken modulo a turn): a differential drive moves only along it. A holonomic agent's is the
    /// direction of its velocity (0 at rest), which no receiver reads.
    pub heading: f64,
    /// Radius (m).
    pub radius: f64,
    /// Speed bound (m/s).
    pub max_speed: f64,
    /// Acceleration bound (m/s²).
    pub max_accel: f64,
    /// Its dynamics.
    pub dynamics: DynamicsKind,
    /// How its planner takes part in avoidance.
    pub cooperation: Cooperation,
    /// Its deadlock mode (the node runs no deadlock resolution: always `Default`, see the crate
    /// docs; receivers do not use it).
    pub mode: Mode,
    /// Its goal (m), for the monitor's arrival and outputs.
    pub goal: DVec2,
    /// Its base's watchdog (s), if it has one: after this long without a new command the base
    /// brakes at its limits to a stop, so a neighbour that falls silent is bounded (see the crate
    /// docs). `None`: no watchdog declared.
    #[serde(default)]
    pub watchdog_s: Option<f64>,
    /// The motion it takes over the step that starts at this state, when it knows it (a
    /// simulated body does); the monitor checks it exactly. `None`: the monitor takes constant
    /// velocity from this state to the next.
    pub motion: Option<StepMotion>,
    /// What yielding needs of it (`vrvo_deadlock::yield_goal`), when it yields; absent (`None`)
    /// for an agent without deadlock resolution, which neighbours never yield to.
    #[serde(default)]
    pub yielding: Option<WireYield>,
}

/// An agent's part in yielding, as its neighbours need it (`vrvo_deadlock::YieldAgent`). What a
/// forged one can do is move a neighbour's goal aside for a while, never its cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WireYield {
    /// The point it planned towards at this state's tick (m): its goal, or its goal moved aside
    /// for a requester; for a requester, the end of its corridor.
    pub target: DVec2,
    /// Whether it is asking for way.
    pub requesting: bool,
    /// How many requests it has made: its priority among requesters.
    pub requests: u64,
}

/// A field out of range: its name and what is wrong.
fn field(id: u32, field: &'static str, why: &'static str) -> WireError {
    WireError::Field { id, field, why }
}

/// Whether `x` is at most `bound`, up to [`WIRE_TOLERANCE`] (relative, with an absolute floor).
pub fn within(x: f64, bound: f64) -> bool {
    x <= bound + WIRE_TOLERANCE * bound.abs().max(1.0)
}

impl StateMessage {
    /// Its limits (unchecked: [`StateMessage::validate`] checks them).
    pub fn limits(&self) -> Limits {
        Limits {
            max_speed: self.max_speed,
            max_accel: self.max_accel,
        }
    }

    /// Checks everything a receiver can check of the message alone: the version, the session's
    /// form, every number finite and within the planners' accepted ranges (lengths and speeds
    /// within `vrvo_planner::MAX_MAGNITUDE`, radius and limits at least `MIN_POSITIVE`), the
    /// velocity within the speed bound, the heading finite (at most 1e6 rad in magnitude), the
    /// watchdog positive and at most [`MAX_WATCHDOG_S`], and the motion finite, of positive
    /// duration, of its dynamics' kind, starting at this state and within its limits.
    pub fn validate(&self) -> Result<(), WireError> {
        if self.v != WIRE_VERSION {
            return Err(WireError::Version(self.v));
        }
        let id = self.id;
        check_session(&self.session).map_err(|why| field(id, "session", why))?;
        let target = self.yielding.map_or(DVec2::ZERO, |y| y.target);
        for (name, v) in [
            ("position", self.position),
            ("velocity", self.velocity),
            ("goal", self.goal),
            ("yielding.target", target),
        ] {
            if !v.is_finite() {
                return Err(field(id, name, "not finite"));
            }
            if v.length() > MAX_MAGNITUDE {
                return Err(field(id, name, "beyond 1e6 (m or m/s)"));
            }
        }
        for (name, x) in [
            ("radius", self.radius),
            ("max_speed", self.max_speed),
            ("max_accel", self.max_accel),
        ] {
            if !(x.is_finite() && (MIN_POSITIVE..=MAX_MAGNITUDE).contains(&x)) {
                return Err(field(id, name, "not a number in [1e-6, 1e6]"));
            }
        }
        if !within(self.velocity.length(), self.max_speed) {
            return Err(field(id, "velocity", "faster than its max_speed"));
        }
        if !(self.heading.is_finite() && self.heading.abs() <= MAX_MAGNITUDE) {
            return Err(field(id, "heading", "not a finite angle within 1e6 rad"));
        }
        if !(self.time.is_finite() && self.time >= 0.0 && self.time <= MAX_MAGNITUDE * 1e3) {
            return Err(field(
                id,
                "time",
                "not a finite time since the fleet's start",
            ));
        }
        if let Some(w) = self.watchdog_s {
            if !(w.is_finite() && w > 0.0 && w <= MAX_WATCHDOG_S) {
                return Err(field(
                    id,
                    "watchdog_s",
                    "not a number of seconds in (0, 3600]",
                ));
            }
        }
        if let Some(m) = &self.motion {
            self.validate_motion(m)?;
        }
        Ok(())
    }

    /// The JSON bytes sent.
    pub fn encode(&self) -> Vec<u8> {
        // A struct of numbers, enums and vectors always encodes; non-finite numbers become null
        // and are refused by the receiver's `validate`.
        serde_json::to_vec(self).unwrap_or_default()
    }

    /// Decodes and [validates](StateMessage::validate) received bytes, refusing more than
    /// [`MAX_STATE_BYTES`] before parsing them.
    pub fn decode(bytes: &[u8]) -> Result<Self, WireError> {
        if bytes.len() > MAX_STATE_BYTES {
            return Err(WireError::TooLarge {
                bytes: bytes.len(),
                max: MAX_STATE_BYTES,
            });
        }
        check_version(bytes)?;
        let m: Self = serde_json::from_slice(bytes).map_err(|e| WireError::Json(e.to_string()))?;
        m.validate()?;
        Ok(m)
    }
}

/// Refuses a message of another [`WIRE_VERSION`] before it is parsed as this version's (whose
/// fields it may lack), so that a fleet of mixed versions says so.
fn check_version(bytes: &[u8]) -> Result<(), WireError> {
    #[derive(Deserialize)]
    struct Versioned {
        v: u32,
    }
    match serde_json::from_slice::<Versioned>(bytes) {
        Ok(Versioned { v }) if v != WIRE_VERSION => Err(WireError::Version(v)),
        _ => Ok(()),
    }
}

/// Checks a session's form: 1 to 64 ASCII hex digits.
pub fn check_session(session: &str) -> Result<(), &'static str> {
    if session.is_empty() || session.len() > 64 {
        return Err("not 1 to 64 hex digits");
    }
    if !session.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err("not 1 to 64 hex digits");
    }
    Ok(())
}

/// A new random session id for a run: 128 bits from the operating system's generator, as 32
/// lowercase hex digits; an error if the operating system has none.
pub fn new_session() -> Result<String, rand_core::OsError> {
    use rand_core::TryRngCore;
    let mut bytes = [0u8; 16];
    rand_core::OsRng.try_fill_bytes(&mut bytes)?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}

/// The fleet's control messages, on [`control_key`], from the fleet (the monitor) to its agents,
/// and each agent's own announcements on [`agent_control_key`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Control {
    /// An agent is up and subscribed; it repeats this until the fleet starts.
    Hello {
        /// [`WIRE_VERSION`].
        v: u32,
        /// The agent.
        id: u32,
        /// How many other agents' hellos it has heard.
        heard: usize,
        /// Its state before the start (tick 0, at rest where it stands), so that every node
        /// knows every other before its first plan; it carries the session.
        state: Box<StateMessage>,
    },
    /// The fleet starts: tick `k` is at `epoch_unix_ns + k · dt / rate` wall time.
    Start {
        /// [`WIRE_VERSION`].
        v: u32,
        /// The run's session ([`StateMessage::session`]).
        session: String,
        /// Wall time of tick 0 (ns since the Unix epoch).
        epoch_unix_ns: u64,
        /// Ticks per scenario step of wall time: 1 is real time, 4 runs four times faster.
        rate: f64,
    },
    /// The run is over: agents publish [`Control::Done`] and exit.
    Stop {
        /// [`WIRE_VERSION`].
        v: u32,
        /// The run's session.
        session: String,
    },
    /// From the fleet: agent `id`'s process has ended (it exited, or was killed), so its body
    /// is left to its base's watchdog. It carries the newest state of it that the fleet took,
    /// so that every agent projects the body from the same state even if it lost that one.
    Gone {
        /// [`WIRE_VERSION`].
        v: u32,
        /// The run's session.
        session: String,
        /// The agent.
        id: u32,
        /// The newest state of it the fleet took, if any.
        last: Option<Box<StateMessage>>,
    },
    /// An agent's report as it exits.
    Done {
        /// [`WIRE_VERSION`].
        v: u32,
        /// The run's session.
        session: String,
        /// The agent.
        id: u32,
        /// Its figures.
        stats: crate::NodeStats,
    },
}

impl Control {
    /// The JSON bytes sent.
    pub fn encode(&self) -> Vec<u8> {
        serde_json::to_vec(self).unwrap_or_default()
    }

    /// The session it carries.
    pub fn session(&self) -> &str {
        match self {
            Control::Hello { state, .. } => &state.session,
            Control::Start { session, .. }
            | Control::Stop { session, .. }
            | Control::Gone { session, .. }
            | Control::Done { session, .. } => session,
        }
    }

    /// Decodes received bytes, refusing more than [`MAX_CONTROL_BYTES`] before parsing, another
    /// [`WIRE_VERSION`], a session of the wrong form, a hello whose state is invalid or of
    /// another agent, a start at a rate that is not a positive number, and a report whose figures
    /// are not finite.
    pub fn decode(bytes: &[u8]) -> Result<Self, WireError> {
        if bytes.len() > MAX_CONTROL_BYTES {
            return Err(WireError::TooLarge {
                bytes: bytes.len(),
                max: MAX_CONTROL_BYTES,
            });
        }
        check_version(bytes)?;
        let c: Self = serde_json::from_slice(bytes).map_err(|e| WireError::Json(e.to_string()))?;
        let v = match &c {
            Control::Hello { v, .. }
            | Control::Start { v, .. }
            | Control::Stop { v, .. }
            | Control::Gone { v, .. }
            | Control::Done { v, .. } => *v,
        };
        if v != WIRE_VERSION {
            return Err(WireError::Version(v));
        }
        let control = |why| WireError::Control { why };
        check_session(c.session()).map_err(|_| control("the session is not 1 to 64 hex digits"))?;
        match &c {
            Control::Hello { id, state, .. } => {
                state.validate()?;
                if state.id != *id {
                    return Err(control("a hello carries the state of another agent"));
                }
            }
            Control::Start { rate, .. } => {
                if !(rate.is_finite() && *rate > 0.0 && *rate <= MAX_MAGNITUDE) {
                    return Err(control("a start at a rate that is not a positive number"));
                }
            }
            Control::Stop { .. } | Control::Gone { last: None, .. } => {}
            Control::Gone {
                id,
                last: Some(state),
                ..
            } => {
                state.validate()?;
                if state.id != *id {
                    return Err(control("a gone carries the state of another agent"));
                }
            }
            Control::Done { stats, .. } => stats.validate().map_err(control)?,
        }
        Ok(c)
    }
}

/// Why a received message was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WireError {
    /// Larger than a receiver decodes.
    #[error("message of {bytes} bytes, more than the {max} a receiver decodes")]
    TooLarge {
        /// Its size.
        bytes: usize,
        /// The largest decoded.
        max: usize,
    },
    /// Not JSON of a message.
    #[error("undecodable message: {0}")]
    Json(String),
    /// Another version of the encoding.
    #[error("message of wire version {0}, this build speaks version {WIRE_VERSION}")]
    Version(u32),
    /// A field out of range.
    #[error("state of agent {id}: {field} is {why}")]
    Field {
        /// The sender.
        id: u32,
        /// The field.
        field: &'static str,
        /// What is wrong with it.
        why: &'static str,
    },
    /// A control message out of range.
    #[error("control message: {why}")]
    Control {
        /// What is wrong with it.
        why: &'static str,
    },
}

/// Checks a fleet name: non-empty, letters, digits, `-` and `_` only (it is part of key
/// expressions, where `/`, `*`, `$`, `?` and `#` mean something).
pub fn check_fleet_name(fleet: &str) -> Result<(), String> {
    if fleet.is_empty() {
        return Err("the fleet name is empty".into());
    }
    match fleet
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '-' || *c == '_'))
    {
        Some(c) => Err(format!(
            "fleet name {fleet:?} has {c:?}: use letters, digits, '-' and '_'"
        )),
        None => Ok(()),
    }
}

/// `vrvo/<fleet>/agent/<id>/state`: where agent `id` publishes its state.
pub fn state_key(fleet: &str, id: u32) -> String {
    format!("vrvo/{fleet}/agent/{id}/state")
}

/// `vrvo/<fleet>/agent/*/state`: every agent's state.
pub fn states_key(fleet: &str) -> String {
    format!("vrvo/{fleet}/agent/*/state")
}

/// `vrvo/<fleet>/control`: the fleet's start and stop.
pub fn control_key(fleet: &str) -> String {
    format!("vrvo/{fleet}/control")
}

/// `vrvo/<fleet>/agent/<id>/control`: agent `id`'s hellos and its final report.
pub fn agent_control_key(fleet: &str, id: u32) -> String {
    format!("vrvo/{fleet}/agent/{id}/control")
}

/// `vrvo/<fleet>/agent/*/control`: every agent's hellos and reports.
pub fn agent_controls_key(fleet: &str) -> String {
    format!("vrvo/{fleet}/agent/*/control")
}

/// The agent id in a key expression of fleet `fleet`: `k` for `vrvo/<fleet>/agent/<k>/<leaf>`
/// with `leaf` `state` or `control`, written as a plain decimal number (no sign, no leading
/// zero); `None` for any other key.
pub fn key_agent(fleet: &str, key: &str) -> Option<u32> {
    let rest = key.strip_prefix("vrvo/")?.strip_prefix(fleet)?;
    let rest = rest.strip_prefix("/agent/")?;
    let (id, leaf) = rest.split_once('/')?;
    if !(leaf == "state" || leaf == "control") {
        return None;
    }
    if id.is_empty()
        || !id.bytes().all(|b| b.is_ascii_digit())
        || (id.len() > 1 && id.starts_with('0'))
    {
        return None;
    }
    id.parse().ok()
}

mod motion;
#[cfg(test)]
mod tests;
