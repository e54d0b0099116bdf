//! V-RVO: Algorithm 1 of the paper, as a per-agent planner.

use glam::DVec2;
use vrvo_dynamics::{
    intermediate_velocity, plan_with_rollout, step_then_brake_stays_in, track_velocity,
    KinematicState, Limits,
};
use vrvo_geometry::{
    babvc_into, braking_cell_into, braking_disc_cell_into, bvc_into, Cell, Disc, GeometryError,
};
use vrvo_vo::{RvoCone, SpeedRule};

use crate::arcs::{free_arcs, free_arcs_by_direction, nearest_free_point, select_p_rvo};
use crate::drive::braking_disc;
use crate::drive_in_cell;
use crate::types::{record_cell, start_call};
use crate::work::{with_work, Work};
use crate::{
    AgentState, BlockedFallback, Command, ConeSpeed, Cooperation, DiCell, DiControl, DynamicsKind,
    Fallback, MovingObstacle, Neighbour, PlanError, PlanReport, Planner, StaticObstacles,
    TargetRule, VRvoConfig, EPSILON,
};

/// The V-RVO planner (Algorithm 1), for one agent. Keep one per agent and call
/// [`Planner::plan_into`] (or [`Planner::plan`]) every step. The planner itself is its
/// configuration; the buffers of a call (cell, cones, intervals) belong to the calling thread and
/// are reused from call to call, so planning does not allocate in the steady state and a world of
/// many agents holds one set of buffers per thread, not one per agent.
///
/// One call:
/// 1. **Cell.** Single integrator: the BVC ([`vrvo_geometry::bvc`]), or the baBVC
///    ([`vrvo_geometry::babvc`]) when moving obstacles are near. Double integrator: the
///    braking-segment cell ([`vrvo_geometry::braking_cell`], default) or the paper's baBVC
///    ([`DiCell`]). No cell (overlap, a moving obstacle within its stopping distance, lost braking
///    room) or a degenerate one: brake, [`Fallback::NoCell`] / [`Fallback::DegenerateCell`].
/// 2. **Target.** The goal itself when it is in the cell. Otherwise `p_rvo`: the RVO cones of the
///    neighbours (reciprocal, `w = 2v - v_i - v_j`) and of the moving obstacles (plain,
///    `w = v - v_j`) are superimposed on the cell boundary, the free arcs `∂V_CF` are computed
///    exactly ([`crate::free_arcs`]), and the free point of least angular deviation from the goal
///    direction is taken ([`crate::select_p_rvo`], with the right-hand preference as tie-break),
///    or the free point nearest the goal ([`crate::TargetRule`]); the cones look `tau` ahead, or
///    no further than the goal ([`crate::ConeHorizon`]).
///    All blocked: [`Fallback::AllBlocked`] and the [`BlockedFallback`] rule.
/// 3. **Control.** Single integrator: the speed rule towards the target, never stepping past it,
///    and the step clamped to the cell's exact half-planes, so the next position is in the cell.
///    Double integrator: the braking-aware plan of Eq. 7/10 with the rollout check over `[0, t_h]`
///    ([`vrvo_dynamics::plan_with_rollout`]); with braking-segment cells also the check that the
///    step and the braking after it stay in the cell. No plan passes: brake,
///    [`Fallback::NoSafePlan`].
#[derive(Debug, Clone)]
pub struct VRvo {
    config: VRvoConfig,
}

impl VRvo {
    /// A planner with `config` (checked).
    pub fn new(config: VRvoConfig) -> Result<Self, PlanError> {
        config.validate()?;
        Ok(Self { config })
    }

    /// The configuration.
    pub fn config(&self) -> &VRvoConfig {
        &self.config
    }
}

