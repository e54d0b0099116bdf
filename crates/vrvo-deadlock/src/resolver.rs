//! The resolver: per-agent modes, detection, the choice of a partner, and the swaps under way.

use std::collections::{BTreeMap, BTreeSet, HashMap, VecDeque};

use glam::DVec2;
use vrvo_dynamics::{Command, StepMotion};
use vrvo_geometry::{bvc, Bounds, Cell, ConstraintSource, Disc, StaticObstacle};

use crate::exec::{at_rest, enter, leg_command, stopping_point, Stage};
use crate::geometry::{
    motion_in_union, motion_segment_distance_lower, point_segment_distance, segment_distance,
    segment_in_union, Capsule,
};
use crate::plan::{Mover, PlanContext, SwapPlan};
use crate::{
    AgentInput, Cause, Counts, DeadlockError, DeadlockParams, Directive, DynamicsKind, Environment,
    Mode, ModeChange, ObstacleInput, SpeedTest, EPSILON,
};

/// A free agent must keep this much more than the radii from a swap's paths, or it is held (m).
pub const GUARD_MARGIN: f64 = 0.01;

/// An agent waiting in `Deadlock` mode tries again every this many steps (planning a swap is the
/// expensive part of the resolver).
pub const WAIT_RETRY_STEPS: u64 = 5;

/// Tolerance of the `touching` test that finds the Voronoi neighbours of a cell (m).
const TOUCH_TOLERANCE: f64 = 1e-7;

/// What the resolver keeps about one agent.
#[derive(Debug, Clone)]
struct Record {
    mode: Mode,
    /// Consecutive stuck steps (instantaneous speed test).
    stuck: u32,
    /// Positions and distances to the goal of the last steps in which it was away from its goal,
    /// at most `detect_steps + 1` (window tests).
    trail: VecDeque<(DVec2, f64)>,
    /// The least distance to its goal before the window, in this stretch away from it (m).
    best_before: f64,
    /// Steps before it may be detected again.
    cooldown: u32,
    /// Steps waited in `Deadlock` mode for the current episode.
    waited: u32,
    /// Episodes that ended without a swap.
    attempts: u32,
    /// Swaps it initiated.
    swaps: u32,
    /// It gave up: never detected again.
    exhausted: bool,
    /// A deadlock episode is open.
    episode: bool,
    /// The swap that claims it (pair or held).
    claimed: Option<u64>,
    /// While waiting: the step of the next attempt.
    next_try: u64,
}

impl Default for Record {
    fn default() -> Self {
        Self {
            mode: Mode::Default,
            stuck: 0,
            trail: VecDeque::new(),
            best_before: f64::INFINITY,
            cooldown: 0,
            waited: 0,
            attempts: 0,
            swaps: 0,
            exhausted: false,
            episode: false,
            claimed: None,
            next_try: 0,
        }
    }
}

impl Record {
    /// Forgets how long it has been stuck.
    fn reset(&mut self) {
        self.stuck = 0;
        self.trail.clear();
        self.best_before = f64::INFINITY;
    }

    /// Adds this step to the window (or empties it when the agent is at its goal).
    fn push(&mut self, position: DVec2, distance: f64, away: bool, len: usize) {
        if !away {
            self.reset();
            return;
        }
        self.trail.push_back((position, distance));
        while self.trail.len() > len {
            if let Some((_, d)) = self.trail.pop_front() {
                self.best_before = self.best_before.min(d);
            }
        }
    }
}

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

/// Inputs of one step, with the lookups built once.
struct Frame<'a, 'b> {
    agents: &'a [AgentInput<'b>],
    obstacles: &'a [ObstacleInput],
    env: &'a Environment<'a>,
    index: HashMap<u64, usize>,
    /// Agent indices in increasing id order.
    order: Vec<usize>,
    step: u64,
}

