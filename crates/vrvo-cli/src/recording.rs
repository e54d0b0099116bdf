//! The recording of one run: what the writers take, in plain data.

use std::collections::{HashMap, HashSet};

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// The smallest width and height (m) of [`Recording::extent`], so a recording of one agent standing
/// still still has a visible scale.
pub const MIN_EXTENT: f64 = 1.0;

/// One run, as the writers see it: the scene, the agents and one [`Frame`] per recorded step.
///
/// Agents are identified by [`AgentInfo::id`], not by their place in a list: a frame lists the
/// agents present at that step ([`Frame::agents`], each with its `id`), so agents can join or leave
/// between frames. An agent absent from a frame is not in the scene at that step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Recording {
    /// The scenario's name (the `name` of its file).
    pub scenario: String,
    /// The planner's name, for example `"vrvo"` or `"orca"`.
    pub planner: String,
    /// The dynamics' name, for example `"single_integrator"`.
    pub dynamics: String,
    /// The simulation time step (s).
    pub dt: f64,
    /// The static obstacles: one polygon each, vertices (m) in order (counter-clockwise in
    /// scenario files), the last vertex joined back to the first.
    pub obstacles: Vec<Vec<DVec2>>,
    /// Every agent that appears in any frame, each once.
    pub agents: Vec<AgentInfo>,
    /// The recorded frames in time order; the first one (step 0) is the initial state.
    pub frames: Vec<Frame>,
    /// The collisions of the run, in time order.
    pub collisions: Vec<Collision>,
}

/// What does not change about an agent during a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentInfo {
    /// The agent's identifier, unique in the recording (agents are numbered from 0 in scenario
    /// files).
    pub id: usize,
    /// The agent's radius (m).
    pub radius: f64,
    /// Where the agent starts (m).
    pub start: DVec2,
    /// Where the agent is going (m).
    pub goal: DVec2,
    /// The agent's colour: an index into [`crate::PALETTE`], taken modulo its length.
    pub colour: usize,
}

/// The state of the scene at one recorded step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// The simulation step (0 for the initial state).
    pub step: u64,
    /// The simulation time (s), usually `step * dt`.
    pub time: f64,
    /// The agents present at this step, each once, in the order the CSV lists them.
    pub agents: Vec<AgentFrame>,
    /// The moving obstacles at this step. An obstacle's place in this list is its identity (the
    /// index a [`Other::MovingObstacle`] names), the same in every frame.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub moving_obstacles: Vec<MovingObstacleFrame>,
}

/// The state of one agent at one recorded step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentFrame {
    /// The agent's [`AgentInfo::id`].
    pub id: usize,
    /// The agent's centre (m).
    pub position: DVec2,
    /// The agent's velocity (m/s).
    pub velocity: DVec2,
    /// The agent's heading (rad, in `(-π, π]`, counter-clockwise from +x): a differential drive's
    /// own, for the integrators the direction they last moved in ([`vrvo_sim::AgentView::heading`]).
    /// Recordings written before headings read back with 0.
    #[serde(default)]
    pub heading: f64,
    /// The cell (buffered Voronoi cell, a convex polygon with vertices in m) the planner used at
    /// this step, if it used one and the run recorded it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell: Option<Vec<DVec2>>,
    /// The agent's planner mode at this step, if the planner has modes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<Mode>,
}

pub use vrvo_sim::Mode;

/// A moving obstacle (a disc) at one recorded step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MovingObstacleFrame {
    /// The obstacle's centre (m).
    pub position: DVec2,
    /// The obstacle's radius (m).
    pub radius: f64,
}

pub use vrvo_sim::{AgentId, Other};

/// A contact found during a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Collision {
    /// The step at which the contact was found.
    pub step: u64,
    /// The time of that step (s).
    pub time: f64,
    /// The agent in contact, by its [`AgentInfo::id`].
    pub agent: usize,
    /// What it touched.
    pub other: Other,
    /// Where the contact is (m): a point between the two shapes.
    pub position: DVec2,
    /// The clearance (m): the distance between the two shapes, negative when they overlap.
    pub clearance: f64,
}

