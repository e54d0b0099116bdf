//! The agent node: one robot's planning from the states it has heard, with the world's neighbour
//! rule and planner call.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use vrvo_deadlock::{yield_goal, DeadlockError, Progress, YieldAgent, YieldParams};
use vrvo_dynamics::{KinematicState, StepMotion};
use vrvo_planner::{
    AgentState, Body, Command, Cooperation, DVec2, DynamicsKind, Limits, PlanError, PlanReport,
    Planner, Selection, StaticObstacles, Surroundings,
};
use vrvo_sim::Mode;

use crate::faults::{FaultError, FaultInjector, Faults};
use crate::wire::{StateMessage, WireCooperation, WireYield, WIRE_VERSION};
use crate::{Transport, TransportError};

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
    /// The fleet's agents are ids `0..fleet_size`: the node brakes until it has heard from every
    /// other one at least once, since it cannot plan around a robot it knows nothing of (0 or 1:
    /// it does not wait).
    pub fleet_size: usize,
    /// How it yields (`vrvo_deadlock::yield_goal`), or `None` to resolve no deadlock: it plans
    /// towards its goal whatever its neighbours ask, and publishes no yielding state.
    pub yielding: Option<YieldParams>,
}

impl NodeConfig {
    fn validate(&self) -> Result<(), NodeError> {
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
        if let Some(y) = &self.yielding {
            y.validate().map_err(|e| match e {
                DeadlockError::BadParameter { what, value } => NodeError::Config { what, value },
                _ => NodeError::Config {
                    what: "yielding",
                    value: f64::NAN,
                },
            })?;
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

/// A simulated body: the exact motion of its dynamics (`vrvo_dynamics::DynamicsKind::motion`).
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
    /// States refused (undecodable, another version, out of range).
    pub refused: u64,
    /// Neighbour-ticks in which a neighbour was fresh (planned with as cooperating).
    pub fresh: u64,
    /// Neighbour-ticks in which a neighbour was stale (planned around as a moving obstacle of
    /// grown radius).
    pub stale: u64,
    /// Planner errors (the node braked instead).
    pub plan_errors: u64,
    /// Ticks in which the planner used a fallback.
    pub fallbacks: u64,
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

/// How many of a neighbour's newest states a node keeps: a node running late plans from the state
/// of its own tick, not from a neighbour's later one.
pub const HISTORY: usize = 4;

/// A state heard from one neighbour.
#[derive(Debug, Clone)]
struct Heard {
    state: StateMessage,
    /// Whether a plan has used this state yet (its latency is then recorded).
    used: bool,
}

/// One agent's node: its own measured state, the newest state heard from each other agent, its
/// planner and its receive path (with [`Faults`]).
///
/// Each tick `k` (fleet time `t = k · dt`), [`Node::step`]:
/// 1. takes every message the transport has, through the fault injector;
/// 2. keeps the newest state of each neighbour (an older one arriving late is dropped);
/// 3. builds a [`Body`] of each from the last instant its state is known exactly (the end of the
///    motion it published with its state, else the state itself), `age` s before `t`: a fresh one
///    (`age` at most `stale_after`) extrapolated to `t`, with its own cooperation and its radius
///    grown by how far it may be from that extrapolation (zero when its motion reaches `t`: one
///    tick late is exact); a stale one as a non-reactive body ([`Cooperation::None`]) at its last
///    known position, its radius grown by its reach over its age and the step ahead
///    ([`DynamicsKind::reach`]), so that it may be anywhere its limits allow since then;
/// 4. chooses the planner's inputs with [`Surroundings::select`] and calls
///    [`Planner::plan_into`], as the world does;
/// 5. drives the body and publishes the state it planned from, with the motion it takes.
pub struct Node {
    config: NodeConfig,
    planner: Box<dyn Planner>,
    cooperation: Cooperation,
    obstacles: StaticObstacles,
    position: DVec2,
    velocity: DVec2,
    /// Each neighbour's newest states, oldest first, at most [`HISTORY`].
    heard: BTreeMap<u32, Vec<Heard>>,
    faults: FaultInjector<StateMessage>,
    surroundings: Surroundings,
    report: PlanReport,
    bodies: Vec<Body>,
    ids: Vec<u32>,
    inbox: Vec<StateMessage>,
    stats: NodeStats,
    /// Its progress towards its goal, for yielding.
    progress: Progress,
    /// What it planned towards at its last tick (m): its goal, or its goal moved aside.
    target: DVec2,
    /// Whether it asked for way at its last tick.
    requesting: bool,
}

impl std::fmt::Debug for Node {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Node")
            .field("config", &self.config)
            .field("position", &self.position)
            .field("velocity", &self.velocity)
            .field("heard", &self.heard.len())
            .finish_non_exhaustive()
    }
}

impl Node {
    /// A node for the agent of `config`, at `start`, planning with `planner` around `obstacles`,
    /// its receive path injecting `faults`.
    pub fn new(
        config: NodeConfig,
        planner: Box<dyn Planner>,
        obstacles: StaticObstacles,
        start: KinematicState,
        faults: Faults,
    ) -> Result<Self, NodeError> {
        config.validate()?;
        let cooperation = planner.cooperation();
        let mut node = Self {
            faults: FaultInjector::new(faults)?,
            planner,
            cooperation,
            obstacles,
            position: DVec2::ZERO,
            velocity: DVec2::ZERO,
            heard: BTreeMap::new(),
            surroundings: Surroundings::new(),
            report: PlanReport::default(),
            bodies: Vec::new(),
            ids: Vec::new(),
            inbox: Vec::new(),
            stats: NodeStats::default(),
            progress: Progress::default(),
            target: config.goal,
            requesting: false,
            config,
        };
        node.set_measured(start.position, start.velocity)?;
        Ok(node)
    }

    /// The configuration.
    pub fn config(&self) -> &NodeConfig {
        &self.config
    }

    /// Its own state now (m, m/s).
    pub fn state(&self) -> KinematicState {
        KinematicState::new(self.position, self.velocity)
    }

    /// What its planner reported in the last tick.
    pub fn report(&self) -> &PlanReport {
        &self.report
    }

    /// Its figures so far.
    pub fn stats(&self) -> &NodeStats {
        &self.stats
    }

    /// Its figures, for the loop that runs it to add what it measures (late ticks).
    pub fn stats_mut(&mut self) -> &mut NodeStats {
        &mut self.stats
    }

    /// Whether it is within its goal tolerance.
    pub fn arrived(&self) -> bool {
        self.position.distance(self.config.goal) <= self.config.goal_tolerance
    }

    /// The bodies its last plan was given, with their ids: fresh neighbours extrapolated, stale
    /// ones grown (see the type docs).
    pub fn bodies(&self) -> impl Iterator<Item = (u32, &Body)> {
        self.ids.iter().copied().zip(&self.bodies)
    }

    /// The newest state it has of agent `id`, if any.
    pub fn heard(&self, id: u32) -> Option<&StateMessage> {
        self.heard.get(&id).and_then(|h| h.last()).map(|h| &h.state)
    }

    /// Sets its own state from the body's measurement (m, m/s).
    pub fn set_measured(&mut self, position: DVec2, velocity: DVec2) -> Result<(), NodeError> {
        let id = self.config.id;
        if !position.is_finite() {
            return Err(NodeError::Measured {
                id,
                what: "position",
            });
        }
        if !velocity.is_finite() {
            return Err(NodeError::Measured {
                id,
                what: "velocity",
            });
        }
        self.position = position;
        self.velocity = velocity;
        Ok(())
    }

    /// A message arrived during tick `tick`: into the receive path (faults), then, when it is
    /// delivered, into what the node has heard. Its own messages and invalid ones are ignored
    /// (invalid ones counted as refused).
    pub fn receive(&mut self, tick: u64, message: StateMessage) {
        if message.id == self.config.id {
            return;
        }
        if message.validate().is_err() {
            self.stats.refused += 1;
            return;
        }
        self.stats.received += 1;
        self.faults.offer(tick, message);
        self.stats.dropped = self.faults.dropped();
    }

    /// Counts a message that could not be decoded.
    pub fn refuse(&mut self) {
        self.stats.refused += 1;
    }

    fn deliver(&mut self, tick: u64) {
        let heard = &mut self.heard;
        self.faults.deliver(tick, |m| {
            let states = heard.entry(m.id).or_default();
            match states.binary_search_by_key(&m.step, |h| h.state.step) {
                // The same tick again, now with its motion (the start-up state had none).
                Ok(at) if states[at].state.motion.is_none() && m.motion.is_some() => {
                    states[at].state = m;
                }
                Ok(_) => {}
                Err(at) => {
                    states.insert(
                        at,
                        Heard {
                            state: m,
                            used: false,
                        },
                    );
                    if states.len() > HISTORY {
                        states.remove(0);
                    }
                }
            }
        });
    }

    /// Plans tick `tick` from what has been delivered by then; `now_unix_ns` is the wall time of
    /// the plan (for the latency figures). Returns the command to apply over the step.
    pub fn plan(&mut self, tick: u64, now_unix_ns: u64) -> Result<Command, NodeError> {
        self.deliver(tick);
        let dt = self.config.dt;
        let time = tick as f64 * dt;
        self.bodies.clear();
        self.ids.clear();
        let own_travel = self
            .config
            .dynamics
            .reach(self.velocity.length(), &self.config.limits, dt)
            .1;
        for (&id, states) in &self.heard {
            let Some(h) = pick(states, tick) else {
                continue;
            };
            let known = Known::of(&h.state, time);
            let body = if known.age.abs() <= self.config.stale_after {
                self.stats.fresh += 1;
                known.neighbour(&h.state, self.position, own_travel, dt)
            } else {
                self.stats.stale += 1;
                known.stale(&h.state, dt)
            };
            self.bodies.push(body);
            self.ids.push(id);
        }
        let mut agent = AgentState {
            position: self.position,
            velocity: self.velocity,
            radius: self.config.radius,
            max_speed: self.config.limits.max_speed,
            max_accel: self.config.limits.max_accel,
            goal: self.config.goal,
        };
        let me = Body::of_agent(&agent, self.config.dynamics, self.cooperation, dt);
        let id = self.config.id;
        self.stats.ticks += 1;
        self.stats.arrived = self.arrived();
        if self.cooperation.is_reactive() {
            self.surroundings
                .select(&me, &self.config.selection, &self.bodies, &[])
                .map_err(|source| NodeError::Plan { id, source })?;
            for &k in self.surroundings.chosen() {
                let states = self.heard.get_mut(&self.ids[k]);
                if let Some(h) = states.and_then(|st| pick_mut(st, tick)) {
                    if !h.used {
                        h.used = true;
                        let timed = h.state.sent_unix_ns > 0;
                        if timed && self.stats.latencies_ms.len() < MAX_LATENCY_SAMPLES {
                            let ns = now_unix_ns.saturating_sub(h.state.sent_unix_ns);
                            self.stats.latencies_ms.push(ns as f64 * 1e-6);
                        }
                    }
                }
            }
        }
        let unheard =
            (0..self.config.fleet_size as u32).any(|j| j != id && !self.heard.contains_key(&j));
        if unheard && self.cooperation.is_reactive() {
            self.stats.waiting += 1;
            self.report.reset();
            return Ok(Command::Brake);
        }
        let (neighbours, moving) = if self.cooperation.is_reactive() {
            agent.goal = self.yield_target(tick);
            (self.surroundings.neighbours(), self.surroundings.moving())
        } else {
            (&[][..], &[][..])
        };
        let start = std::time::Instant::now();
        let result = self.planner.plan_into(
            &agent,
            neighbours,
            &self.obstacles,
            moving,
            dt,
            &mut self.report,
        );
        self.stats.plan_ns += start.elapsed().as_nanos() as u64;
        match result {
            Ok(command) => {
                self.stats.fallbacks += u64::from(self.report.fallback.is_some());
                Ok(command)
            }
            Err(source) => {
                self.stats.plan_errors += 1;
                self.report.reset();
                Err(NodeError::Plan { id, source })
            }
        }
    }

    /// The goal to plan tick `tick` towards, as the world's yielding chooses it
    /// (`vrvo_deadlock::yield_goal`): its own goal moved out of the corridors of the requesting
    /// neighbours among the planner's inputs, from the yielding state each published. It asks for
    /// way itself when its progress says so, and, with `requesters_yield`, not while it yields
    /// (it did at its last tick). Without yielding, its goal.
    fn yield_target(&mut self, tick: u64) -> DVec2 {
        let goal = self.config.goal;
        let Some(params) = self.config.yielding else {
            return goal;
        };
        self.requesting = self.progress.asks_for_way(&params, self.target != goal);
        let me = YieldAgent {
            position: self.position,
            radius: self.config.radius,
            goal,
            requesting: self.requesting,
            requests: self.progress.requests(),
            id: u64::from(self.config.id),
        };
        let (bodies, ids, heard) = (&self.bodies, &self.ids, &self.heard);
        let others = self.surroundings.chosen().iter().filter_map(|&k| {
            let m = &pick(heard.get(&ids[k])?, tick)?.state;
            let y = m.yielding?;
            Some(YieldAgent {
                position: bodies[k].position,
                radius: m.radius,
                goal: y.target,
                requesting: y.requesting,
                requests: y.requests,
                id: u64::from(m.id),
            })
        });
        self.target = yield_goal(&me, others, &params);
        self.target
    }

    /// The state message of tick `tick`: its state now, published at `now_unix_ns`, with the
    /// motion it takes over the step when known.
    pub fn message(&self, tick: u64, now_unix_ns: u64, motion: Option<StepMotion>) -> StateMessage {
        let c = &self.config;
        StateMessage {
            v: WIRE_VERSION,
            id: c.id,
            step: tick,
            time: tick as f64 * c.dt,
            sent_unix_ns: now_unix_ns,
            position: self.position,
            velocity: self.velocity,
            radius: c.radius,
            max_speed: c.limits.max_speed,
            max_accel: c.limits.max_accel,
            dynamics: c.dynamics,
            cooperation: WireCooperation::from(self.cooperation),
            mode: Mode::Default,
            goal: c.goal,
            motion,
            yielding: c.yielding.map(|_| WireYield {
                target: self.target,
                requesting: self.requesting,
                requests: self.progress.requests(),
            }),
        }
    }

    /// One tick: receive everything `transport` has, plan (braking if the planner refuses its
    /// inputs: the error is counted and returned after the tick is done), drive the body,
    /// publish the state planned from with its motion, and take the measured state.
    pub fn step(
        &mut self,
        tick: u64,
        now_unix_ns: u64,
        transport: &mut dyn Transport,
        drive: &mut dyn Drive,
    ) -> Result<Tick, NodeError> {
        let mut inbox = std::mem::take(&mut self.inbox);
        inbox.clear();
        let refused = transport.receive(&mut inbox)?;
        self.stats.refused += refused;
        for m in inbox.drain(..) {
            self.receive(tick, m);
        }
        self.inbox = inbox;
        let (command, plan_error) = match self.plan(tick, now_unix_ns) {
            Ok(c) => (c, None),
            Err(e @ NodeError::Plan { .. }) => (Command::Brake, Some(e)),
            Err(e) => return Err(e),
        };
        let from = self.state();
        let measured = drive
            .drive(&from, &command, self.config.dt)
            .map_err(|message| NodeError::Drive {
                id: self.config.id,
                message,
            })?;
        transport.publish(&self.message(tick, now_unix_ns, measured.motion))?;
        self.set_measured(measured.position, measured.velocity)?;
        if let Some(params) = &self.config.yielding {
            let goal = self.config.goal;
            let (distance, arrived) = (self.position.distance(goal), self.arrived());
            self.progress.observe(distance, goal, arrived, params);
        }
        Ok(Tick {
            command,
            plan_error,
        })
    }
}

/// What one [`Node::step`] did.
#[derive(Debug)]
pub struct Tick {
    /// The command applied.
    pub command: Command,
    /// The planner's error, when it refused its inputs and the node braked instead.
    pub plan_error: Option<NodeError>,
}

/// The state of a neighbour to plan tick `tick` from: the newest of a step up to `tick`, else (a
/// node running behind its neighbours) the earliest.
fn pick(states: &[Heard], tick: u64) -> Option<&Heard> {
    states
        .iter()
        .rev()
        .find(|h| h.state.step <= tick)
        .or(states.first())
}

fn pick_mut(states: &mut [Heard], tick: u64) -> Option<&mut Heard> {
    let k = states
        .iter()
        .rposition(|h| h.state.step <= tick)
        .unwrap_or(0);
    states.get_mut(k)
}

/// What a neighbour's state tells of it at a planning time: its state at the last instant
/// known exactly (the end of the motion it published, or else the state itself), and how long
/// before the planning time that instant is.
#[derive(Debug, Clone, Copy)]
struct Known {
    state: KinematicState,
    /// Planning time minus the instant of `state` (s): negative when the state is from after the
    /// planning time (a node running behind), and then as uncertain backwards as forwards.
    age: f64,
}

impl Known {
    fn of(m: &StateMessage, time: f64) -> Self {
        let exact = |mo: &StepMotion| mo.position_at(0.0).distance(m.position) < 1e-9;
        match m.motion.filter(exact) {
            Some(mo) if m.time <= time && time <= m.time + mo.duration() => {
                let t = time - m.time;
                Known {
                    state: KinematicState::new(mo.position_at(t), mo.velocity_at(t)),
                    age: 0.0,
                }
            }
            Some(mo) if time > m.time => Known {
                state: mo.end_state(),
                age: time - m.time - mo.duration(),
            },
            _ => Known {
                state: KinematicState::new(m.position, m.velocity),
                age: time - m.time,
            },
        }
    }

    /// A cooperating neighbour known `age` s ago, as the planner is given it. Where it is now is
    /// uncertain: a single integrator is within `v_max · age` of where it was known (its velocity
    /// can change at once); a double integrator within `a_max · age² / 2` of its constant-velocity
    /// extrapolation, and the end of its braking segment within that plus
    /// `(|v| + a_max · age) · age`. Its radius grows by that uncertainty `u`, so the cell's line keeps half the
    /// gap to every position it may have; and by `2 s · 2 sin(θ / 2)`, where `s` is how far this
    /// agent can travel in the step and `θ = asin(u / d)` the most the direction to it can turn at
    /// distance `d`, so that no point of this agent's reachable part of the cell is beyond the
    /// bisector of any of those positions. With `u = 0` (its motion to now was published) it is
    /// the exact neighbour of the world.
    fn neighbour(&self, m: &StateMessage, me: DVec2, own_travel: f64, dt: f64) -> Body {
        let limits = m.limits();
        let (p, v, a) = (self.state.position, self.state.velocity, self.age);
        let (centre, u) = match m.dynamics {
            DynamicsKind::Single => (p, m.max_speed * a.abs()),
            // Its velocity too is uncertain, by `a_max · age`, and its braking segment (the cell's
            // input) ends where that velocity stops it: `v |v| / (2 a_max)` moves by at most
            // `(|v| + a_max · age) · age` when `v` moves by `a_max · age`.
            DynamicsKind::Double => {
                let a = a.abs();
                let stop = (v.length() + m.max_accel * a) * a;
                (p + v * self.age, 0.5 * m.max_accel * a * a + stop)
            }
        };
        let d = centre.distance(me);
        let turn = if u <= 0.0 {
            0.0
        } else if u >= d {
            std::f64::consts::FRAC_PI_2
        } else {
            (u / d).asin()
        };
        let grown = u + 4.0 * own_travel * (0.5 * turn).sin();
        Body::new(
            centre,
            v,
            m.radius + grown,
            m.dynamics,
            limits,
            Cooperation::from(m.cooperation),
            dt,
        )
    }

    /// A neighbour not heard from for longer than the timeout, as the planner is given it: a
    /// non-reactive body at its last known position, with its last velocity, whose radius covers
    /// everywhere its limits let it get by the end of this step.
    fn stale(&self, m: &StateMessage, dt: f64) -> Body {
        let limits = m.limits();
        let v = self.state.velocity;
        let (grown, _) = m.dynamics.reach(v.length(), &limits, self.age.abs() + dt);
        Body::new(
            self.state.position,
            v,
            m.radius + grown,
            m.dynamics,
            limits,
            Cooperation::None,
            dt,
        )
    }
}
