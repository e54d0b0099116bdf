//! The fleet monitor: every agent's published states, checked on arrival ([`Gate`]), assembled
//! step by step and checked with the world's continuous-time safety monitor
//! (`vrvo_sim::check_pair` between agents, `vrvo_sim::check_static` against static obstacles).

use std::collections::{BTreeMap, BTreeSet};

use vrvo_dynamics::StepMotion;
use vrvo_planner::{Cooperation, DVec2, StaticObstacles};
use vrvo_sim::{check_pair, check_static, AgentId, Other, PairCheck, MONITOR_MARGIN};

use crate::gate::{Gate, Plausibility, RefusalLog, Refused, Roster};
use crate::scripted::ScriptedObstacles;
use crate::watchdog::{held_still, WatchdogBody};
use crate::wire::StateMessage;

/// One agent in one checked step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentStep {
    /// Position at the start of the step (m).
    pub position: DVec2,
    /// Velocity at the start of the step (m/s), as the agent measured it and published it with its
    /// state: for a single integrator the velocity of the step before (as the world's frames
    /// have it), for a double integrator the velocity its motion starts with.
    pub velocity: DVec2,
    /// Position at the end of the step (m).
    pub end_position: DVec2,
    /// Velocity at the end of the step (m/s).
    pub end_velocity: DVec2,
    /// Heading at the start of the step (rad, in `(-π, π]`, counter-clockwise from +x): a
    /// differential drive's, from its arc; a holonomic agent's, the direction of its velocity
    /// over the step (0 at rest) (`StepMotion::heading_at`).
    pub heading: f64,
    /// Heading at the end of the step (rad, as `heading`).
    pub end_heading: f64,
    /// Whether its state of this step was heard; if not (it crashed, or it was late), it is held
    /// still at its last known position, or driven by its base's watchdog if it is gone and has
    /// one, and counted as non-reactive.
    pub heard: bool,
}

/// A collision the monitor found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FleetCollision {
    /// Step.
    pub step: u64,
    /// Time of the least clearance (s since the start).
    pub time: f64,
    /// The agent.
    pub agent: u32,
    /// What it collided with.
    pub other: Other,
    /// Least clearance (m, negative).
    pub clearance: f64,
    /// Where (m).
    pub point: DVec2,
    /// The world's rule: whether a reactive agent moved towards the other (towards a static
    /// obstacle: whether the agent is reactive) at first contact.
    pub at_fault: bool,
}

/// One checked step.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedStep {
    /// Step number.
    pub step: u64,
    /// Every agent, by id.
    pub agents: Vec<AgentStep>,
    /// Collisions in the step.
    pub collisions: Vec<FleetCollision>,
    /// Each scripted moving obstacle's motion over the step and its radius (m).
    pub moving_obstacles: Vec<(StepMotion, f64)>,
}

/// Checks the agents' states on arrival, assembles them into steps and checks each step, as the
/// world's monitor does: every pair's exact closest approach over the step and every agent's
/// least clearance from every static obstacle, from the motion each agent published (or
/// constant velocity from its state), a collision below `-1e-9` m, and who was at fault.
///
/// A state is taken only through [`FleetMonitor::receive`], which refuses what a node refuses
/// ([`Gate`]). An agent gone (its process ended) is non-reactive from then on: with a watchdog
/// in the roster its body follows its last command until the watchdog fires and then brakes to a
/// stop ([`WatchdogBody`]), without one it is held still where its last published motion ended.
#[derive(Debug, Clone)]
pub struct FleetMonitor {
    gate: Gate,
    goals: Vec<DVec2>,
    goal_tolerance: f64,
    obstacles: StaticObstacles,
    scripted: ScriptedObstacles,
    pending: BTreeMap<u64, Vec<Option<StateMessage>>>,
    last: Vec<Option<StateMessage>>,
    gone: Vec<bool>,
    ghosts: Vec<Option<WatchdogBody>>,
    next: u64,
    arrived_at: Vec<Option<f64>>,
    path_length: Vec<f64>,
    collisions: u64,
    obstacle_collisions: u64,
    moving_obstacle_collisions: u64,
    at_fault: u64,
    pairs: BTreeSet<(u32, u32)>,
    min_clearance: Option<f64>,
    min_obstacle_clearance: Option<f64>,
    late: u64,
    missing: u64,
}