/// Why a [`Recording`] cannot be written: its parts do not fit together.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RecordingError {
    /// Two entries of [`Recording::agents`] have the same id.
    #[error("agent {id} is listed twice in the recording's agents")]
    DuplicateAgent {
        /// The repeated id.
        id: usize,
    },
    /// A frame names an agent that [`Recording::agents`] does not list.
    #[error("step {step}: agent {id} is not in the recording's agents")]
    UnknownAgent {
        /// The frame's step.
        step: u64,
        /// The unknown id.
        id: usize,
    },
    /// A frame lists the same agent twice.
    #[error("step {step}: agent {id} appears twice in the frame")]
    AgentTwiceInFrame {
        /// The frame's step.
        step: u64,
        /// The repeated id.
        id: usize,
    },
    /// A collision names an agent or static obstacle that the recording does not have.
    #[error("the collision at step {step} names {what}, which the recording does not have")]
    UnknownCollider {
        /// The collision's step.
        step: u64,
        /// What it names, for example `agent 7` or `static obstacle 2`.
        what: String,
    },
}

impl Recording {
    /// The recording of a run of `scenario` before its first frame: its name, the agents'
    /// planner and dynamics ([`vrvo_sim::one_label`]), its step, obstacles and agents (id =
    /// index, colour = index).
    pub fn of_scenario(scenario: &vrvo_scenario::Scenario) -> Self {
        Self {
            scenario: scenario.name.clone(),
            planner: vrvo_sim::one_label(scenario.agents.iter().map(|a| a.planner)),
            dynamics: vrvo_sim::one_label(scenario.agents.iter().map(|a| a.dynamics)),
            dt: scenario.dt,
            obstacles: scenario.obstacles.clone(),
            agents: scenario
                .agents
                .iter()
                .enumerate()
                .map(|(k, a)| AgentInfo {
                    id: k,
                    radius: a.radius,
                    start: a.position,
                    goal: a.goal,
                    colour: k,
                })
                .collect(),
            frames: Vec::new(),
            collisions: Vec::new(),
        }
    }