impl Frame<'_, '_> {
    fn stop(&self, i: usize) -> DVec2 {
        let a = &self.agents[i];
        stopping_point(a.dynamics, &a.state(), a.limits.max_accel)
    }

    fn capsule(&self, i: usize) -> Capsule {
        Capsule {
            a: self.agents[i].position,
            b: self.stop(i),
            radius: self.agents[i].radius,
        }
    }

    fn bounds(&self, range: f64) -> Bounds {
        match self.env.walls {
            Some(w) => Bounds::Workspace(w),
            None => Bounds::Local { half_extent: range },
        }
    }

    fn statics_near(&self, p: DVec2, range: f64) -> Vec<StaticObstacle> {
        self.env
            .static_obstacles
            .iter()
            .filter(|o| o.distance_to_point(p) <= range)
            .cloned()
            .collect()
    }

    fn motion(&self, i: usize, command: &Command) -> Result<StepMotion, DeadlockError> {
        let a = &self.agents[i];
        a.dynamics
            .motion(&a.state(), command, &a.limits, self.env.dt)
            .map_err(|source| DeadlockError::Dynamics {
                agent: a.id,
                source,
            })
    }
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

fn validate(
    agents: &[AgentInput<'_>],
    obstacles: &[ObstacleInput],
    env: &Environment<'_>,
) -> Result<(), DeadlockError> {
    if !(env.dt.is_finite() && env.dt > 0.0) {
        return Err(DeadlockError::BadParameter {
            what: "dt",
            value: env.dt,
        });
    }
    let n = agents.len();
    for a in agents {
        for (what, v) in [
            ("position", a.position),
            ("velocity", a.velocity),
            ("goal", a.goal),
        ] {
            if !v.is_finite() {
                return Err(DeadlockError::NonFinite { what, agent: a.id });
            }
        }
        if let Command::Velocity(v) | Command::Acceleration(v) = a.command {
            if !v.is_finite() {
                return Err(DeadlockError::NonFinite {
                    what: "command",
                    agent: a.id,
                });
            }
        }
        for (what, v) in [
            ("radius", a.radius),
            ("max_speed", a.limits.max_speed),
            ("max_accel", a.limits.max_accel),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(DeadlockError::NotPositive {
                    what,
                    agent: a.id,
                    value: v,
                });
            }
        }
        if let Some(&index) = a.neighbours.iter().find(|&&j| j >= n) {
            return Err(DeadlockError::BadNeighbour {
                agent: a.id,
                index,
                count: n,
            });
        }
    }
    for o in obstacles {
        if !(o.position.is_finite() && o.velocity.is_finite()) {
            return Err(DeadlockError::NonFinite {
                what: "moving obstacle state",
                agent: u64::MAX,
            });
        }
        for (what, v) in [
            ("moving obstacle radius", o.radius),
            ("moving obstacle max_accel", o.max_accel),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(DeadlockError::NotPositive {
                    what,
                    agent: u64::MAX,
                    value: v,
                });
            }
        }
    }
    Ok(())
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
        self.records.get(&id).map_or(Mode::Default, |r| r.mode)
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
            .retain(|id, r| frame.index.contains_key(id) || r.claimed.is_some());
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

    /// Sets the mode of `id`, recording the change.
    fn set_mode(&mut self, step: u64, id: u64, to: Mode, partner: Option<u64>, cause: Cause) {
        let from = self.records.get(&id).map_or(Mode::Default, |r| r.mode);
        if let Some(r) = self.records.get_mut(&id) {
            r.mode = to;
        }
        self.event(step, id, from, to, partner, cause);
    }

