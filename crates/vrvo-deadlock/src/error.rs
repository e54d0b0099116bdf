//! Errors of the resolver: invalid input only. Situations of a valid run (no feasible swap, a
//! time-out) are reported as mode changes, never as errors.

use thiserror::Error;
use vrvo_dynamics::DynamicsError;

/// Invalid input to the [`crate::Resolver`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DeadlockError {
    /// A parameter is out of its range (the message names it).
    #[error("deadlock parameter {what} is out of range: {value}")]
    BadParameter {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A position, velocity, goal or command is NaN or infinite.
    #[error("{what} of agent {agent} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The agent's id (`u64::MAX` for a moving obstacle).
        agent: u64,
    },
    /// A radius or limit is not finite and positive.
    #[error("{what} of agent {agent} must be finite and positive, got {value}")]
    NotPositive {
        /// Which input.
        what: &'static str,
        /// The agent's id (`u64::MAX` for a moving obstacle).
        agent: u64,
        /// The value given.
        value: f64,
    },
    /// A neighbour index is not an index into the agents given.
    #[error("agent {agent} lists neighbour index {index}, but only {count} agents were given")]
    BadNeighbour {
        /// The agent's id.
        agent: u64,
        /// The index given.
        index: usize,
        /// Number of agents.
        count: usize,
    },
    /// A dynamics model rejected a state or command.
    #[error("agent {agent}: {source}")]
    Dynamics {
        /// The agent's id.
        agent: u64,
        /// The model's error.
        source: DynamicsError,
    },
    /// Two agents have the same id.
    #[error("two agents have id {0}")]
    DuplicateId(u64),
}
