//! The fleet monitor: every agent's published states, assembled step by step and checked with the
//! world's continuous-time safety monitor (`vrvo_sim::check_pair`).

use std::collections::{BTreeMap, BTreeSet};

use vrvo_dynamics::StepMotion;
use vrvo_planner::{Cooperation, DVec2};
use vrvo_sim::{check_pair, PairCheck, MONITOR_MARGIN};

use crate::wire::StateMessage;

/// An agent as the monitor knows it before it hears from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitoredAgent {
    /// Start (m).
    pub start: DVec2,
    /// Goal (m).
    pub goal: DVec2,
    /// Radius (m).
    pub radius: f64,
}

/// One agent in one checked step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentStep {
    /// Position at the start of the step (m).
    pub position: DVec2,
    /// Velocity at the start of the step (m/s).
    pub velocity: DVec2,
    /// Position at the end of the step (m).
    pub end_position: DVec2,
    /// Velocity at the end of the step (m/s).
    pub end_velocity: DVec2,
    /// Whether its state of this step was heard; if not (it crashed, or it was late), it is held
    /// still at its last known position and counted as non-reactive.
    pub heard: bool,
}

/// A collision the monitor found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FleetCollision {
    /// Step.
    pub step: u64,
    /// Time of the least clearance (s since the start).
    pub time: f64,
    /// The two agents.
    pub agents: (u32, u32),
    /// Least clearance (m, negative).
    pub clearance: f64,
    /// Where (m).
    pub point: DVec2,
    /// Whether a reactive agent of the pair moved towards the other at first contact.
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
}

/// Assembles the agents' states into steps and checks each step, as the world's monitor does:
/// every pair's exact closest approach over the step, from the motion each agent published (or
/// constant velocity from its state), a collision below `-1e-9` m, and who was at fault.
#[derive(Debug, Clone)]
pub struct FleetMonitor {
    dt: f64,
    goal_tolerance: f64,
    agents: Vec<MonitoredAgent>,
    pending: BTreeMap<u64, Vec<Option<StateMessage>>>,
    last: Vec<Option<StateMessage>>,
    gone: Vec<bool>,
    next: u64,
    arrived_at: Vec<Option<f64>>,
    path_length: Vec<f64>,
    collisions: u64,
    at_fault: u64,
    pairs: BTreeSet<(u32, u32)>,
    min_clearance: Option<f64>,
    late: u64,
    missing: u64,
}

impl FleetMonitor {
    /// A monitor of `agents` (by id), with the step `dt` (s) and goal tolerance (m).
    pub fn new(agents: Vec<MonitoredAgent>, dt: f64, goal_tolerance: f64) -> Self {
        let n = agents.len();
        Self {
            dt,
            goal_tolerance,
            agents,
            pending: BTreeMap::new(),
            last: vec![None; n],
            gone: vec![false; n],
            next: 0,
            arrived_at: vec![None; n],
            path_length: vec![0.0; n],
            collisions: 0,
            at_fault: 0,
            pairs: BTreeSet::new(),
            min_clearance: None,
            late: 0,
            missing: 0,
        }
    }

    /// Takes a published state. States of steps already checked are counted as late and
    /// otherwise ignored, as are states of unknown agents.
    pub fn push(&mut self, m: StateMessage) {
        let id = m.id as usize;
        if id >= self.agents.len() {
            return;
        }
        if m.step < self.next {
            self.late += 1;
            return;
        }
        let n = self.agents.len();
        let step = m.step;
        self.pending.entry(step).or_insert_with(|| vec![None; n])[id] = Some(m);
    }

