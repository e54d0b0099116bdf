//! The simulator's engines and one step's velocities: ORCA as RVO2 computes it, or V-RVO or BVC
//! through the world's planners and neighbour rule, every agent from the same frozen state.

use std::cell::RefCell;

use glam::DVec2;
use rayon::prelude::*;
use vrvo_dynamics::{DoubleIntegrator, Dynamics, KinematicState};
use vrvo_planner::{
    AgentState, Body, Bvc, Command, Cooperation, DynamicsKind, Indexed, Limits, Nearby, PlanError,
    StaticObstacles, VRvo,
};
use vrvo_scenario::{AgentSpec, PlannerKind};
use vrvo_vo::{
    compute_new_velocity_shared, obstacle_range_sq, AgentKdTree, AgentNeighbors, ObstacleSet,
    OrcaAgent, OrcaParams,
};

use super::agent::{Agent, CellPlanner};
use super::error::Rvo2Error;

/// The acceleration bound of agent `a` as the cells see it (m/s²): its own
/// ([`super::Simulator::set_agent_max_acceleration`]), or else the world's default agent's
/// (`AgentSpec::default()`), as RVO2 has none; a single integrator uses it only for the stopping
/// distances it keeps from non-reactive obstacles.
fn cell_max_accel(a: &Agent) -> f64 {
    a.max_accel.unwrap_or(AgentSpec::default().max_accel)
}

/// What computes an agent's velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Engine {
    /// RVO2's own computation (`vrvo_vo::compute_new_velocity`) towards the preferred velocity.
    #[default]
    Orca,
    /// V-RVO's planner towards `position + prefVelocity * timeHorizon`.
    Vrvo,
    /// BVC's planner (the cell without the cones) towards the same goal as V-RVO.
    Bvc,
}

impl Engine {
    /// Every engine, in the order the error message lists them.
    pub const ALL: [Engine; 3] = [Engine::Orca, Engine::Vrvo, Engine::Bvc];

    /// The planner this engine runs: the one place the simulator names planner kinds.
    pub fn kind(self) -> PlannerKind {
        match self {
            Engine::Orca => PlannerKind::Orca,
            Engine::Vrvo => PlannerKind::Vrvo,
            Engine::Bvc => PlannerKind::Bvc,
        }
    }

    /// The engine of a planner word (`PlannerKind`'s spelling: `orca`, `vrvo`, `bvc`).
    pub fn parse(word: &str) -> Result<Self, Rvo2Error> {
        let kind = word.parse::<PlannerKind>().ok();
        Self::ALL
            .into_iter()
            .find(|e| Some(e.kind()) == kind)
            .ok_or_else(|| Rvo2Error::UnknownPlanner(word.to_owned()))
    }

    /// Its planner's word: `"orca"`, `"vrvo"` or `"bvc"`.
    pub fn as_str(self) -> &'static str {
        self.kind().as_str()
    }

    /// Whether it plans in cells, which need the obstacles as convex shapes.
    pub fn uses_cells(self) -> bool {
        self != Engine::Orca
    }

    /// Whether an agent goes no faster than its preferred velocity in a step (else up to its
    /// `maxSpeed`).
    pub(super) fn caps_speed_at_preferred(self) -> bool {
        self.uses_cells()
    }
}

/// Why an agent's velocity could not be computed: its index and the message.
pub(super) type AgentError = (usize, String);

/// What a step reads beside the agents: the obstacles, the kd-tree, the threads.
pub(super) struct Step<'a> {
    /// The time step (s).
    pub(super) dt: f64,
    /// The processed obstacles, as RVO2 stores them.
    pub(super) obstacles: &'a ObstacleSet,
    /// The same as convex shapes, for the cells; `Err` with the reason they could not be made.
    pub(super) shapes: Result<&'a StaticObstacles, &'a str>,
    /// The agent kd-tree, built again here.
    pub(super) tree: &'a mut AgentKdTree,
    /// The planning threads, if more than one.
    pub(super) pool: Option<&'a rayon::ThreadPool>,
}

/// Everything a velocity computation reads: the frozen state of the step.
struct Frame<'a> {
    positions: &'a [DVec2],
    velocities: &'a [DVec2],
    radii: &'a [f64],
    /// Whether each agent avoids collisions ([`Agent::cooperating`]).
    cooperating: &'a [bool],
    /// Every agent as the cells' neighbour rule sees it (its reach: how far it can go in this step).
    bodies: &'a [Body],
    /// The largest radius plus reach (m).
    max_radius_reach: f64,
    tree: &'a AgentKdTree,
    obstacles: &'a ObstacleSet,
    shapes: Result<&'a StaticObstacles, &'a str>,
    dt: f64,
}