impl Work {
    fn cell(
        &mut self,
        config: &VRvoConfig,
        agent: &AgentState,
        neighbours: &[Neighbour],
        obstacles: &StaticObstacles,
        moving: &[MovingObstacle],
        dt: f64,
    ) -> Result<(), GeometryError> {
        obstacles.near_into(
            agent.position,
            config.obstacle_range,
            &mut self.near_obstacles,
        );
        self.obstacle_movers.clear();
        self.obstacle_movers
            .extend(moving.iter().map(MovingObstacle::moving_disc));
        let bounds = &config.bounds;
        if config.dynamics == DynamicsKind::Double && config.di_cell == DiCell::BrakingSegments {
            self.movers.clear();
            self.movers
                .extend(neighbours.iter().map(Neighbour::moving_disc));
            // Moving obstacles may keep going until the agent stands still: one step, and the
            // braking from the fastest speed it can have after it.
            let horizon = crate::sensing::obstacle_horizon(agent, dt);
            return braking_cell_into(
                &agent.moving_disc(),
                &self.movers,
                &self.near_obstacles,
                &self.obstacle_movers,
                horizon,
                bounds,
                &mut self.cell,
            );
        }
        if let Some(acceleration) = config.accelerated_drive() {
            self.movers.clear();
            self.movers
                .extend(neighbours.iter().map(Neighbour::moving_disc));
            return braking_disc_cell_into(
                &braking_disc(agent, agent.radius, acceleration),
                &self.movers,
                &self.near_obstacles,
                &self.obstacle_movers,
                bounds,
                &mut self.cell,
            );
        }
        self.discs.clear();
        self.discs
            .extend(neighbours.iter().map(|n| Disc::new(n.position, n.radius)));
        let me = Disc::new(agent.position, agent.radius);
        if moving.is_empty() {
            bvc_into(
                &me,
                &self.discs,
                &self.near_obstacles,
                bounds,
                &mut self.cell,
            )
        } else {
            babvc_into(
                &me,
                &self.discs,
                &self.near_obstacles,
                &self.obstacle_movers,
                bounds,
                &mut self.cell,
            )
        }
    }

    /// Step 2: the point to head for in the cell just built, or `None` to stop.
    #[allow(clippy::too_many_arguments)]
    fn target(
        &mut self,
        config: &VRvoConfig,
        agent: &AgentState,
        neighbours: &[Neighbour],
        moving: &[MovingObstacle],
        rule: &SpeedRule,
        dt: f64,
        report: &mut PlanReport,
    ) -> Result<Option<DVec2>, PlanError> {
        let cell = &self.cell;
        if cell.contains(agent.goal, 0.0) {
            report.goal_in_cell = true;
            return Ok(Some(agent.goal));
        }
        let p = agent.position;
        let goal_dir = agent.goal - p;
        let hit = cell.polygon.ray_exit(p, goal_dir);
        report.p_goal = hit.map(|h| h.point);
        let tau = config.cone_horizon.horizon(
            config.time_horizon,
            goal_dir.length(),
            agent.max_speed,
            dt,
        );
        self.cones.clear();
        // `start_call` checked the agent and every neighbour, and `tau` is positive and finite
        // (from the checked time step, positions and configuration): the cones need no checks.
        self.cones.extend(neighbours.iter().map(|n| {
            RvoCone::reciprocal_prechecked(
                n.position - p,
                agent.radius + n.radius,
                tau,
                agent.velocity,
                n.velocity,
            )
        }));
        for m in moving {
            self.cones.push(RvoCone::non_reactive(
                m.position - p,
                agent.radius + m.radius,
                tau,
                m.velocity,
            )?);
        }
        if config.cone_speed == ConeSpeed::Preferred {
            free_arcs_by_direction(
                &cell.polygon,
                p,
                &self.cones,
                agent.max_speed,
                &mut report.free_arcs,
                &mut self.blocked,
                &mut self.scratch,
                &mut self.buf,
            )?;
        } else {
            let cone_rule = config.cone_speed.rule(rule, agent.max_speed)?;
            free_arcs(
                &cell.polygon,
                p,
                &self.cones,
                &cone_rule,
                &mut report.free_arcs,
                &mut self.scratch,
                &mut self.buf,
            )?;
        }
        let p_goal = hit.map(|h| (h.edge, h.edge_t, h.point));
        let p_rvo = match config.target_rule {
            TargetRule::LeastAngle => select_p_rvo(
                &report.free_arcs,
                p,
                goal_dir,
                p_goal,
                config.right_preference,
            ),
            TargetRule::NearestGoal => nearest_free_point(&report.free_arcs, p, agent.goal),
        };
        if let Some(p_rvo) = p_rvo {
            report.p_rvo = Some(p_rvo);
            return Ok(Some(p_rvo));
        }
        report.fallback = Some(Fallback::AllBlocked);
        Ok(match config.blocked_fallback {
            BlockedFallback::ClosestToGoal => cell.polygon.closest_point(agent.goal),
            BlockedFallback::Stop => None,
        })
    }
}

