//! ORCA, the baseline: RVO2's velocity computation from `vrvo-vo`.

use glam::DVec2;
use vrvo_dynamics::Turning;
#[cfg(feature = "clarabel")]
use vrvo_vo::ClarabelSolver;
use vrvo_vo::{
    compute_new_velocity_shared, obstacle_range_sq, OrcaAgent, OrcaParams, VelocitySolver,
};

use crate::drive::{follow_to_goal, tracking_error};
use crate::types::start_call;
use crate::work::with_work;
use crate::{
    AgentState, Command, Cooperation, DynamicsKind, Fallback, MovingObstacle, Neighbour, PlanError,
    PlanReport, Planner, StaticObstacles,
};

/// The default [`OrcaConfig::tracking_error`] (m).
pub const DEFAULT_TRACKING_ERROR: f64 = 0.05;

/// The default [`OrcaConfig::avoidance_share`]: RVO2's half.
pub const DEFAULT_AVOIDANCE_SHARE: f64 = vrvo_vo::RESPONSIBILITY;

/// Which solver ORCA's velocity program goes to.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
pub enum OrcaSolverKind {
    /// RVO2's incremental 2-D LP with its 3-D fallback (the default; what RVO2 runs).
    #[default]
    Incremental,
    /// The same program as a conic program solved by `clarabel` (about 100 times slower; the
    /// cross-check). Needs the crate's cargo feature `clarabel` (on by default); without it
    /// [`Orca::new`] refuses it.
    Clarabel,
}

/// Parameters of [`Orca`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrcaConfig {
    /// Single or double integrator.
    pub dynamics: DynamicsKind,
    /// Horizon against agents (s): RVO2's `timeHorizon`.
    pub time_horizon: f64,
    /// Horizon against static obstacles (s): RVO2's `timeHorizonObst`.
    pub time_horizon_obst: f64,
    /// The solver.
    pub solver: OrcaSolverKind,
    /// A differential drive's turning and reverse limits (unused by the integrators).
    pub turning: Turning,
    /// A differential drive's tracking error `E` (m), NH-ORCA's: every radius is grown by it, and
    /// when following ORCA's velocity would stray from it by more within the step, the velocity is
    /// solved for again within the speed `E / dt`, which every heading can track within `E`.
    pub tracking_error: f64,
    /// This agent's share, in `(0, 1]`, of each pair's avoidance (RVO2's 1/2): its line against
    /// each neighbour and moving obstacle passes through `v + share * u` instead of `v + u / 2`.
    /// ORCA's guarantee for a pair holds when the two shares add up to at least 1 (0.2 against
    /// 0.8: the first gives way less, a priority). Like RVO2, ORCA does not know who cooperates:
    /// against a moving obstacle that avoids no one, only a share of 1 keeps the guarantee.
    #[serde(default = "default_avoidance_share")]
    pub avoidance_share: f64,
}

fn default_avoidance_share() -> f64 {
    DEFAULT_AVOIDANCE_SHARE
}

impl Default for OrcaConfig {
    /// The paper's comparison: 2 s horizons, incremental LP, single integrator.
    fn default() -> Self {
        Self {
            dynamics: DynamicsKind::Single,
            time_horizon: 2.0,
            time_horizon_obst: 2.0,
            solver: OrcaSolverKind::Incremental,
            turning: Turning::default(),
            tracking_error: DEFAULT_TRACKING_ERROR,
            avoidance_share: DEFAULT_AVOIDANCE_SHARE,
        }
    }
}

/// ORCA (van den Berg et al. 2011) exactly as RVO2 computes it, behind the [`Planner`] trait.
///
/// The preferred velocity is RVO2's example rule towards the goal: `v_max` towards it when it is
/// farther than `v_max dt`, else `(g - p)/dt`. Neighbours must be given in RVO2's order (nearest
/// first) for the trajectories to match RVO2; moving obstacles count as agents (ORCA assumes every
/// one avoids half). Single integrator: the ORCA velocity is the command. Double integrator (the
/// paper's DI comparison): the ORCA velocity is tracked with bounded acceleration,
/// `u = clamp((v_orca - v)/dt, a_max)`.
#[derive(Debug)]
pub struct Orca {
    config: OrcaConfig,
    /// Boxed: the solver's workspace is 4.5 kB, and most ORCA planners never use one. (The
    /// incremental LP's buffers, like the lines', are the thread's.)
    #[cfg(feature = "clarabel")]
    clarabel: Option<Box<ClarabelSolver>>,
}

