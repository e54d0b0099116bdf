//! What configures a node and what it reports: its settings, errors, drives and figures.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use vrvo_deadlock::{DeadlockError, YieldParams};
use vrvo_dynamics::{KinematicState, StepMotion};
use vrvo_planner::{Command, Cooperation, DVec2, DynamicsKind, Limits, PlanError, Selection};

use crate::faults::FaultError;
use crate::gate::{Plausibility, Roster, RosterEntry};
use crate::wire::MAX_WATCHDOG_S;
use crate::TransportError;

/// At most this many latency samples are kept per node (the first ones), so a long run's final
/// report stays one message of bounded size.
pub const MAX_LATENCY_SAMPLES: usize = 20_000;

/// What a node knows of its own agent and how it plans.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeConfig {
    /// The agent's id in the fleet.
    pub id: u32,
    /// Radius (m).
    pub radius: f64,
    /// Speed and acceleration bounds (m/s, m/s²).
    pub limits: Limits,
    /// Its dynamics.
    pub dynamics: DynamicsKind,
    /// Goal (m).
    pub goal: DVec2,
    /// Within this distance of the goal (m) it counts as arrived (reported, not used to plan).
    pub goal_tolerance: f64,
    /// RVO2's neighbour parameters (`vrvo_planner::Surroundings`).
    pub selection: Selection,
    /// The planning step (s): tick `k` is at fleet time `k · dt`.
    pub dt: f64,
    /// A neighbour whose newest state is older than this (s) is stale: no longer trusted to
    /// cooperate (see the crate docs).
    pub stale_after: f64,
    /// Its base's watchdog (s), declared in its state: after this long without a new command the
    /// base brakes at its limits to a stop. `None`: no watchdog.
    pub watchdog_s: Option<f64>,
    /// How much a received state may differ from what the node expects (the receive path's
    /// checks, [`Gate`](crate::Gate)).
    pub plausibility: Plausibility,
    /// How it yields (`vrvo_deadlock::yield_goal`), or `None` to resolve no deadlock: it plans
    /// towards its goal whatever its neighbours ask, and publishes no yielding state.
    pub yielding: Option<YieldParams>,
}

impl NodeConfig {
    pub(super) fn validate(&self) -> Result<(), NodeError> {
        let positive = [
            ("radius", self.radius),
            ("max_speed", self.limits.max_speed),
            ("max_accel", self.limits.max_accel),
            ("goal_tolerance", self.goal_tolerance),
            ("dt", self.dt),
            ("neighbor_dist", self.selection.neighbor_dist),
        ];
        for (what, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(NodeError::Config { what, value });
            }
        }
        if !(self.stale_after.is_finite() && self.stale_after >= 0.0) {
            return Err(NodeError::Config {
                what: "stale_after",
                value: self.stale_after,
            });
        }
        if !self.goal.is_finite() {
            return Err(NodeError::Config {
                what: "goal",
                value: f64::NAN,
            });
        }
        if let Some(w) = self.watchdog_s {
            if !(w.is_finite() && w > 0.0 && w <= MAX_WATCHDOG_S) {
                return Err(NodeError::Config {
                    what: "watchdog_s",
                    value: w,
                });
            }
        }
        if let Some(y) = &self.yielding {
            y.validate().map_err(|e| match e {
                DeadlockError::BadParameter { what, value } => NodeError::Config { what, value },
                _ => NodeError::Config {
                    what: "yielding",
                    value: f64::NAN,
                },
            })?;
        }
        self.plausibility
            .validate()
            .map_err(|why| NodeError::Roster { id: self.id, why })?;
        Ok(())
    }

    /// Checks that the roster has this agent as configured.
    pub(super) fn check_roster(
        &self,
        roster: &Roster,
        cooperation: Cooperation,
    ) -> Result<(), NodeError> {
        let why = |why: String| NodeError::Roster { id: self.id, why };
        let entry = roster
            .get(self.id)
            .ok_or_else(|| why(format!("the roster has {} agents", roster.len())))?;
        let own = RosterEntry {
            start: entry.start,
            radius: self.radius,
            limits: self.limits,
            dynamics: self.dynamics,
            cooperation,
            watchdog_s: self.watchdog_s,
        };
        if *entry != own {
            return Err(why(format!(
                "its entry {entry:?} differs from its configuration {own:?}"
            )));
        }
        if (roster.dt - self.dt).abs() > 1e-12 * self.dt {
            return Err(why(format!(
                "the roster's step is {} s, the node's {} s",
                roster.dt, self.dt
            )));
        }
        Ok(())
    }
}

