//! What the resolver reads each step, and what it answers: plain data.

use glam::DVec2;
use vrvo_dynamics::{Command, DynamicsKind, KinematicState, Limits, StepMotion};
use vrvo_geometry::{Aabb, ConvexPolygon, StaticObstacle};

/// One agent as the resolver sees it in one step, after every agent has planned.
#[derive(Debug, Clone, Copy)]
pub struct AgentInput<'a> {
    /// A stable id: the resolver keeps each agent's mode and counters under it across steps, and
    /// lower ids win conflicts.
    pub id: u64,
    /// Position of the centre (m).
    pub position: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Goal (m).
    pub goal: DVec2,
    /// Radius (m), positive.
    pub radius: f64,
    /// Speed (m/s) and acceleration (m/s²) bounds; swaps keep within them.
    pub limits: Limits,
    /// Single or double integrator, or differential drive.
    pub dynamics: DynamicsKind,
    /// Heading (rad): a differential drive's own (it moves only along it; a swap turns it in
    /// place to face each leg first). The integrators' is ignored.
    pub heading: f64,
    /// A differential drive's largest angular speed (rad/s), positive; the integrators' is
    /// ignored.
    pub max_angular_speed: f64,
    /// Whether it takes part in deadlock resolution: only agents with deadlock resolution on that
    /// run V-RVO or BVC. Others (ORCA, non-reactive agents) are never chosen for a swap and never
    /// held; they are obstacles to the swaps.
    pub takes_part: bool,
    /// The cell its planner used this step (m); empty when it had none (ORCA, no cell).
    pub cell: &'a ConvexPolygon,
    /// Its neighbours this step, as indices into the slice of agents given with it (those its
    /// planner saw, in any order).
    pub neighbours: &'a [usize],
    /// The command its planner chose this step.
    pub command: Command,
}

impl AgentInput<'_> {
    pub(crate) fn state(&self) -> KinematicState {
        KinematicState::with_heading(self.position, self.velocity, self.heading)
    }
}

/// A scripted moving obstacle (a disc that follows its own motion and avoids nobody). It is
/// never held or swapped; swaps keep clear of it, pausing when it comes too close.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleInput {
    /// Position of the centre (m).
    pub position: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Radius (m), positive.
    pub radius: f64,
    /// Its braking deceleration (m/s²), positive.
    pub max_accel: f64,
    /// Its motion during this step.
    pub motion: StepMotion,
}

/// What does not move: static obstacles, walls, and the time step.
#[derive(Debug, Clone, Copy)]
pub struct Environment<'a> {
    /// Static convex obstacles (m).
    pub static_obstacles: &'a [StaticObstacle],
    /// Workspace walls: every disc stays inside (m). `None`: no walls.
    pub walls: Option<Aabb>,
    /// Time step (s), positive.
    pub dt: f64,
}

/// What an agent does this step, by the resolver's decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Directive {
    /// Apply the planner's command (mode `Default`, or `Deadlock` while waiting for a partner).
    Keep,
    /// Stop: velocity zero at once for a single integrator, braking at `max_accel` until at rest
    /// for a double integrator (mode `Hold`, or a swap that pauses or stops).
    Hold,
    /// This step of a swap: apply this command instead of the planner's.
    Swap(Command),
}

impl Directive {
    /// The command to apply, given the planner's.
    pub fn apply(self, planned: Command) -> Command {
        match self {
            Directive::Keep => planned,
            Directive::Hold => Command::Brake,
            Directive::Swap(c) => c,
        }
    }
}
