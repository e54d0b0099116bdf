//! The inputs of one step as the resolver reads them: the [`Frame`] with its lookups, and the
//! checks of the inputs ([`validate`]).

use std::collections::HashMap;

use glam::DVec2;
use vrvo_dynamics::{Command, StepMotion};
use vrvo_geometry::{Bounds, StaticObstacle};

use crate::exec::stopping_point;
use crate::geometry::Capsule;
use crate::{AgentInput, DeadlockError, DynamicsKind, Environment, ObstacleInput};

/// Inputs of one step, with the lookups built once.
pub(super) struct Frame<'a, 'b> {
    pub(super) agents: &'a [AgentInput<'b>],
    pub(super) obstacles: &'a [ObstacleInput],
    pub(super) env: &'a Environment<'a>,
    pub(super) index: HashMap<u64, usize>,
    /// Agent indices in increasing id order.
    pub(super) order: Vec<usize>,
    pub(super) step: u64,
}

impl Frame<'_, '_> {
    pub(super) fn stop(&self, i: usize) -> DVec2 {
        let a = &self.agents[i];
        stopping_point(a.dynamics, &a.state(), a.limits.max_accel)
    }

    pub(super) fn capsule(&self, i: usize) -> Capsule {
        Capsule {
            a: self.agents[i].position,
            b: self.stop(i),
            radius: self.agents[i].radius,
        }
    }

    pub(super) fn bounds(&self, range: f64) -> Bounds {
        match self.env.walls {
            Some(w) => Bounds::Workspace(w),
            None => Bounds::Local { half_extent: range },
        }
    }

    pub(super) fn statics_near(&self, p: DVec2, range: f64) -> Vec<StaticObstacle> {
        self.env
            .static_obstacles
            .iter()
            .filter(|o| o.distance_to_point(p) <= range)
            .cloned()
            .collect()
    }

    pub(super) fn motion(&self, i: usize, command: &Command) -> Result<StepMotion, DeadlockError> {
        let a = &self.agents[i];
        a.dynamics
            .motion(&a.state(), command, &a.limits, self.env.dt)
            .map_err(|source| DeadlockError::Dynamics {
                agent: a.id,
                source,
            })
    }
}

/// Checks the inputs of a step: a positive finite `dt`; finite agent states, goals and commands;
/// positive finite radii and limits; neighbour indices within the agents; and moving obstacles
/// with finite states and positive finite radii and decelerations.
pub(super) fn validate(
    agents: &[AgentInput<'_>],
    obstacles: &[ObstacleInput],
    env: &Environment<'_>,
) -> Result<(), DeadlockError> {
    if !(env.dt.is_finite() && env.dt > 0.0) {
        return Err(DeadlockError::BadParameter {
            what: "dt",
            value: env.dt,
        });
    }
    let n = agents.len();
    for a in agents {
        for (what, v) in [
            ("position", a.position),
            ("velocity", a.velocity),
            ("goal", a.goal),
        ] {
            if !v.is_finite() {
                return Err(DeadlockError::NonFinite { what, agent: a.id });
            }
        }
        if a.dynamics == DynamicsKind::DifferentialDrive {
            if !a.heading.is_finite() {
                return Err(DeadlockError::NonFinite {
                    what: "heading",
                    agent: a.id,
                });
            }
            if !(a.max_angular_speed.is_finite() && a.max_angular_speed > 0.0) {
                return Err(DeadlockError::NotPositive {
                    what: "max_angular_speed",
                    agent: a.id,
                    value: a.max_angular_speed,
                });
            }
        }
        if let Command::Velocity(v) | Command::Acceleration(v) = a.command {
            if !v.is_finite() {
                return Err(DeadlockError::NonFinite {
                    what: "command",
                    agent: a.id,
                });
            }
        }
        for (what, v) in [
            ("radius", a.radius),
            ("max_speed", a.limits.max_speed),
            ("max_accel", a.limits.max_accel),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(DeadlockError::NotPositive {
                    what,
                    agent: a.id,
                    value: v,
                });
            }
        }
        if let Some(&index) = a.neighbours.iter().find(|&&j| j >= n) {
            return Err(DeadlockError::BadNeighbour {
                agent: a.id,
                index,
                count: n,
            });
        }
    }
    for o in obstacles {
        if !(o.position.is_finite() && o.velocity.is_finite()) {
            return Err(DeadlockError::NonFinite {
                what: "moving obstacle state",
                agent: u64::MAX,
            });
        }
        for (what, v) in [
            ("moving obstacle radius", o.radius),
            ("moving obstacle max_accel", o.max_accel),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(DeadlockError::NotPositive {
                    what,
                    agent: u64::MAX,
                    value: v,
                });
            }
        }
    }
    Ok(())
}
