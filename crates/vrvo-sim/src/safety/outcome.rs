//! What one run measures ([`SceneOutcome`]: collisions, the cell guarantee, [`CellViolation`]s,
//! [`AtFault`] collisions with their evidence), and [`run_world`], which measures it.

use glam::DVec2;
use vrvo_dynamics::{Command, StepMotion};
use vrvo_geometry::{EmptyCellReason, GeometryError, StaticObstacle};
use vrvo_planner::Fallback;

use super::{short, ShortAgent, CELL_TOLERANCE};
use crate::{Metrics, Other, SimError, SimEvent, World};

/// An agent-step whose new position is outside the cell its planner reported.
#[derive(Debug, Clone, PartialEq)]
pub struct CellViolation {
    /// The step (from 0).
    pub step: u64,
    /// The agent's index in the scene.
    pub agent: usize,
    /// How far outside (m): the distance to the cell's boundary.
    pub excess: f64,
    /// The position before the step (m).
    pub from: DVec2,
    /// The position after the step (m).
    pub to: DVec2,
    /// The command the agent applied.
    pub command: Command,
    /// Whether the reported cell was degenerate (a point or a segment: the agent held still).
    pub degenerate: bool,
}

impl CellViolation {
    /// Whether the agent held still (it did not move) in a degenerate cell: then it is not the
    /// command that left the cell, but the polygon, snapped at `vrvo_geometry::EPSILON`, that lies
    /// beside the agent's own position.
    pub fn held_still_in_a_degenerate_cell(&self) -> bool {
        self.degenerate && self.from == self.to
    }
}

/// An at-fault collision, with what the agent's planner did in that step: the evidence for its
/// cause.
#[derive(Debug, Clone, PartialEq)]
pub struct AtFault {
    /// The step (from 0).
    pub step: u64,
    /// The agent's index in the scene.
    pub agent: usize,
    /// What it collided with.
    pub other: Other,
    /// Least clearance in the step (m).
    pub clearance: f64,
    /// The agent's velocity at the start of the step (m/s).
    pub velocity: DVec2,
    /// The command it applied.
    pub command: Command,
    /// Its planner's fallback in that step, if any.
    pub fallback: Option<Fallback>,
}

impl AtFault {
    /// Whether the agent was braking because its braking path came too close to a moving
    /// obstacle's (its braking-segment cell was empty): the cause analysed in `docs/results.md`.
    pub fn braking_for_a_moving_obstacle(&self) -> bool {
        self.command == Command::Brake
            && matches!(
                self.fallback,
                Some(Fallback::NoCell(GeometryError::EmptyCell(
                    EmptyCellReason::BrakingPathObstacleTooClose { .. }
                )))
            )
    }
}

/// What one scene measured.
#[derive(Debug, Clone)]
pub struct SceneOutcome {
    /// Its seed.
    pub seed: u64,
    /// The world's metrics at the end.
    pub metrics: Metrics,
    /// Agents, static and moving obstacles in the scene.
    pub counts: (usize, usize, usize),
    /// Agent-steps checked (agents times steps run).
    pub agent_steps: u64,
    /// At-fault collisions with another agent.
    pub at_fault_with_agents: u64,
    /// At-fault collisions with a moving obstacle.
    pub at_fault_with_moving: u64,
    /// Every collision event of the run.
    pub collisions: Vec<SimEvent>,
    /// The at-fault collisions, with the agent's command and fallback.
    pub at_fault: Vec<AtFault>,
    /// Agent-steps whose cell was checked (the planner reported a non-empty cell).
    pub cell_checks: u64,
    /// Agent-steps without a cell (no cell could be built; the agent braked).
    pub cell_less_steps: u64,
    /// Agent-steps that left their cell by more than [`CELL_TOLERANCE`].
    pub cell_violations: Vec<CellViolation>,
    /// The largest distance of a new position outside its cell, violations or not (m).
    pub worst_cell_excess: f64,
    /// Agents within the goal tolerance after each step: entry `k` after step `k + 1`.
    pub arrived_by_step: Vec<usize>,
    /// The agents short of their goals at the end, and why ([`ShortAgent`]).
    pub short: Vec<ShortAgent>,
}

