//! Why an agent is short of its goal at the end of a scene: its distance, speed, how long since it
//! last got closer, and the body in its way ([`ShortAgent`]), so that a regression in arrival can
//! be diagnosed from one run of `vrvo suite --why-short`.

use glam::DVec2;
use serde::Serialize;
use vrvo_geometry::StaticObstacle;
use vrvo_planner::FallbackKind;

use crate::World;

/// Progress (m) that counts as getting closer: the same 5 cm as yielding's default
/// (`vrvo_deadlock::YieldParams::progress`).
pub const PROGRESS: f64 = 0.05;

/// One agent's best distance to its goal so far, and the step it was reached.
#[derive(Debug, Clone, Copy)]
pub(super) struct Best {
    distance: f64,
    step: u64,
}

impl Best {
    pub(super) fn new(distance: f64) -> Self {
        Self { distance, step: 0 }
    }

    /// Records the distance after `step` steps: a new best when closer by [`PROGRESS`].
    pub(super) fn observe(&mut self, distance: f64, step: u64) {
        if distance < self.distance - PROGRESS {
            *self = Self { distance, step };
        }
    }
}

/// What stands in a short agent's way.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Blocker {
    /// Another agent, which is at its own goal (`parked`) or not; `gap` is the distance between
    /// the two discs (m).
    Agent {
        /// Its index in the scene.
        agent: usize,
        /// Whether it is within the goal tolerance of its own goal.
        parked: bool,
        /// Disc-to-disc distance (m).
        gap: f64,
    },
    /// A static obstacle; `gap` from the agent's disc (m).
    StaticObstacle {
        /// Its index.
        index: usize,
        /// Distance from the agent's disc (m).
        gap: f64,
    },
    /// A moving obstacle; `gap` disc to disc (m).
    MovingObstacle {
        /// Its index.
        index: usize,
        /// Disc-to-disc distance (m).
        gap: f64,
    },
    /// Nothing within reach: the corridor to the goal is clear.
    Nothing,
}

/// An agent short of its goal at the end of a scene, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShortAgent {
    /// The scene's seed.
    pub seed: u64,
    /// Its index in the scene.
    pub agent: usize,
    /// Distance from its goal (m).
    pub distance: f64,
    /// Speed at the end (m/s).
    pub speed: f64,
    /// Time since it last got [`PROGRESS`] closer to its goal than ever before (s).
    pub stalled_for: f64,
    /// The body in its corridor to the goal nearest to it (the segment to the goal widened by
    /// both radii), or else the nearest body within [`REACH`] of its disc.
    pub blocker: Blocker,
    /// Its planner's fallback in the last step, if any.
    pub fallback: Option<FallbackKind>,
    /// Whether its goal was inside its cell in the last step.
    pub goal_in_cell: bool,
    /// Whether it was asking its neighbours for way (yielding's request).
    pub requesting: bool,
    /// Whether it planned towards a point other than its route in the last step: it was
    /// yielding to a neighbour's request.
    pub yielding: bool,
}

/// How far from the agent's disc a body off its corridor still counts as its blocker (m).
pub const REACH: f64 = 0.5;

/// A candidate blocker: the body, the gap from the agent's disc, and whether it is in the corridor.
struct Candidate {
    blocker: Blocker,
    gap: f64,
    in_corridor: bool,
}

/// Whether a disc of `radius` at `c` meets the corridor from `p` to `goal` of half-width
/// `r + radius`, ahead of `p`.
fn in_corridor(p: DVec2, goal: DVec2, r: f64, c: DVec2, radius: f64) -> bool {
    let d = goal - p;
    let len = d.length();
    if len <= f64::EPSILON {
        return false;
    }
    let u = d / len;
    let t = (c - p).dot(u);
    t > 0.0 && t < len + radius && u.perp_dot(c - p).abs() < r + radius
}

