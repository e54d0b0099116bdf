//! What the resolver keeps about each agent: its [`Status`] in deadlock resolution, what it
//! [`Resume`]s when a swap lets go of it, and its [`Record`] of progress for detection.

use std::collections::VecDeque;

use glam::DVec2;

use crate::Mode;

/// Where an agent is in deadlock resolution: its mode, and what goes with that mode alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Status {
    /// `Default`, planning on its own; it may be detected once `cooldown` steps have passed.
    Free { cooldown: u32 },
    /// `Default` for good: it gave up and is never detected again.
    GaveUp,
    /// `Deadlock`, its episode open and no swap yet: `waited` steps counted against
    /// `max_wait_steps`, the next attempt at step `next_try`.
    Waiting { waited: u32, next_try: u64 },
    /// `Deadlock`, one of the two agents of swap `swap`.
    Swapping { swap: u64, resume: Resume },
    /// `Hold` for swap `swap`.
    Held { swap: u64, resume: Resume },
}

/// What an agent claimed by a swap returns to when the swap ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Resume {
    /// [`Status::Free`] with this cooldown.
    Free { cooldown: u32 },
    /// [`Status::GaveUp`].
    GaveUp,
    /// Its own deadlock episode, open when the swap started: the swap resolves it or not.
    Episode,
}

impl Status {
    /// The mode it is in.
    pub(super) fn mode(self) -> Mode {
        match self {
            Status::Free { .. } | Status::GaveUp => Mode::Default,
            Status::Waiting { .. } | Status::Swapping { .. } => Mode::Deadlock,
            Status::Held { .. } => Mode::Hold,
        }
    }

    /// Whether a swap claims it (as one of its pair, or held).
    pub(super) fn claimed(self) -> bool {
        matches!(self, Status::Swapping { .. } | Status::Held { .. })
    }

    /// Whether it gave up, or will be when the swap that holds it lets go.
    pub(super) fn gave_up(self) -> bool {
        matches!(
            self,
            Status::GaveUp
                | Status::Held {
                    resume: Resume::GaveUp,
                    ..
                }
        )
    }

    /// Whether its own deadlock episode is open.
    pub(super) fn episode(self) -> bool {
        matches!(
            self,
            Status::Waiting { .. }
                | Status::Swapping {
                    resume: Resume::Episode,
                    ..
                }
        )
    }

    /// What it returns to when a swap that claims it now ends (its episode, if open, ended).
    pub(super) fn resume(self) -> Resume {
        match self {
            Status::Free { cooldown } => Resume::Free { cooldown },
            Status::GaveUp => Resume::GaveUp,
            Status::Waiting { .. } => Resume::Episode,
            Status::Swapping { resume, .. } | Status::Held { resume, .. } => resume,
        }
    }
}

impl Resume {
    /// The status it resumes, with any episode of its own closed.
    pub(super) fn status(self) -> Status {
        match self {
            Resume::Free { cooldown } => Status::Free { cooldown },
            Resume::GaveUp => Status::GaveUp,
            // An episode is only detected after the cooldown has run out.
            Resume::Episode => Status::Free { cooldown: 0 },
        }
    }
}

/// What the resolver keeps about one agent.
#[derive(Debug, Clone)]
pub(super) struct Record {
    pub(super) status: Status,
    /// Consecutive stuck steps (instantaneous speed test).
    pub(super) stuck: u32,
    /// Positions and distances to the goal of the last steps in which it was away from its goal,
    /// at most `detect_steps + 1` (window tests).
    pub(super) trail: VecDeque<(DVec2, f64)>,
    /// The least distance to its goal before the window, in this stretch away from it (m).
    pub(super) best_before: f64,
    /// Episodes that ended without a swap.
    pub(super) attempts: u32,
    /// Swaps it initiated.
    pub(super) swaps: u32,
}

impl Default for Record {
    fn default() -> Self {
        Self {
            status: Status::Free { cooldown: 0 },
            stuck: 0,
            trail: VecDeque::new(),
            best_before: f64::INFINITY,
            attempts: 0,
            swaps: 0,
        }
    }
}

impl Record {
    /// Forgets how long it has been stuck.
    pub(super) fn reset(&mut self) {
        self.stuck = 0;
        self.trail.clear();
        self.best_before = f64::INFINITY;
    }

    /// Adds this step to the window (or empties it when the agent is at its goal).
    pub(super) fn push(&mut self, position: DVec2, distance: f64, away: bool, len: usize) {
        if !away {
            self.reset();
            return;
        }
        self.trail.push_back((position, distance));
        while self.trail.len() > len {
            if let Some((_, d)) = self.trail.pop_front() {
                self.best_before = self.best_before.min(d);
            }
        }
    }
}
