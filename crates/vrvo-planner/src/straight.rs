//! The non-reactive agent: straight to its goal, avoiding no one.

use crate::types::start_call;
use crate::{
    preferred_velocity, AgentState, Command, Cooperation, MovingObstacle, Neighbour, PlanError,
    PlanReport, Planner, StaticObstacles, Turning,
};

/// A planner that avoids nothing: it heads straight for its goal at RVO2's preferred velocity
/// ([`preferred_velocity`]), whatever is around it, and commands that velocity with either
/// integrator; a differential drive follows it ([`vrvo_dynamics::follow`], within its
/// [`Straight::turning`]). Other planners treat its agent as a moving obstacle ([`Cooperation::None`]). The
/// scenario files' `planner = "none"`; a stand-in for people or robots that do not avoid.
///
/// Its report stays empty: no cell, no target, no fallback.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Straight {
    /// For a differential drive, its turning limits; `None` for the integrators.
    pub turning: Option<Turning>,
}

impl Planner for Straight {
    fn plan_into(
        &mut self,
        agent: &AgentState,
        neighbours: &[Neighbour],
        _: &StaticObstacles,
        moving: &[MovingObstacle],
        dt: f64,
        report: &mut PlanReport,
    ) -> Result<Command, PlanError> {
        start_call(report, agent, neighbours, moving, dt)?;
        let v = preferred_velocity(agent.position, agent.goal, agent.max_speed, dt);
        Ok(match &self.turning {
            None => Command::Velocity(v),
            Some(turning) => {
                let (speed, angular_speed) = crate::drive::follow_to_goal(agent, v, turning, dt);
                Command::Unicycle {
                    speed,
                    angular_speed,
                }
            }
        })
    }

    fn cooperation(&self) -> Cooperation {
        Cooperation::None
    }
}
