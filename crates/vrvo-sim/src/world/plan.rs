//! Step 2: every agent plans from the same frozen state.

use std::cell::RefCell;
use std::time::Instant;

use glam::DVec2;
use vrvo_deadlock::{yield_goal, DeadlockParams, YieldAgent};
use vrvo_dynamics::{Command, Limits};
use vrvo_planner::{
    AgentState, Body, Cooperation, Indexed, MovingObstacle, Nearby, Neighbour, SensingError,
    StaticObstacles, Surroundings,
};
use vrvo_vo::AgentKdTree;

use super::{deadlock::resolves_by, slots, Agent, AgentId};
use crate::grid::Grid;
use crate::moving::MovingObstacleState;
use crate::SimError;

/// The state of every agent at the start of a step: what every planner sees. Its buffers are
/// reused from step to step.
#[derive(Default)]
pub(super) struct Frozen {
    /// Every agent as a body, in the world's order.
    pub(super) bodies: Vec<Body>,
    /// Their positions (m), for the indexes.
    pub(super) positions: Vec<DVec2>,
    /// What yielding needs of each.
    pub(super) yields: Vec<Yielding>,
    /// Their ids.
    pub(super) ids: Vec<AgentId>,
    /// The scripted moving obstacles, as planners take them.
    pub(super) moving: Vec<MovingObstacle>,
}

/// An agent as yielding sees it.
#[derive(Clone, Copy, Default)]
pub(super) struct Yielding {
    /// What it planned towards in the last step (m): for a requester, the end of its corridor.
    goal: DVec2,
    /// Whether it resolves deadlocks by yielding.
    pub(super) yields: bool,
    /// Whether it is asking for way (yielding agents only): with
    /// `vrvo_deadlock::YieldParams::requesters_yield`, not while it yields to an outranking
    /// requester (it did last step).
    requesting: bool,
    /// Requests it has made, its priority among requesters.
    requests: u64,
}

impl Frozen {
    /// Freezes the agents and moving obstacles for a step of `dt` (s).
    pub(super) fn refill(
        &mut self,
        pool: Option<&rayon::ThreadPool>,
        agents: &mut [Agent],
        moving: &[MovingObstacleState],
        dt: f64,
        params: Option<&DeadlockParams>,
    ) {
        let n = agents.len();
        let pad = Body {
            position: DVec2::ZERO,
            velocity: DVec2::ZERO,
            radius: 0.0,
            max_accel: 0.0,
            reach: 0.0,
            cooperation: Cooperation::None,
        };
        let bodies = slots(&mut self.bodies, n, pad);
        let positions = slots(&mut self.positions, n, DVec2::ZERO);
        let yields = slots(&mut self.yields, n, Yielding::default());
        let ids = slots(&mut self.ids, n, AgentId(0));
        let freeze = |(a, body, position, yielding, id): (
            &mut Agent,
            &mut Body,
            &mut DVec2,
            &mut Yielding,
            &mut AgentId,
        )| {
            let limits = Limits {
                max_speed: a.spec.max_speed,
                max_accel: a.spec.max_accel,
            };
            let (p, v, r) = (a.position, a.velocity, a.spec.radius);
            *body = Body::new(p, v, r, a.spec.dynamics, limits, a.cooperation, dt);
            *position = p;
            let yields = resolves_by(a, params).yields();
            *yielding = Yielding {
                goal: a.target,
                yields,
                requesting: yields
                    && params.is_some_and(|p| {
                        let yielding = p.yielding(a.spec.dynamics);
                        a.progress.asks_for_way(&yielding, a.target != a.route)
                    }),
                requests: a.progress.requests(),
            };
            *id = a.id;
        };
        match pool {
            Some(pool) => pool.install(|| {
                use rayon::prelude::*;
                (agents, bodies, positions, yields, ids)
                    .into_par_iter()
                    .for_each(freeze)
            }),
            None => {
                let rows = agents
                    .iter_mut()
                    .zip(bodies)
                    .zip(positions)
                    .zip(yields)
                    .zip(ids);
                rows.for_each(|((((a, b), p), y), id)| freeze((a, b, p, y, id)));
            }
        }
        self.moving.clear();
        self.moving.extend(moving.iter().map(|m| MovingObstacle {
            position: m.position,
            velocity: m.velocity,
            radius: m.spec.radius,
            max_accel: m.spec.max_accel,
        }));
    }
}

