//! Which of the bodies around an agent its planner is given, and as what: the rule the cells'
//! safety rests on, in one place for the simulator and for a robot.

use glam::DVec2;
use vrvo_dynamics::{DynamicsKind, Limits};
use vrvo_vo::AgentNeighbors;

use crate::{AgentState, MovingObstacle, Neighbour, PlanError};

vrvo_dynamics::spelled_enum! {
    /// How a planner takes part in collision avoidance: what other planners may assume of its
    /// agent ([`crate::Planner::cooperation`]). Spelled `none`, `cell` and `reciprocal` (in fleet
    /// messages, for one).
    Cooperation, "cooperation" {
        /// It avoids no one (a scripted agent, a person, a robot running something unknown):
        /// every planner treats it as a moving obstacle, and it is never at fault in a collision.
        None => "none",
        /// It keeps to its buffered Voronoi cell every step (V-RVO, BVC). A cell is built from
        /// the agent's cooperating neighbours and is safe only if every body that could reach it
        /// within the step is among the bodies it was built from ([`Surroundings`] sees to
        /// that). Cell planners cooperate only with each other: anyone else is a moving obstacle
        /// to them, given a plain velocity obstacle and its stopping distance kept free.
        Cell => "cell",
        /// It takes its half of reciprocal avoidance (ORCA). It treats every body as a neighbour
        /// that takes the other half, as RVO2 does, non-reactive ones included.
        Reciprocal => "reciprocal",
    }
}

impl Cooperation {
    /// Whether it avoids collisions at all.
    pub fn is_reactive(self) -> bool {
        self != Cooperation::None
    }

    /// Whether an agent of this kind treats a body of kind `other` as a cooperating
    /// [`Neighbour`] (else as a [`MovingObstacle`]).
    pub fn cooperates_with(self, other: Cooperation) -> bool {
        match self {
            Cooperation::Cell => other == Cooperation::Cell,
            Cooperation::Reciprocal => true,
            Cooperation::None => false,
        }
    }
}

/// Another body around the planning agent (or the agent itself), at the start of the step, as
/// sensed or received.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Position of the centre (m).
    pub position: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Radius (m), positive.
    pub radius: f64,
    /// Its acceleration bound (m/s²), positive: the braking-segment cells need it.
    pub max_accel: f64,
    /// How far it can get within the step, plus for a double integrator its braking distance after
    /// it (m): [`DynamicsKind::reach`]. [`Body::new`] computes it.
    pub reach: f64,
    /// How it avoids collisions.
    pub cooperation: Cooperation,
}

impl Body {
    /// A body with its [reach](Body::reach) over a step of `dt` (s) computed from its dynamics and
    /// limits (m/s, m/s²).
    pub fn new(
        position: DVec2,
        velocity: DVec2,
        radius: f64,
        dynamics: DynamicsKind,
        limits: Limits,
        cooperation: Cooperation,
        dt: f64,
    ) -> Self {
        Self {
            position,
            velocity,
            radius,
            max_accel: limits.max_accel,
            reach: dynamics.reach(velocity.length(), &limits, dt).0,
            cooperation,
        }
    }

    /// The planning agent itself as a body, with the dynamics and cooperation of its planner.
    pub fn of_agent(
        agent: &AgentState,
        dynamics: DynamicsKind,
        cooperation: Cooperation,
        dt: f64,
    ) -> Self {
        let limits = Limits {
            max_speed: agent.max_speed,
            max_accel: agent.max_accel,
        };
        Self::new(
            agent.position,
            agent.velocity,
            agent.radius,
            dynamics,
            limits,
            cooperation,
            dt,
        )
    }

    /// Whether this body and `other` could touch within the step: their centres are closer than
    /// the sum of their radii and reaches.
    pub fn may_reach(&self, other: &Body) -> bool {
        let critical = self.radius + other.radius + self.reach + other.reach;
        self.position.distance_squared(other.position) < critical * critical
    }

    fn validate(&self, what: &'static str) -> Result<(), PlanError> {
        if !(self.position.is_finite() && self.velocity.is_finite()) {
            return Err(PlanError::NonFinite { what });
        }
        for value in [self.radius, self.max_accel] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PlanError::BadParameter { what, value });
            }
        }
        if !(self.reach.is_finite() && self.reach >= 0.0) {
            return Err(PlanError::BadParameter {
                what,
                value: self.reach,
            });
        }
        Ok(())
    }
}

