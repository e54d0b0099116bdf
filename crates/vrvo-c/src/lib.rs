#![doc = include_str!("../README.md")]
// A C ABI: every entry point takes raw pointers from C, checked for null before use.
#![allow(unsafe_code)]

mod agents;
mod error;
mod neighbours;
mod roles;
mod simulator;

pub use agents::*;
pub use error::{vrvo_last_error_message, VrvoStatus};
pub use neighbours::*;
pub use roles::*;
pub use simulator::*;

use vrvo_sim::rvo2::{AgentParams, Engine, Simulator};
use vrvo_sim::DVec2;

use error::Failure;

/// A point or vector in the plane: a position (m) or a velocity (m/s).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VrvoVector2 {
    /// First coordinate.
    pub x: f64,
    /// Second coordinate.
    pub y: f64,
}

impl From<VrvoVector2> for DVec2 {
    fn from(v: VrvoVector2) -> Self {
        DVec2::new(v.x, v.y)
    }
}

impl From<DVec2> for VrvoVector2 {
    fn from(v: DVec2) -> Self {
        Self { x: v.x, y: v.y }
    }
}

/// An agent's RVO2 parameters: those `vrvo_simulator_add_agent_with` and
/// `vrvo_simulator_set_agent_defaults` take.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VrvoAgentParams {
    /// Agents whose centres are closer than this are neighbours (m, finite, positive).
    pub neighbor_dist: f64,
    /// At most this many nearest agents are neighbours.
    pub max_neighbors: usize,
    /// Horizon of the velocity obstacles against agents (s, finite, positive).
    pub time_horizon: f64,
    /// Horizon of the velocity obstacles against static obstacles (s, finite, positive).
    pub time_horizon_obst: f64,
    /// Radius (m, finite, positive).
    pub radius: f64,
    /// Largest speed (m/s, finite, positive).
    pub max_speed: f64,
    /// The velocity a new agent starts with (m/s).
    pub velocity: VrvoVector2,
}

impl From<VrvoAgentParams> for AgentParams {
    fn from(p: VrvoAgentParams) -> Self {
        AgentParams {
            neighbor_dist: p.neighbor_dist,
            max_neighbors: p.max_neighbors,
            time_horizon: p.time_horizon,
            time_horizon_obst: p.time_horizon_obst,
            radius: p.radius,
            max_speed: p.max_speed,
            velocity: p.velocity.into(),
        }
    }
}

/// An ORCA line of the last step, in velocity space (m/s): the permitted velocities lie to the
/// left of `direction` (a unit vector) through `point`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VrvoLine {
    /// A point on the line (m/s).
    pub point: VrvoVector2,
    /// The line's direction (unit vector).
    pub direction: VrvoVector2,
}

/// What computes an agent's velocity; functions taking a planner take one of these values as a
/// `uint32_t` and refuse any other with `VRVO_STATUS_INVALID_ARGUMENT`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VrvoPlanner {
    /// RVO2's ORCA towards the preferred velocity (the default).
    Orca = 0,
    /// V-RVO towards `position + prefVelocity * timeHorizon`, no faster than `|prefVelocity|`.
    Vrvo = 1,
    /// BVC (the cell without the cones) towards the same goal as V-RVO.
    Bvc = 2,
}

impl VrvoPlanner {
    fn engine(self) -> Engine {
        match self {
            VrvoPlanner::Orca => Engine::Orca,
            VrvoPlanner::Vrvo => Engine::Vrvo,
            VrvoPlanner::Bvc => Engine::Bvc,
        }
    }

    fn of(engine: Engine) -> Self {
        match engine {
            Engine::Orca => VrvoPlanner::Orca,
            Engine::Vrvo => VrvoPlanner::Vrvo,
            Engine::Bvc => VrvoPlanner::Bvc,
        }
    }

    /// The planner of a C value, or an error naming the value.
    fn from_c(value: u32) -> Result<Self, Failure> {
        [VrvoPlanner::Orca, VrvoPlanner::Vrvo, VrvoPlanner::Bvc]
            .into_iter()
            .find(|p| *p as u32 == value)
            .ok_or_else(|| {
                Failure::invalid(format!(
                    "unknown planner {value}, expected VRVO_PLANNER_ORCA (0), VRVO_PLANNER_VRVO (1) or VRVO_PLANNER_BVC (2)"
                ))
            })
    }
}

/// An RVO2 simulator: agents, obstacles and their step. Opaque to C: made by
/// `vrvo_simulator_new` or `vrvo_simulator_new_with_defaults`, freed by `vrvo_simulator_free`.
pub struct VrvoSimulator {
    sim: Simulator,
}

/// The simulator behind a handle, or an error for a null one.
///
/// # Safety
/// `sim` is null or a handle from `vrvo_simulator_new*` not yet freed, used by one thread at a
/// time.
unsafe fn sim_ref<'a>(sim: *const VrvoSimulator) -> Result<&'a Simulator, Failure> {
    // SAFETY: the caller's contract: null (checked) or a live handle.
    unsafe { sim.as_ref() }
        .map(|s| &s.sim)
        .ok_or_else(|| Failure::null("simulator"))
}

/// The simulator behind a handle, mutably, or an error for a null one.
///
/// # Safety
/// As [`sim_ref`], and no other reference to it is alive.
unsafe fn sim_mut<'a>(sim: *mut VrvoSimulator) -> Result<&'a mut Simulator, Failure> {
    // SAFETY: the caller's contract: null (checked) or a live handle used by this thread alone.
    unsafe { sim.as_mut() }
        .map(|s| &mut s.sim)
        .ok_or_else(|| Failure::null("simulator"))
}

/// Writes `value` to `out`, or an error for a null `out`.
///
/// # Safety
/// `out` is null or valid for a write of a `T`.
unsafe fn write<T>(out: *mut T, value: T) -> Result<(), Failure> {
    if out.is_null() {
        return Err(Failure::null("out"));
    }
    // SAFETY: not null, and valid for a write by the caller's contract.
    unsafe { out.write(value) };
    Ok(())
}

/// The value behind `p`, or an error naming `what` for a null one.
///
/// # Safety
/// `p` is null or valid for a read of a `T`.
unsafe fn read<T: Copy>(p: *const T, what: &'static str) -> Result<T, Failure> {
    // SAFETY: the caller's contract: null (checked) or valid for a read.
    unsafe { p.as_ref() }
        .copied()
        .ok_or_else(|| Failure::null(what))
}