impl FleetMonitor {
    /// A monitor of the agents of `roster` (by id), with their goals (m), the goal tolerance
    /// (m), the scenario's static obstacles, and the receive path's tolerances.
    pub fn new(
        roster: Roster,
        goals: Vec<DVec2>,
        goal_tolerance: f64,
        obstacles: StaticObstacles,
        plausibility: Plausibility,
    ) -> Self {
        let n = roster.len();
        let dt = roster.dt;
        Self {
            gate: Gate::new(roster, None, plausibility),
            goals,
            goal_tolerance,
            obstacles,
            scripted: ScriptedObstacles::none(dt),
            pending: BTreeMap::new(),
            last: vec![None; n],
            gone: vec![false; n],
            ghosts: vec![None; n],
            next: 0,
            arrived_at: vec![None; n],
            path_length: vec![0.0; n],
            collisions: 0,
            obstacle_collisions: 0,
            moving_obstacle_collisions: 0,
            at_fault: 0,
            pairs: BTreeSet::new(),
            min_clearance: None,
            min_obstacle_clearance: None,
            late: 0,
            missing: 0,
        }
    }

    /// The monitor with the scenario's scripted moving obstacles, checked as the world checks
    /// them (a collision is the agent's fault when it is reactive and moved towards the obstacle).
    pub fn with_moving_obstacles(mut self, scripted: ScriptedObstacles) -> Self {
        self.scripted = scripted;
        self
    }

    /// The roster.
    pub fn roster(&self) -> &Roster {
        self.gate.roster()
    }

    /// A state arrived on `key` while the fleet clock is at step `tick`: checked ([`Gate`]), and
    /// kept for its step if taken. States of steps already checked are counted as late and
    /// otherwise ignored. Returns when the state taken was published (ns since the Unix epoch,
    /// 0 if untimed), `None` when it was refused.
    pub fn receive(&mut self, key: &str, payload: &[u8], tick: u64) -> Option<u64> {
        let (m, _) = self.gate.admit(key, payload, tick).ok()?;
        let sent = m.sent_unix_ns;
        self.push(m);
        Some(sent)
    }

    /// A control message arrived on `key`: decoded and checked ([`Gate::admit_control`]); `None`
    /// (counted by reason) when refused.
    pub fn admit_control(&mut self, key: &str, payload: &[u8]) -> Option<crate::wire::Control> {
        self.gate.admit_control(key, payload).ok()
    }

    fn push(&mut self, m: StateMessage) {
        let id = m.id as usize;
        if id >= self.last.len() {
            return;
        }
        if m.step < self.next {
            self.late += 1;
            return;
        }
        // At most as many pending steps as the gate lets a state be ahead of the clock, per agent.
        let n = self.last.len();
        let slot = &mut self.pending.entry(m.step).or_insert_with(|| vec![None; n])[id];
        // A state completed by its motion replaces the one without.
        if slot.as_ref().is_none_or(|s| s.motion.is_none()) {
            *slot = Some(m);
        }
    }

    /// Counts a message refused elsewhere (a control message).
    pub fn refuse(&mut self, r: Refused) {
        self.gate.refuse(r);
    }

    /// The refusals so far, by reason.
    pub fn refusals(&self) -> &RefusalLog {
        self.gate.log()
    }

    /// The first refusal of each reason not yet returned (for the caller to log).
    pub fn new_refusals(&mut self) -> Vec<Refused> {
        self.gate.log_mut().new_firsts().to_vec()
    }

    /// Agent `id` will publish no more (its process ended): from now on its body is driven by
    /// its watchdog, or held still without one.
    pub fn mark_gone(&mut self, id: u32) {
        if let Some(g) = self.gone.get_mut(id as usize) {
            *g = true;
        }
    }