/// RVO2's two neighbour parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Selection {
    /// Only bodies whose centres are closer than this are neighbours by count (m), positive.
    pub neighbor_dist: f64,
    /// At most this many nearest bodies are neighbours by count.
    pub max_neighbors: usize,
}

impl Default for Selection {
    /// The scenario files' defaults: 5 m and 20 neighbours.
    fn default() -> Self {
        Self {
            neighbor_dist: 5.0,
            max_neighbors: 20,
        }
    }
}

/// `x` (a distance, or a squared distance) widened by a relative `1e-9` and an absolute `1e-12`
/// (m or m²): a bound a little beyond `x`, so that a search bounded by it, or a test against it,
/// misses nothing at `x` to within rounding.
pub fn just_beyond(x: f64) -> f64 {
    x * (1.0 + 1e-9) + 1e-12
}

/// Where to look for the bodies that could reach an agent: a caller's spatial index.
pub trait Nearby {
    /// Calls `f` with the index of every body whose centre may be within `range` (m) of
    /// `center` (m). Calling it with more is harmless; missing one loses the guarantee.
    fn for_each_near(&self, center: DVec2, range: f64, f: impl FnMut(usize));
}

/// Every body is near: the brute-force index of [`Surroundings::select`].
struct Everyone(usize);

impl Nearby for Everyone {
    fn for_each_near(&self, _: DVec2, _: f64, f: impl FnMut(usize)) {
        (0..self.0).for_each(f);
    }
}

/// The bodies around an agent as a caller with its own spatial index has them
/// ([`Surroundings::complete`]).
#[derive(Debug, Clone, Copy)]
pub struct Indexed<'a, N> {
    /// Every body the index holds; the agent itself may be one of them, at `me`.
    pub bodies: &'a [Body],
    /// The agent's own index among `bodies`, if it is there.
    pub me: Option<usize>,
    /// The agent's neighbours by count: its `max_neighbors` nearest within `neighbor_dist`,
    /// nearest first, in the order the caller's search found ties.
    pub nearest: &'a AgentNeighbors,
    /// The index over `bodies`.
    pub nearby: &'a N,
    /// An upper bound of every body's radius plus reach (m).
    pub max_radius_reach: f64,
}

/// A planner's inputs chosen from the bodies around its agent: its [`Neighbour`]s and
/// [`MovingObstacle`]s, in reused buffers.
///
/// The rule, for an agent `i`:
/// 1. Its neighbours by count: the [`Selection::max_neighbors`] nearest bodies whose centres are
///    within [`Selection::neighbor_dist`] (RVO2's rule; ties by the order given).
/// 2. For a [`Cooperation::Cell`] agent, also every body `j` that could reach its cell within the
///    step, whatever the count: `|p_i - p_j| < r_i + r_j + reach_i + reach_j`
///    ([`Body::may_reach`]), nearest first.
/// 3. Each chosen body is a neighbour if the agent [cooperates with](Cooperation::cooperates_with)
///    it, else a moving obstacle; then the given moving obstacles closer than
///    `neighbor_dist + radius + reach_i`.
///
/// **The guarantee.** Two cell agents planned this way never collide within the step: each is
/// given the other whenever they could touch, so their cells are disjoint, and each stays in its
/// own. It needs, from the caller:
/// - every body within `r_i + reach_i + max_j (r_j + reach_j)` of the agent among the bodies it
///   is given (a sensor's range, or a fleet's messages, must cover that);
/// - each body's reach from its true limits ([`Body::new`]), and every state from the same
///   instant (extrapolate older ones);
/// - the other cell agents planning by the same rule.
///
/// A planner called with fewer neighbours (say only the 10 nearest) plans a cell that another
/// agent may enter: the guarantee is gone, silently. Double integrators need the braking distance
/// in the reach, which [`Body::new`] adds.
#[derive(Debug, Clone, Default)]
pub struct Surroundings {
    nearest: AgentNeighbors,
    extra: Vec<(f64, usize)>,
    chosen: Vec<usize>,
    pub(crate) neighbours: Vec<Neighbour>,
    pub(crate) moving: Vec<MovingObstacle>,
}

