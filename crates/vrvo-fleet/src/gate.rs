//! The receive path's checks of a state against what the receiver knows: the fleet's roster, the
//! run's session, the key it came on, the receiver's clock and the sender's last states.
//!
//! A [`Gate`] stands in front of everything that uses a received state (a node's planning, the
//! monitor's checks). It decodes the bytes ([`StateMessage::decode`]: size, JSON, version, every
//! field's range) and then refuses, naming the reason ([`Refusal`]):
//! - a state of another session (recorded in another run);
//! - a state whose key names another agent than the state does (`vrvo/<fleet>/agent/<k>/state`
//!   carries agent `k`'s states only), or the receiver's own id;
//! - an id outside the roster, or a radius, limits, dynamics, cooperation or watchdog other than
//!   the roster's for that id;
//! - a time that is not `step · dt`, a step further ahead of the receiver's clock than
//!   [`Plausibility::future_s`], a motion longer than `dt`;
//! - a state that the sender could not have reached from its last accepted one within its limits
//!   ([`Plausibility::reach_tolerance_m`] of slack), or from its start in the roster for its
//!   first ([`Plausibility::start_tolerance_m`]), or, for a differential drive, moving across its
//!   heading (by more than the same slack, in m/s);
//! - a second, different state of a step already accepted (in position, velocity or heading); a state older than the sender's newest
//!   accepted by more than [`HISTORY`] steps (late or replayed: nothing would use it).
//!
//! It counts refusals by reason and keeps the first of each reason, for the caller to log. Its
//! memory is bounded by the roster: [`HISTORY`] states per agent.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};
use vrvo_dynamics::KinematicState;
use vrvo_planner::{Cooperation, DVec2, DynamicsKind, Limits};

mod refusal;

pub use refusal::{Refusal, RefusalLog, Refused};

use crate::node::HISTORY;
use crate::wire::{control_key, key_agent, within, Control, StateMessage, WIRE_TOLERANCE};

/// One agent of the fleet as every receiver knows it in advance (from the scenario).
#[derive(Debug, Clone, PartialEq)]
pub struct RosterEntry {
    /// Radius (m).
    pub radius: f64,
    /// Speed and acceleration bounds (m/s, m/s²).
    pub limits: Limits,
    /// Its dynamics.
    pub dynamics: DynamicsKind,
    /// How its planner takes part in avoidance.
    pub cooperation: Cooperation,
    /// Its base's watchdog (s), if declared.
    pub watchdog_s: Option<f64>,
    /// Where it starts, at step 0 (m, m/s, rad).
    pub start: KinematicState,
}

/// The fleet every receiver checks states against.
#[derive(Debug, Clone, PartialEq)]
pub struct Roster {
    /// The fleet's name (part of every key expression).
    pub fleet: String,
    /// The run's session ([`StateMessage::session`]).
    pub session: String,
    /// The planning step (s): tick `k` is at fleet time `k · dt`.
    pub dt: f64,
    /// The agents, by id.
    pub agents: Vec<RosterEntry>,
}

impl Roster {
    /// The number of agents.
    pub fn len(&self) -> usize {
        self.agents.len()
    }

    /// Whether it has no agent.
    pub fn is_empty(&self) -> bool {
        self.agents.is_empty()
    }

    /// Agent `id`'s entry.
    pub fn get(&self, id: u32) -> Option<&RosterEntry> {
        self.agents.get(id as usize)
    }
}

/// How much a state may differ from what the receiver expects and still be taken.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plausibility {
    /// Slack of the reachability check between two states of a sender (m): measured states of a
    /// real robot are noisy; a simulated body's are exact.
    pub reach_tolerance_m: f64,
    /// Slack of a sender's first state against its start in the roster (m): how far from its
    /// scenario start a robot may be placed.
    pub start_tolerance_m: f64,
    /// How far ahead of the receiver's clock a state's time may be (s): the clocks' disagreement
    /// and a receiver running behind.
    pub future_s: f64,
}

