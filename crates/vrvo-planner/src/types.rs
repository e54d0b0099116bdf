//! The plain data every planner reads and writes.

use glam::DVec2;
use serde::{Deserialize, Serialize};
use thiserror::Error;
use vrvo_dynamics::Limits;
use vrvo_geometry::{Cell, ConvexPolygon, GeometryError, MovingDisc, StaticObstacle};
use vrvo_vo::{ObstacleSet, VoError};

use crate::{MAX_MAGNITUDE, MIN_POSITIVE};

/// The agent that plans: its state, limits and goal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AgentState {
    /// Position of the centre (m).
    pub position: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Radius (m), positive.
    pub radius: f64,
    /// Largest speed (m/s), positive.
    pub max_speed: f64,
    /// Largest acceleration (m/s²), positive; also the braking deceleration.
    pub max_accel: f64,
    /// Goal position (m).
    pub goal: DVec2,
    /// Heading (rad, counter-clockwise from +x): a differential drive moves only along it. The
    /// holonomic planners ignore it.
    #[serde(default)]
    pub heading: f64,
    /// Angular speed (rad/s, counter-clockwise positive) held over the last step: where an
    /// acceleration-limited differential drive's next angular speed may change from
    /// ([`vrvo_dynamics::DriveAcceleration`]). The others ignore it; 0 when unknown.
    #[serde(default)]
    pub angular_speed: f64,
}

impl AgentState {
    /// An agent at `position` (m) moving at `velocity` (m/s), of `radius` (m), within `limits`,
    /// heading for `goal` (m).
    pub fn new(position: DVec2, velocity: DVec2, radius: f64, limits: Limits, goal: DVec2) -> Self {
        Self {
            position,
            velocity,
            radius,
            max_speed: limits.max_speed,
            max_accel: limits.max_accel,
            goal,
            heading: 0.0,
            angular_speed: 0.0,
        }
    }

    /// The agent as a braking disc.
    pub fn moving_disc(&self) -> MovingDisc {
        MovingDisc {
            center: self.position,
            velocity: self.velocity,
            radius: self.radius,
            max_accel: self.max_accel,
        }
    }

    /// Checks every field: finite; coordinates within [`crate::MAX_MAGNITUDE`]; radius and limits
    /// positive, from [`crate::MIN_POSITIVE`] to [`crate::MAX_MAGNITUDE`].
    pub fn validate(&self) -> Result<(), PlanError> {
        for (what, v) in [
            ("agent position", self.position),
            ("agent velocity", self.velocity),
            ("agent goal", self.goal),
        ] {
            if !v.is_finite() {
                return Err(PlanError::NonFinite { what });
            }
        }
        for (what, v) in [
            ("agent heading", self.heading),
            ("agent angular speed", self.angular_speed),
        ] {
            if !v.is_finite() {
                return Err(PlanError::NonFinite { what });
            }
        }
        for (what, v) in [
            ("agent radius", self.radius),
            ("agent max_speed", self.max_speed),
            ("agent max_accel", self.max_accel),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(PlanError::BadParameter { what, value: v });
            }
        }
        for (what, v) in [
            ("agent position", self.position),
            ("agent velocity", self.velocity),
            ("agent goal", self.goal),
        ] {
            check_magnitude(what, v)?;
        }
        for (what, v) in [
            ("agent radius", self.radius),
            ("agent max_speed", self.max_speed),
            ("agent max_accel", self.max_accel),
        ] {
            check_range(what, v)?;
        }
        Ok(())
    }
}

/// A neighbouring agent that also avoids collisions (it runs a planner of its own).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Neighbour {
    /// Position of the centre (m).
    pub position: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Radius (m).
    pub radius: f64,
    /// Its acceleration bound (m/s²): the braking-segment cells need it.
    pub max_accel: f64,
}

impl Neighbour {
    /// The neighbour as a braking disc.
    pub fn moving_disc(&self) -> MovingDisc {
        MovingDisc {
            center: self.position,
            velocity: self.velocity,
            radius: self.radius,
            max_accel: self.max_accel,
        }
    }
}

/// A moving obstacle: a disc with known position and velocity but unknown plans, which does not
/// avoid anyone (a person, a robot running something else). V-RVO gives it a plain velocity
/// obstacle and keeps its stopping distance free (passive-friendly).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MovingObstacle {
    /// Position of the centre (m).
    pub position: DVec2,
    /// Velocity (m/s).
    pub velocity: DVec2,
    /// Radius (m).
    pub radius: f64,
    /// Its braking deceleration (m/s²), positive.
    pub max_accel: f64,
}

