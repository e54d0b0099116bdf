//! The buffers of a planner call, one set per thread.

use std::cell::RefCell;

use vrvo_geometry::{Cell, Disc, MovingDisc, StaticObstacle};
use vrvo_vo::{IncrementalLp, IntervalBuf, Line, ObstacleNeighbor, RvoCone};

/// What a planner call computes on the way (the cell, cones, intervals, ORCA's lines), in buffers
/// that keep their memory from call to call. They belong to the thread, not the planner, so that a
/// world of many agents holds one set per thread: a planner is its configuration. Every call
/// overwrites what it reads, so nothing passes from one agent's call to another's.
#[derive(Debug, Default)]
pub(crate) struct Work {
    pub(crate) discs: Vec<Disc>,
    pub(crate) movers: Vec<MovingDisc>,
    pub(crate) obstacle_movers: Vec<MovingDisc>,
    pub(crate) near_obstacles: Vec<StaticObstacle>,
    pub(crate) cones: Vec<RvoCone>,
    pub(crate) blocked: IntervalBuf,
    pub(crate) scratch: IntervalBuf,
    pub(crate) buf: IntervalBuf,
    /// The cell of the current call, rebuilt in place.
    pub(crate) cell: Cell,
    /// ORCA's lines and its solver's buffer.
    pub(crate) lines: Vec<Line>,
    pub(crate) lp: IncrementalLp,
    pub(crate) obstacle_neighbors: Vec<ObstacleNeighbor>,
}

thread_local! {
    static WORK: RefCell<Work> = RefCell::new(Work::default());
}

/// Runs `f` with this thread's buffers; a call from within a call on the same thread (a planner
/// that wraps another) gets buffers of its own.
pub(crate) fn with_work<R>(f: impl FnOnce(&mut Work) -> R) -> R {
    WORK.with(|work| match work.try_borrow_mut() {
        Ok(mut work) => f(&mut work),
        Err(_) => f(&mut Work::default()),
    })
}
