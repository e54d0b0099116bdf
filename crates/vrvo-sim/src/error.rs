//! The errors of the simulator.

use thiserror::Error;
use vrvo_deadlock::DeadlockError;
use vrvo_dynamics::DynamicsError;
use vrvo_planner::PlanError;

/// Why the world could not be built or stepped.
#[derive(Debug, Error)]
pub enum SimError {
    /// A parameter is not finite or not positive (the message names it).
    #[error("{what} must be finite and positive, got {value}")]
    BadParameter {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A position, velocity or goal is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: String,
    },
    /// A new agent would overlap an agent already in the world.
    #[error("agent {new} at {position:?} overlaps agent {existing}")]
    Overlap {
        /// Id of the agent being added.
        new: u64,
        /// Id of the agent it overlaps.
        existing: u64,
        /// Position of the new agent (m).
        position: [f64; 2],
    },
    /// No agent has this id.
    #[error("no agent with id {0}")]
    UnknownAgent(u64),
    /// A static obstacle is invalid (the message names which).
    #[error("{0}")]
    Obstacles(PlanError),
    /// A bound of the sensing errors is invalid (the message names which).
    #[error("sensing: {0}")]
    Sensing(PlanError),
    /// A planner rejected its input.
    #[error("agent {agent}: {source}")]
    Plan {
        /// Id of the agent.
        agent: u64,
        /// The planner's error.
        source: PlanError,
    },
    /// A dynamics model rejected a state or command.
    #[error("agent {agent}: {source}")]
    Dynamics {
        /// Id of the agent.
        agent: u64,
        /// The model's error.
        source: DynamicsError,
    },
    /// The deadlock resolver rejected its input or parameters.
    #[error("deadlock resolution: {0}")]
    Deadlock(#[from] DeadlockError),
    /// The thread pool could not be built.
    #[error("cannot start {threads} planning threads: {message}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// The reason.
        message: String,
    },
    /// The guidance roadmap of an agent's radius could not be built.
    #[error("agent {agent}: guidance: {source}")]
    Guidance {
        /// Id of the agent.
        agent: u64,
        /// Why.
        source: vrvo_guidance::GuidanceError,
    },
}

pub(crate) fn positive(what: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimError::BadParameter { what, value })
    }
}
