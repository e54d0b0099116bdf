//! The agent node: one robot's planning from the states it has heard, with the world's neighbour
//! rule and planner call.

use std::collections::BTreeMap;

use vrvo_deadlock::{Mode, Progress};
use vrvo_dynamics::{KinematicState, StepMotion};
use vrvo_planner::{
    Body, Command, Cooperation, DVec2, MovingObstacle, PlanReport, Planner, StaticObstacles,
    Surroundings,
};

use crate::faults::{FaultInjector, Faults};
use crate::gate::{Admitted, Gate, Refused, Roster};
use crate::wire::{StateMessage, WireYield, WIRE_VERSION};
use crate::{Inbound, Transport};

mod config;
mod known;
mod moving;
mod plan;

pub use config::{
    Drive, Measured, NodeConfig, NodeError, NodeStats, SimulatedBody, HISTORY, MAX_LATENCY_SAMPLES,
};
pub use moving::MovingObstacleSource;

/// A state heard from one neighbour.
#[derive(Debug, Clone)]
struct Heard {
    state: StateMessage,
    /// Whether a plan has used this state yet (its latency is then recorded).
    used: bool,
}

/// One agent's node: its own measured state, the newest state heard from each other agent, its
/// planner and its receive path (the checks of a [`Gate`], then the injected [`Faults`]).
///
/// Each tick `k` (fleet time `t = k · dt`), [`Node::step`]:
/// 1. takes every message the transport has, checks it against the roster, the session, the key
///    and its sender's last states ([`Gate`]: a refused one is counted by reason and dropped),
///    and passes the rest through the fault injector;
/// 2. keeps the newest state of each neighbour (an older one arriving late is dropped);
/// 3. builds a [`Body`] of each from the last instant its state is known exactly (the end of the
///    motion it published with its state, else the state itself), `age` s before `t`: a fresh one
///    (`age` at most `stale_after`) extrapolated to `t`, with its own cooperation and its radius
///    grown by how far it may be from that extrapolation (zero when its motion reaches `t`: one
///    tick late is exact); a stale one as a non-reactive body ([`Cooperation::None`]) at its last
///    known position, its radius grown by its reach over its age and the step ahead
///    ([`DynamicsKind::reach`](vrvo_planner::DynamicsKind::reach)), so that it may be anywhere
///    its limits allow since then. With a watchdog in the roster, a fresh neighbour
///    cooperates, with the uncertainty of a state as much older as its base may keep its last
///    command beyond the published step (it may have died since; none more for a watchdog of at
///    most a step), and one the fleet said is gone ([`Node::mark_gone`]) is dead: a non-reactive
///    body where its base's watchdog takes it ([`crate::watchdog::watchdog_projection`]), a
///    static disc once it stands still;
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
    /// Its heading (rad): a differential drive's own, a holonomic agent's the direction of its
    /// velocity.
    heading: f64,
    /// Each neighbour's newest states, oldest first, at most [`HISTORY`].
    heard: BTreeMap<u32, Vec<Heard>>,
    /// The agents the fleet said are gone, with the newest state it took of each.
    gone: BTreeMap<u32, Option<StateMessage>>,
    /// Where it learns of the moving obstacles around it, if any.
    moving_source: Option<Box<dyn MovingObstacleSource>>,
    moving: Vec<MovingObstacle>,
    gate: Gate,
    faults: FaultInjector<StateMessage>,
    surroundings: Surroundings,
    report: PlanReport,
    bodies: Vec<Body>,
    ids: Vec<u32>,
    inbox: Vec<Inbound>,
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
    /// A node for the agent of `config` in the fleet of `roster` (which must list it as
    /// configured), at `start`, planning with `planner` around `obstacles`, its receive path
    /// injecting `faults`.
    pub fn new(
        config: NodeConfig,
        roster: Roster,
        planner: Box<dyn Planner>,
        obstacles: StaticObstacles,
        start: KinematicState,
        faults: Faults,
    ) -> Result<Self, NodeError> {
        config.validate()?;
        let cooperation = planner.cooperation();
        config.check_roster(&roster, cooperation)?;
        let mut node = Self {
            progress: Progress::default(),
            target: config.goal,
            requesting: false,
            gate: Gate::new(roster, Some(config.id), config.plausibility),
            faults: FaultInjector::new(faults)?,
            config,
            planner,
            cooperation,
            obstacles,
            position: DVec2::ZERO,
            velocity: DVec2::ZERO,
            heading: 0.0,
            heard: BTreeMap::new(),
            gone: BTreeMap::new(),
            moving_source: None,
            moving: Vec::new(),
            surroundings: Surroundings::new(),
            report: PlanReport::default(),
            bodies: Vec::new(),
            ids: Vec::new(),
            inbox: Vec::new(),
            stats: NodeStats::default(),
        };
        node.set_measured(&start)?;
        Ok(node)
    }

    /// The configuration.
    pub fn config(&self) -> &NodeConfig {
        &self.config
    }

    /// Its own state now (m, m/s, rad).
    pub fn state(&self) -> KinematicState {
        KinematicState::with_heading(self.position, self.velocity, self.heading)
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

    /// Sets its own state from the body's measurement (m, m/s, rad; the heading taken modulo a
    /// turn, into `(-π, π]`).
    pub fn set_measured(&mut self, state: &KinematicState) -> Result<(), NodeError> {
        let id = self.config.id;
        let what = if !state.position.is_finite() {
            "position"
        } else if !state.velocity.is_finite() {
            "velocity"
        } else if !state.heading.is_finite() {
            "heading"
        } else {
            self.position = state.position;
            self.velocity = state.velocity;
            self.heading = vrvo_dynamics::wrap_angle(state.heading);
            return Ok(());
        };
        Err(NodeError::Measured { id, what })
    }

    /// The node with the moving obstacles of `source`, which it plans around at each tick: a
    /// scenario's script (`ScriptedObstacles`, known exactly on the fleet clock, as the world's
    /// agents know them) or a robot's own perception.
    pub fn with_moving_obstacles(mut self, source: impl MovingObstacleSource + 'static) -> Self {
        self.moving_source = Some(Box::new(source));
        self
    }

    /// The roster it checks states against.
    pub fn roster(&self) -> &Roster {
        self.gate.roster()
    }

    /// A message arrived on `key` during tick `tick`: checked ([`Gate::admit`]), then into the
    /// fault injector, then, when it is delivered, into what the node has heard. Nothing in it
    /// can make the node panic or keep more than [`HISTORY`] states of each agent of the roster.
    pub fn receive(&mut self, tick: u64, key: &str, payload: &[u8]) {
        self.stats.received += 1;
        match self.gate.admit(key, payload, tick) {
            Ok((m, admitted)) => self.offer(tick, m, admitted),
            Err(_) => self.count_refusals(),
        }
    }

    /// A state that arrived decoded (with a hello, on agent `key_id`'s control key; `None`: on
    /// no agent's key) during tick `tick`: checked as [`Node::receive`] checks states. Returns
    /// whether the checks took it (it may still be lost to the injected faults).
    pub fn receive_state(&mut self, tick: u64, key_id: Option<u32>, m: StateMessage) -> bool {
        self.stats.received += 1;
        if let Err(e) = m.validate() {
            self.gate.refuse(Refused {
                reason: crate::Refusal::of_wire(&e),
                message: e.to_string(),
            });
            self.count_refusals();
            return false;
        }
        match self.gate.check(key_id, &m, tick) {
            Ok(admitted) => {
                self.offer(tick, m, admitted);
                true
            }
            Err(r) => {
                self.gate.refuse(r);
                self.count_refusals();
                false
            }
        }
    }

    /// Counts a message refused elsewhere on the receive path (a control message), with its
    /// reason.
    pub fn refuse(&mut self, r: Refused) {
        self.gate.refuse(r);
        self.count_refusals();
    }

    /// A control message arrived on `key`: decoded and checked ([`Gate::admit_control`]);
    /// `None` (counted by reason) when refused. A hello's state is not taken here: give it to
    /// [`Node::receive_state`].
    pub fn admit_control(&mut self, key: &str, payload: &[u8]) -> Option<crate::wire::Control> {
        let c = self.gate.admit_control(key, payload).ok();
        if c.is_none() {
            self.count_refusals();
        }
        c
    }

    /// The fleet says agent `id`'s process has ended ([`crate::wire::Control::Gone`]), its newest
    /// state being `last` if the fleet took one. With a watchdog in the roster it is planned
    /// around from now on as its base's watchdog leaves it (from the newer of `last` and the
    /// newest state this node has of it); without one, as a stale neighbour. A `last` that is not
    /// a valid state of `id` in this session is ignored; ids outside the roster, and this
    /// node's own, are.
    pub fn mark_gone(&mut self, id: u32, last: Option<StateMessage>) {
        let roster = self.gate.roster();
        if roster.get(id).is_none() || id == self.config.id {
            return;
        }
        let last =
            last.filter(|m| m.id == id && m.session == roster.session && m.validate().is_ok());
        self.gone.insert(id, last);
    }

    /// The first refusal of each reason not yet returned (for the caller to log).
    pub fn new_refusals(&mut self) -> Vec<Refused> {
        self.gate.log_mut().new_firsts().to_vec()
    }

    fn count_refusals(&mut self) {
        let log = self.gate.log();
        self.stats.refused = log.total();
        self.stats.refusals = log.by_name();
    }

    fn offer(&mut self, tick: u64, m: StateMessage, admitted: Admitted) {
        if admitted == Admitted::Again {
            return;
        }
        self.faults.offer(tick, m);
        self.stats.dropped = self.faults.dropped();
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

    /// The state message of tick `tick`: its state now, published at `now_unix_ns`, with the
    /// motion it takes over the step when known.
    pub fn message(&self, tick: u64, now_unix_ns: u64, motion: Option<StepMotion>) -> StateMessage {
        let c = &self.config;
        StateMessage {
            v: WIRE_VERSION,
            session: self.gate.roster().session.clone(),
            id: c.id,
            step: tick,
            time: tick as f64 * c.dt,
            sent_unix_ns: now_unix_ns,
            position: self.position,
            velocity: self.velocity,
            heading: self.heading,
            radius: c.radius,
            max_speed: c.limits.max_speed,
            max_accel: c.limits.max_accel,
            dynamics: c.dynamics,
            cooperation: self.cooperation,
            mode: Mode::Default,
            goal: c.goal,
            watchdog_s: c.watchdog_s,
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
        transport.receive(&mut inbox)?;
        for m in inbox.drain(..) {
            self.receive(tick, &m.key, &m.payload);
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
        self.set_measured(&measured.state())?;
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
