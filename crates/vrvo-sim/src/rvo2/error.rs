//! Why an operation of the RVO2-style simulator was refused.

use thiserror::Error;

/// Why an operation of [`super::Simulator`] was refused: bad input, a number that names nothing,
/// or a planner that could not compute a velocity. Nothing changed in the simulator when an
/// operation returns one (a step that fails moves no agent).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Rvo2Error {
    /// A parameter is not finite or not positive, named as RVO2 names it (`neighborDist`, ...).
    #[error("{what} must be finite and positive, got {value}")]
    NotPositive {
        /// RVO2's name of the parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter is negative or not finite where zero is allowed (`radius` of a visibility
    /// query).
    #[error("{what} must be finite and not negative, got {value}")]
    Negative {
        /// RVO2's name of the parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A point or vector has a NaN or infinite coordinate.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which point or vector.
        what: &'static str,
    },
    /// A share that is not in (0, 1] (`avoidanceShare`).
    #[error("{what} must be in (0, 1], got {value}")]
    NotAShare {
        /// The name of the parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// No agent has this number.
    #[error("agent {agent} does not exist: the simulator has {count} agents")]
    NoAgent {
        /// The number asked for.
        agent: usize,
        /// How many agents there are.
        count: usize,
    },
    /// No obstacle vertex has this number.
    #[error("obstacle vertex {vertex} does not exist: the simulator has {count} vertices")]
    NoVertex {
        /// The number asked for.
        vertex: usize,
        /// How many vertices there are.
        count: usize,
    },
    /// An agent's list of the last step (agent neighbours, obstacle neighbours, ORCA lines) is
    /// shorter than the index asked for.
    #[error("agent {agent} had {count} {what}, not {}", index + 1)]
    NoEntry {
        /// The agent.
        agent: usize,
        /// Which list: `agent neighbours`, `obstacle neighbours` or `ORCA lines`.
        what: &'static str,
        /// The index asked for (from 0).
        index: usize,
        /// The length of the list.
        count: usize,
    },
    /// A planner word that is not one of [`super::Engine::ALL`].
    #[error("unknown planner `{0}`, expected one of: orca, vrvo, bvc")]
    UnknownPlanner(String),
    /// An agent was added with the position alone before any defaults were set.
    #[error("no agent defaults: set them (setAgentDefaults) before adding an agent with its position alone")]
    NoDefaults,
    /// A polygon RVO2 refuses (fewer than two vertices, a vertex not finite).
    #[error("obstacle: {0}")]
    Obstacle(String),
    /// The obstacles are not convex polygons, which the cells of V-RVO and BVC need.
    #[error("obstacle for V-RVO: {0}")]
    CellObstacle(String),
    /// An agent's planner refused its input or its result is not finite.
    #[error("agent {agent}: {message}")]
    Agent {
        /// The agent.
        agent: usize,
        /// The planner's message.
        message: String,
    },
    /// The planning threads could not be started.
    #[error("cannot start {threads} planning threads: {message}")]
    Threads {
        /// How many were asked for.
        threads: usize,
        /// The operating system's message.
        message: String,
    },
}

/// `value`, or [`Rvo2Error::NotPositive`] naming `what` when it is not finite and positive.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64, Rvo2Error> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Rvo2Error::NotPositive { what, value })
    }
}

/// `v`, or [`Rvo2Error::NonFinite`] naming `what`.
pub(crate) fn finite(what: &'static str, v: glam::DVec2) -> Result<glam::DVec2, Rvo2Error> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Rvo2Error::NonFinite { what })
    }
}