    /// Ends `id`'s episode without a swap: back to `Default`, a retry later, or giving up.
    fn end_unresolved(&mut self, step: u64, id: u64, cause: Cause) {
        let (max_attempts, retry) = (self.params.max_attempts, self.params.retry_steps);
        let mut cause = cause;
        if let Some(r) = self.records.get_mut(&id) {
            if r.episode {
                r.episode = false;
                r.attempts += 1;
                self.counts.unresolved += 1;
                match cause {
                    Cause::NoFeasibleSwap => self.counts.unresolved_no_feasible_swap += 1,
                    Cause::WaitedTooLong => self.counts.unresolved_waited_too_long += 1,
                    _ => self.counts.unresolved_swap_stopped += 1,
                }
            }
            r.cooldown = retry;
            r.reset();
            if r.attempts >= max_attempts && !r.exhausted {
                r.exhausted = true;
                self.counts.gave_up += 1;
                cause = Cause::GaveUp;
            }
        }
        self.set_mode(step, id, Mode::Default, None, cause);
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
            r.claimed = None;
            r.reset();
            let open = r.episode;
            if cause == Cause::SwapCompleted || !open {
                if open {
                    r.episode = false;
                    self.counts.resolved += 1;
                }
                self.set_mode(step, id, Mode::Default, Some(partner), cause);
            } else {
                self.end_unresolved(step, id, cause);
                if let Some(e) = self.events.last_mut() {
                    e.partner = Some(partner);
                }
            }
        }
        for &id in &swap.held {
            if let Some(r) = self.records.get_mut(&id) {
                r.claimed = None;
                r.reset();
                self.set_mode(step, id, Mode::Default, Some(swap.pair[0]), cause);
            }
        }
        if cause == Cause::SwapCompleted {
            self.counts.swaps_completed += 1;
        } else {
            self.counts.swaps_stopped += 1;
        }
        let max_swaps = self.params.max_swaps;
        let spent = self.records.get_mut(&swap.pair[0]).is_some_and(|r| {
            let spent = r.swaps >= max_swaps && !r.exhausted;
            r.exhausted |= spent;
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

    /// Swaps that finished, stopped, lost an agent, or ran out of time.
    fn settle_swaps(&mut self, frame: &Frame<'_, '_>) {
        let mut s = 0;
        while s < self.swaps.len() {
            let swap = &self.swaps[s];
            let members = swap.pair.iter().chain(&swap.held);
            if members.clone().any(|id| !frame.index.contains_key(id)) {
                self.release(frame, s, Cause::Aborted);
                continue;
            }
            let Some(pair) = Self::pair_indices(frame, swap) else {
                s += 1;
                continue;
            };
            let rest = pair
                .iter()
                .all(|&i| at_rest(frame.agents[i].dynamics, frame.agents[i].velocity));
            match swap.stage {
                Stage::Finished => {
                    self.release(frame, s, Cause::SwapCompleted);
                    continue;
                }
                Stage::Stopping { cause } if rest => {
                    self.release(frame, s, cause);
                    continue;
                }
                Stage::Stopping { .. } => {}
                _ if frame.step >= swap.deadline => {
                    self.swaps[s].stage = Stage::Stopping {
                        cause: Cause::TimedOut,
                    };
                }
                _ => {}
            }
            s += 1;
        }
    }

    /// Detection, and the end of episodes whose agent moved on.
    fn detect(&mut self, frame: &Frame<'_, '_>) {
        let p = self.params;
        let k = p.detect_steps as usize;
        for &i in &frame.order {
            let a = &frame.agents[i];
            let Some(r) = self.records.get_mut(&a.id) else {
                continue;
            };
            if !a.takes_part {
                r.reset();
                continue;
            }
            if r.claimed.is_some() {
                continue;
            }
            let away = a.position.distance(a.goal) >= p.eps_p;
            let on_boundary =
                !a.cell.is_empty() && a.cell.boundary_distance(a.position) <= p.boundary_tolerance;
            // Slow for the whole window (`detected`), and still slow (`still`, for an agent that
            // waits in `Deadlock` mode): by the speed itself (the paper's test), or by the mean
            // speed over the window.
            let test = match a.dynamics {
                DynamicsKind::Single => p.single_integrator_test,
                DynamicsKind::Double => p.double_integrator_test,
            };
            let (detected, still) = match test {
                SpeedTest::Instantaneous => {
                    let slow = a.velocity.length() <= p.eps_v;
                    r.stuck = if away && slow { r.stuck + 1 } else { 0 };
                    (r.stuck as usize >= k, away && slow)
                }
                SpeedTest::WindowMean | SpeedTest::NoProgress => {
                    let k = if test == SpeedTest::NoProgress {
                        p.progress_steps as usize
                    } else {
                        k
                    };
                    r.push(a.position, a.position.distance(a.goal), away, k + 1);
                    let budget = p.eps_v * k as f64 * frame.env.dt;
                    let within = match (r.trail.front(), r.trail.back()) {
                        (Some(first), Some(last)) if r.trail.len() == k + 1 => {
                            Some(if test == SpeedTest::WindowMean {
                                first.0.distance(last.0) <= budget
                            } else {
                                let best =
                                    r.trail.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
                                let before = r.best_before.min(first.1);
                                before - best <= budget
                            })
                        }
                        _ => None,
                    };
                    (within == Some(true), away && within != Some(false))
                }
            };
            let change = match r.mode {
                Mode::Deadlock if !still => {
                    r.episode = false;
                    r.reset();
                    self.counts.cleared += 1;
                    Some((Mode::Default, Cause::Cleared))
                }
                Mode::Deadlock => None,
                // Only a swap holds an agent; one left over is released quietly.
                Mode::Hold => {
                    r.mode = Mode::Default;
                    None
                }
                Mode::Default if r.exhausted => None,
                Mode::Default if r.cooldown > 0 => {
                    r.cooldown -= 1;
                    r.reset();
                    None
                }
                Mode::Default if detected && on_boundary => {
                    r.waited = 0;
                    r.next_try = frame.step;
                    r.episode = true;
                    self.counts.detected += 1;
                    Some((Mode::Deadlock, Cause::Detected))
                }
                Mode::Default => None,
            };
            if let Some((to, cause)) = change {
                self.set_mode(frame.step, a.id, to, None, cause);
            }
        }
    }

    /// Agents in `Deadlock` mode without a swap try to start one, lowest id first.
    fn start_swaps(&mut self, frame: &Frame<'_, '_>) {
        for &i in &frame.order {
            let id = frame.agents[i].id;
            let step = frame.step;
            let waiting = self.records.get(&id).is_some_and(|r| {
                r.mode == Mode::Deadlock && r.claimed.is_none() && r.next_try <= step
            });
            if !waiting {
                continue;
            }
            match self.try_start(frame, i) {
                Attempt::Started => {}
                Attempt::Wait { counted } => {
                    let max_wait = self.params.max_wait_steps;
                    let over = self.records.get_mut(&id).is_some_and(|r| {
                        r.waited += if counted { WAIT_RETRY_STEPS as u32 } else { 0 };
                        r.next_try = step + WAIT_RETRY_STEPS;
                        r.waited > max_wait
                    });
                    if over {
                        self.end_unresolved(frame.step, id, Cause::WaitedTooLong);
                    }
                }
                Attempt::Infeasible => self.end_unresolved(frame.step, id, Cause::NoFeasibleSwap),
            }
        }
    }

    /// The Voronoi neighbours `N̄` of agent `i` (indices): the agents whose half-plane carries part
    /// of the boundary of its buffered Voronoi cell among its neighbours, at their positions now.
    fn voronoi(&self, frame: &Frame<'_, '_>, i: usize) -> Option<Vec<usize>> {
        let a = &frame.agents[i];
        let mut nbs: Vec<usize> = a.neighbours.iter().copied().filter(|&j| j != i).collect();
        nbs.sort_unstable();
        nbs.dedup();
        let discs: Vec<Disc> = nbs
            .iter()
            .map(|&j| Disc::new(frame.agents[j].position, frame.agents[j].radius))
            .collect();
        let range = self.params.plan_range;
        let cell = bvc(
            &Disc::new(a.position, a.radius),
            &discs,
            &frame.statics_near(a.position, range),
            &frame.bounds(range),
        )
        .ok()?;
        let mut out: Vec<usize> = cell
            .touching(TOUCH_TOLERANCE)
            .filter_map(|s| match s {
                ConstraintSource::Neighbour(n) => nbs.get(n).copied(),
                _ => None,
            })
            .collect();
        out.sort_unstable();
        out.dedup();
        Some(out)
    }

    fn mover(frame: &Frame<'_, '_>, i: usize) -> Mover {
        let a = &frame.agents[i];
        Mover {
            radius: a.radius,
            limits: a.limits,
            dynamics: a.dynamics,
        }
    }

    /// What a swap of `i` and `k` must keep clear of, from where everyone stops if braking now.
    fn context(&self, frame: &Frame<'_, '_>, i: usize, k: usize) -> Option<PlanContext> {
        let start = [frame.stop(i), frame.stop(k)];
        let movers = [Self::mover(frame, i), Self::mover(frame, k)];
        if start[0].distance(start[1]) < movers[0].radius + movers[1].radius - EPSILON {
            return None;
        }
        let m = 0.5 * (start[0] + start[1]);
        let range = self.params.plan_range;
        let statics = frame.statics_near(m, range);
        let bounds = frame.bounds(range);
        let cell = |me: usize, other: usize, at: DVec2| {
            let discs: Vec<Disc> = frame.agents[me]
                .neighbours
                .iter()
                .filter(|&&j| j != me && j != other)
                .map(|&j| Disc::new(frame.stop(j), frame.agents[j].radius))
                .collect();
            bvc(
                &Disc::new(at, frame.agents[me].radius),
                &discs,
                &statics,
                &bounds,
            )
            .ok()
        };
        let cells = [cell(i, k, start[0])?, cell(k, i, start[1])?];
        let mut others: Vec<Capsule> = (0..frame.agents.len())
            .filter(|&j| j != i && j != k)
            .map(|j| frame.capsule(j))
            .collect();
        others.extend(frame.obstacles.iter().map(|o| Capsule {
            a: o.position,
            b: o.position + o.velocity * o.velocity.length() / (2.0 * o.max_accel),
            radius: o.radius,
        }));
        others.retain(|c| point_segment_distance(m, c.a, c.b) <= range + c.radius);
        Some(PlanContext {
            movers,
            start,
            cells,
            others,
            statics,
            walls: frame.env.walls,
            dt: frame.env.dt,
            rotation_vertices: self.params.rotation_vertices,
        })
    }

    /// Agent `i` (in `Deadlock` mode) tries its Voronoi neighbours, closest to its goal direction
    /// first.
    fn try_start(&mut self, frame: &Frame<'_, '_>, i: usize) -> Attempt {
        let a = &frame.agents[i];
        let Some(vor_i) = self.voronoi(frame, i) else {
            return Attempt::Infeasible;
        };
        let goal_dir = a.goal - a.position;
        let (mut blocked, mut moving) = (false, false);
        let mut candidates: Vec<(f64, u64, usize)> = Vec::new();
        for &j in &vor_i {
            let b = &frame.agents[j];
            let Some(r) = self.records.get(&b.id) else {
                continue;
            };
            if !b.takes_part || r.exhausted {
                continue;
            }
            let angle = angle_between(goal_dir, b.position - a.position);
            if angle > self.params.max_goal_angle {
                continue;
            }
            if r.claimed.is_some() {
                blocked = true;
                continue;
            }
            if b.velocity.length() > self.params.eps_v {
                moving = true;
                continue;
            }
            candidates.push((angle, b.id, j));
        }
        candidates.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        for &(_, _, k) in &candidates {
            let Some(ctx) = self.context(frame, i, k) else {
                continue;
            };
            let Some(plan) = ctx.best() else {
                continue;
            };
            let zone = ctx.zone(&plan);
            // Held: the Voronoi neighbours of both (the paper), and every other agent that takes
            // part and could not stop clear of the swap's paths.
            let vor_k = self.voronoi(frame, k).unwrap_or_default();
            let mut held: BTreeSet<usize> = vor_i
                .iter()
                .chain(&vor_k)
                .copied()
                .filter(|&j| j != i && j != k && frame.agents[j].takes_part)
                .collect();
            for j in 0..frame.agents.len() {
                if j != i && j != k && frame.agents[j].takes_part {
                    let c = frame.capsule(j);
                    if zone.iter().any(|z| !z.clear_of(&c)) {
                        held.insert(j);
                    }
                }
            }
            // Claims: lower ids first, swaps under way first.
            let conflict = std::iter::once(k).chain(held.iter().copied()).any(|j| {
                let b = &frame.agents[j];
                self.records.get(&b.id).is_some_and(|r| {
                    r.claimed.is_some() || (r.mode == Mode::Deadlock && b.id < a.id)
                })
            }) || self
                .swaps
                .iter()
                .any(|s| s.zone.iter().any(|z| zone.iter().any(|y| !z.clear_of(y))));
            if conflict {
                return Attempt::Wait { counted: false };
            }
            let steps = ctx.steps(&plan);
            self.start(frame, i, k, ctx, plan, zone, held, steps);
            return Attempt::Started;
        }
        if blocked || moving {
            Attempt::Wait { counted: !blocked }
        } else {
            Attempt::Infeasible
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn start(
        &mut self,
        frame: &Frame<'_, '_>,
        i: usize,
        k: usize,
        ctx: PlanContext,
        plan: SwapPlan,
        zone: Vec<Capsule>,
        held: BTreeSet<usize>,
        steps: u64,
    ) {
        let id = self.next_swap;
        self.next_swap += 1;
        let (ia, ka) = (&frame.agents[i], &frame.agents[k]);
        let dt = frame.env.dt;
        let rest = at_rest(ia.dynamics, ia.velocity) && at_rest(ka.dynamics, ka.velocity);
        let stage = if rest {
            Stage::Moving {
                phase: 0,
                leg: None,
            }
        } else {
            Stage::Settling
        };
        let budget = self.params.timeout_factor * steps as f64 + self.params.timeout_margin / dt;
        let deadline = frame.step + budget.ceil() as u64 + 1;
        let step = frame.step;
        if let Some(r) = self.records.get_mut(&ia.id) {
            r.claimed = Some(id);
            r.swaps += 1;
        }
        self.event(
            step,
            ia.id,
            Mode::Deadlock,
            Mode::Deadlock,
            Some(ka.id),
            Cause::SwapStarted,
        );
        if let Some(r) = self.records.get_mut(&ka.id) {
            r.claimed = Some(id);
        }
        self.set_mode(step, ka.id, Mode::Deadlock, Some(ia.id), Cause::SwapStarted);
        let mut held_ids = Vec::with_capacity(held.len());
        for j in held {
            let hid = frame.agents[j].id;
            self.hold(step, hid, id, ia.id);
            held_ids.push(hid);
        }
        self.counts.swaps_started += 1;
        self.swaps.push(Swap {
            id,
            pair: [ia.id, ka.id],
            movers: ctx.movers,
            held: held_ids,
            plan,
            cells: ctx.cells,
            zone,
            stage,
            started: step,
            deadline,
        });
    }

    /// Puts `id` into `Hold` for swap `swap` (initiated by `initiator`).
    fn hold(&mut self, step: u64, id: u64, swap: u64, initiator: u64) {
        let Some(r) = self.records.get_mut(&id) else {
            return;
        };
        r.claimed = Some(swap);
        r.reset();
        let pre_empted = r.mode == Mode::Deadlock;
        if pre_empted && r.episode {
            r.episode = false;
            self.counts.unresolved += 1;
            self.counts.unresolved_pre_empted += 1;
        }
        let cause = if pre_empted {
            Cause::PreEmpted
        } else {
            Cause::Held
        };
        self.set_mode(step, id, Mode::Hold, Some(initiator), cause);
    }

    /// The indices of a swap's two agents (all members are present after `settle_swaps`).
    fn pair_indices(frame: &Frame<'_, '_>, swap: &Swap) -> Option<[usize; 2]> {
        Some([
            *frame.index.get(&swap.pair[0])?,
            *frame.index.get(&swap.pair[1])?,
        ])
    }

    /// This step of every swap: commands, guards, continuous-time checks, directives.
    fn drive_swaps(&mut self, frame: &Frame<'_, '_>) -> Result<(), DeadlockError> {
        let dt = frame.env.dt;
        // Commands of the two agents, and Hold for the held ones.
        for swap in &mut self.swaps {
            let Some(pair) = Self::pair_indices(frame, swap) else {
                continue;
            };
            let states = pair.map(|i| frame.agents[i].state());
            let rest = pair
                .iter()
                .all(|&i| at_rest(frame.agents[i].dynamics, frame.agents[i].velocity));
            let positions = [states[0].position, states[1].position];
            match swap.stage {
                Stage::Settling if rest => {
                    swap.stage = enter(&swap.plan, &swap.movers, 0, positions, dt);
                }
                Stage::Paused { phase } if rest => {
                    swap.stage = enter(&swap.plan, &swap.movers, phase, positions, dt);
                }
                Stage::Moving { phase, leg: None } => {
                    swap.stage = enter(&swap.plan, &swap.movers, phase, positions, dt);
                }
                _ => {}
            }
            let cmd = match swap.stage {
                Stage::Moving {
                    phase,
                    leg: Some(leg),
                } => match swap.plan.waypoints.get(phase) {
                    Some(to) => [
                        leg_command(&swap.movers[0], &states[0], &leg, to[0], dt, 0),
                        leg_command(&swap.movers[1], &states[1], &leg, to[1], dt, 1),
                    ],
                    None => [Command::Brake, Command::Brake],
                },
                Stage::Settling => [Command::Brake, Command::Brake],
                _ => [Command::Brake, Command::Brake],
            };
            for (w, &i) in pair.iter().enumerate() {
                self.directives[i] = Directive::Swap(cmd[w]);
            }
            for id in &swap.held {
                if let Some(&h) = frame.index.get(id) {
                    self.directives[h] = Directive::Hold;
                }
            }
        }
        // Guards: a free agent that takes part and would not stop clear of a swap's paths is held.
        for s in 0..self.swaps.len() {
            let (swap_id, initiator) = (self.swaps[s].id, self.swaps[s].pair[0]);
            for &j in &frame.order {
                let b = &frame.agents[j];
                let free =
                    b.takes_part && self.records.get(&b.id).is_some_and(|r| r.claimed.is_none());
                if !free {
                    continue;
                }
                let motion = frame.motion(j, &self.directives[j].apply(b.command))?;
                let end = motion.end_state();
                let stop = stopping_point(b.dynamics, &end, b.limits.max_accel);
                let intrudes = self.swaps[s].zone.iter().any(|z| {
                    let reach = z.radius + b.radius + GUARD_MARGIN;
                    let along = match motion {
                        StepMotion::Linear { start, .. } => {
                            segment_distance(start, end.position, z.a, z.b)
                        }
                        _ => motion_segment_distance_lower(&motion, z.a, z.b),
                    };
                    along < reach || segment_distance(end.position, stop, z.a, z.b) < reach
                });
                if intrudes {
                    self.hold(frame.step, b.id, swap_id, initiator);
                    self.swaps[s].held.push(b.id);
                    self.directives[j] = Directive::Hold;
                }
            }
        }
        // Continuous-time checks of every swap motion against everything else's motion.
        let motions = frame
            .agents
            .iter()
            .enumerate()
            .map(|(j, b)| frame.motion(j, &self.directives[j].apply(b.command)))
            .collect::<Result<Vec<StepMotion>, DeadlockError>>()?;
        let clear = |m: &StepMotion, r: f64, o: &StepMotion, ro: f64| {
            m.closest_approach(o).0 >= r + ro - EPSILON
        };
        // Where each body goes if it brakes after this step (a swap that pauses or stops brakes
        // its agents with `Command::Brake`, straight back along their legs).
        let after: Vec<Capsule> = frame
            .agents
            .iter()
            .zip(&motions)
            .map(|(b, m)| {
                let end = m.end_state();
                Capsule {
                    a: end.position,
                    b: stopping_point(b.dynamics, &end, b.limits.max_accel),
                    radius: b.radius,
                }
            })
            .collect();
        let obstacles_after: Vec<Capsule> = frame
            .obstacles
            .iter()
            .map(|o| {
                let end = o.motion.end_state();
                Capsule {
                    a: end.position,
                    b: end.position + end.velocity * end.velocity.length() / (2.0 * o.max_accel),
                    radius: o.radius,
                }
            })
            .collect();
        for swap in &mut self.swaps {
            let Some(pair) = Self::pair_indices(frame, swap) else {
                continue;
            };
            let Stage::Moving {
                phase,
                leg: Some(mut leg),
            } = swap.stage
            else {
                if matches!(swap.stage, Stage::Paused { .. }) {
                    self.counts.pause_steps += 1;
                }
                continue;
            };
            let pm = [motions[pair[0]], motions[pair[1]]];
            let radii = [frame.agents[pair[0]].radius, frame.agents[pair[1]].radius];
            let brake_after = |w: usize| after[pair[w]];
            let ours = [brake_after(0), brake_after(1)];
            let held: Vec<usize> = swap
                .held
                .iter()
                .filter_map(|id| frame.index.get(id).copied())
                .collect();
            let own_ok = clear(&pm[0], radii[0], &pm[1], radii[1])
                && ours[0].clear_of(&ours[1])
                && (0..2).all(|w| {
                    motion_in_union(&swap.cells, &pm[w], EPSILON)
                        && segment_in_union(&swap.cells, ours[w].a, ours[w].b, EPSILON)
                })
                && held.iter().all(|&h| {
                    (0..2).all(|w| {
                        clear(&pm[w], radii[w], &motions[h], frame.agents[h].radius)
                            && ours[w].clear_of(&after[h])
                    })
                });
            let others_ok = (0..frame.agents.len())
                .filter(|j| !pair.contains(j) && !held.contains(j))
                .all(|j| {
                    (0..2).all(|w| {
                        clear(&pm[w], radii[w], &motions[j], frame.agents[j].radius)
                            && ours[w].clear_of(&after[j])
                    })
                })
                && frame.obstacles.iter().zip(&obstacles_after).all(|(o, oa)| {
                    (0..2).all(|w| {
                        clear(&pm[w], radii[w], &o.motion, o.radius) && ours[w].clear_of(oa)
                    })
                });
            if own_ok && others_ok {
                leg.done += 1;
                swap.stage = if leg.done < leg.profile.steps {
                    Stage::Moving {
                        phase,
                        leg: Some(leg),
                    }
                } else if phase + 1 < swap.plan.waypoints.len() {
                    Stage::Moving {
                        phase: phase + 1,
                        leg: None,
                    }
                } else {
                    Stage::Finished
                };
                continue;
            }
            swap.stage = if own_ok {
                self.counts.pause_steps += 1;
                Stage::Paused { phase }
            } else {
                Stage::Stopping {
                    cause: Cause::Aborted,
                }
            };
            for &i in &pair {
                self.directives[i] = Directive::Swap(Command::Brake);
            }
        }
        Ok(())
    }
}