    /// Checks that the parts fit together: agent ids are unique, every frame lists only known
    /// agents and each at most once, and collisions name known agents and static obstacles.
    /// Every writer of a recording checks this first.
    pub fn validate(&self) -> Result<(), RecordingError> {
        let mut known = HashSet::with_capacity(self.agents.len());
        for agent in &self.agents {
            if !known.insert(agent.id) {
                return Err(RecordingError::DuplicateAgent { id: agent.id });
            }
        }
        let mut seen = HashSet::new();
        for frame in &self.frames {
            seen.clear();
            for state in &frame.agents {
                if !known.contains(&state.id) {
                    return Err(RecordingError::UnknownAgent {
                        step: frame.step,
                        id: state.id,
                    });
                }
                if !seen.insert(state.id) {
                    return Err(RecordingError::AgentTwiceInFrame {
                        step: frame.step,
                        id: state.id,
                    });
                }
            }
        }
        for collision in &self.collisions {
            let unknown = |what: String| RecordingError::UnknownCollider {
                step: collision.step,
                what,
            };
            if !known.contains(&collision.agent) {
                return Err(unknown(format!("agent {}", collision.agent)));
            }
            match collision.other {
                Other::Agent(id) if !known.contains(&(id.0 as usize)) => {
                    return Err(unknown(format!("agent {}", id.0)));
                }
                Other::StaticObstacle(index) if index >= self.obstacles.len() => {
                    return Err(unknown(format!("static obstacle {index}")));
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The recording with every `every`-th frame (by place in [`Recording::frames`]: the first,
    /// the `every`-th, the `2 * every`-th, ...) and always the last one; `every` 0 or 1 keeps all.
    ///
    /// ```
    /// # use vrvo_cli::{Frame, Recording};
    /// # let frame = |step: u64| Frame { step, time: step as f64 * 0.1, agents: vec![], moving_obstacles: vec![] };
    /// # let recording = Recording { scenario: "s".into(), planner: "vrvo".into(), dynamics: "single_integrator".into(),
    /// #     dt: 0.1, obstacles: vec![], agents: vec![], frames: (0..8).map(frame).collect(), collisions: vec![] };
    /// let steps: Vec<u64> = recording.thinned(3).frames.iter().map(|f| f.step).collect();
    /// assert_eq!(steps, [0, 3, 6, 7]);
    /// ```
    pub fn thinned(&self, every: usize) -> Recording {
        let Recording {
            scenario,
            planner,
            dynamics,
            dt,
            obstacles,
            agents,
            frames,
            collisions,
        } = self;
        Recording {
            scenario: scenario.clone(),
            planner: planner.clone(),
            dynamics: dynamics.clone(),
            dt: *dt,
            obstacles: obstacles.clone(),
            agents: agents.clone(),
            frames: thinned_frames(frames, every).cloned().collect(),
            collisions: collisions.clone(),
        }
    }

    /// The recording with every `every`-th agent (by place in [`Recording::agents`]: the first,
    /// the `every`-th, ...) and every agent named by a collision, in every frame; `every` 0 or 1
    /// keeps all. Collisions, obstacles and moving obstacles are all kept.
    pub fn with_every_nth_agent(&self, every: usize) -> Recording {
        let every = every.max(1);
        let mut kept: HashSet<usize> = self.agents.iter().step_by(every).map(|a| a.id).collect();
        for c in &self.collisions {
            kept.insert(c.agent);
            if let Other::Agent(id) = c.other {
                kept.insert(id.0 as usize);
            }
        }
        let mut out = self.thinned(1);
        out.agents.retain(|a| kept.contains(&a.id));
        for frame in &mut out.frames {
            frame.agents.retain(|s| kept.contains(&s.id));
        }
        out
    }

    /// How many simulation steps apart the frames are: the step of the second frame less that of
    /// the first (1 for a recording of every step), 1 with fewer than two frames.
    pub fn step_spacing(&self) -> u64 {
        match self.frames.as_slice() {
            [first, second, ..] => second.step.saturating_sub(first.step).max(1),
            _ => 1,
        }
    }

    /// The agents by id.
    pub(crate) fn agents_by_id(&self) -> HashMap<usize, &AgentInfo> {
        self.agents.iter().map(|a| (a.id, a)).collect()
    }

    /// The region the plot and the replay show, as `(min, max)` corners (m): the smallest
    /// axis-aligned box that holds every agent's disc at its start, its goal and every recorded
    /// position, every moving obstacle's disc in every frame and every static obstacle vertex,
    /// widened about its centre to at least [`MIN_EXTENT`] in each direction. Cells and collision
    /// points do not count. Non-finite numbers are left out; with nothing left it is
    /// `(-1, -1)`–`(1, 1)`.
    pub fn extent(&self) -> (DVec2, DVec2) {
        self.extent_of(&self.frames.iter().collect::<Vec<_>>())
    }

    /// [`Recording::extent`] as if the recording had only `frames`.
    pub(crate) fn extent_of(&self, frames: &[&Frame]) -> (DVec2, DVec2) {
        let mut min = DVec2::splat(f64::INFINITY);
        let mut max = DVec2::splat(f64::NEG_INFINITY);
        let mut add = |centre: DVec2, radius: f64| {
            let radius = if radius.is_finite() {
                radius.max(0.0)
            } else {
                0.0
            };
            if centre.is_finite() {
                min = min.min(centre - radius);
                max = max.max(centre + radius);
            }
        };
        let radii: HashMap<usize, f64> = self.agents.iter().map(|a| (a.id, a.radius)).collect();
        for agent in &self.agents {
            add(agent.start, agent.radius);
            add(agent.goal, agent.radius);
        }
        for frame in frames {
            for state in &frame.agents {
                add(state.position, radii.get(&state.id).copied().unwrap_or(0.0));
            }
            for obstacle in &frame.moving_obstacles {
                add(obstacle.position, obstacle.radius);
            }
        }
        for vertex in self.obstacles.iter().flatten() {
            add(*vertex, 0.0);
        }
        if min.x > max.x || min.y > max.y {
            return (DVec2::splat(-1.0), DVec2::splat(1.0));
        }
        let centre = (min + max) / 2.0;
        let half = ((max - min) / 2.0).max(DVec2::splat(MIN_EXTENT / 2.0));
        (centre - half, centre + half)
    }
}

/// Every `every`-th frame (by place: the first, the `every`-th, ...) and always the last one;
/// `every` 0 or 1 gives them all.
pub(crate) fn thinned_frames(frames: &[Frame], every: usize) -> impl Iterator<Item = &Frame> {
    let every = every.max(1);
    let last = frames.len().saturating_sub(1);
    frames
        .iter()
        .enumerate()
        .filter(move |(k, _)| k % every == 0 || *k == last)
        .map(|(_, f)| f)
}

/// The note a thinned replay or plot carries, for frames `every` steps apart: `"every 12th step
/// shown"`; `None` for every step.
pub(crate) fn thinning_note(every: u64) -> Option<String> {
    (every > 1).then(|| format!("every {} step shown", ordinal(every)))
}

/// The note a plot or replay of every `every`-th agent carries: `"every 4th agent shown"`; `None`
/// for every agent.
pub(crate) fn agent_note(every: usize) -> Option<String> {
    (every > 1).then(|| format!("every {} agent shown", ordinal(every as u64)))
}

/// `1st`, `2nd`, `3rd`, `4th`, ..., `11th`, `12th`, `13th`, ..., `21st`, ...
fn ordinal(n: u64) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

/// The frames of a running simulation, kept within a byte budget whatever the run's length: every
/// frame while their JSON (as the replay embeds it) fits in the budget; when it would not, every
/// other kept frame is dropped and only every `2 * stride`-th step is kept from then on. The first
/// frame and the newest one are always kept, so the memory held is about the budget (at least
/// those two frames).
///
/// The newest frame stays open until the next one arrives ([`FrameKeeper::newest_mut`]), so a
/// planner's cell, known only after the step, can still be added to the state it planned from.
#[derive(Debug, Clone)]
pub struct FrameKeeper {
    budget: usize,
    stride: u64,
    kept: Vec<(Frame, usize)>,
    kept_bytes: usize,
    newest: Option<Frame>,
}

impl FrameKeeper {
    /// A keeper for frames whose JSON takes at most `budget` bytes (`usize::MAX`: keep every frame).
    pub fn new(budget: usize) -> Self {
        FrameKeeper {
            budget,
            stride: 1,
            kept: Vec::new(),
            kept_bytes: 0,
            newest: None,
        }
    }

    /// Adds the newest frame; the one before it is then final, and kept if the stride and the
    /// budget allow. Frames must come in step order, starting at step 0, one per step.
    pub fn push(&mut self, frame: Frame) {
        if let Some(previous) = self.newest.replace(frame) {
            self.offer(previous);
        }
    }

    /// The newest frame, still open for changes.
    pub fn newest_mut(&mut self) -> Option<&mut Frame> {
        self.newest.as_mut()
    }

    /// Keeps `frame` if its step is on the stride, doubling the stride while the budget is full.
    fn offer(&mut self, frame: Frame) {
        if !frame.step.is_multiple_of(self.stride) {
            return;
        }
        let size = json_len(&frame);
        while self.kept_bytes.saturating_add(size) > self.budget && self.kept.len() > 1 {
            self.stride = self.stride.saturating_mul(2);
            let stride = self.stride;
            self.kept.retain(|(f, _)| f.step.is_multiple_of(stride));
            self.kept_bytes = self.kept.iter().map(|(_, size)| size).sum();
            if !frame.step.is_multiple_of(self.stride) {
                return;
            }
        }
        self.kept_bytes += size;
        self.kept.push((frame, size));
    }

    /// How many steps apart the kept frames are (1 while every frame fits).
    pub fn stride(&self) -> u64 {
        self.stride
    }

    /// The kept frames and the newest, in step order.
    pub fn into_frames(self) -> Vec<Frame> {
        let mut frames: Vec<Frame> = self.kept.into_iter().map(|(f, _)| f).collect();
        frames.extend(self.newest);
        frames
    }
}

/// The length (bytes) of a value's compact JSON, without building the text.
pub(crate) fn json_len(value: &impl Serialize) -> usize {
    struct Count(usize);
    impl std::io::Write for Count {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0 += buf.len();
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let mut count = Count(0);
    // Counting cannot fail, and the recording's types always serialise.
    let _ = serde_json::to_writer(&mut count, value);
    count.0
}

#[cfg(test)]
mod tests;