/// The agent kd-tree as the index of [`vrvo_planner::Surroundings::complete`]: every agent within
/// a range, by RVO2's query into a list that doubles until it holds them all.
struct TreeNear<'a> {
    tree: &'a AgentKdTree,
    positions: &'a [DVec2],
    me: usize,
    found: RefCell<AgentNeighbors>,
}

impl Nearby for TreeNear<'_> {
    fn for_each_near(&self, _: DVec2, range: f64, f: impl FnMut(usize)) {
        let mut found = self.found.borrow_mut();
        loop {
            self.tree
                .query(self.positions, self.me, range * range, &mut found);
            if found.len() < found.max_neighbors() {
                break;
            }
            *found = AgentNeighbors::new(2 * found.max_neighbors().max(8));
        }
        found.indices().for_each(f);
    }
}

/// Agent `i`'s velocity by RVO2's computation towards its preferred velocity, from RVO2's
/// neighbours.
fn orca_velocity(i: usize, a: &mut Agent, f: &Frame<'_>) -> Result<DVec2, AgentError> {
    let p = &a.params;
    f.tree.query(
        f.positions,
        i,
        p.neighbor_dist * p.neighbor_dist,
        &mut a.nearest,
    );
    let range = obstacle_range_sq(p.time_horizon_obst, p.max_speed, p.radius);
    f.obstacles
        .query_neighbors(a.position, range, &mut a.obstacle_neighbors);
    let me = OrcaAgent {
        position: a.position,
        velocity: a.velocity,
        radius: p.radius,
        max_speed: p.max_speed,
        pref_velocity: a.pref_velocity,
    };
    let params = OrcaParams {
        time_horizon: p.time_horizon,
        time_horizon_obst: p.time_horizon_obst,
        time_step: f.dt,
    };
    // Against a neighbour that does not avoid, this agent takes the whole change (a share of 1,
    // as it would against a moving obstacle); against the others, its own share (RVO2: 1/2).
    let others = a.nearest.indices().map(|j| {
        let state = vrvo_vo::AgentState {
            position: f.positions[j],
            velocity: f.velocities[j],
            radius: f.radii[j],
        };
        (state, if f.cooperating[j] { a.share } else { 1.0 })
    });
    compute_new_velocity_shared(
        &me,
        others,
        f.obstacles,
        &a.obstacle_neighbors,
        &params,
        &mut a.lines,
        &mut a.lp,
    )
    .map(|s| s.velocity)
    .map_err(|e| (i, e.to_string()))
}

/// Makes agent `i`'s cell planner from its parameters when it has none.
fn ensure_cell_planner(a: &mut Agent) -> Result<(), PlanError> {
    if a.planner.is_none() {
        let p = a.params;
        let spec = AgentSpec {
            dynamics: a.dynamics(),
            radius: p.radius,
            max_speed: p.max_speed,
            max_accel: cell_max_accel(a),
            planner: a.engine.kind(),
            neighbor_dist: p.neighbor_dist,
            max_neighbors: p.max_neighbors,
            time_horizon: p.time_horizon,
            time_horizon_obst: p.time_horizon_obst,
            ..AgentSpec::default()
        };
        let config = crate::vrvo_config(&spec, None);
        let planner = match a.engine {
            Engine::Bvc => CellPlanner::Bvc(Bvc::new(config)?),
            Engine::Vrvo | Engine::Orca => CellPlanner::Vrvo(VRvo::new(config)?),
        };
        a.planner = Some(planner);
    }
    Ok(())
}