impl MovingObstacle {
    /// The obstacle as a braking disc.
    pub fn moving_disc(&self) -> MovingDisc {
        MovingDisc {
            center: self.position,
            velocity: self.velocity,
            radius: self.radius,
            max_accel: self.max_accel,
        }
    }
}

/// The static polygon obstacles of a world, kept in the two forms the planners use: convex shapes
/// for the cells (`vrvo-geometry`) and RVO2's linked vertices for ORCA (`vrvo-vo`). Build once,
/// share between all planners.
#[derive(Debug, Clone, Default)]
pub struct StaticObstacles {
    shapes: Vec<StaticObstacle>,
    orca: ObstacleSet,
}

impl StaticObstacles {
    /// No obstacles.
    pub fn new() -> Self {
        Self::default()
    }

    /// A shared empty set, for a planner call in a place without static obstacles.
    pub fn none() -> &'static StaticObstacles {
        static NONE: std::sync::LazyLock<StaticObstacles> =
            std::sync::LazyLock::new(StaticObstacles::default);
        &NONE
    }

    /// Obstacles from convex polygons (m), each in either orientation. Errors name the polygon.
    pub fn from_polygons<P: AsRef<[DVec2]>>(polygons: &[P]) -> Result<Self, PlanError> {
        let mut shapes = Vec::with_capacity(polygons.len());
        let mut orca = ObstacleSet::new();
        for (index, poly) in polygons.iter().enumerate() {
            if let Some(v) = poly
                .as_ref()
                .iter()
                .map(|v| v.abs().max_element())
                .find(|x| x.is_finite() && *x > MAX_MAGNITUDE)
            {
                return Err(PlanError::OutOfRange {
                    what: format!("static obstacle {index} vertex"),
                    value: v,
                    min: 0.0,
                    max: MAX_MAGNITUDE,
                });
            }
            let shape = StaticObstacle::new(poly.as_ref())
                .map_err(|source| PlanError::Obstacle { index, source })?;
            // RVO2 wants obstacles counter-clockwise, as the shape stores them.
            orca.add_polygon(shape.polygon().vertices())
                .map_err(|source| PlanError::OrcaObstacle { index, source })?;
            shapes.push(shape);
        }
        Ok(Self { shapes, orca })
    }

    /// The convex shapes, in the order given.
    pub fn shapes(&self) -> &[StaticObstacle] {
        &self.shapes
    }

    /// RVO2's form of the same obstacles.
    pub fn orca_set(&self) -> &ObstacleSet {
        &self.orca
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Replaces `out` with the shapes within `range` (m) of `position` (m): those a cell takes.
    pub(crate) fn near_into(&self, position: DVec2, range: f64, out: &mut Vec<StaticObstacle>) {
        out.clear();
        out.extend(
            self.shapes
                .iter()
                .filter(|o| o.distance_to_point(position) <= range)
                .cloned(),
        );
    }
}

/// Why a planner did something other than its main rule. Each is counted by the simulator.
#[derive(Debug, Clone, PartialEq)]
pub enum Fallback {
    /// Every boundary point of the cell is blocked by some RVO cone: the configured fallback rule
    /// was used (V-RVO).
    AllBlocked,
    /// The cell has no interior (neighbours press from opposite sides): the agent holds still.
    DegenerateCell,
    /// No cell could be built: the agent overlaps a neighbour or an obstacle, or (baBVC,
    /// braking-segment cells) a moving obstacle or a braking path is too close. The agent brakes.
    NoCell(GeometryError),
    /// No braking-aware plan stays in the cell (double integrator): the agent brakes.
    NoSafePlan,
    /// ORCA's 2-D linear program was infeasible and RVO2's 3-D fallback was used.
    OrcaInfeasible,
}

impl Fallback {
    /// Which kind of fallback, without its details.
    pub fn kind(&self) -> FallbackKind {
        match self {
            Fallback::AllBlocked => FallbackKind::AllBlocked,
            Fallback::DegenerateCell => FallbackKind::DegenerateCell,
            Fallback::NoCell(_) => FallbackKind::NoCell,
            Fallback::NoSafePlan => FallbackKind::NoSafePlan,
            Fallback::OrcaInfeasible => FallbackKind::OrcaInfeasible,
        }
    }
}

vrvo_dynamics::spelled_enum! {
    /// The kind of a [`Fallback`], spelled as the simulator's outputs count and log it
    /// (`metrics.json`'s `fallbacks_by_kind`, `events.csv`). Its order is that of the spellings,
    /// so a map keyed by it lists kinds alphabetically.
    FallbackKind, "fallback" {
        /// [`Fallback::AllBlocked`].
        AllBlocked => "all_blocked",
        /// [`Fallback::DegenerateCell`].
        DegenerateCell => "degenerate_cell",
        /// [`Fallback::NoCell`].
        NoCell => "no_cell",
        /// [`Fallback::NoSafePlan`].
        NoSafePlan => "no_safe_plan",
        /// [`Fallback::OrcaInfeasible`].
        OrcaInfeasible => "orca_infeasible",
    }
}