impl Surroundings {
    /// Empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Chooses the inputs of an agent `me` from every body it knows of (`bodies`, not including
    /// itself) and the moving obstacles it knows of, by the rule of the type docs. Errors name a
    /// body with a non-finite or non-positive value.
    pub fn select(
        &mut self,
        me: &Body,
        selection: &Selection,
        bodies: &[Body],
        moving: &[MovingObstacle],
    ) -> Result<(), PlanError> {
        me.validate("agent")?;
        for b in bodies {
            b.validate("neighbour")?;
        }
        let nd = selection.neighbor_dist;
        if !(nd.is_finite() && nd > 0.0) {
            return Err(PlanError::BadParameter {
                what: "neighbor_dist",
                value: nd,
            });
        }
        let mut nearest = std::mem::take(&mut self.nearest);
        if nearest.max_neighbors() != selection.max_neighbors {
            nearest = AgentNeighbors::new(selection.max_neighbors);
        }
        nearest.clear();
        let mut range_sq = nd * nd;
        for (j, b) in bodies.iter().enumerate() {
            nearest.insert(me.position.distance_squared(b.position), j, &mut range_sq);
        }
        let around = Indexed {
            bodies,
            me: None,
            nearest: &nearest,
            nearby: &Everyone(bodies.len()),
            max_radius_reach: f64::INFINITY,
        };
        self.complete(me, nd, around, moving);
        self.nearest = nearest;
        Ok(())
    }

    /// [`Surroundings::select`] for a caller that found the agent's neighbours by count with an
    /// index of its own (the simulator, with RVO2's kd-tree): adds the bodies that could reach the
    /// agent, found through `around.nearby` (not searched when the list is full and its farthest
    /// is beyond any body's reach: all nearer ones are in it), and sorts them all into neighbours
    /// and moving obstacles. The values are not checked (the planner checks what it is given).
    pub fn complete<N: Nearby>(
        &mut self,
        me: &Body,
        neighbor_dist: f64,
        around: Indexed<'_, N>,
        moving: &[MovingObstacle],
    ) {
        let nearest = around.nearest.as_slice();
        self.extra.clear();
        let range = me.radius + me.reach + around.max_radius_reach;
        // Every body nearer than the farthest of a full list is in the list, so when that one is
        // beyond the range (with a margin for the rounding of the reach test), no search is needed.
        let covered = || match nearest.last() {
            Some(&(farthest_sq, _)) if nearest.len() == around.nearest.max_neighbors() => {
                let beyond = just_beyond(range);
                farthest_sq >= beyond * beyond
            }
            _ => false,
        };
        if me.cooperation == Cooperation::Cell && !covered() {
            around.nearby.for_each_near(me.position, range, |j| {
                let o = &around.bodies[j];
                if Some(j) != around.me && me.may_reach(o) && !nearest.iter().any(|&(_, k)| k == j)
                {
                    self.extra
                        .push((me.position.distance_squared(o.position), j));
                }
            });
            self.extra
                .sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        }
        self.chosen.clear();
        self.neighbours.clear();
        self.moving.clear();
        for j in nearest.iter().chain(&self.extra).map(|&(_, j)| j) {
            let o = &around.bodies[j];
            self.chosen.push(j);
            if me.cooperation.cooperates_with(o.cooperation) {
                self.neighbours.push(Neighbour {
                    position: o.position,
                    velocity: o.velocity,
                    radius: o.radius,
                    max_accel: o.max_accel,
                });
            } else {
                self.moving.push(MovingObstacle {
                    position: o.position,
                    velocity: o.velocity,
                    radius: o.radius,
                    max_accel: o.max_accel,
                });
            }
        }
        self.moving.extend(
            moving
                .iter()
                .filter(|m| m.position.distance(me.position) < neighbor_dist + m.radius + me.reach)
                .copied(),
        );
    }

    /// The cooperating neighbours, for [`crate::Planner::plan_into`].
    pub fn neighbours(&self) -> &[Neighbour] {
        &self.neighbours
    }

    /// The moving obstacles, for [`crate::Planner::plan_into`].
    pub fn moving(&self) -> &[MovingObstacle] {
        &self.moving
    }

    /// The indices (into the bodies given) of every body chosen, neighbours by count first, then
    /// those added by reach.
    pub fn chosen(&self) -> &[usize] {
        &self.chosen
    }
}
