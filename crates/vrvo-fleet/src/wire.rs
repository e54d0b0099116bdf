//! What goes over the network: an agent's state, the fleet's control messages, and their key
//! expressions. JSON, with a version number in every message.

use serde::{Deserialize, Serialize};
use vrvo_dynamics::StepMotion;
use vrvo_planner::{Cooperation, DVec2, DynamicsKind, Limits};
use vrvo_sim::Mode;

/// The version of the encoding, carried in every message as `"v"`. A receiver refuses any other.
pub const WIRE_VERSION: u32 = 1;

/// How a body takes part in avoidance, as written on the wire (`vrvo_planner::Cooperation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WireCooperation {
    /// [`Cooperation::None`].
    None,
    /// [`Cooperation::Cell`].
    Cell,
    /// [`Cooperation::Reciprocal`].
    Reciprocal,
}

impl From<Cooperation> for WireCooperation {
    fn from(c: Cooperation) -> Self {
        match c {
            Cooperation::None => Self::None,
            Cooperation::Cell => Self::Cell,
            Cooperation::Reciprocal => Self::Reciprocal,
        }
    }
}

impl From<WireCooperation> for Cooperation {
    fn from(c: WireCooperation) -> Self {
        match c {
            WireCooperation::None => Self::None,
            WireCooperation::Cell => Self::Cell,
            WireCooperation::Reciprocal => Self::Reciprocal,
        }
    }
}

/// One agent's state at one planning tick, published on [`state_key`] every tick.
///
/// Times are on the fleet clock: seconds since the fleet's start, `step · dt` at tick `step`.
/// Lengths in m, velocities in m/s, accelerations in m/s².
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateMessage {
    /// [`WIRE_VERSION`].
    pub v: u32,
    /// The agent's id (its index in the scenario).
    pub id: u32,
    /// The tick this state belongs to; increases by one every tick, so a receiver keeps the
    /// newest and drops older ones that arrive late.
    pub step: u64,
    /// Fleet time of the state (s).
    pub time: f64,
    /// When it was published, in nanoseconds since the Unix epoch (the latency measurement); 0
    /// for a state sent before the fleet's start, which is not timed.
    pub sent_unix_ns: u64,
    /// Position of the centre (m).
    pub position: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Radius (m).
    pub radius: f64,
    /// Speed bound (m/s).
    pub max_speed: f64,
    /// Acceleration bound (m/s²).
    pub max_accel: f64,
    /// Its dynamics.
    pub dynamics: DynamicsKind,
    /// How its planner takes part in avoidance.
    pub cooperation: WireCooperation,
    /// Its deadlock mode (the node runs no deadlock resolution: always `Default`, see the crate
    /// docs).
    pub mode: Mode,
    /// Its goal (m), for the monitor's arrival and outputs.
    pub goal: DVec2,
    /// The motion it takes over the step that starts at this state, when it knows it (a
    /// simulated body does); the monitor checks it exactly. `None`: the monitor takes constant
    /// velocity from this state to the next.
    pub motion: Option<StepMotion>,
    /// What yielding needs of it (`vrvo_deadlock::yield_goal`), when it yields; absent (`None`)
    /// for an agent without deadlock resolution, which neighbours never yield to.
    #[serde(default)]
    pub yielding: Option<WireYield>,
}

/// An agent's part in yielding, as its neighbours need it (`vrvo_deadlock::YieldAgent`).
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

impl StateMessage {
    /// Its limits (unchecked: [`StateMessage::validate`] checks them).
    pub fn limits(&self) -> Limits {
        Limits {
            max_speed: self.max_speed,
            max_accel: self.max_accel,
        }
    }

    /// Checks what a receiver relies on: the version, finite numbers, positive radius and limits.
    pub fn validate(&self) -> Result<(), WireError> {
        if self.v != WIRE_VERSION {
            return Err(WireError::Version(self.v));
        }
        let target = self.yielding.map_or(DVec2::ZERO, |y| y.target);
        let vectors = [
            ("position", self.position),
            ("velocity", self.velocity),
            ("goal", self.goal),
            ("yielding.target", target),
        ];
        for (field, v) in vectors {
            if !v.is_finite() {
                return Err(WireError::Field {
                    id: self.id,
                    field,
                    why: "not finite",
                });
            }
        }
        let scalars = [
            ("radius", self.radius),
            ("max_speed", self.max_speed),
            ("max_accel", self.max_accel),
        ];
        for (field, x) in scalars {
            if !(x.is_finite() && x > 0.0) {
                return Err(WireError::Field {
                    id: self.id,
                    field,
                    why: "not a positive finite number",
                });
            }
        }
        if !(self.time.is_finite() && self.time >= 0.0) {
            return Err(WireError::Field {
                id: self.id,
                field: "time",
                why: "not a finite time since the fleet's start",
            });
        }
        Ok(())
    }