/// What went wrong in a node.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// A setting is out of range.
    #[error("agent node: {what} is {value}, must be a positive finite number")]
    Config {
        /// The setting.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The start or a measured state is not finite.
    #[error("agent {id}: the measured state {what} is not finite")]
    Measured {
        /// The agent.
        id: u32,
        /// Which.
        what: &'static str,
    },
    /// The roster does not have this agent as configured.
    #[error("agent {id}: roster: {why}")]
    Roster {
        /// The agent.
        id: u32,
        /// What differs.
        why: String,
    },
    /// Invalid faults.
    #[error(transparent)]
    Faults(#[from] FaultError),
    /// The planner (or the neighbour rule) refused its inputs.
    #[error("agent {id}: planning: {source}")]
    Plan {
        /// The agent.
        id: u32,
        /// The planner's error.
        source: PlanError,
    },
    /// The transport failed.
    #[error(transparent)]
    Transport(#[from] TransportError),
    /// The drive (simulated body or robot) failed.
    #[error("agent {id}: drive: {message}")]
    Drive {
        /// The agent.
        id: u32,
        /// What the drive said.
        message: String,
    },
}

/// A state measured on the body after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// Position (m).
    pub position: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Heading (rad, counter-clockwise from +x): a differential drive's, which it moves along; a
    /// holonomic body's is the direction of its velocity (0 at rest), which its planner ignores.
    pub heading: f64,
    /// The motion over the step just commanded, when the drive knows it (a simulated body does);
    /// published for the monitor.
    pub motion: Option<StepMotion>,
}

/// What moves the agent: a simulated body, or a real robot's callback.
pub trait Drive {
    /// Applies `command` for one step of `dt` s from `from`, the state the node planned from, and
    /// returns the state measured at the end of the step (for a real robot: at the next tick).
    fn drive(
        &mut self,
        from: &KinematicState,
        command: &Command,
        dt: f64,
    ) -> Result<Measured, String>;
}

impl Measured {
    /// The measured state (m, m/s, rad).
    pub fn state(&self) -> KinematicState {
        KinematicState::with_heading(self.position, self.velocity, self.heading)
    }
}

/// A simulated body: the exact motion of its dynamics (`vrvo_dynamics::DynamicsKind::motion`,
/// which turns a differential drive from the heading of the state it is given).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulatedBody {
    /// Its dynamics.
    pub dynamics: DynamicsKind,
    /// Its limits.
    pub limits: Limits,
}

impl Drive for SimulatedBody {
    fn drive(
        &mut self,
        from: &KinematicState,
        command: &Command,
        dt: f64,
    ) -> Result<Measured, String> {
        let motion = self
            .dynamics
            .motion(from, command, &self.limits, dt)
            .map_err(|e| e.to_string())?;
        let end = motion.end_state();
        Ok(Measured {
            position: end.position,
            velocity: end.velocity,
            heading: end.heading,
            motion: Some(motion),
        })
    }
}

/// A robot's callback as a [`Drive`]: any `FnMut(&KinematicState, &Command, dt) -> Result<Measured, String>`.
impl<F> Drive for F
where
    F: FnMut(&KinematicState, &Command, f64) -> Result<Measured, String>,
{
    fn drive(
        &mut self,
        from: &KinematicState,
        command: &Command,
        dt: f64,
    ) -> Result<Measured, String> {
        self(from, command, dt)
    }
}

/// A node's figures over its run, reported when it exits.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NodeStats {
    /// Ticks planned.
    pub ticks: u64,
    /// States received (before fault injection).
    pub received: u64,
    /// Of those, dropped by the injected loss.
    pub dropped: u64,
    /// Messages refused by the receive path's checks ([`Gate`](crate::Gate)), all reasons.
    pub refused: u64,
    /// Of those, how many for each reason ([`crate::Refusal::name`]).
    #[serde(default)]
    pub refusals: BTreeMap<String, u64>,
    /// Neighbour-ticks in which a neighbour was fresh (planned with as cooperating).
    pub fresh: u64,
    /// Neighbour-ticks in which a neighbour was stale (planned around as a moving obstacle of
    /// grown radius).
    pub stale: u64,
    /// Planner errors (the node braked instead).
    pub plan_errors: u64,
    /// Ticks in which the planner used a fallback.
    pub fallbacks: u64,
    /// Of those, how many of each kind.
    #[serde(default)]
    pub fallbacks_by_kind: BTreeMap<vrvo_planner::FallbackKind, u64>,
    /// Ticks it braked because it had not yet heard from every agent of the fleet.
    pub waiting: u64,
    /// Total wall time in the planner (ns).
    pub plan_ns: u64,
    /// For each timed state first used by a plan (the neighbour rule chose it): the wall time
    /// from its publication to that plan (ms). At most [`MAX_LATENCY_SAMPLES`].
    pub latencies_ms: Vec<f64>,
    /// Ticks whose work started after the next tick was due (set by the loop that runs the node).
    pub late_ticks: u64,
    /// The longest a tick's work started after it was due (ms; set by the loop that runs the
    /// node).
    pub max_lag_ms: f64,
    /// Whether the agent was within its goal tolerance at its last tick.
    pub arrived: bool,
}

impl NodeStats {
    /// Checks a report received from the network: finite figures, at most
    /// [`MAX_LATENCY_SAMPLES`] latencies, at most 64 refusal reasons of at most 32 bytes.
    pub fn validate(&self) -> Result<(), &'static str> {
        if self.latencies_ms.len() > MAX_LATENCY_SAMPLES {
            return Err("a report with more latency samples than a node keeps");
        }
        let time = |x: f64| x.is_finite() && x >= 0.0;
        if !(self.latencies_ms.iter().all(|&x| time(x)) && time(self.max_lag_ms)) {
            return Err("a report with a latency that is not a finite number >= 0");
        }
        if self.refusals.len() > 64 || self.refusals.keys().any(|k| k.len() > 32) {
            return Err("a report with more refusal reasons than there are");
        }
        Ok(())
    }
}

/// How many of a neighbour's newest states a node keeps: a node running late plans from the state
/// of its own tick, not from a neighbour's later one.
pub const HISTORY: usize = 4;