impl Default for Plausibility {
    /// 1 cm of reach slack, 10 cm at the start, 2 s ahead.
    fn default() -> Self {
        Self {
            reach_tolerance_m: 0.01,
            start_tolerance_m: 0.1,
            future_s: 2.0,
        }
    }
}

impl Plausibility {
    /// Checks that every tolerance is a finite non-negative number.
    pub fn validate(&self) -> Result<(), String> {
        for (what, x) in [
            ("reach_tolerance_m", self.reach_tolerance_m),
            ("start_tolerance_m", self.start_tolerance_m),
            ("future_s", self.future_s),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(format!("{what} is {x}, must be a finite number >= 0"));
            }
        }
        Ok(())
    }
}

/// What [`Gate::check`] took.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Admitted {
    /// A state of a step not seen before from its sender.
    New,
    /// The same state again (the same step, position and velocity), now with the motion that the
    /// one accepted lacked (a state sent before the start has none).
    Completes,
    /// The same state again, adding nothing.
    Again,
}

/// A sender's accepted state, for the reachability of the next.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Accepted {
    step: u64,
    position: DVec2,
    velocity: DVec2,
    heading: f64,
    has_motion: bool,
}

/// The receive path's checks (see the module docs) for one receiver: agent `me` of the roster,
/// or the monitor (`None`).
#[derive(Debug, Clone)]
pub struct Gate {
    roster: Roster,
    me: Option<u32>,
    tolerance: Plausibility,
    accepted: Vec<VecDeque<Accepted>>,
    log: RefusalLog,
}

impl Gate {
    /// A gate for receiver `me` (`None`: the monitor) of `roster`.
    pub fn new(roster: Roster, me: Option<u32>, tolerance: Plausibility) -> Self {
        let n = roster.len();
        Self {
            roster,
            me,
            tolerance,
            accepted: vec![VecDeque::new(); n],
            log: RefusalLog::default(),
        }
    }

    /// The roster.
    pub fn roster(&self) -> &Roster {
        &self.roster
    }

    /// The refusals so far.
    pub fn log(&self) -> &RefusalLog {
        &self.log
    }

    /// The refusals so far, to take the first of each reason from.
    pub fn log_mut(&mut self) -> &mut RefusalLog {
        &mut self.log
    }

    /// Counts a refusal found elsewhere on the receive path (a control message).
    pub fn refuse(&mut self, r: Refused) {
        self.log.count(r);
    }

    /// Decodes a state received on `key` while the receiver's clock is at `tick` and checks it
    /// ([`Gate::check`]); a refusal is counted and returned.
    pub fn admit(
        &mut self,
        key: &str,
        payload: &[u8],
        tick: u64,
    ) -> Result<(StateMessage, Admitted), Refusal> {
        let m = match StateMessage::decode(payload) {
            Ok(m) => m,
            Err(e) => {
                let reason = Refusal::of_wire(&e);
                self.log.count(Refused {
                    reason,
                    message: format!("on {key}: {e}"),
                });
                return Err(reason);
            }
        };
        let key_id = key_agent(&self.roster.fleet, key);
        match self.check(key_id, &m, tick) {
            Ok(a) => Ok((m, a)),
            Err(r) => {
                let reason = r.reason;
                self.log.count(Refused {
                    reason,
                    message: format!("on {key}: {}", r.message),
                });
                Err(reason)
            }
        }
    }