    /// The newest state of agent `id` taken, checked or not (for [`crate::wire::Control::Gone`]).
    pub fn newest_state(&self, id: u32) -> Option<&StateMessage> {
        let i = id as usize;
        self.pending
            .values()
            .rev()
            .find_map(|states| states.get(i).and_then(Option::as_ref))
            .or_else(|| self.last.get(i).and_then(Option::as_ref))
    }

    /// The next step to check.
    pub fn next_step(&self) -> u64 {
        self.next
    }

    /// Whether every agent that is not gone has published its state of the next step.
    pub fn ready(&self) -> bool {
        let Some(states) = self.pending.get(&self.next) else {
            return false;
        };
        states
            .iter()
            .zip(&self.gone)
            .all(|(s, &gone)| gone || s.is_some())
    }

    /// The newest step any agent has published.
    pub fn newest_published(&self) -> Option<u64> {
        self.pending.keys().next_back().copied()
    }

    /// The motion of agent `i` over step `step` when its state of the step was not heard.
    fn unheard_motion(&mut self, i: usize, step: u64) -> StepMotion {
        let roster = self.gate.roster();
        let (dt, entry) = (roster.dt, &roster.agents[i]);
        // Where it was last known: the end of its last published motion, else its last state,
        // else its start.
        let known = self.last[i].as_ref().map_or(entry.start, |m| {
            m.motion.map_or(
                vrvo_dynamics::KinematicState::with_heading(m.position, m.velocity, m.heading),
                |mo| mo.end_state(),
            )
        });
        if self.gone[i] {
            if self.ghosts[i].is_none() {
                if let (Some(w), Some(m)) = (entry.watchdog_s, &self.last[i]) {
                    self.ghosts[i] = Some(WatchdogBody::new(
                        entry.dynamics,
                        entry.limits,
                        dt,
                        m.step,
                        known,
                        m.motion.as_ref(),
                        w,
                    ));
                }
            }
            if let Some(ghost) = &mut self.ghosts[i] {
                return ghost.step(step);
            }
        }
        held_still(entry.dynamics, &known, dt)
    }

    /// Checks the next step with what it has: an agent without a state of this step is held
    /// still at its last known one (counted as missing unless it is gone), or driven by its
    /// watchdog when it is gone.
    pub fn check_next(&mut self) -> CheckedStep {
        let step = self.next;
        let (motions, agents, reactive) = self.assemble(step);
        let mut collisions = Vec::new();
        self.check_agents(step, &motions, &reactive, &mut collisions);
        self.check_static_obstacles(step, &motions, &reactive, &mut collisions);
        let scripted = self.check_moving_obstacles(step, &motions, &reactive, &mut collisions);
        self.add_to_totals(step, &motions, &collisions);
        self.next += 1;
        CheckedStep {
            step,
            agents,
            collisions,
            moving_obstacles: scripted,
        }
    }

    /// Every agent's motion over step `step` (its published one, or the one [`Self::check_next`]
    /// gives it without), what the step's record shows of it, and whether it was reactive.
    fn assemble(&mut self, step: u64) -> (Vec<StepMotion>, Vec<AgentStep>, Vec<bool>) {
        let n = self.last.len();
        let dt = self.gate.roster().dt;
        let states = self.pending.remove(&step).unwrap_or_else(|| vec![None; n]);
        let mut motions = Vec::with_capacity(n);
        let mut agents = Vec::with_capacity(n);
        let mut reactive = Vec::with_capacity(n);
        for (i, s) in states.into_iter().enumerate() {
            let heard = s.is_some();
            let measured = s.as_ref().map(|m| m.velocity);
            let (motion, coop) = match s {
                Some(m) => {
                    // Validated: a motion starts at its state and lasts at most the step.
                    let motion = m.motion.unwrap_or(StepMotion::Linear {
                        start: m.position,
                        velocity: m.velocity,
                        duration: dt,
                    });
                    let coop = m.cooperation;
                    self.last[i] = Some(m);
                    (motion, coop)
                }
                None => {
                    if !self.gone[i] {
                        self.missing += 1;
                    }
                    (self.unheard_motion(i, step), Cooperation::None)
                }
            };
            let start = motion.start_state();
            let end = motion.end_state();
            agents.push(AgentStep {
                position: start.position,
                velocity: measured.unwrap_or(DVec2::ZERO),
                end_position: end.position,
                end_velocity: end.velocity,
                heading: start.heading,
                end_heading: end.heading,
                heard,
            });
            motions.push(motion);
            reactive.push(heard && coop.is_reactive());
        }
        (motions, agents, reactive)
    }

