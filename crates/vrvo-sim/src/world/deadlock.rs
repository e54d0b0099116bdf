//! Step 3: deadlock resolution (`vrvo-deadlock`), between planning and moving; and yielding's
//! progress, observed after moving.

use vrvo_deadlock::{
    AgentInput, DeadlockParams, Directive, Environment, ObstacleInput, Resolution, Resolver,
};
use vrvo_dynamics::Limits;
use vrvo_planner::Cooperation;
use vrvo_scenario::AgentSpec;

use super::{plan::Frozen, Agent, AgentId, SimEvent, World};
use crate::SimError;

impl World {
    /// Creates the deadlock resolver the first time an agent asks for resolution.
    pub(super) fn ensure_resolver(&mut self, spec: &AgentSpec) -> Result<(), SimError> {
        if spec.deadlock && self.deadlock.is_none() {
            self.deadlock = Some(Resolver::new(DeadlockParams {
                eps_p: self.config.goal_tolerance,
                ..DeadlockParams::default()
            })?);
        }
        Ok(())
    }

    /// The deadlock resolver, when some agent has `deadlock = true`: modes, swaps under way and
    /// counts.
    pub fn deadlock(&self) -> Option<&Resolver> {
        self.deadlock.as_ref()
    }

    /// Replaces the deadlock resolver by a new one with `params` (checked), whether or not an
    /// agent asked for it; call it before the first step (modes and counts start afresh).
    pub fn set_deadlock_params(&mut self, params: DeadlockParams) -> Result<(), SimError> {
        self.deadlock = Some(Resolver::new(params)?);
        Ok(())
    }

    /// Runs the resolver on the planned commands (and the moving obstacles' motions of this step)
    /// and applies its directives. Agents take part when their `deadlock` flag is on and their
    /// planner keeps to a cell.
    pub(super) fn resolve_deadlocks(&mut self) -> Result<(), SimError> {
        let Some(resolver) = self.deadlock.as_mut() else {
            return Ok(());
        };
        let params = *resolver.params();
        let mut neighbours: Vec<usize> = Vec::new();
        let mut spans = Vec::with_capacity(self.agents.len());
        for a in &self.agents {
            let start = neighbours.len();
            neighbours.extend_from_slice(&a.chosen);
            spans.push(start..neighbours.len());
        }
        let inputs: Vec<AgentInput<'_>> = self
            .agents
            .iter()
            .zip(&spans)
            .map(|(a, span)| AgentInput {
                id: a.id.0,
                position: a.position,
                velocity: a.velocity,
                goal: a.route,
                radius: a.spec.radius,
                limits: Limits {
                    max_speed: a.spec.max_speed,
                    max_accel: a.spec.max_accel,
                },
                dynamics: a.spec.dynamics,
                heading: a.heading,
                max_angular_speed: a.spec.max_angular_speed,
                takes_part: resolves_by(a, Some(&params)).swaps(),
                cell: &a.report.cell,
                neighbours: &neighbours[span.clone()],
                command: a.command,
            })
            .collect();
        let obstacles: Vec<ObstacleInput> = self
            .scene
            .moving
            .iter()
            .zip(&self.scene.motions)
            .map(|(m, &motion)| ObstacleInput {
                position: m.position,
                velocity: m.velocity,
                radius: m.spec.radius,
                max_accel: m.spec.max_accel,
                motion,
            })
            .collect();
        let env = Environment {
            static_obstacles: self.scene.obstacles.shapes(),
            walls: self.config.bounds,
            dt: self.config.dt,
        };
        let directives: Vec<Directive> = resolver
            .step(self.step, &inputs, &obstacles, &env)?
            .to_vec();
        drop(inputs);
        for (a, d) in self.agents.iter_mut().zip(directives) {
            a.command = d.apply(a.command);
        }
        for e in resolver.take_events() {
            self.log.events.push(SimEvent::Mode {
                step: e.step,
                agent: AgentId(e.agent),
                from: e.from,
                to: e.to,
                partner: e.partner.map(AgentId),
                cause: e.cause,
            });
        }
        Ok(())
    }
}

/// How an agent resolves deadlocks: its `deadlock` flag, its planner (cell planners only: V-RVO
/// and BVC) and the resolution the parameters give its dynamics.
pub(super) fn resolves_by(a: &Agent, params: Option<&DeadlockParams>) -> Resolution {
    resolution_of(&a.spec, a.cooperation, params)
}

/// How an agent of `spec` whose planner cooperates as `cooperation` resolves deadlocks under
/// `params` (`None`: resolution off for everyone): with its `deadlock` flag set and a cell
/// planner (V-RVO, BVC), the resolution `params` give its dynamics, without swaps for an
/// acceleration-limited differential drive (a swap's legs change speed at once); else none. The world's rule,
/// for the fleet's nodes too.
pub fn resolution_of(
    spec: &AgentSpec,
    cooperation: Cooperation,
    params: Option<&DeadlockParams>,
) -> Resolution {
    match params {
        Some(p) if spec.deadlock && cooperation == Cooperation::Cell => {
            let r = p.resolution(spec.dynamics);
            if spec.drive_acceleration().is_some() {
                r.without_swaps()
            } else {
                r
            }
        }
        _ => Resolution::Off,
    }
}

/// Updates the progress of every yielding agent along its route, after the agents moved: the
/// distance it still has to go to its goal along guidance's route ([`vrvo_guidance::Guide::remaining`]),
/// or straight. Not the distance to the route point, which moves on along the path when the next
/// waypoint comes into sight (and, with a lead, past the waypoint on the line from the agent):
/// it moved every step, each step started a new stretch, and an agent stuck behind parked ones
/// never asked for way.
pub(super) fn observe_progress(
    agents: &mut [Agent],
    frozen: &Frozen,
    goal_tolerance: f64,
    params: &DeadlockParams,
) {
    for (a, y) in agents.iter_mut().zip(&frozen.yields) {
        if y.yields {
            let arrived = a.position.distance(a.spec.goal) <= goal_tolerance;
            let remaining = a.guide.as_ref().map_or_else(
                || a.position.distance(a.spec.goal),
                |g| g.remaining(a.position),
            );
            let yielding = params.yielding(a.spec.dynamics);
            a.progress
                .observe(remaining, a.spec.goal, arrived, &yielding);
        }
    }
}