/// Agent `i`'s velocity by its cell planner (V-RVO or BVC) towards `position + prefVelocity *
/// timeHorizon`, from the world's neighbour rule, at no more than its step speed. A double
/// integrator's motion over the step is kept in `new_motion`.
fn cell_velocity(i: usize, a: &mut Agent, f: &Frame<'_>) -> Result<DVec2, AgentError> {
    let p = a.params;
    let shapes = f
        .shapes
        .map_err(|e| (i, format!("obstacle for V-RVO: {e}")))?;
    f.tree.query(
        f.positions,
        i,
        p.neighbor_dist * p.neighbor_dist,
        &mut a.nearest,
    );
    // The world's neighbour rule (`vrvo_planner::Surroundings`): the nearest by count, and every
    // agent that could reach this one's cell within the step, whatever `maxNeighbors` says.
    let near = TreeNear {
        tree: f.tree,
        positions: f.positions,
        me: i,
        found: RefCell::new(std::mem::take(&mut a.reach)),
    };
    let around = Indexed {
        bodies: f.bodies,
        me: Some(i),
        nearest: &a.nearest,
        nearby: &near,
        max_radius_reach: f.max_radius_reach,
    };
    a.inputs
        .complete(&f.bodies[i], p.neighbor_dist, around, &[]);
    a.reach = near.found.into_inner();
    let speed = a.step_speed();
    let goal = if a.pref_velocity.length() > vrvo_planner::MIN_POSITIVE {
        a.position + a.pref_velocity * p.time_horizon
    } else {
        a.position
    };
    let limits = Limits {
        max_speed: speed,
        max_accel: cell_max_accel(a),
    };
    let state = AgentState {
        heading: 0.0,
        angular_speed: 0.0,
        position: a.position,
        velocity: a.velocity,
        radius: p.radius,
        max_speed: limits.max_speed,
        max_accel: limits.max_accel,
        goal,
    };
    let dynamics = a.dynamics();
    let (inputs, report) = (&a.inputs, &mut a.report);
    let planner = match a.planner.as_mut() {
        Some(planner) => planner.planner(),
        None => return Err((i, "no cell planner".into())),
    };
    let command = planner
        .plan_into(
            &state,
            inputs.neighbours(),
            shapes,
            inputs.moving(),
            f.dt,
            report,
        )
        .map_err(|e| (i, e.to_string()))?;
    if dynamics == DynamicsKind::Double {
        // Integrated exactly, as the braking-aware cell assumes (not by RVO2's Euler step).
        let start = KinematicState::new(state.position, state.velocity);
        let motion = DoubleIntegrator
            .motion(&start, &command, &limits, f.dt)
            .map_err(|e| (i, e.to_string()))?;
        let velocity = motion.end_state().velocity;
        a.new_motion = Some(motion);
        return Ok(velocity);
    }
    Ok(match command {
        Command::Velocity(v) => v.clamp_length_max(speed),
        Command::Acceleration(u) => (state.velocity + u * f.dt).clamp_length_max(speed),
        // RVO2's agents have no heading.
        Command::Brake | Command::Unicycle { .. } => DVec2::ZERO,
    })
}

/// Agent `i`'s new velocity (m/s) from the frame, by its engine.
fn velocity(i: usize, a: &mut Agent, f: &Frame<'_>) -> Result<DVec2, AgentError> {
    a.new_motion = None;
    if !a.cooperating {
        // It avoids no one: no neighbours, no lines, its preferred velocity.
        a.nearest.clear();
        a.lines.clear();
        a.obstacle_neighbors.clear();
        return Ok(a.passive_velocity());
    }
    if a.engine == Engine::Orca {
        return orca_velocity(i, a, f);
    }
    ensure_cell_planner(a).map_err(|e| (i, e.to_string()))?;
    cell_velocity(i, a, f)
}

/// The new velocity of every agent (its `new_velocity`), from the current state, in parallel
/// when the step has a pool.
pub(super) fn compute_velocities(agents: &mut [Agent], step: Step<'_>) -> Result<(), AgentError> {
    let Step {
        dt,
        obstacles,
        shapes,
        tree,
        pool,
    } = step;
    let positions: Vec<DVec2> = agents.iter().map(|a| a.position).collect();
    let velocities: Vec<DVec2> = agents.iter().map(|a| a.velocity).collect();
    let radii: Vec<f64> = agents.iter().map(|a| a.params.radius).collect();
    let cooperating: Vec<bool> = agents.iter().map(|a| a.cooperating).collect();
    // The cells' bodies: single or double integrators at the speed of their step, each taking
    // part in avoidance as its planner does (cells, or reciprocal for ORCA), or not at all (a
    // non-cooperating agent, which the cells then see as a moving obstacle at its velocity).
    let bodies: Vec<Body> = agents
        .iter()
        .map(|a| {
            let limits = Limits {
                max_speed: a.step_speed(),
                max_accel: cell_max_accel(a),
            };
            let (p, v, r) = (a.position, a.velocity, a.params.radius);
            let cooperation = if a.cooperating {
                crate::cooperation_of(a.engine.kind())
            } else {
                Cooperation::None
            };
            Body::new(p, v, r, a.dynamics(), limits, cooperation, dt)
        })
        .collect();
    tree.build(&positions);
    let frame = Frame {
        positions: &positions,
        velocities: &velocities,
        radii: &radii,
        cooperating: &cooperating,
        bodies: &bodies,
        max_radius_reach: bodies
            .iter()
            .map(|b| b.radius + b.reach)
            .fold(0.0, f64::max),
        tree,
        obstacles,
        shapes,
        dt,
    };
    let one = |(i, a): (usize, &mut Agent)| -> Result<(), AgentError> {
        let v = velocity(i, a, &frame)?;
        // ORCA checks that its input is finite, not that its arithmetic stays so: with
        // coordinates near f64's range its products overflow.
        if !v.is_finite() {
            return Err((
                i,
                "the new velocity is not finite (coordinates too large?)".into(),
            ));
        }
        a.new_velocity = v;
        Ok(())
    };
    match pool {
        Some(pool) => pool.install(|| agents.par_iter_mut().enumerate().try_for_each(one)),
        None => agents.iter_mut().enumerate().try_for_each(one),
    }
}
