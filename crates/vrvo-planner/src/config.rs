//! Options shared by the planners.

use serde::{Deserialize, Serialize};
use vrvo_dynamics::{DynamicsKind, Turning};
use vrvo_geometry::Bounds;
use vrvo_vo::SpeedRule;

use crate::PlanError;

vrvo_dynamics::spelled_enum! {
    /// How V-RVO turns a boundary point into a commanded speed (single integrator; the same
    /// velocity is what the RVO cones are tested with). Scenario key `speed_rule`.
    SpeedRuleKind, "speed rule", default Fast {
        /// `speed = min(v_max, |p - p_i| / dt)`: full speed until the point is one step away.
        /// Keeps the next position on the segment to the point, so inside the cell.
        Fast => "fast",
        /// The paper's Eq. 9: `v_max` beyond 1 m, and `u = p - p_i` (speed equal to the distance
        /// in m) within 1 m. Measured side by side with `Fast` on the paper's circles in
        /// `docs/results.md`, section "Ablation: the single-integrator speed rule".
        Paper => "paper",
    }
}

impl SpeedRuleKind {
    /// The rule for an agent with `max_speed` (m/s) and time step `dt` (s).
    pub fn rule(self, max_speed: f64, dt: f64) -> Result<SpeedRule, PlanError> {
        Ok(match self {
            SpeedRuleKind::Fast => SpeedRule::fast(max_speed, dt)?,
            SpeedRuleKind::Paper => SpeedRule::paper(max_speed)?,
        })
    }
}

vrvo_dynamics::spelled_enum! {
    /// Which velocity an RVO cone is tested with for a boundary point `p` (the paper leaves it open).
    ///
    /// The three readings are measured side by side on the paper's circles by `vrvo report`
    /// (`docs/results.md`, "Ablation: which velocity the RVO cones test"). Testing with the commanded
    /// speed lets agents creep towards nearby boundary points at low speed, which looks safe to the
    /// cones, and on the 25-agent circle they jam in a slowly turning ring; full speed in the point's
    /// direction does not.
    ConeSpeed, "cone speed", default Preferred {
        /// `v_max (p - p_i)/|p - p_i|`: the direction at full speed, what the agent would like to
        /// do in that direction. The speed rule only decides how far it goes this step.
        Preferred => "preferred",
        /// The velocity the speed rule commands towards `p`.
        Commanded => "commanded",
        /// `p - p_i` read as a velocity (1 m ↔ 1 m/s): the paper's literal superposition of
        /// velocity space on the cell with `p_i` as origin.
        Overlay => "overlay",
    }
}

impl ConeSpeed {
    /// The rule that maps a boundary offset to the velocity the cones are tested with.
    pub fn rule(self, commanded: &SpeedRule, max_speed: f64) -> Result<SpeedRule, PlanError> {
        Ok(match self {
            // Gains this large make the linear part of the rule shorter than EPSILON.
            ConeSpeed::Preferred => {
                SpeedRule::new(max_speed, max_speed / crate::EPSILON, f64::INFINITY)?
            }
            ConeSpeed::Commanded => *commanded,
            ConeSpeed::Overlay => SpeedRule::new(1.0 / crate::EPSILON, 1.0, f64::INFINITY)?,
        })
    }
}

vrvo_dynamics::spelled_enum! {
    /// Which free boundary point V-RVO heads for, `p_rvo` (Algorithm 1, line 8).
    ///
    /// The default was chosen on prototype runs of the double-integrator suite (commit `85ca10c`;
    /// `vrvo report` does not repeat them, and `docs/results.md`, section "Liveness", measures the
    /// defaults): with the paper's least angle, a point in the goal's direction
    /// is often a few millimetres away, on the line the agent is squeezed against, and a double
    /// integrator must stop at it.
    ///
    /// Scenario key `target_rule`.
    TargetRule, "target rule", default NearestGoal {
        /// The free point nearest the goal (the pure BVC's rule applied to the free arcs), exact
        /// on each arc; ties within [`crate::ANGLE_TIE`] m go to the point right of the goal
        /// direction. The default.
        NearestGoal => "nearest-goal",
        /// The paper's Eq. 4: the free point of least angular deviation from the goal direction
        /// ([`crate::angular_cost`], with the right-hand preference), exact at arc ends.
        LeastAngle => "least-angle",
    }
}

