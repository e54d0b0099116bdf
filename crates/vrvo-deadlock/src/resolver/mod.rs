//! The resolver: per-agent modes, detection, the choice of a partner, and the swaps under way.
//!
//! This module holds the [`Resolver`] and its swaps, and the bookkeeping of modes and events;
//! `status` what it keeps per agent, `frame` one step's inputs, `detect` settling swaps and
//! detecting deadlocks, `start` starting swaps, `drive` this step of every swap.

use std::collections::{BTreeMap, BTreeSet, HashMap};

use glam::DVec2;
use vrvo_dynamics::{Command, StepMotion};
use vrvo_geometry::{bvc, Cell, ConstraintSource, Disc, MovingDisc};

use crate::exec::{at_rest, enter, facing_turn, leg_command, stopping_point, Stage};
use crate::geometry::{
    motion_in_union, motion_segment_distance_lower, point_segment_distance, segment_distance,
    segment_in_union, Capsule,
};
use crate::plan::{Mover, PlanContext, SwapPlan};

mod detect;
mod drive;
mod frame;
mod start;
mod status;

use crate::{
    AgentInput, Cause, Counts, DeadlockError, DeadlockParams, Directive, DynamicsKind, Environment,
    Mode, ModeChange, ObstacleInput, SpeedTest, EPSILON,
};
use frame::{validate, Frame};
use status::{Record, Resume, Status};

/// A free agent must keep this much more than the radii from a swap's paths, or it is held (m).
pub const GUARD_MARGIN: f64 = 0.01;

/// An agent waiting in `Deadlock` mode tries again every this many steps (planning a swap is the
/// expensive part of the resolver).
pub const WAIT_RETRY_STEPS: u64 = 5;

/// Tolerance of the `touching` test that finds the Voronoi neighbours of a cell (m).
const TOUCH_TOLERANCE: f64 = 1e-7;

/// A swap under way.
#[derive(Debug, Clone)]
struct Swap {
    id: u64,
    /// Initiator, partner (ids).
    pair: [u64; 2],
    movers: [Mover; 2],
    /// Held agents (ids), in the order they were held.
    held: Vec<u64>,
    plan: SwapPlan,
    cells: [Cell; 2],
    zone: Vec<Capsule>,
    stage: Stage,
    started: u64,
    deadline: u64,
}

/// A swap under way, as seen from outside (for plots and tests).
#[derive(Debug, Clone, Copy)]
pub struct SwapView<'a> {
    /// The deadlocked agent that initiated it (id).
    pub initiator: u64,
    /// The neighbour it trades places with (id).
    pub partner: u64,
    /// The agents held for it (ids).
    pub held: &'a [u64],
    /// The plan.
    pub plan: &'a SwapPlan,
    /// The initiator's cell without the partner and the partner's without the initiator: the
    /// room the swap may use.
    pub cells: &'a [Cell; 2],
    /// The step it started in.
    pub started: u64,
    /// The step from which it is stopped if not finished.
    pub deadline: u64,
}

/// Deadlock detection and resolution for a group of agents (the paper's Algorithm 2, with the
/// decisions of the crate docs). Call [`Resolver::step`] once per step, after every agent has
/// planned and before anyone moves.
#[derive(Debug, Clone)]
pub struct Resolver {
    params: DeadlockParams,
    records: BTreeMap<u64, Record>,
    swaps: Vec<Swap>,
    next_swap: u64,
    directives: Vec<Directive>,
    events: Vec<ModeChange>,
    counts: Counts,
}

/// How an attempt to start a swap ended.
enum Attempt {
    Started,
    /// Waiting: for a partner at rest (counted against `max_wait_steps`), or for a claim held by
    /// another swap (not counted: that swap has a time-out of its own).
    Wait {
        counted: bool,
    },
    Infeasible,
}

/// Angle between two directions (rad, in `[0, π]`); π when either is zero.
fn angle_between(a: DVec2, b: DVec2) -> f64 {
    if a.length_squared() == 0.0 || b.length_squared() == 0.0 {
        return std::f64::consts::PI;
    }
    a.angle_to(b).abs()
}