/// Step 3, double integrator: the acceleration towards `target` by the configured
/// [`DiControl`], or `None` to brake.
fn double_integrator_accel(
    config: &VRvoConfig,
    agent: &AgentState,
    cell: &Cell,
    target: DVec2,
    rule: &SpeedRule,
    dt: f64,
    report: &mut PlanReport,
) -> Option<DVec2> {
    let state = KinematicState::new(agent.position, agent.velocity);
    let limits = Limits {
        max_speed: agent.max_speed,
        max_accel: agent.max_accel,
    };
    // Tracking relies on the braking-segment cell's recursive feasibility: its candidates are
    // checked in the cell from the end of the step on. The paper's cell, from positions only, does
    // not keep a braking path clear of the neighbours', so it keeps the paper's control.
    if config.di_control == DiControl::Track && config.di_cell == DiCell::BrakingSegments {
        let mut desired = single_integrator_velocity(agent.position, target, rule, cell, dt);
        if report.goal_in_cell {
            // The speed at the end of the step from which braking at a_max still stops on the
            // goal: Eq. 7 over one step. When there is none, even a stop within the step at
            // constant deceleration passes the goal: braking at a_max now stops nearer (on the
            // goal, when the last step ended at the speed of this cap).
            let to_goal = target - agent.position;
            let d = to_goal.length();
            let along = if d > 0.0 {
                agent.velocity.dot(to_goal) / d
            } else {
                0.0
            };
            let cap = intermediate_velocity(d, along, agent.max_accel, dt)?;
            desired = desired.clamp_length_max(cap);
        }
        if let Some(u) = track_velocity(&state, desired, &limits, dt, cell) {
            return Some(u);
        }
    }
    braking_plan_accel(config, &state, &limits, cell, target, dt, report)
}

/// The paper's braking-aware plan towards `target` (Eqs. 7 and 10, the rollout check and, with
/// braking-segment cells, the step-then-brake check), or `None` to brake.
fn braking_plan_accel(
    config: &VRvoConfig,
    state: &KinematicState,
    limits: &Limits,
    cell: &Cell,
    target: DVec2,
    dt: f64,
    report: &mut PlanReport,
) -> Option<DVec2> {
    // A boundary point is aimed at from just inside: the plans are checked against the cell's
    // exact half-planes with no tolerance, and a stop exactly on the line fails by rounding.
    let d = target - state.position;
    let target = if d.length() > AIM_INSIDE {
        target - d * (AIM_INSIDE / d.length())
    } else {
        target
    };
    let plan = plan_with_rollout(state, target, limits, config.braking_horizon, dt, cell, 0.0)?;
    report.p_int = Some(plan.p_int);
    // Recursive feasibility: the step and the braking after it stay in the cell.
    if config.di_cell == DiCell::BrakingSegments
        && !step_then_brake_stays_in(state, plan.accel, limits, dt, cell, 0.0)
    {
        return None;
    }
    Some(plan.accel)
}

/// How far inside the cell a double integrator aims when its target is on the boundary (m).
pub const AIM_INSIDE: f64 = 1e-6;

/// The single-integrator velocity towards `target`: the speed rule, never past the target, and
/// the step shortened so that it satisfies every half-plane of the cell exactly.
fn single_integrator_velocity(
    p: DVec2,
    target: DVec2,
    rule: &SpeedRule,
    cell: &Cell,
    dt: f64,
) -> DVec2 {
    let d = target - p;
    let dist = d.length();
    if dist <= EPSILON {
        return DVec2::ZERO;
    }
    let step = d * (rule.speed(dist) * dt / dist).min(1.0);
    let mut s: f64 = 1.0;
    for c in &cell.constraints {
        let rate = c.plane.normal().dot(step);
        if rate > 0.0 {
            s = s.min((-c.plane.signed_distance(p) / rate).max(0.0));
        }
    }
    step * s / dt
}

impl Planner for VRvo {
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
        let plan =
            |work: &mut Work| {
                let rule = config.speed_rule.rule(agent.max_speed, dt)?;
                let built = work.cell(config, agent, neighbours, obstacles, moving, dt);
                if !record_cell(built, &work.cell, report) {
                    return Ok(Command::Brake);
                }
                let target = work.target(config, agent, neighbours, moving, &rule, dt, report)?;
                report.target = target;
                let cell = &work.cell;
                Ok(match (target, config.dynamics) {
                    (None, _) => Command::Brake,
                    (Some(q), DynamicsKind::Single) => Command::Velocity(
                        single_integrator_velocity(agent.position, q, &rule, cell, dt),
                    ),
                    (Some(q), DynamicsKind::DifferentialDrive) => {
                        let velocity =
                            single_integrator_velocity(agent.position, q, &rule, cell, dt);
                        match drive_in_cell(agent, velocity, &config.turning, dt, &cell.polygon) {
                            Some(command) => command,
                            None => {
                                report.fallback.get_or_insert(Fallback::NoSafePlan);
                                Command::Brake
                            }
                        }
                    }
                    (Some(q), DynamicsKind::Double) => {
                        match double_integrator_accel(config, agent, cell, q, &rule, dt, report) {
                            Some(u) => Command::Acceleration(u),
                            None => {
                                report.fallback.get_or_insert(Fallback::NoSafePlan);
                                Command::Brake
                            }
                        }
                    }
                })
            };
        with_work(plan)
    }

    fn cooperation(&self) -> Cooperation {
        Cooperation::Cell
    }
}