    /// Agent `id` will publish no more (its process ended): from now on it is held still at its
    /// last known state.
    pub fn mark_gone(&mut self, id: u32) {
        if let Some(g) = self.gone.get_mut(id as usize) {
            *g = true;
        }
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

    /// Checks the next step with what it has: an agent without a state of this step is held
    /// still at its last known one (counted as missing unless it is gone).
    pub fn check_next(&mut self) -> CheckedStep {
        let step = self.next;
        let n = self.agents.len();
        let states = self.pending.remove(&step).unwrap_or_else(|| vec![None; n]);
        let dt = self.dt;
        let mut motions = Vec::with_capacity(n);
        let mut agents = Vec::with_capacity(n);
        let mut reactive = Vec::with_capacity(n);
        for (i, s) in states.into_iter().enumerate() {
            let heard = s.is_some();
            if heard {
                self.last[i] = s;
            } else if !self.gone[i] {
                self.missing += 1;
            }
            let (position, velocity, motion, coop) = match &self.last[i] {
                Some(m) if heard => (
                    m.position,
                    m.velocity,
                    m.motion
                        .filter(|mo| mo.position_at(0.0).distance(m.position) < 1e-9)
                        .unwrap_or(StepMotion::Linear {
                            start: m.position,
                            velocity: m.velocity,
                            duration: dt,
                        }),
                    Cooperation::from(m.cooperation),
                ),
                last => {
                    let p = last
                        .as_ref()
                        .map_or(self.agents[i].start, |m| held_position(m, dt));
                    (
                        p,
                        DVec2::ZERO,
                        StepMotion::Linear {
                            start: p,
                            velocity: DVec2::ZERO,
                            duration: dt,
                        },
                        Cooperation::None,
                    )
                }
            };
            let end = motion.end_state();
            agents.push(AgentStep {
                position,
                velocity,
                end_position: end.position,
                end_velocity: end.velocity,
                heard,
            });
            motions.push(motion);
            reactive.push(heard && coop.is_reactive());
        }
        let mut collisions = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let (ri, rj) = (self.agents[i].radius, self.agents[j].radius);
                let c: PairCheck = check_pair(&motions[i], ri, &motions[j], rj);
                if c.clearance < MONITOR_MARGIN {
                    self.min_clearance = Some(
                        self.min_clearance
                            .map_or(c.clearance, |m| m.min(c.clearance)),
                    );
                }
                if c.is_collision() {
                    let at_fault = (c.towards[0] && reactive[i]) || (c.towards[1] && reactive[j]);
                    self.collisions += 1;
                    self.at_fault += u64::from(at_fault);
                    self.pairs.insert((i as u32, j as u32));
                    collisions.push(FleetCollision {
                        step,
                        time: step as f64 * dt + c.time,
                        agents: (i as u32, j as u32),
                        clearance: c.clearance,
                        point: c.point,
                        at_fault,
                    });
                }
            }
        }
        let end_time = (step + 1) as f64 * dt;
        for (i, m) in motions.iter().enumerate() {
            let end = m.end_state().position;
            self.path_length[i] += end.distance(m.position_at(0.0));
            if self.arrived_at[i].is_none()
                && end.distance(self.agents[i].goal) <= self.goal_tolerance
            {
                self.arrived_at[i] = Some(end_time);
            }
        }
        self.next += 1;
        CheckedStep {
            step,
            agents,
            collisions,
        }
    }

    /// Totals so far.
    pub fn totals(&self) -> MonitorTotals {
        MonitorTotals {
            steps: self.next,
            collisions: self.collisions,
            colliding_pairs: self.pairs.len(),
            at_fault_collisions: self.at_fault,
            min_clearance_m: self.min_clearance,
            arrived_at: self.arrived_at.clone(),
            path_length_m: self.path_length.clone(),
            late_states: self.late,
            missing_states: self.missing,
        }
    }
}

/// Where a body last heard at state `m` is held: the end of the motion it published (where a
/// simulated body stopped being driven), else its position.
fn held_position(m: &StateMessage, dt: f64) -> DVec2 {
    match m.motion {
        Some(mo) if mo.position_at(0.0).distance(m.position) < 1e-9 => mo.position_at(dt),
        _ => m.position,
    }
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
    /// Collisions in which a reactive agent moved towards the other at first contact.
    pub at_fault_collisions: u64,
    /// Least clearance within [`MONITOR_MARGIN`] of touching (m), if any pair came that close.
    pub min_clearance_m: Option<f64>,
    /// When each agent first reached its goal (s), by id.
    pub arrived_at: Vec<Option<f64>>,
    /// Each agent's path length (m), summed over steps as straight segments.
    pub path_length_m: Vec<f64>,
    /// States that arrived after their step was checked.
    pub late_states: u64,
    /// Agent-steps checked without the agent's state (not counting agents gone).
    pub missing_states: u64,
}