    /// Every pair of agents over the step: the least clearance and the collisions.
    fn check_agents(
        &mut self,
        step: u64,
        motions: &[StepMotion],
        reactive: &[bool],
        collisions: &mut Vec<FleetCollision>,
    ) {
        let (n, dt) = (motions.len(), self.gate.roster().dt);
        let radius = |i: usize| self.gate.roster().agents[i].radius;
        let mut min_clearance = self.min_clearance;
        for i in 0..n {
            for j in i + 1..n {
                let c: PairCheck = check_pair(&motions[i], radius(i), &motions[j], radius(j));
                if c.clearance < MONITOR_MARGIN {
                    min_clearance = Some(min_clearance.map_or(c.clearance, |m| m.min(c.clearance)));
                }
                if c.is_collision() {
                    let at_fault = (c.towards[0] && reactive[i]) || (c.towards[1] && reactive[j]);
                    self.pairs.insert((i as u32, j as u32));
                    collisions.push(FleetCollision {
                        step,
                        time: step as f64 * dt + c.time,
                        agent: i as u32,
                        other: Other::Agent(AgentId(u64::from(j as u32))),
                        clearance: c.clearance,
                        point: c.point,
                        at_fault,
                    });
                }
            }
        }
        self.min_clearance = min_clearance;
    }

    /// Every agent against every static obstacle over the step.
    fn check_static_obstacles(
        &mut self,
        step: u64,
        motions: &[StepMotion],
        reactive: &[bool],
        collisions: &mut Vec<FleetCollision>,
    ) {
        let dt = self.gate.roster().dt;
        let radius = |i: usize| self.gate.roster().agents[i].radius;
        for (i, m) in motions.iter().enumerate() {
            let (r, p) = (radius(i), m.position_at(0.0));
            for (k, o) in self.obstacles.shapes().iter().enumerate() {
                if o.distance_to_point(p) > r + m.duration() * max_speed(m) + MONITOR_MARGIN {
                    continue;
                }
                let c = check_static(m, r, o);
                self.min_obstacle_clearance = Some(
                    self.min_obstacle_clearance
                        .map_or(c.clearance, |x| x.min(c.clearance)),
                );
                if c.is_collision() {
                    collisions.push(FleetCollision {
                        step,
                        time: step as f64 * dt + c.time,
                        agent: i as u32,
                        other: Other::StaticObstacle(k),
                        clearance: c.clearance,
                        point: c.point,
                        at_fault: reactive[i],
                    });
                }
            }
        }
    }

    /// Every agent against every scripted moving obstacle over the step; returns their motions
    /// and radii.
    fn check_moving_obstacles(
        &mut self,
        step: u64,
        motions: &[StepMotion],
        reactive: &[bool],
        collisions: &mut Vec<FleetCollision>,
    ) -> Vec<(StepMotion, f64)> {
        let dt = self.gate.roster().dt;
        let radius = |i: usize| self.gate.roster().agents[i].radius;
        self.scripted.seek(step);
        let scripted: Vec<(StepMotion, f64)> = self.scripted.motions().collect();
        for (i, m) in motions.iter().enumerate() {
            for (k, (om, ro)) in scripted.iter().enumerate() {
                let c = check_pair(m, radius(i), om, *ro);
                if c.clearance < MONITOR_MARGIN {
                    self.min_obstacle_clearance = Some(
                        self.min_obstacle_clearance
                            .map_or(c.clearance, |x| x.min(c.clearance)),
                    );
                }
                if c.is_collision() {
                    collisions.push(FleetCollision {
                        step,
                        time: step as f64 * dt + c.time,
                        agent: i as u32,
                        other: Other::MovingObstacle(k),
                        clearance: c.clearance,
                        point: c.point,
                        at_fault: c.towards[0] && reactive[i],
                    });
                }
            }
        }
        scripted
    }