/// A boundary arc of the cell whose points are outside every RVO cone: from `start` to `end`
/// counter-clockwise along edge `edge`, at edge parameters `t0 <= t1`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FreeArc {
    /// Index of the cell edge.
    pub edge: usize,
    /// Edge parameter of the start, in `[0, 1]`.
    pub t0: f64,
    /// Edge parameter of the end, in `[0, 1]`.
    pub t1: f64,
    /// Start point (m).
    pub start: DVec2,
    /// End point (m).
    pub end: DVec2,
}

/// Free arcs. On the heap, so that a report without them (ORCA's, BVC's) stays small: a world
/// keeps one report per agent. A reused report keeps its capacity, so V-RVO's reports stop
/// allocating once they have held the most arcs their agent meets.
pub type FreeArcs = Vec<FreeArc>;

/// What a planner computed on the way to its command, for plots, tests and metrics.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlanReport {
    /// The cell the agent planned in (empty for ORCA, or when no cell could be built).
    pub cell: ConvexPolygon,
    /// Where the ray from the agent towards its goal leaves the cell (m), if it was needed.
    pub p_goal: Option<DVec2>,
    /// The free boundary point of least angular deviation from the goal direction (m).
    pub p_rvo: Option<DVec2>,
    /// Double integrator: the end of the plan's constant-acceleration phase, `p_int` (m).
    pub p_int: Option<DVec2>,
    /// The point the agent headed for (m): the goal, `p_rvo`, or the fallback's point.
    pub target: Option<DVec2>,
    /// Whether the goal was inside the cell (then it is the target).
    pub goal_in_cell: bool,
    /// The free boundary set `∂V_CF` as exact arcs (V-RVO).
    pub free_arcs: FreeArcs,
    /// Why the main rule was not used, if it was not.
    pub fallback: Option<Fallback>,
}

impl PlanReport {
    /// Empties the report for the next plan, keeping its buffers: the state of
    /// `PlanReport::default()`.
    pub fn reset(&mut self) {
        let PlanReport {
            cell,
            p_goal,
            p_rvo,
            p_int,
            target,
            goal_in_cell,
            free_arcs,
            fallback,
        } = self;
        cell.clear();
        free_arcs.clear();
        (*p_goal, *p_rvo, *p_int, *target) = (None, None, None, None);
        *goal_in_cell = false;
        *fallback = None;
    }
}

