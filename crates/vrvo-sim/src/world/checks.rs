//! Step 5: the safety monitor checks every pair that could touch over the whole step, exactly.

use glam::DVec2;
use vrvo_dynamics::StepMotion;
use vrvo_planner::{Body, StaticObstacles};

use super::tally::min_opt;
use super::tally::AgentTally;
use super::{for_each_with, plan::Frozen, plan::Index, Agent, AgentId, Other, Scene};
use crate::grid::Grid;
use crate::monitor::{check_pair, check_static, PairCheck, MONITOR_MARGIN};
use crate::moving::MovingObstacleState;

/// What the monitor found for one agent in one step (pairs with higher-index agents only).
#[derive(Default)]
pub(super) struct Checks {
    pub(super) min_clearance: Option<f64>,
    pub(super) min_obstacle_clearance: Option<f64>,
    pub(super) collisions: Vec<(Other, PairCheck, bool)>,
}

impl Checks {
    /// Empties it for the next step, keeping its buffer.
    fn clear(&mut self) {
        self.min_clearance = None;
        self.min_obstacle_clearance = None;
        self.collisions.clear();
    }
}

/// An agent's motion in this step, as the monitor sees it.
#[derive(Clone, Copy)]
pub(super) struct Moved {
    motion: StepMotion,
    radius: f64,
    /// Upper bound of the distance travelled (m).
    travel: f64,
}

impl Moved {
    /// The motion `motion` of a disc of radius `radius` (m).
    pub(super) fn new(motion: StepMotion, radius: f64) -> Self {
        Self {
            motion,
            radius,
            travel: travel(&motion),
        }
    }
}

/// Shared, read-only inputs of the monitor.
struct CheckFrame<'a> {
    motions: &'a [Moved],
    bodies: &'a [Body],
    ids: &'a [AgentId],
    obstacle_motions: &'a [StepMotion],
    moving: &'a [MovingObstacleState],
    grid: &'a Grid,
    obstacles: &'a StaticObstacles,
    max_radius: f64,
    max_travel: f64,
}

/// Every agent's motion of this step as the monitor sees it, in a buffer reused from step to
/// step.
#[derive(Default)]
pub(super) struct Motions {
    moved: Vec<Moved>,
}

/// What the monitor checks against: the frozen state, its indexes and the scene.
pub(super) struct Frame<'a> {
    pub(super) frozen: &'a Frozen,
    pub(super) index: &'a Index,
    pub(super) scene: &'a Scene,
}

impl Motions {
    /// The slots of this step's motions, one per agent (`n`), for the pass that moves them.
    pub(super) fn slots(&mut self, n: usize) -> &mut [Moved] {
        let still = StepMotion::Linear {
            start: DVec2::ZERO,
            velocity: DVec2::ZERO,
            duration: 0.0,
        };
        let pad = Moved::new(still, 0.0);
        super::slots(&mut self.moved, n, pad)
    }

    /// Checks every agent's motion of this step (as the pass that moved them wrote it) against
    /// the others' (from their frozen positions), the moving obstacles' and the static obstacles,
    /// writing each agent's [`Checks`]; then runs `then` on the agent, and fills `tallies` with
    /// what the run's totals take of it ([`AgentTally`]).
    ///
    /// `then` may change the agent's own state: the other agents' checks read the frozen state
    /// and this step's motions, copied before the checks start. Without a `frame` (the world's
    /// monitor is off) nothing is checked: the agents' [`Checks`] are left empty.
    pub(super) fn check_all(
        &mut self,
        pool: Option<&rayon::ThreadPool>,
        agents: &mut [Agent],
        frame: Option<Frame<'_>>,
        tallies: &mut Vec<AgentTally>,
        then: impl Fn(&mut Agent) + Send + Sync,
    ) {
        let max_travel = self.moved.iter().map(|m| m.travel).fold(0.0, f64::max);
        let moved = &self.moved;
        let frame = frame.map(
            |Frame {
                 frozen,
                 index,
                 scene,
             }| CheckFrame {
                motions: moved,
                bodies: &frozen.bodies,
                ids: &frozen.ids,
                obstacle_motions: &scene.motions,
                moving: &scene.moving,
                grid: &index.grid,
                obstacles: &scene.obstacles,
                max_radius: index.max_radius,
                max_travel,
            },
        );
        let tallies = super::slots(tallies, agents.len(), AgentTally::default());
        for_each_with(pool, agents, tallies, |i, a, t| {
            match &frame {
                Some(frame) => monitor_agent(i, a, frame),
                None => a.checks.clear(),
            }
            then(a);
            *t = AgentTally::of(a);
        });
    }
}

/// An upper bound on the distance travelled during a motion (m): its largest speed times its
/// duration (the speed along a constant-acceleration step is convex in time).
fn travel(m: &StepMotion) -> f64 {
    let d = m.duration();
    m.velocity_at(0.0).length().max(m.velocity_at(d).length()) * d
}

/// Step 4 for one agent: its pairs with higher-index agents, moving and static obstacles.
fn monitor_agent(i: usize, a: &mut Agent, f: &CheckFrame<'_>) {
    let Moved {
        motion: m,
        radius: r,
        travel,
    } = f.motions[i];
    let bodies = f.bodies;
    let mut checks = std::mem::take(&mut a.checks);
    checks.clear();
    let reactive = |k: usize| bodies[k].cooperation.is_reactive();
    let p = bodies[i].position;
    f.grid.for_each_near(
        p,
        r + f.max_radius + travel + f.max_travel + MONITOR_MARGIN,
        |j| {
            if j <= i {
                return;
            }
            let o = &f.motions[j];
            if p.distance(bodies[j].position) > r + o.radius + travel + o.travel + MONITOR_MARGIN {
                return;
            }
            let (mj, rj) = (o.motion, o.radius);
            let c = check_pair(&m, r, &mj, rj);
            checks.min_clearance = min_opt(checks.min_clearance, Some(c.clearance));
            if c.is_collision() {
                let at_fault = (c.towards[0] && reactive(i)) || (c.towards[1] && reactive(j));
                checks
                    .collisions
                    .push((Other::Agent(f.ids[j]), c, at_fault));
            }
        },
    );
    for (k, (o, om)) in f.moving.iter().zip(f.obstacle_motions).enumerate() {
        if p.distance(o.position) > r + o.spec.radius + travel + self::travel(om) + MONITOR_MARGIN {
            continue;
        }
        let c = check_pair(&m, r, om, o.spec.radius);
        checks.min_obstacle_clearance = min_opt(checks.min_obstacle_clearance, Some(c.clearance));
        if c.is_collision() {
            checks
                .collisions
                .push((Other::MovingObstacle(k), c, c.towards[0] && reactive(i)));
        }
    }
    for (k, o) in f.obstacles.shapes().iter().enumerate() {
        if o.distance_to_point(p) > r + travel + MONITOR_MARGIN {
            continue;
        }
        let c = check_static(&m, r, o);
        checks.min_obstacle_clearance = min_opt(checks.min_obstacle_clearance, Some(c.clearance));
        if c.is_collision() {
            checks
                .collisions
                .push((Other::StaticObstacle(k), c, reactive(i)));
        }
    }
    a.checks = checks;
}
