//! The figures of a suite summed over its scenes: [`SuiteSummary`] and [`summarise`].

use std::collections::BTreeMap;

use super::SceneOutcome;

/// The figures of a suite, summed over its scenes.
#[derive(Debug, Clone, Default)]
pub struct SuiteSummary {
    /// Scenes run.
    pub scenes: usize,
    /// Scenes in which every agent arrived.
    pub all_arrived: usize,
    /// Agents over all scenes.
    pub agents: usize,
    /// Agents within the goal tolerance at the end of their scene.
    pub arrived: usize,
    /// Scenes with static obstacles, and with moving obstacles.
    pub scenes_with_obstacles: (usize, usize),
    /// Agent-steps checked.
    pub agent_steps: u64,
    /// Agent–agent collision pair-steps.
    pub collisions: u64,
    /// At-fault collisions (agents and moving obstacles).
    pub at_fault: u64,
    /// Agent–static-obstacle collision pair-steps.
    pub obstacle_collisions: u64,
    /// Agent–moving-obstacle collision pair-steps, of which at fault: `at_fault_with_moving`.
    pub moving_obstacle_collisions: u64,
    /// At-fault collisions with moving obstacles.
    pub at_fault_with_moving: u64,
    /// At-fault collisions with other agents.
    pub at_fault_with_agents: u64,
    /// Least agent–agent clearance over all scenes (m).
    pub min_clearance: Option<f64>,
    /// Least agent–obstacle clearance (static or moving) over all scenes (m).
    pub min_obstacle_clearance: Option<f64>,
    /// Agent-steps whose cell was checked, and those without a cell.
    pub cell_checks: u64,
    /// Agent-steps without a cell.
    pub cell_less_steps: u64,
    /// Agent-steps that left their cell.
    pub cell_violations: u64,
    /// Of those, the ones in which the agent held still in a degenerate cell
    /// ([`CellViolation::held_still_in_a_degenerate_cell`]).
    ///
    /// [`CellViolation::held_still_in_a_degenerate_cell`]:
    /// super::CellViolation::held_still_in_a_degenerate_cell
    pub cell_violations_holding_still: u64,
    /// The largest excess of a new position outside its cell (m).
    pub worst_cell_excess: f64,
    /// Fallbacks by kind over all scenes.
    pub fallbacks: BTreeMap<vrvo_planner::FallbackKind, u64>,
    /// At-fault collisions in which the agent was braking because its braking path came too close
    /// to a moving obstacle's ([`AtFault::braking_for_a_moving_obstacle`]).
    ///
    /// [`AtFault::braking_for_a_moving_obstacle`]: super::AtFault::braking_for_a_moving_obstacle
    pub at_fault_braking_for_moving: u64,
    /// Seeds of the scenes with an at-fault collision.
    pub at_fault_seeds: Vec<u64>,
    /// Seeds of the scenes with any collision (agents or obstacles).
    pub collision_seeds: Vec<u64>,
    /// Seeds of the scenes with a cell violation.
    pub cell_violation_seeds: Vec<u64>,
}

fn min_opt(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

impl SuiteSummary {
    /// Adds a scene's outcome.
    pub fn add(&mut self, o: &SceneOutcome) {
        let m = &o.metrics;
        self.scenes += 1;
        self.all_arrived += usize::from(m.all_arrived);
        self.agents += o.counts.0;
        self.arrived += m.arrived;
        self.scenes_with_obstacles.0 += usize::from(o.counts.1 > 0);
        self.scenes_with_obstacles.1 += usize::from(o.counts.2 > 0);
        self.agent_steps += o.agent_steps;
        self.collisions += m.collisions;
        self.at_fault += m.at_fault_collisions;
        self.obstacle_collisions += m.obstacle_collisions;
        self.moving_obstacle_collisions += m.moving_obstacle_collisions;
        self.at_fault_with_moving += o.at_fault_with_moving;
        self.at_fault_with_agents += o.at_fault_with_agents;
        self.min_clearance = min_opt(self.min_clearance, m.min_clearance_m);
        self.min_obstacle_clearance =
            min_opt(self.min_obstacle_clearance, m.min_obstacle_clearance_m);
        self.cell_checks += o.cell_checks;
        self.cell_less_steps += o.cell_less_steps;
        self.cell_violations += o.cell_violations.len() as u64;
        self.cell_violations_holding_still += o
            .cell_violations
            .iter()
            .filter(|v| v.held_still_in_a_degenerate_cell())
            .count() as u64;
        self.worst_cell_excess = self.worst_cell_excess.max(o.worst_cell_excess);
        for (k, v) in &m.fallbacks_by_kind {
            *self.fallbacks.entry(*k).or_default() += v;
        }
        self.at_fault_braking_for_moving += o
            .at_fault
            .iter()
            .filter(|a| a.braking_for_a_moving_obstacle())
            .count() as u64;
        if m.at_fault_collisions > 0 {
            self.at_fault_seeds.push(o.seed);
        }
        if m.collisions + m.obstacle_collisions + m.moving_obstacle_collisions > 0 {
            self.collision_seeds.push(o.seed);
        }
        if !o.cell_violations.is_empty() {
            self.cell_violation_seeds.push(o.seed);
        }
    }
}

/// The summary of outcomes.
pub fn summarise(outcomes: &[SceneOutcome]) -> SuiteSummary {
    let mut s = SuiteSummary::default();
    for o in outcomes {
        s.add(o);
    }
    s
}