    /// Adds the step's collisions, paths and arrivals to the run's totals.
    fn add_to_totals(&mut self, step: u64, motions: &[StepMotion], collisions: &[FleetCollision]) {
        let dt = self.gate.roster().dt;
        for c in collisions {
            match c.other {
                Other::Agent(_) => self.collisions += 1,
                Other::StaticObstacle(_) => self.obstacle_collisions += 1,
                Other::MovingObstacle(_) => self.moving_obstacle_collisions += 1,
            }
            self.at_fault += u64::from(c.at_fault);
        }
        let end_time = (step + 1) as f64 * dt;
        for (i, m) in motions.iter().enumerate() {
            let end = m.end_state().position;
            self.path_length[i] += end.distance(m.position_at(0.0));
            let arrived = self
                .goals
                .get(i)
                .is_some_and(|g| end.distance(*g) <= self.goal_tolerance);
            if self.arrived_at[i].is_none() && arrived {
                self.arrived_at[i] = Some(end_time);
            }
        }
    }

    /// Totals so far.
    pub fn totals(&self) -> MonitorTotals {
        MonitorTotals {
            steps: self.next,
            collisions: self.collisions,
            colliding_pairs: self.pairs.len(),
            obstacle_collisions: self.obstacle_collisions,
            moving_obstacle_collisions: self.moving_obstacle_collisions,
            at_fault_collisions: self.at_fault,
            min_clearance_m: self.min_clearance,
            min_obstacle_clearance_m: self.min_obstacle_clearance,
            arrived_at: self.arrived_at.clone(),
            path_length_m: self.path_length.clone(),
            late_states: self.late,
            missing_states: self.missing,
        }
    }
}

/// The largest speed along a motion (m/s): at one of its ends (the speed of a constant
/// acceleration is convex in time).
fn max_speed(m: &StepMotion) -> f64 {
    m.velocity_at(0.0)
        .length()
        .max(m.velocity_at(m.duration()).length())
}

/// The monitor's totals.
#[derive(Debug, Clone, PartialEq)]
pub struct MonitorTotals {
    /// Steps checked.
    pub steps: u64,
    /// Agent–agent pair-steps below `-1e-9` m clearance.
    pub collisions: u64,
    /// Distinct pairs that collided.
    pub colliding_pairs: usize,
    /// Agent-steps below `-1e-9` m clearance from a static obstacle.
    pub obstacle_collisions: u64,
    /// Agent-steps below `-1e-9` m clearance from a scripted moving obstacle.
    pub moving_obstacle_collisions: u64,
    /// Collisions (with agents and obstacles) in which a reactive agent was at fault (the world's
    /// rule).
    pub at_fault_collisions: u64,
    /// Least agent–agent clearance within [`MONITOR_MARGIN`] of touching (m), if any pair came
    /// that close.
    pub min_clearance_m: Option<f64>,
    /// Least agent–obstacle clearance (static or moving) within [`MONITOR_MARGIN`] of touching
    /// (m), if any.
    pub min_obstacle_clearance_m: Option<f64>,
    /// When each agent first reached its goal (s), by id.
    pub arrived_at: Vec<Option<f64>>,
    /// Each agent's path length (m), summed over steps as straight segments.
    pub path_length_m: Vec<f64>,
    /// States that arrived after their step was checked.
    pub late_states: u64,
    /// Agent-steps checked without the agent's state (not counting agents gone).
    pub missing_states: u64,
}