/// The neighbour indexes over the frozen positions: RVO2's kd-tree for the neighbours by count,
/// a uniform grid for the bodies that could reach a cell (and for the monitor).
#[derive(Default)]
pub(super) struct Index {
    tree: AgentKdTree,
    pub(super) grid: Grid,
    /// The largest radius of any agent (m).
    pub(super) max_radius: f64,
    /// The largest reach of any agent (m).
    max_reach: f64,
}

impl Index {
    /// Builds both indexes over `frozen`, at once on two threads when there is a pool.
    pub(super) fn build(&mut self, frozen: &Frozen, pool: Option<&rayon::ThreadPool>) {
        let bodies = &frozen.bodies;
        self.max_radius = bodies.iter().map(|b| b.radius).fold(0.0, f64::max);
        self.max_reach = bodies.iter().map(|b| b.reach).fold(0.0, f64::max);
        let cell = (2.0 * (self.max_radius + self.max_reach)).max(0.1);
        let (tree, grid) = (&mut self.tree, &mut self.grid);
        let mut build_tree = || tree.build(&frozen.positions);
        let mut build_grid = || grid.build(&frozen.positions, cell);
        match pool {
            Some(pool) => {
                pool.install(|| rayon::join(build_tree, build_grid));
            }
            None => {
                build_tree();
                build_grid();
            }
        }
    }

    /// The kd-tree (tests compare the world's neighbours with a full search of it).
    #[cfg(test)]
    pub(super) fn tree(&self) -> &AgentKdTree {
        &self.tree
    }
}

impl Nearby for Grid {
    fn for_each_near(&self, center: DVec2, range: f64, f: impl FnMut(usize)) {
        Grid::for_each_near(self, center, range, f);
    }
}

/// Shared, read-only inputs of the planning stage.
pub(super) struct Frame<'a> {
    pub(super) frozen: &'a Frozen,
    pub(super) index: &'a Index,
    pub(super) obstacles: &'a StaticObstacles,
    pub(super) dt: f64,
    /// Whether each agent keeps the indices of the bodies its planner was given (deadlock
    /// resolution reads them).
    pub(super) keep_chosen: bool,
    /// Parameters of deadlock resolution (the defaults when it is off), for yielding's.
    pub(super) deadlock: DeadlockParams,
    /// Observation errors, their seed and the step ([`super::World::set_sensing`]).
    pub(super) sensing: Option<(&'a SensingError, u64, u64)>,
}

thread_local! {
    /// This thread's planner inputs: built and used within one agent's planning, so one set per
    /// thread, not per agent.
    static INPUTS: RefCell<Surroundings> = RefCell::new(Surroundings::new());
}

/// Step 2 for one agent: its neighbours from the frozen frame, then its planner.
pub(super) fn plan_agent(i: usize, a: &mut Agent, f: &Frame<'_>) {
    INPUTS.with_borrow_mut(|inputs| plan_with(i, a, f, inputs));
}

/// [`plan_agent`], with the thread's buffers for the planner's inputs.
fn plan_with(i: usize, a: &mut Agent, f: &Frame<'_>, inputs: &mut Surroundings) {
    let me = f.frozen.bodies[i];
    a.plan_ns = 0;
    a.chosen.clear();
    // Its goal is set below, once its neighbours are known (yielding reads them).
    let mut state = AgentState {
        position: a.position,
        velocity: a.velocity,
        radius: a.spec.radius,
        max_speed: a.spec.max_speed,
        max_accel: a.spec.max_accel,
        goal: a.spec.goal,
        heading: a.heading,
        angular_speed: a.angular_speed,
    };
    let (neighbours, moving): (&[Neighbour], &[MovingObstacle]) = if me.cooperation.is_reactive() {
        find_nearest(i, a, f);
        let around = Indexed {
            bodies: &f.frozen.bodies,
            me: Some(i),
            nearest: &a.nearest,
            nearby: &f.index.grid,
            max_radius_reach: f.index.max_radius + f.index.max_reach,
        };
        inputs.complete(&me, a.spec.neighbor_dist, around, &f.frozen.moving);
        if let Some((error, seed, step)) = f.sensing {
            let draw = |k| observation_error(error, [seed, step, a.id.0, k as u64]);
            inputs.observe(&state, a.spec.dynamics, f.dt, error, draw);
        }
        if f.keep_chosen {
            a.chosen.extend_from_slice(inputs.chosen());
        }
        (inputs.neighbours(), inputs.moving())
    } else {
        (&[], &[])
    };
    a.route = match a.guide.as_mut() {
        Some(guide) => guide.target(a.position),
        None => a.spec.goal,
    };
    a.target = if f.frozen.yields[i].yields {
        yielding_target(i, a, f)
    } else {
        a.route
    };
    state.goal = a.target;
    let start = Instant::now();
    let result = a
        .planner
        .plan_into(&state, neighbours, f.obstacles, moving, f.dt, &mut a.report);
    if me.cooperation.is_reactive() {
        a.plan_ns = start.elapsed().as_nanos() as u64;
    }
    match result {
        Ok(command) => a.command = command,
        Err(source) => {
            a.report.reset();
            a.command = Command::Brake;
            a.error = Some(SimError::Plan {
                agent: a.id.0,
                source,
            });
        }
    }
}