impl Orca {
    /// A planner with `config` (checked).
    pub fn new(config: OrcaConfig) -> Result<Self, PlanError> {
        for (what, v) in [
            ("time_horizon", config.time_horizon),
            ("time_horizon_obst", config.time_horizon_obst),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(PlanError::BadParameter { what, value: v });
            }
            crate::types::check_range(what, v)?;
        }
        crate::types::check_share("avoidance_share", config.avoidance_share)?;
        if config.solver == OrcaSolverKind::Clarabel && !cfg!(feature = "clarabel") {
            return Err(PlanError::FeatureDisabled {
                what: "the ORCA solver `clarabel`",
                feature: "clarabel",
            });
        }
        Ok(Self {
            config,
            #[cfg(feature = "clarabel")]
            clarabel: (config.solver == OrcaSolverKind::Clarabel)
                .then(|| Box::new(ClarabelSolver::new())),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &OrcaConfig {
        &self.config
    }
}

/// RVO2's preferred velocity towards `goal` (m/s): `max_speed` towards it when it is farther than
/// `max_speed dt`, else the velocity that reaches it in one step.
pub fn preferred_velocity(position: DVec2, goal: DVec2, max_speed: f64, dt: f64) -> DVec2 {
    let d = goal - position;
    let dist = d.length();
    if dist > max_speed * dt {
        d * (max_speed / dist)
    } else {
        d / dt
    }
}

impl Orca {
    /// ORCA's velocity for an agent of radius `radius` and speed bound `max_speed`, every
    /// neighbour's radius grown by `grow` (m).
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &mut self,
        agent: &AgentState,
        radius: f64,
        max_speed: f64,
        grow: f64,
        neighbours: &[Neighbour],
        obstacles: &StaticObstacles,
        moving: &[MovingObstacle],
        dt: f64,
    ) -> Result<vrvo_vo::Solution, PlanError> {
        let me = OrcaAgent {
            position: agent.position,
            velocity: agent.velocity,
            radius,
            max_speed,
            pref_velocity: preferred_velocity(agent.position, agent.goal, max_speed, dt),
        };
        let params = OrcaParams {
            time_horizon: self.config.time_horizon,
            time_horizon_obst: self.config.time_horizon_obst,
            time_step: dt,
        };
        let set = obstacles.orca_set();
        let range = obstacle_range_sq(params.time_horizon_obst, max_speed, radius);
        let others = neighbours
            .iter()
            .map(|n| (n.position, n.velocity, n.radius + grow))
            .chain(moving.iter().map(|m| (m.position, m.velocity, m.radius)))
            .map(|(position, velocity, radius)| {
                let state = vrvo_vo::AgentState {
                    position,
                    velocity,
                    radius,
                };
                (state, self.config.avoidance_share)
            });
        #[cfg(feature = "clarabel")]
        let clarabel = self.clarabel.as_deref_mut();
        Ok(with_work(|work| {
            set.query_neighbors(agent.position, range, &mut work.obstacle_neighbors);
            #[cfg(feature = "clarabel")]
            let solver: &mut dyn VelocitySolver = match clarabel {
                Some(c) => c,
                None => &mut work.lp,
            };
            #[cfg(not(feature = "clarabel"))]
            let solver: &mut dyn VelocitySolver = &mut work.lp;
            compute_new_velocity_shared(
                &me,
                others,
                set,
                &work.obstacle_neighbors,
                &params,
                &mut work.lines,
                solver,
            )
        })?)
    }
}

impl Planner for Orca {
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
        let drive = self.config.dynamics == DynamicsKind::DifferentialDrive;
        // NH-ORCA: every robot's radius grown by the tracking error it keeps within.
        let e = if drive {
            self.config.tracking_error
        } else {
            0.0
        };
        let (radius, top) = (agent.radius + e, agent.max_speed);
        let mut solution = self.solve(agent, radius, top, e, neighbours, obstacles, moving, dt)?;
        let mut unicycle = (0.0, 0.0);
        if drive {
            let turning = self.config.turning;
            unicycle = follow_to_goal(agent, solution.velocity, &turning, dt);
            let (v, w) = unicycle;
            if tracking_error(agent, solution.velocity, v, w, dt) > e {
                // Not trackable within `e`: the velocities every heading can track within it
                // over the step, the disc of radius e / dt (a turn in place strays by |v| dt).
                let slow = top.min(e / dt);
                solution = self.solve(agent, radius, slow, e, neighbours, obstacles, moving, dt)?;
                unicycle = follow_to_goal(agent, solution.velocity, &turning, dt);
            }
        }
        report.target = Some(agent.position + solution.velocity * dt);
        if !solution.feasible {
            report.fallback = Some(Fallback::OrcaInfeasible);
        }
        Ok(match self.config.dynamics {
            DynamicsKind::Single => Command::Velocity(solution.velocity),
            DynamicsKind::Double => Command::Acceleration(
                ((solution.velocity - agent.velocity) / dt).clamp_length_max(agent.max_accel),
            ),
            DynamicsKind::DifferentialDrive => Command::Unicycle {
                speed: unicycle.0,
                angular_speed: unicycle.1,
            },
        })
    }

    fn cooperation(&self) -> Cooperation {
        Cooperation::Reciprocal
    }
}