vrvo_dynamics::spelled_enum! {
    /// How far ahead V-RVO's RVO cones look.
    ///
    /// An agent near its goal stops there, so a neighbour beyond the goal never meets it; with the
    /// fixed horizon the cones of agents that have arrived around a goal block every direction to it,
    /// and the agent circles at full speed instead of going in (seen on the random suites; what
    /// blocks the agents left short with the defaults: `docs/results.md`, section "Liveness").
    ///
    /// Scenario key `cone_horizon`.
    ConeHorizon, "cone horizon", default ToGoal {
        /// `min(tau, dt + GOAL_HORIZON_FACTOR · |g_i - p_i| / v_max)`: the cones look no further
        /// than the time the agent needs to reach its goal. A reciprocal cone counts both agents'
        /// motion, so half the time to the goal at full speed ([`GOAL_HORIZON_FACTOR`]) covers
        /// the agent's own distance to it against a neighbour at rest.
        UntilGoal => "until-goal",
        /// `min(tau, GOAL_HORIZON_FACTOR · |g_i - p_i| / v_max)`, at least
        /// [`MIN_CONE_HORIZON`]: as [`ConeHorizon::UntilGoal`] without the step, so that a cone
        /// tested at full speed reaches no further than the goal. With the step, a neighbour parked
        /// just beyond the goal blocks the last metres to it, and an agent that has been moved off
        /// its goal (yielding) cannot go back between its parked neighbours. The default.
        ToGoal => "to-goal",
        /// `tau` ([`VRvoConfig::time_horizon`]) whatever the goal's distance: the paper's reading.
        Fixed => "fixed",
    }
}

/// The factor of [`ConeHorizon::UntilGoal`]: 0.5, for the two agents' shares of a reciprocal cone.
pub const GOAL_HORIZON_FACTOR: f64 = 0.5;

/// The shortest horizon of [`ConeHorizon::ToGoal`] (s), for an agent on its goal: cones need a
/// positive horizon.
pub const MIN_CONE_HORIZON: f64 = 1e-3;

impl ConeHorizon {
    /// The horizon (s) for an agent `distance` m from its goal, with `max_speed` (m/s), cone
    /// horizon `tau` (s) and time step `dt` (s).
    pub fn horizon(self, tau: f64, distance: f64, max_speed: f64, dt: f64) -> f64 {
        match self {
            ConeHorizon::Fixed => tau,
            ConeHorizon::UntilGoal => tau.min(dt + GOAL_HORIZON_FACTOR * distance / max_speed),
            ConeHorizon::ToGoal => tau
                .min(GOAL_HORIZON_FACTOR * distance / max_speed)
                .max(MIN_CONE_HORIZON.min(tau)),
        }
    }
}

vrvo_dynamics::spelled_enum! {
    /// Which cell a double-integrator V-RVO agent plans in. Scenario key `di_cell`.
    DiCell, "double-integrator cell", default BrakingSegments {
        /// Separating lines between the agents' braking segments
        /// ([`vrvo_geometry::braking_cell`]), and every step checked so that braking from the end
        /// of the step stays in the cell: passive safety by construction (recursive
        /// feasibility).
        BrakingSegments => "braking-segments",
        /// The paper's reading: cells from positions ([`vrvo_geometry::babvc`]), Eq. 7 plans
        /// checked over `[0, t_h]` in today's cell only.
        Paper => "paper",
    }
}

vrvo_dynamics::spelled_enum! {
    /// How a double-integrator V-RVO agent turns its target into an acceleration. Scenario key
    /// `di_control`.
    ///
    /// Whatever the rule, the chosen acceleration is checked against the cell (with
    /// [`DiCell::BrakingSegments`]: the step and the braking after it stay in it), so the rule only
    /// decides how fast the agent gets where it goes, never whether it stays safe. Tracking runs
    /// in the braking-segment cells only, whose recursive feasibility its check relies on; with
    /// [`DiCell::Paper`] (cells from positions, which do not keep braking paths apart) the agent
    /// keeps the paper's plan whatever this says. Measured on the randomised double-integrator
    /// suite, tracking took more agents home than the paper's plan, and made yielding take more
    /// home than no resolution (issue 34; `docs/results.md`, "Liveness", measures the defaults):
    /// the paper's plan heads to *stop at* `p_rvo` over `t_h`, so an agent whose target is a
    /// boundary point a few centimetres away creeps, and one whose target moves (a yielding
    /// neighbour's) keeps braking.
    DiControl, "double-integrator control", default Track {
        /// Track the velocity a single integrator would command towards the target (the speed
        /// rule, its step clamped to the cell), capped when the goal is in the cell by Eq. 7 over
        /// one step (the speed at the end of the step from which braking at `a_max` stops on the
        /// goal; braking now when there is none), so that the agent stops on it: the feasible
        /// acceleration nearest it ([`vrvo_dynamics::track_velocity`]); when none is feasible,
        /// the paper's plan, then braking. The default.
        Track => "track",
        /// The paper's braking-aware plan, Eqs. 7 and 10 with the rollout check
        /// ([`vrvo_dynamics::plan_with_rollout`]); none passes: brake.
        BrakingPlan => "braking-plan",
    }
}

/// What V-RVO does when every boundary point of its cell is blocked by some RVO cone (the paper
/// says nothing).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum BlockedFallback {
    /// Head for the point of the cell closest to the goal (the pure BVC rule): the cell keeps the
    /// agent safe, and it keeps making progress.
    #[default]
    ClosestToGoal,
    /// Stop (single integrator) or brake (double integrator).
    Stop,
}

