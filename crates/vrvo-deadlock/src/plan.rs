//! Swap plans: the straight legs two agents follow to trade places, and their checks.
//!
//! This module holds the plans themselves ([`PlanKind`], [`SwapPlan`]) and the agents as planning
//! sees them; `profile` times the legs, `context` checks plans against their surroundings and
//! plans rotations, and `staged` plans one agent at a time on roadmaps.

mod context;
mod profile;
mod staged;

use glam::DVec2;
use serde::Serialize;
use vrvo_dynamics::Limits;

use crate::{DynamicsKind, EPSILON};

pub(crate) use context::PlanContext;
pub(crate) use profile::{leg_profile, phase_profile, Profile};

/// Legs shorter than this are no motion (m).
pub(crate) const MIN_LEG: f64 = EPSILON;

/// Which family a swap plan is from. Index 0 is the initiator (the deadlocked agent), 1 its
/// partner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum PlanKind {
    /// Both agents move at once, point-symmetric about their midpoint `m`, along the polygon of
    /// `rotation_vertices` vertices that circumscribes the circle through them: every point of
    /// either path is at least `|p_i - p_k| / 2` from `m`, so the two stay at least their start
    /// distance apart. Counter-clockwise or clockwise about `m`.
    Rotation {
        /// The sense of the rotation.
        counter_clockwise: bool,
    },
    /// One agent moves at a time, the other stands still, along paths of straight legs on a
    /// roadmap of sample points: agent `first` goes to a staging point, the other to a staging
    /// point of its own (or straight to the first's start), the first on to the other's start, and
    /// the other to the first's start. For narrow places where the two cannot circle each other
    /// (an agent in a slot between held neighbours, two agents in a corridor).
    Staged {
        /// The agent that moves first (0: the initiator, 1: the partner).
        first: usize,
    },
}

/// A swap plan: phases of straight legs. In each phase both agents go from where the previous
/// phase left them to their waypoint (one of them may stay put), with a common time profile, so
/// their distance is linear in the profile's progress. Positions in m.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwapPlan {
    /// The family.
    pub kind: PlanKind,
    /// Where the two agents start, at rest: `[initiator, partner]`.
    pub start: [DVec2; 2],
    /// The end of each phase: `[initiator, partner]`. The last is `[start[1], start[0]]`.
    pub waypoints: Vec<[DVec2; 2]>,
}

impl SwapPlan {
    /// The phases as `(from, to)` pairs of positions.
    pub fn phases(&self) -> impl Iterator<Item = ([DVec2; 2], [DVec2; 2])> + '_ {
        std::iter::once(self.start)
            .chain(self.waypoints.iter().copied())
            .zip(self.waypoints.iter().copied())
    }

    /// Length of agent `who`'s path (m).
    pub fn path_length(&self, who: usize) -> f64 {
        self.phases().map(|(f, t)| f[who].distance(t[who])).sum()
    }
}

/// One agent of a swap, as planning sees it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Mover {
    pub radius: f64,
    pub limits: Limits,
    pub dynamics: DynamicsKind,
    /// A differential drive's largest angular speed (rad/s).
    pub max_angular_speed: f64,
}

#[cfg(test)]
mod tests;