/// The agents of `world` short of their goals, with `best` their records over the run.
pub(super) fn short_agents(
    world: &World,
    seed: u64,
    best: &[Best],
    obstacles: &[StaticObstacle],
) -> Vec<ShortAgent> {
    let views: Vec<_> = world.agents().collect();
    let dt = world.config().dt;
    let now = world.step_count();
    views
        .iter()
        .enumerate()
        .filter(|(_, a)| !a.arrived)
        .map(|(k, a)| {
            let (p, r, goal) = (a.position, a.spec.radius, a.route);
            let mut candidates: Vec<Candidate> = Vec::new();
            for (j, b) in views.iter().enumerate().filter(|&(j, _)| j != k) {
                candidates.push(Candidate {
                    blocker: Blocker::Agent {
                        agent: j,
                        parked: b.arrived,
                        gap: p.distance(b.position) - r - b.spec.radius,
                    },
                    gap: p.distance(b.position) - r - b.spec.radius,
                    in_corridor: in_corridor(p, goal, r, b.position, b.spec.radius),
                });
            }
            for (index, m) in world.moving_obstacles().iter().enumerate() {
                let gap = p.distance(m.position) - r - m.spec.radius;
                candidates.push(Candidate {
                    blocker: Blocker::MovingObstacle { index, gap },
                    gap,
                    in_corridor: in_corridor(p, goal, r, m.position, m.spec.radius),
                });
            }
            for (index, o) in obstacles.iter().enumerate() {
                let gap = o.distance_to_point(p) - r;
                let crosses = o
                    .closest_to_segment(p, goal)
                    .is_none_or(|(a, b)| a.distance(b) < r);
                candidates.push(Candidate {
                    blocker: Blocker::StaticObstacle { index, gap },
                    gap,
                    in_corridor: crosses,
                });
            }
            let nearest = |corridor: bool| {
                candidates
                    .iter()
                    .filter(|c| c.in_corridor == corridor && (corridor || c.gap <= REACH))
                    .min_by(|x, y| x.gap.total_cmp(&y.gap))
                    .map(|c| c.blocker)
            };
            let record = best.get(k).map_or(0, |b| b.step);
            ShortAgent {
                seed,
                agent: k,
                distance: p.distance(a.spec.goal),
                speed: a.velocity.length(),
                stalled_for: now.saturating_sub(record) as f64 * dt,
                blocker: nearest(true)
                    .or_else(|| nearest(false))
                    .unwrap_or(Blocker::Nothing),
                fallback: a.report.fallback.as_ref().map(|f| f.kind()),
                goal_in_cell: a.report.goal_in_cell,
                requesting: a.requesting,
                yielding: a.target != a.route,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::safety::run_world;
    use crate::{AgentSpec, DynamicsKind, WorldConfig};

    #[test]
    fn an_agent_behind_a_parked_one_is_short_with_the_parked_agent_in_its_way() {
        let mut world = World::new(WorldConfig::default()).unwrap_or_else(|e| panic!("{e}"));
        let spec = |p: DVec2, g: DVec2| AgentSpec {
            position: p,
            goal: g,
            dynamics: DynamicsKind::Double,
            // Without resolution the parked agents stay in the way.
            deadlock: false,
            ..AgentSpec::default()
        };
        // A wall of touching parked agents across the way, the goal just behind its middle one.
        let mut agents = vec![spec(DVec2::ZERO, DVec2::new(1.6, 0.0))];
        agents.extend((-3..=3).map(|k| {
            let parked = DVec2::new(1.0, 0.5 * f64::from(k));
            spec(parked, parked)
        }));
        world.add_agents(agents).unwrap_or_else(|e| panic!("{e}"));
        let outcome = run_world(&mut world, 3, 100).unwrap_or_else(|e| panic!("{e}"));
        let [short] = outcome.short.as_slice() else {
            panic!("{:?}", outcome.short)
        };
        assert_eq!((short.seed, short.agent), (3, 0));
        assert!(
            matches!(
                short.blocker,
                Blocker::Agent { agent: 1..=7, parked: true, gap } if (0.0..0.5).contains(&gap)
            ),
            "{short:?}"
        );
        assert!(
            // At the wall within a couple of seconds, and no closer for the rest of the 10 s.
            short.distance > 0.6 && (5.0..=10.0).contains(&short.stalled_for),
            "{short:?}"
        );
    }

    #[test]
    fn stalled_time_counts_from_the_last_step_that_got_five_centimetres_closer_than_ever() {
        let mut best = Best::new(2.0);
        for (step, d) in [(1, 1.97), (2, 1.96), (3, 1.99), (4, 1.94), (5, 1.92)] {
            best.observe(d, step);
        }
        // 1.97 and 1.96 are not 5 cm below 2.0; 1.94 is, at step 4; 1.92 is not 5 cm below it.
        assert_eq!((best.distance, best.step), (1.94, 4));
    }

    #[test]
    fn a_body_counts_as_in_the_corridor_only_ahead_and_within_both_radii() {
        let (p, g) = (DVec2::ZERO, DVec2::new(4.0, 0.0));
        assert!(in_corridor(p, g, 0.25, DVec2::new(2.0, 0.49), 0.25));
        assert!(!in_corridor(p, g, 0.25, DVec2::new(2.0, 0.51), 0.25));
        assert!(!in_corridor(p, g, 0.25, DVec2::new(-0.3, 0.0), 0.25));
        assert!(in_corridor(p, g, 0.25, DVec2::new(4.2, 0.0), 0.25));
        assert!(!in_corridor(p, g, 0.25, DVec2::new(4.3, 0.0), 0.25));
        assert!(!in_corridor(p, p, 0.25, DVec2::new(0.1, 0.0), 0.25));
    }
}