    /// Decodes a control message received on `key` and checks where it may come from: a start or
    /// a stop on the fleet's control key only, with this run's session; an agent's hello or
    /// report on that agent's control key only, from an agent of the roster, with this run's
    /// session (a hello's state is checked as a state when the node takes it). A refusal is
    /// counted and returned.
    pub fn admit_control(&mut self, key: &str, payload: &[u8]) -> Result<Control, Refusal> {
        let c = match Control::decode(payload) {
            Ok(c) => c,
            Err(e) => {
                let reason = Refusal::of_wire(&e);
                self.log.count(Refused {
                    reason,
                    message: format!("on {key}: {e}"),
                });
                return Err(reason);
            }
        };
        let fleet = &self.roster.fleet;
        let why = if c.session() != self.roster.session {
            Some((
                Refusal::Session,
                format!(
                    "a control message of session {}, not this run's",
                    c.session()
                ),
            ))
        } else {
            match &c {
                Control::Start { .. } | Control::Stop { .. } | Control::Gone { .. }
                    if key != control_key(fleet) =>
                {
                    Some((
                        Refusal::Control,
                        "a start, stop or gone that is not on the fleet's control key".to_owned(),
                    ))
                }
                Control::Gone { id, last, .. }
                    if self.roster.get(*id).is_none()
                        || last
                            .as_ref()
                            .is_some_and(|s| s.session != self.roster.session) =>
                {
                    Some((
                        Refusal::Control,
                        format!(
                            "agent {id} gone: not in the fleet, or its state of another session"
                        ),
                    ))
                }
                Control::Hello { id, .. } | Control::Done { id, .. }
                    if key_agent(fleet, key) != Some(*id) =>
                {
                    Some((
                        Refusal::Key,
                        format!("agent {id}'s hello or report on another key"),
                    ))
                }
                Control::Hello { id, .. } | Control::Done { id, .. }
                    if self.roster.get(*id).is_none() =>
                {
                    Some((
                        Refusal::UnknownId,
                        format!("agent {id}'s hello or report: not in the fleet"),
                    ))
                }
                _ => None,
            }
        };
        match why {
            Some((reason, message)) => {
                self.log.count(Refused {
                    reason,
                    message: format!("on {key}: {message}"),
                });
                Err(reason)
            }
            None => Ok(c),
        }
    }

    /// Checks a decoded, [validated](StateMessage::validate) state that came on the key of agent
    /// `key_id` (`None`: on no agent's key) while the receiver's clock is at `tick`, and
    /// remembers it as its sender's when it is taken. Not counted: the caller counts a refusal
    /// ([`Gate::refuse`]) or uses [`Gate::admit`].
    pub fn check(
        &mut self,
        key_id: Option<u32>,
        m: &StateMessage,
        tick: u64,
    ) -> Result<Admitted, Refused> {
        let entry = self.check_sender(key_id, m)?.clone();
        self.check_clock(m, tick)?;
        self.check_against_history(&entry, m)
    }

    /// The sender's roster entry, if the state is of this run, on its sender's key, not this
    /// receiver's own, and of an agent of the roster as the roster has it.
    fn check_sender(&self, key_id: Option<u32>, m: &StateMessage) -> Result<&RosterEntry, Refused> {
        let id = m.id;
        let refuse = |reason, message: String| Refused { reason, message };
        if m.session != self.roster.session {
            return Err(refuse(
                Refusal::Session,
                format!(
                    "state of agent {id} of session {}, not this run's",
                    m.session
                ),
            ));
        }
        if key_id != Some(id) {
            let on = key_id.map_or("no agent's key".to_owned(), |k| format!("agent {k}'s key"));
            return Err(refuse(
                Refusal::Key,
                format!("state of agent {id} published on {on}"),
            ));
        }
        if self.me == Some(id) {
            return Err(refuse(
                Refusal::OwnId,
                format!("state of agent {id}, this receiver's own id, from another process"),
            ));
        }
        let Some(entry) = self.roster.get(id) else {
            return Err(refuse(
                Refusal::UnknownId,
                format!(
                    "state of agent {id}, not in the fleet (ids 0 to {})",
                    self.roster.len().saturating_sub(1)
                ),
            ));
        };
        roster_mismatch(entry, m).map_or(Ok(()), |what| {
            Err(refuse(
                Refusal::Roster,
                format!("state of agent {id}: {what}"),
            ))
        })?;
        Ok(entry)
    }