/// Parameters of [`crate::VRvo`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VRvoConfig {
    /// Single or double integrator, or differential drive.
    pub dynamics: DynamicsKind,
    /// A differential drive's turning and reverse limits (unused by the integrators).
    pub turning: Turning,
    /// Horizon of the RVO cones, `tau` (s).
    pub time_horizon: f64,
    /// Speed rule towards a boundary point.
    pub speed_rule: SpeedRuleKind,
    /// The velocity the RVO cones are tested with.
    pub cone_speed: ConeSpeed,
    /// How far ahead the RVO cones look.
    pub cone_horizon: ConeHorizon,
    /// Which free boundary point is `p_rvo`.
    pub target_rule: TargetRule,
    /// Extra angular cost of boundary points left of the goal direction (rad): the documented
    /// tie-break that makes agents pass on the right. Zero disables it (exact ties still go right).
    pub right_preference: f64,
    /// First-phase horizon `t_h` of the braking-aware plan (s), double integrator.
    pub braking_horizon: f64,
    /// Cell construction for double integrators.
    pub di_cell: DiCell,
    /// How a double integrator turns its target into an acceleration.
    pub di_control: DiControl,
    /// What to do when the whole boundary is blocked.
    pub blocked_fallback: BlockedFallback,
    /// What closes the cell off: workspace walls or a box around the agent.
    pub bounds: Bounds,
    /// Static obstacles farther than this from the agent are ignored (m).
    pub obstacle_range: f64,
}

impl Default for VRvoConfig {
    /// The paper's parameters where it gives them, and the notes' choices where it does not:
    /// `tau` 2 s, `t_h` 1 s, the fast speed rule, cones tested at the preferred speed and looking
    /// no further than the goal, `p_rvo` the free point nearest the goal (the paper's least angle
    /// is [`TargetRule::LeastAngle`]), 0.1 rad right preference, braking-segment cells and
    /// velocity tracking for double integrators,
    /// a 5 m box around the agent and a 5 m obstacle range.
    fn default() -> Self {
        Self {
            dynamics: DynamicsKind::Single,
            turning: Turning::default(),
            time_horizon: 2.0,
            speed_rule: SpeedRuleKind::Fast,
            cone_speed: ConeSpeed::Preferred,
            cone_horizon: ConeHorizon::ToGoal,
            target_rule: TargetRule::NearestGoal,
            right_preference: 0.1,
            braking_horizon: 1.0,
            di_cell: DiCell::BrakingSegments,
            di_control: DiControl::Track,
            blocked_fallback: BlockedFallback::ClosestToGoal,
            bounds: Bounds::Local { half_extent: 5.0 },
            obstacle_range: 5.0,
        }
    }
}

impl VRvoConfig {
    /// The acceleration limits of a differential drive that has them (`dynamics` a differential
    /// drive and `turning.acceleration` given), whose cell keeps every body's braking disc
    /// ([`vrvo_geometry::braking_disc_cell_into`]); `None` otherwise.
    pub fn accelerated_drive(&self) -> Option<vrvo_dynamics::DriveAcceleration> {
        self.turning
            .acceleration
            .filter(|_| self.dynamics == DynamicsKind::DifferentialDrive)
    }

    /// Checks the numeric parameters: horizons and the obstacle range finite and positive, the
    /// right preference finite and non-negative, the bounds finite and positive; horizons, range
    /// and local bounds in the range from [`crate::MIN_POSITIVE`] to [`crate::MAX_MAGNITUDE`],
    /// workspace corners within [`crate::MAX_MAGNITUDE`].
    pub fn validate(&self) -> Result<(), PlanError> {
        for (what, v) in [
            ("time_horizon", self.time_horizon),
            ("braking_horizon", self.braking_horizon),
            ("obstacle_range", self.obstacle_range),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(PlanError::BadParameter { what, value: v });
            }
            crate::types::check_range(what, v)?;
        }
        if let Some(a) = self.turning.acceleration {
            for (what, v) in [
                ("turning max_accel", a.linear),
                ("turning max_angular_accel", a.angular),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(PlanError::BadParameter { what, value: v });
                }
                crate::types::check_range(what, v)?;
            }
        }
        if !(self.right_preference.is_finite() && self.right_preference >= 0.0) {
            return Err(PlanError::BadParameter {
                what: "right_preference",
                value: self.right_preference,
            });
        }
        match self.bounds {
            Bounds::Local { half_extent } => {
                if !(half_extent.is_finite() && half_extent > 0.0) {
                    return Err(PlanError::BadParameter {
                        what: "bounds half_extent",
                        value: half_extent,
                    });
                }
                crate::types::check_range("bounds half_extent", half_extent)?;
            }
            Bounds::Workspace(b) => {
                crate::types::check_magnitude("bounds min", b.min())?;
                crate::types::check_magnitude("bounds max", b.max())?;
            }
        }
        Ok(())
    }
}
