//! The pure buffered-Voronoi-cell controller of Zhou et al. (2017), as an ablation.

use vrvo_dynamics::{plan_with_rollout, KinematicState, Limits};
use vrvo_geometry::{braking_disc_cell_into, bvc_into, Disc};

use crate::drive::braking_disc;
use crate::drive_in_cell;
use crate::types::{record_cell, start_call};
use crate::work::with_work;
use crate::{
    AgentState, Command, Cooperation, DynamicsKind, Fallback, MovingObstacle, Neighbour, PlanError,
    PlanReport, Planner, StaticObstacles, VRvoConfig, EPSILON,
};

/// The BVC controller (Zhou et al. 2017): head for the point of the cell closest to the goal.
///
/// It uses no velocity information, so it shows what V-RVO's RVO superposition adds. Moving
/// obstacles count as neighbours. Single integrator: the fast speed rule towards the point (or the
/// paper's rule, from `config.speed_rule`). Double integrator: the braking-aware plan towards it,
/// with the rollout check, else brake. Uses `dynamics`, `speed_rule`, `braking_horizon`, `bounds`
/// and `obstacle_range` of the [`VRvoConfig`].
///
/// The cell is buffered by the radius plus [`BVC_MARGIN`]: BVC stops on the cell's boundary, and
/// the cell's polygon may stand up to [`EPSILON`] outside its exact half-planes (the clip keeps
/// vertices within `EPSILON` of a line), so two agents on their exact buffers would overlap by up
/// to `2 EPSILON`; with the margin (each agent gives up `EPSILON` of its half of the gap to a
/// neighbour, the whole margin to a static obstacle) their clearance is at least 0.
#[derive(Debug, Clone)]
pub struct Bvc {
    config: VRvoConfig,
}

/// How much more than its radius BVC buffers an agent's cell by (m): `2 EPSILON`
/// ([`Bvc`]'s docs say why).
pub const BVC_MARGIN: f64 = 2.0 * EPSILON;

impl Bvc {
    /// A planner with `config` (checked).
    pub fn new(config: VRvoConfig) -> Result<Self, PlanError> {
        config.validate()?;
        Ok(Self { config })
    }
}

impl Planner for Bvc {
    fn plan_into(
        &mut self,
        agent: &AgentState,
        neighbours: &[Neighbour],
        obstacles: &StaticObstacles,
        moving: &[MovingObstacle],
        dt: f64,
        report: &mut PlanReport,
    ) -> Result<Command, PlanError> {
        start_call(report, agent, neighbours, moving, dt)?;
        let config = &self.config;
        let Some(target) = with_work(|work| {
            work.discs.clear();
            work.discs.extend(
                neighbours
                    .iter()
                    .map(|n| Disc::new(n.position, n.radius))
                    .chain(moving.iter().map(|m| Disc::new(m.position, m.radius))),
            );
            obstacles.near_into(
                agent.position,
                config.obstacle_range,
                &mut work.near_obstacles,
            );
            let built = match config.accelerated_drive() {
                Some(acceleration) => {
                    work.movers.clear();
                    work.movers
                        .extend(neighbours.iter().map(Neighbour::moving_disc));
                    work.obstacle_movers.clear();
                    work.obstacle_movers
                        .extend(moving.iter().map(MovingObstacle::moving_disc));
                    braking_disc_cell_into(
                        &braking_disc(agent, agent.radius + BVC_MARGIN, acceleration),
                        &work.movers,
                        &work.near_obstacles,
                        &work.obstacle_movers,
                        &config.bounds,
                        &mut work.cell,
                    )
                }
                None => bvc_into(
                    &Disc::new(agent.position, agent.radius + BVC_MARGIN),
                    &work.discs,
                    &work.near_obstacles,
                    &config.bounds,
                    &mut work.cell,
                ),
            };
            if !record_cell(built, &work.cell, report) {
                return None;
            }
            let target = work.cell.polygon.closest_point(agent.goal)?;
            // The double integrator's plan is checked in the cell.
            let plan = (config.dynamics == DynamicsKind::Double).then(|| {
                let state = KinematicState::new(agent.position, agent.velocity);
                let limits = Limits {
                    max_speed: agent.max_speed,
                    max_accel: agent.max_accel,
                };
                plan_with_rollout(
                    &state,
                    target,
                    &limits,
                    config.braking_horizon,
                    dt,
                    &work.cell,
                    0.0,
                )
            });
            Some((target, plan))
        }) else {
            return Ok(Command::Brake);
        };
        let (target, plan) = target;
        report.target = Some(target);
        report.goal_in_cell = target == agent.goal;
        let velocity = || -> Result<glam::DVec2, PlanError> {
            let d = target - agent.position;
            let dist = d.length();
            if dist <= EPSILON {
                return Ok(glam::DVec2::ZERO);
            }
            let rule = config.speed_rule.rule(agent.max_speed, dt)?;
            Ok(d * (rule.speed(dist) / dist).min(1.0 / dt))
        };
        let command = match config.dynamics {
            DynamicsKind::Single => Command::Velocity(velocity()?),
            DynamicsKind::DifferentialDrive => {
                let cell = &report.cell;
                match drive_in_cell(agent, velocity()?, &config.turning, dt, cell) {
                    Some(command) => command,
                    None => {
                        report.fallback = Some(Fallback::NoSafePlan);
                        Command::Brake
                    }
                }
            }
            DynamicsKind::Double => match plan.flatten() {
                Some(plan) => {
                    report.p_int = Some(plan.p_int);
                    Command::Acceleration(plan.accel)
                }
                None => {
                    report.fallback = Some(Fallback::NoSafePlan);
                    Command::Brake
                }
            },
        };
        Ok(command)
    }

    fn cooperation(&self) -> Cooperation {
        Cooperation::Cell
    }
}