    /// Whether the state's time is its step's, not too far ahead of `tick`, its motion within
    /// the step.
    fn check_clock(&self, m: &StateMessage, tick: u64) -> Result<(), Refused> {
        let id = m.id;
        let refuse = |reason, message: String| Refused { reason, message };
        let dt = self.roster.dt;
        let expected = m.step as f64 * dt;
        if (m.time - expected).abs() > 1e-9 * expected.max(1.0) {
            return Err(refuse(
                Refusal::Clock,
                format!(
                    "state of agent {id}: time {} s is not step {} times dt {dt} s",
                    m.time, m.step
                ),
            ));
        }
        let ahead = (self.tolerance.future_s / dt).ceil() as u64;
        if m.step > tick.saturating_add(ahead) {
            return Err(refuse(
                Refusal::Clock,
                format!(
                    "state of agent {id} of step {}, more than {} s ahead of this receiver's step {tick}",
                    m.step, self.tolerance.future_s
                ),
            ));
        }
        if let Some(mo) = &m.motion {
            if !within(mo.duration(), dt) {
                return Err(refuse(
                    Refusal::Clock,
                    format!(
                        "state of agent {id}: its motion lasts {} s, longer than the step of {dt} s",
                        mo.duration()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Whether the state fits its sender's accepted states (not superseded, not a conflicting
    /// second state of a step, reachable from the nearest); remembers it when it is new.
    fn check_against_history(
        &mut self,
        entry: &RosterEntry,
        m: &StateMessage,
    ) -> Result<Admitted, Refused> {
        let (id, dt) = (m.id, self.roster.dt);
        let refuse = |reason, message: String| Refused { reason, message };
        let history = &self.accepted[id as usize];
        if let Some(newest) = history.back() {
            if m.step.saturating_add(HISTORY as u64) < newest.step {
                return Err(refuse(
                    Refusal::Superseded,
                    format!(
                        "state of agent {id} of step {}, older than its newest accepted (step {}) by more than {HISTORY} steps",
                        m.step, newest.step
                    ),
                ));
            }
        }
        let this = Accepted {
            step: m.step,
            position: m.position,
            velocity: m.velocity,
            heading: m.heading,
            has_motion: m.motion.is_some(),
        };
        let at = history.partition_point(|a| a.step < m.step);
        if let Some(same) = history.get(at).filter(|a| a.step == m.step) {
            let scale = same.position.length().max(1.0);
            let turned = vrvo_dynamics::wrap_angle(same.heading - m.heading).abs();
            let equal = same.position.distance(m.position) <= WIRE_TOLERANCE * scale
                && same.velocity.distance(m.velocity) <= WIRE_TOLERANCE * scale
                && turned <= WIRE_TOLERANCE * same.heading.abs().max(1.0);
            if !equal {
                return Err(refuse(
                    Refusal::Conflict,
                    format!(
                        "state of agent {id} of step {} at ({}, {}) m, where it was already heard at ({}, {}) m",
                        m.step, m.position.x, m.position.y, same.position.x, same.position.y
                    ),
                ));
            }
            if !same.has_motion && this.has_motion {
                self.accepted[id as usize][at].has_motion = true;
                return Ok(Admitted::Completes);
            }
            return Ok(Admitted::Again);
        }
        // The nearest accepted state in steps (the one before, else the one after), else the
        // start in the roster.
        let (reference, slack) = match (
            at.checked_sub(1).and_then(|k| history.get(k)),
            history.get(at),
        ) {
            (Some(a), _) | (None, Some(a)) => (*a, self.tolerance.reach_tolerance_m),
            (None, None) => (
                Accepted {
                    step: 0,
                    position: entry.start.position,
                    velocity: entry.start.velocity,
                    heading: entry.start.heading,
                    has_motion: false,
                },
                self.tolerance.start_tolerance_m,
            ),
        };
        let span = m.step.abs_diff(reference.step) as f64 * dt;
        if let Some(why) = unreachable(entry, &reference, &this, span, slack) {
            return Err(refuse(
                Refusal::Unreachable,
                format!(
                    "state of agent {id} of step {}: {why} (from its state of step {})",
                    m.step, reference.step
                ),
            ));
        }
        let history = &mut self.accepted[id as usize];
        history.insert(at, this);
        if history.len() > HISTORY {
            history.pop_front();
        }
        Ok(Admitted::New)
    }
}

/// What differs from the roster's entry, if anything.
fn roster_mismatch(entry: &RosterEntry, m: &StateMessage) -> Option<String> {
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
    if !same(m.radius, entry.radius) {
        return Some(format!(
            "radius {} m, the fleet's is {} m",
            m.radius, entry.radius
        ));
    }
    if !same(m.max_speed, entry.limits.max_speed) || !same(m.max_accel, entry.limits.max_accel) {
        return Some(format!(
            "limits {} m/s and {} m/s², the fleet's are {} m/s and {} m/s²",
            m.max_speed, m.max_accel, entry.limits.max_speed, entry.limits.max_accel
        ));
    }
    if m.dynamics != entry.dynamics {
        return Some(format!(
            "dynamics {}, the fleet's is {}",
            m.dynamics, entry.dynamics
        ));
    }
    if m.cooperation != entry.cooperation {
        return Some(format!(
            "cooperation {:?}, the fleet's is {:?}",
            m.cooperation, entry.cooperation
        ));
    }
    let watchdog_same = match (m.watchdog_s, entry.watchdog_s) {
        (None, None) => true,
        (Some(a), Some(b)) => same(a, b),
        _ => false,
    };
    if !watchdog_same {
        let w = |x: Option<f64>| x.map_or("none".to_owned(), |s| format!("{s} s"));
        return Some(format!(
            "watchdog {}, the fleet's is {}",
            w(m.watchdog_s),
            w(entry.watchdog_s)
        ));
    }
    None
}

/// Why `to` cannot follow (or precede) `from` by `span` seconds within `entry`'s limits, with
/// `slack` m of tolerance on positions (and `slack` m/s on a double integrator's velocity):
/// a single integrator moves at most `v_max · span`; a double integrator's velocity changes by at
/// most `a_max · span` and its position is within `a_max · span² / 2` of constant velocity (in
/// both directions of time), and within `v_max · span` too; a differential drive moves at most
/// `v_max · span` (the length of its arcs), along its heading (`slack` m/s of its velocity across
/// it).
fn unreachable(
    entry: &RosterEntry,
    from: &Accepted,
    to: &Accepted,
    span: f64,
    slack: f64,
) -> Option<String> {
    let Limits {
        max_speed,
        max_accel,
    } = entry.limits;
    let moved = from.position.distance(to.position);
    let bound = max_speed * span + slack;
    if moved > bound {
        return Some(format!(
            "{moved} m from its last position in {span} s, more than {bound} m"
        ));
    }
    if entry.dynamics == DynamicsKind::DifferentialDrive {
        let across = to.velocity.dot(DVec2::from_angle(to.heading).perp()).abs();
        if across > slack {
            return Some(format!(
                "its velocity has {across} m/s across its heading, more than {slack} m/s"
            ));
        }
    }
    if entry.dynamics == DynamicsKind::Double {
        let dv = from.velocity.distance(to.velocity);
        let dv_bound = max_accel * span + slack;
        if dv > dv_bound {
            return Some(format!(
                "its velocity changed by {dv} m/s in {span} s, more than {dv_bound} m/s"
            ));
        }
        let sign = if to.step >= from.step { 1.0 } else { -1.0 };
        let drift = (to.position - (from.position + from.velocity * (sign * span))).length();
        let drift_bound = 0.5 * max_accel * span * span + slack;
        if drift > drift_bound {
            return Some(format!(
                "{drift} m from its constant-velocity path in {span} s, more than {drift_bound} m"
            ));
        }
    }
    None
}