impl Resolver {
    /// A resolver with `params` (checked).
    pub fn new(params: DeadlockParams) -> Result<Self, DeadlockError> {
        params.validate()?;
        Ok(Self {
            params,
            records: BTreeMap::new(),
            swaps: Vec::new(),
            next_swap: 0,
            directives: Vec::new(),
            events: Vec::new(),
            counts: Counts::default(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &DeadlockParams {
        &self.params
    }

    /// The run's totals so far.
    pub fn counts(&self) -> Counts {
        self.counts
    }

    /// The mode of the agent with this id (`Default` for an agent never seen).
    pub fn mode(&self, id: u64) -> Mode {
        self.records
            .get(&id)
            .map_or(Mode::Default, |r| r.status.mode())
    }

    /// The swaps under way, in the order they started.
    pub fn swaps(&self) -> impl ExactSizeIterator<Item = SwapView<'_>> + '_ {
        self.swaps.iter().map(|s| SwapView {
            initiator: s.pair[0],
            partner: s.pair[1],
            held: &s.held,
            plan: &s.plan,
            cells: &s.cells,
            started: s.started,
            deadline: s.deadline,
        })
    }

    /// Takes the mode changes recorded since the last call.
    pub fn take_events(&mut self) -> Vec<ModeChange> {
        std::mem::take(&mut self.events)
    }

    /// One step: from every agent's state, cell, neighbours and planned command (`agents`, ids
    /// unique), the moving obstacles with their motions this step, and the environment, the
    /// directive of each agent, in the order of `agents`.
    ///
    /// Order within the step: swaps that finished or stopped release their agents; detection;
    /// agents in `Deadlock` mode try to start a swap, in increasing id order; then each swap's
    /// commands for this step are computed, free agents that would come too close are held, and
    /// every swap motion is checked in continuous time against its partner, the held agents and
    /// every other body (a failed check against a body that is not held pauses the swap). Errors
    /// only for invalid input.
    pub fn step(
        &mut self,
        step: u64,
        agents: &[AgentInput<'_>],
        obstacles: &[ObstacleInput],
        env: &Environment<'_>,
    ) -> Result<&[Directive], DeadlockError> {
        validate(agents, obstacles, env)?;
        let mut index = HashMap::with_capacity(agents.len());
        for (i, a) in agents.iter().enumerate() {
            if index.insert(a.id, i).is_some() {
                return Err(DeadlockError::DuplicateId(a.id));
            }
        }
        let mut order: Vec<usize> = (0..agents.len()).collect();
        order.sort_by_key(|&i| agents[i].id);
        let frame = Frame {
            agents,
            obstacles,
            env,
            index,
            order,
            step,
        };
        self.directives.clear();
        self.directives.resize(agents.len(), Directive::Keep);
        self.records
            .retain(|id, r| frame.index.contains_key(id) || r.status.claimed());
        for a in agents {
            self.records.entry(a.id).or_default();
        }
        self.settle_swaps(&frame);
        self.detect(&frame);
        self.start_swaps(&frame);
        self.drive_swaps(&frame)?;
        self.records.retain(|id, _| frame.index.contains_key(id));
        Ok(&self.directives)
    }

    fn event(
        &mut self,
        step: u64,
        agent: u64,
        from: Mode,
        to: Mode,
        partner: Option<u64>,
        cause: Cause,
    ) {
        self.events.push(ModeChange {
            step,
            agent,
            from,
            to,
            partner,
            cause,
        });
    }

    /// Sets the status of `id`, recording the change of mode.
    fn set_status(&mut self, step: u64, id: u64, to: Status, partner: Option<u64>, cause: Cause) {
        let Some(r) = self.records.get_mut(&id) else {
            return;
        };
        let from = r.status.mode();
        r.status = to;
        self.event(step, id, from, to.mode(), partner, cause);
    }

    /// Ends `id`'s episode without a swap: back to `Default`, a retry later, or giving up.
    fn end_unresolved(&mut self, step: u64, id: u64, cause: Cause) {
        let (max_attempts, retry) = (self.params.max_attempts, self.params.retry_steps);
        let mut cause = cause;
        let mut to = Status::Free { cooldown: retry };
        if let Some(r) = self.records.get_mut(&id) {
            if r.status.episode() {
                r.attempts += 1;
                self.counts.unresolved += 1;
                match cause {
                    Cause::NoFeasibleSwap => self.counts.unresolved_no_feasible_swap += 1,
                    Cause::WaitedTooLong => self.counts.unresolved_waited_too_long += 1,
                    _ => self.counts.unresolved_swap_stopped += 1,
                }
            }
            r.reset();
            if r.status.gave_up() {
                to = Status::GaveUp;
            } else if r.attempts >= max_attempts {
                to = Status::GaveUp;
                self.counts.gave_up += 1;
                cause = Cause::GaveUp;
            }
        }
        self.set_status(step, id, to, None, cause);
    }

    /// Releases every agent of swap `s` (removing it) with `cause`.
    fn release(&mut self, frame: &Frame<'_, '_>, s: usize, cause: Cause) {
        let swap = self.swaps.remove(s);
        let step = frame.step;
        for (w, &id) in swap.pair.iter().enumerate() {
            let partner = swap.pair[1 - w];
            let Some(r) = self.records.get_mut(&id) else {
                continue;
            };
            r.reset();
            let resume = r.status.resume();
            let open = resume == Resume::Episode;
            if cause == Cause::SwapCompleted || !open {
                if open {
                    self.counts.resolved += 1;
                }
                self.set_status(step, id, resume.status(), Some(partner), cause);
            } else {
                self.end_unresolved(step, id, cause);
                if let Some(e) = self.events.last_mut() {
                    e.partner = Some(partner);
                }
            }
        }
        for &id in &swap.held {
            if let Some(r) = self.records.get_mut(&id) {
                r.reset();
                let to = r.status.resume().status();
                self.set_status(step, id, to, Some(swap.pair[0]), cause);
            }
        }
        if cause == Cause::SwapCompleted {
            self.counts.swaps_completed += 1;
        } else {
            self.counts.swaps_stopped += 1;
        }
        let max_swaps = self.params.max_swaps;
        let spent = self.records.get_mut(&swap.pair[0]).is_some_and(|r| {
            let spent = r.swaps >= max_swaps && !r.status.gave_up();
            if spent {
                r.status = Status::GaveUp;
            }
            spent
        });
        if spent {
            self.counts.gave_up += 1;
            self.event(
                step,
                swap.pair[0],
                Mode::Default,
                Mode::Default,
                None,
                Cause::GaveUp,
            );
        }
    }

    /// Puts `id` into `Hold` for swap `swap` (initiated by `initiator`).
    fn hold(&mut self, step: u64, id: u64, swap: u64, initiator: u64) {
        let Some(r) = self.records.get_mut(&id) else {
            return;
        };
        r.reset();
        let pre_empted = r.status.mode() == Mode::Deadlock;
        if r.status.episode() {
            self.counts.unresolved += 1;
            self.counts.unresolved_pre_empted += 1;
        }
        let cause = if pre_empted {
            Cause::PreEmpted
        } else {
            Cause::Held
        };
        // A pre-empted episode ends: the agent resumes free, as after any episode.
        let resume = match r.status.resume() {
            Resume::Episode => Resume::Free { cooldown: 0 },
            other => other,
        };
        let to = Status::Held { swap, resume };
        self.set_status(step, id, to, Some(initiator), cause);
    }

    /// The indices of a swap's two agents (all members are present after `settle_swaps`).
    fn pair_indices(frame: &Frame<'_, '_>, swap: &Swap) -> Option<[usize; 2]> {
        Some([
            *frame.index.get(&swap.pair[0])?,
            *frame.index.get(&swap.pair[1])?,
        ])
    }
}