/// Runs `world` until all have arrived or it has taken `steps` steps, checking every agent-step
/// as [`run_scene`] does. `seed` only labels the outcome. The world's agents must not be removed
/// during the run (their ids are their indices).
///
/// [`run_scene`]: super::run_scene
pub fn run_world(world: &mut World, seed: u64, steps: u64) -> Result<SceneOutcome, SimError> {
    let mut outcome = SceneOutcome::start(world, seed);
    let mut best: Vec<short::Best> = world
        .agents()
        .map(|a| short::Best::new(a.position.distance(a.spec.goal)))
        .collect();
    let mut before: Vec<(DVec2, DVec2)> = Vec::with_capacity(world.agents().len());
    while world.step_count() < steps && !world.all_arrived() {
        let step = world.step_count();
        before.clear();
        before.extend(world.agents().map(|a| (a.position, a.velocity)));
        world.step()?;
        outcome
            .arrived_by_step
            .push(world.agents().filter(|a| a.arrived).count());
        for (b, a) in best.iter_mut().zip(world.agents()) {
            b.observe(a.position.distance(a.spec.goal), world.step_count());
        }
        outcome.check_cells(world, &before, step);
        outcome.record_collisions(world, &before, step);
    }
    outcome.metrics = world.metrics();
    let obstacles: Vec<StaticObstacle> = world
        .obstacle_polygons()
        .iter()
        .filter_map(|p| StaticObstacle::new(p).ok())
        .collect();
    outcome.short = short::short_agents(world, seed, &best, &obstacles);
    Ok(outcome)
}

impl SceneOutcome {
    /// The outcome of `world`, labelled `seed`, before its first step: its counts and metrics,
    /// nothing checked yet.
    fn start(world: &World, seed: u64) -> Self {
        SceneOutcome {
            seed,
            metrics: world.metrics(),
            counts: (
                world.agents().len(),
                world.obstacle_polygons().len(),
                world.moving_obstacles().len(),
            ),
            agent_steps: 0,
            at_fault_with_agents: 0,
            at_fault_with_moving: 0,
            collisions: Vec::new(),
            at_fault: Vec::new(),
            cell_checks: 0,
            cell_less_steps: 0,
            cell_violations: Vec::new(),
            worst_cell_excess: 0.0,
            arrived_by_step: Vec::new(),
            short: Vec::new(),
        }
    }

    /// The cell guarantee after step `step`: every agent's new position against the cell its
    /// planner reported (`before`: positions and velocities at the start of the step).
    fn check_cells(&mut self, world: &World, before: &[(DVec2, DVec2)], step: u64) {
        for (k, (a, &(from, _))) in world.agents().zip(before).enumerate() {
            self.agent_steps += 1;
            let cell = &a.report.cell;
            if cell.is_empty() {
                self.cell_less_steps += 1;
                continue;
            }
            self.cell_checks += 1;
            // A differential drive's whole arc must be in the cell (exactly: `stays_in`); how far
            // it strays is measured at 64 instants. The integrators' cells are convex and their
            // steps end where they are furthest, so their new positions say it.
            let arc = matches!(a.motion, StepMotion::Arc { .. });
            let excess = if arc {
                a.motion
                    .sample_positions(64)
                    .filter(|&p| !cell.contains(p, 0.0))
                    .map(|p| cell.boundary_distance(p))
                    .fold(0.0, f64::max)
            } else if cell.contains(a.position, 0.0) {
                0.0
            } else {
                cell.boundary_distance(a.position)
            };
            self.worst_cell_excess = self.worst_cell_excess.max(excess);
            let inside = if arc {
                a.motion.stays_in(cell, CELL_TOLERANCE)
            } else {
                cell.contains(a.position, CELL_TOLERANCE)
            };
            if !inside {
                self.cell_violations.push(CellViolation {
                    step,
                    agent: k,
                    excess,
                    from,
                    to: a.position,
                    command: a.command,
                    degenerate: cell.is_degenerate(),
                });
            }
        }
    }

    /// Takes the world's events of step `step` and records its collisions: counted by kind, and
    /// each at-fault one with the agent's velocity at the start of the step (from `before`), its
    /// command and its fallback.
    fn record_collisions(&mut self, world: &mut World, before: &[(DVec2, DVec2)], step: u64) {
        for e in world.take_events() {
            if let SimEvent::Collision {
                agent,
                other,
                at_fault,
                clearance,
                ..
            } = &e
            {
                match (other, at_fault) {
                    (Other::Agent(_), true) => self.at_fault_with_agents += 1,
                    (Other::MovingObstacle(_), true) => self.at_fault_with_moving += 1,
                    _ => {}
                }
                // Ids are given in order of addition and no agent is removed: the id is the index.
                let k = agent.0 as usize;
                if let (true, Some(a), Some(&(_, velocity))) =
                    (*at_fault, world.agents().nth(k), before.get(k))
                {
                    self.at_fault.push(AtFault {
                        step,
                        agent: k,
                        other: *other,
                        clearance: *clearance,
                        velocity,
                        command: a.command,
                        fallback: a.report.fallback.clone(),
                    });
                }
                self.collisions.push(e);
            }
        }
    }
}
