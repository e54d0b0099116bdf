//! The pure buffered-Voronoi-cell controller of Zhou et al. (2017), as an ablation.

use vrvo_dynamics::{plan_with_rollout, KinematicState, Limits};
use vrvo_geometry::{bvc, Disc, StaticObstacle};

use crate::types::{check_dt, check_others};
use crate::{
    AgentState, Command, DynamicsKind, Fallback, MovingObstacle, Neighbour, PlanError, PlanReport,
    Planner, StaticObstacles, VRvoConfig, EPSILON,
};

/// The BVC controller (Zhou et al. 2017): head for the point of the cell closest to the goal.
///
/// It uses no velocity information, so it shows what V-RVO's RVO superposition adds. Moving
/// obstacles count as neighbours. Single integrator: the fast speed rule towards the point (or the
/// paper's rule, from `config.speed_rule`). Double integrator: the braking-aware plan towards it,
/// with the rollout check, else brake. Uses `dynamics`, `speed_rule`, `braking_horizon`, `bounds`
/// and `obstacle_range` of the [`VRvoConfig`].
#[derive(Debug, Clone)]
pub struct Bvc {
    config: VRvoConfig,
    discs: Vec<Disc>,
    near_obstacles: Vec<StaticObstacle>,
}

impl Bvc {
    /// A planner with `config` (checked).
    pub fn new(config: VRvoConfig) -> Result<Self, PlanError> {
        config.validate()?;
        Ok(Self {
            config,
            discs: Vec::new(),
            near_obstacles: Vec::new(),
        })
    }
}

impl Planner for Bvc {
    fn plan(
        &mut self,
        agent: &AgentState,
        neighbours: &[Neighbour],
        obstacles: &StaticObstacles,
        moving: &[MovingObstacle],
        dt: f64,
    ) -> Result<(Command, PlanReport), PlanError> {
        agent.validate()?;
        check_dt(dt)?;
        check_others(neighbours, moving)?;
        let mut report = PlanReport::default();
        self.discs.clear();
        self.discs.extend(
            neighbours
                .iter()
                .map(|n| Disc::new(n.position, n.radius))
                .chain(moving.iter().map(|m| Disc::new(m.position, m.radius))),
        );
        let range = self.config.obstacle_range;
        self.near_obstacles.clear();
        self.near_obstacles.extend(
            obstacles
                .shapes()
                .iter()
                .filter(|o| o.distance_to_point(agent.position) <= range)
                .cloned(),
        );
        let me = Disc::new(agent.position, agent.radius);
        let cell = match bvc(&me, &self.discs, &self.near_obstacles, &self.config.bounds) {
            Ok(c) if !c.polygon.is_degenerate() => c,
            Ok(c) => {
                report.cell = c.polygon;
                report.fallback = Some(Fallback::DegenerateCell);
                return Ok((Command::Brake, report));
            }
            Err(e) => {
                report.fallback = Some(Fallback::NoCell(e));
                return Ok((Command::Brake, report));
            }
        };
        let Some(target) = cell.polygon.closest_point(agent.goal) else {
            return Ok((Command::Brake, report));
        };
        report.target = Some(target);
        report.goal_in_cell = target == agent.goal;
        let command = match self.config.dynamics {
            DynamicsKind::Single => {
                let d = target - agent.position;
                let dist = d.length();
                if dist <= EPSILON {
                    Command::Velocity(glam::DVec2::ZERO)
                } else {
                    let rule = self.config.speed_rule.rule(agent.max_speed, dt)?;
                    Command::Velocity(d * (rule.speed(dist) / dist).min(1.0 / dt))
                }
            }
            DynamicsKind::Double => {
                let state = KinematicState::new(agent.position, agent.velocity);
                let limits = Limits {
                    max_speed: agent.max_speed,
                    max_accel: agent.max_accel,
                };
                match plan_with_rollout(
                    &state,
                    target,
                    &limits,
                    self.config.braking_horizon,
                    dt,
                    &cell,
                    0.0,
                ) {
                    Some(plan) => {
                        report.p_int = Some(plan.p_int);
                        Command::Acceleration(plan.accel)
                    }
                    None => {
                        report.fallback = Some(Fallback::NoSafePlan);
                        Command::Brake
                    }
                }
            }
        };
        report.cell = cell.polygon;
        Ok((command, report))
    }
}