/// Bad input to a planner. Situations that arise in a valid run (overlaps, blocked cells) are not
/// errors: they are [`Fallback`]s with a safe command.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    /// A position, velocity or goal is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A radius, limit, horizon or time step is not finite and positive.
    #[error("{what} must be finite and positive, got {value}")]
    BadParameter {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A neighbour or moving obstacle is invalid.
    #[error("invalid neighbour or obstacle: {0}")]
    Geometry(#[from] GeometryError),
    /// A static obstacle polygon is invalid.
    #[error("static obstacle {index}: {source}")]
    Obstacle {
        /// Index of the polygon.
        index: usize,
        /// What is wrong with it.
        source: GeometryError,
    },
    /// A static obstacle polygon could not be turned into RVO2's form.
    #[error("static obstacle {index}: {source}")]
    OrcaObstacle {
        /// Index of the polygon.
        index: usize,
        /// What is wrong with it.
        source: VoError,
    },
    /// The velocity-obstacle computation rejected its input.
    #[error("velocity obstacles: {0}")]
    Vo(#[from] VoError),
    /// A choice this build of the crate leaves out: it needs a cargo feature that is off.
    #[error("{what} needs vrvo-planner's cargo feature `{feature}`, which this build leaves out")]
    FeatureDisabled {
        /// What was asked for.
        what: &'static str,
        /// The cargo feature that provides it.
        feature: &'static str,
    },
    /// A finite number outside the range the planners work in: a coordinate beyond
    /// [`MAX_MAGNITUDE`], or a radius, limit, time step or horizon outside the range from
    /// [`MIN_POSITIVE`] to [`MAX_MAGNITUDE`]. Planning with it would overflow or underflow.
    #[error("{what} is {value}, outside the range the planners accept [{min}, {max}]")]
    OutOfRange {
        /// Which input.
        what: String,
        /// The value (for a vector, its largest absolute coordinate).
        value: f64,
        /// The smallest value accepted (0 for coordinates).
        min: f64,
        /// The largest value accepted.
        max: f64,
    },
    /// A share of the avoidance outside `(0, 1]` ([`crate::OrcaConfig::avoidance_share`]).
    #[error("{what} must be in (0, 1], got {value}")]
    NotAShare {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
}

/// `share`, or [`PlanError::NotAShare`] naming `what` when it is not in `(0, 1]`.
pub fn check_share(what: &'static str, share: f64) -> Result<f64, PlanError> {
    if share > 0.0 && share <= 1.0 {
        Ok(share)
    } else {
        Err(PlanError::NotAShare { what, value: share })
    }
}

/// Checks that a finite vector's coordinates are within [`MAX_MAGNITUDE`].
pub(crate) fn check_magnitude(what: &str, v: DVec2) -> Result<(), PlanError> {
    let value = v.abs().max_element();
    if value > MAX_MAGNITUDE {
        Err(PlanError::OutOfRange {
            what: what.to_owned(),
            value,
            min: 0.0,
            max: MAX_MAGNITUDE,
        })
    } else {
        Ok(())
    }
}

/// Checks that a finite positive quantity is in the range from [`MIN_POSITIVE`] to
/// [`MAX_MAGNITUDE`].
pub(crate) fn check_range(what: &str, value: f64) -> Result<(), PlanError> {
    if (MIN_POSITIVE..=MAX_MAGNITUDE).contains(&value) {
        Ok(())
    } else {
        Err(PlanError::OutOfRange {
            what: what.to_owned(),
            value,
            min: MIN_POSITIVE,
            max: MAX_MAGNITUDE,
        })
    }
}

/// The start of every planner call: clears `report` and checks the agent, the time step and the
/// other bodies, in that order (the first problem is the error).
pub(crate) fn start_call(
    report: &mut PlanReport,
    agent: &AgentState,
    neighbours: &[Neighbour],
    moving: &[MovingObstacle],
    dt: f64,
) -> Result<(), PlanError> {
    report.reset();
    agent.validate()?;
    check_dt(dt)?;
    check_others(neighbours, moving)
}

/// Records in `report` the cell a planner just built into `cell` (`built` is how that went), or
/// why there is none; whether the planner can go on with it (else it brakes: no cell, or a
/// degenerate one).
pub(crate) fn record_cell(
    built: Result<(), GeometryError>,
    cell: &Cell,
    report: &mut PlanReport,
) -> bool {
    if let Err(e) = built {
        report.fallback = Some(Fallback::NoCell(e));
        return false;
    }
    report.cell.clone_from(&cell.polygon);
    if cell.polygon.is_degenerate() {
        report.fallback = Some(Fallback::DegenerateCell);
        return false;
    }
    true
}

/// Checks a time step.
fn check_dt(dt: f64) -> Result<(), PlanError> {
    if dt.is_finite() && dt > 0.0 {
        check_range("dt", dt)
    } else {
        Err(PlanError::BadParameter {
            what: "dt",
            value: dt,
        })
    }
}

/// Checks the neighbours and moving obstacles for non-finite or non-positive values.
fn check_others(neighbours: &[Neighbour], moving: &[MovingObstacle]) -> Result<(), PlanError> {
    // Every check at once, without branching per value: almost always all of them pass. The
    // comparisons are false for NaN, so a non-finite value fails them.
    let within = |x: f64| x.abs() <= MAX_MAGNITUDE;
    let plausible = |p: DVec2, v: DVec2, r: f64, a: f64| {
        within(p.x)
            & within(p.y)
            & within(v.x)
            & within(v.y)
            & (MIN_POSITIVE..=MAX_MAGNITUDE).contains(&r)
            & (MIN_POSITIVE..=MAX_MAGNITUDE).contains(&a)
    };
    if neighbours
        .iter()
        .all(|n| plausible(n.position, n.velocity, n.radius, n.max_accel))
        && moving
            .iter()
            .all(|m| plausible(m.position, m.velocity, m.radius, m.max_accel))
    {
        return Ok(());
    }
    let bodies = neighbours
        .iter()
        .map(|n| (n.position, n.velocity, n.radius, n.max_accel, "neighbour"))
        .chain(moving.iter().map(|m| {
            (
                m.position,
                m.velocity,
                m.radius,
                m.max_accel,
                "moving obstacle",
            )
        }));
    for (p, v, r, a, what) in bodies {
        if !(p.is_finite() && v.is_finite()) {
            return Err(PlanError::NonFinite { what });
        }
        if !(r.is_finite() && r > 0.0) {
            return Err(PlanError::BadParameter { what, value: r });
        }
        if !(a.is_finite() && a > 0.0) {
            return Err(PlanError::BadParameter { what, value: a });
        }
        check_magnitude(what, p)?;
        check_magnitude(what, v)?;
        check_range(what, r)?;
        check_range(what, a)?;
    }
    Ok(())
}