/// An observation's (position, velocity) error for the key `[seed, step, observer id, input
/// rank]`: each uniform in the disc of its bound (m, m/s), from a splitmix64 hash of the key.
fn observation_error(bounds: &SensingError, key: [u64; 4]) -> (DVec2, DVec2) {
    fn mix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    let h = key.iter().fold(0u64, |h, &k| mix(h ^ k));
    let unit = |n: u64| (mix(h.wrapping_add(n)) >> 11) as f64 / (1u64 << 53) as f64;
    let in_disc = |bound: f64, n: u64| {
        let (r, a) = (bound * unit(n).sqrt(), std::f64::consts::TAU * unit(n + 1));
        DVec2::new(r * a.cos(), r * a.sin())
    };
    (in_disc(bounds.position, 1), in_disc(bounds.velocity, 3))
}

/// RVO2's neighbours of agent `i`, searched first within a range just beyond the farthest of last
/// step's neighbours where they are now, and again within the whole range if that finds fewer
/// than `max_neighbors`. Last step's `max_neighbors` neighbours are all within that range, so its
/// search fills the list unless the agents changed (one was removed, and an index now names
/// another agent or this one). A search that fills the list within the smaller range gives RVO2's
/// list exactly, ties included: it visits the tree in the same order, skipping only boxes beyond
/// that range, whose agents are farther than the whole list.
fn find_nearest(i: usize, a: &mut Agent, f: &Frame<'_>) {
    let range_sq = a.spec.neighbor_dist * a.spec.neighbor_dist;
    let k = a.nearest.max_neighbors();
    let positions = &f.frozen.positions;
    let p = positions[i];
    let guess_sq = if a.nearest.len() == k {
        // From the bodies rather than the positions: the planner's inputs read the same bodies
        // next, and they are mostly last step's neighbours.
        let bodies = &f.frozen.bodies;
        let distance_sq = |j: usize| {
            bodies
                .get(j)
                .map_or(f64::INFINITY, |b| (p - b.position).length_squared())
        };
        let farthest_sq = a.nearest.indices().map(distance_sq).fold(0.0, f64::max);
        // The query keeps distances strictly below its range: a little beyond the farthest.
        vrvo_planner::just_beyond(farthest_sq).min(range_sq)
    } else {
        range_sq
    };
    f.index.tree.query(positions, i, guess_sq, &mut a.nearest);
    if guess_sq < range_sq && a.nearest.len() < k {
        f.index.tree.query(positions, i, range_sq, &mut a.nearest);
    }
}

/// The goal of a yielding agent: its route, moved out of the corridors of the stuck neighbours
/// that ask for way. A requester's corridor runs to where it plans to go: its target, which for a
/// requester is its route (a requester never yields).
fn yielding_target(i: usize, a: &Agent, f: &Frame<'_>) -> DVec2 {
    let agent = |j: usize| {
        let (b, y) = (&f.frozen.bodies[j], &f.frozen.yields[j]);
        YieldAgent {
            position: b.position,
            radius: b.radius,
            goal: y.goal,
            requesting: y.requesting,
            requests: y.requests,
            id: f.frozen.ids[j].0,
        }
    };
    let others = a
        .nearest
        .indices()
        .filter(|&j| f.frozen.yields[j].yields)
        .map(agent);
    let me = YieldAgent {
        goal: a.route,
        ..agent(i)
    };
    yield_goal(&me, others, &f.deadlock.yielding(a.spec.dynamics))
}