    /// The JSON bytes sent.
    pub fn encode(&self) -> Vec<u8> {
        // A struct of numbers, enums and vectors always encodes; non-finite numbers become null
        // and are refused by the receiver's `validate`.
        serde_json::to_vec(self).unwrap_or_default()
    }

    /// Decodes and [validates](StateMessage::validate) received bytes.
    pub fn decode(bytes: &[u8]) -> Result<Self, WireError> {
        let m: Self = serde_json::from_slice(bytes).map_err(|e| WireError::Json(e.to_string()))?;
        m.validate()?;
        Ok(m)
    }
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
        /// knows every other before its first plan.
        state: Box<StateMessage>,
    },
    /// The fleet starts: tick `k` is at `epoch_unix_ns + k · dt / rate` wall time.
    Start {
        /// [`WIRE_VERSION`].
        v: u32,
        /// Wall time of tick 0 (ns since the Unix epoch).
        epoch_unix_ns: u64,
        /// Ticks per scenario step of wall time: 1 is real time, 4 runs four times faster.
        rate: f64,
    },
    /// The run is over: agents publish [`Control::Done`] and exit.
    Stop {
        /// [`WIRE_VERSION`].
        v: u32,
    },
    /// An agent's report as it exits.
    Done {
        /// [`WIRE_VERSION`].
        v: u32,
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

    /// Decodes received bytes, refusing another [`WIRE_VERSION`].
    pub fn decode(bytes: &[u8]) -> Result<Self, WireError> {
        let c: Self = serde_json::from_slice(bytes).map_err(|e| WireError::Json(e.to_string()))?;
        let v = match &c {
            Control::Hello { v, .. }
            | Control::Start { v, .. }
            | Control::Stop { v }
            | Control::Done { v, .. } => *v,
        };
        if v != WIRE_VERSION {
            return Err(WireError::Version(v));
        }
        Ok(c)
    }
}

/// Why a received message was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WireError {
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

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn message(id: u32, step: u64) -> StateMessage {
        StateMessage {
            v: WIRE_VERSION,
            id,
            step,
            time: step as f64 * 0.1,
            sent_unix_ns: 0,
            position: DVec2::new(1.0, 2.0),
            velocity: DVec2::new(0.5, 0.0),
            radius: 0.25,
            max_speed: 2.0,
            max_accel: 1.0,
            dynamics: DynamicsKind::Single,
            cooperation: WireCooperation::Cell,
            mode: Mode::Default,
            goal: DVec2::new(3.0, 2.0),
            motion: None,
            yielding: None,
        }
    }

    #[test]
    fn a_state_without_yielding_decodes_and_a_non_finite_target_is_refused() {
        let m = message(3, 7);
        let mut json: serde_json::Value = serde_json::from_slice(&m.encode()).unwrap();
        json.as_object_mut().unwrap().remove("yielding");
        let bytes = serde_json::to_vec(&json).unwrap();
        assert_eq!(StateMessage::decode(&bytes), Ok(m.clone()));
        let forged = StateMessage {
            yielding: Some(WireYield {
                target: DVec2::new(f64::INFINITY, 0.0),
                requesting: true,
                requests: 1,
            }),
            ..m
        };
        assert!(matches!(
            forged.validate(),
            Err(WireError::Field {
                field: "yielding.target",
                ..
            })
        ));
        assert!(StateMessage::decode(&forged.encode()).is_err());
    }

    #[test]
    fn state_round_trips_through_json() {
        let m = message(3, 7);
        assert_eq!(StateMessage::decode(&m.encode()), Ok(m));
    }

    #[test]
    fn another_wire_version_is_refused() {
        let mut m = message(3, 7);
        m.v = 2;
        assert_eq!(
            StateMessage::decode(&m.encode()),
            Err(WireError::Version(2))
        );
    }

    #[test]
    fn a_non_positive_radius_is_refused_naming_the_field() {
        let mut m = message(3, 7);
        m.radius = 0.0;
        let e = StateMessage::decode(&m.encode()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "state of agent 3: radius is not a positive finite number"
        );
    }

    #[test]
    fn a_non_finite_position_is_refused() {
        let mut m = message(3, 7);
        m.position.x = f64::NAN;
        // NaN is written as null, which is not a number: refused while decoding.
        assert!(StateMessage::decode(&m.encode()).is_err());
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        assert!(matches!(
            StateMessage::decode(b"\xff{not json"),
            Err(WireError::Json(_))
        ));
        assert!(Control::decode(b"{\"kind\":\"stop\",\"v\":9}").is_err());
    }

    #[test]
    fn fleet_names_with_key_expression_characters_are_refused() {
        assert!(check_fleet_name("lab-2_a").is_ok());
        for bad in ["", "a/b", "a*", "x y", "$z"] {
            assert!(check_fleet_name(bad).is_err(), "{bad:?}");
        }
    }
}
