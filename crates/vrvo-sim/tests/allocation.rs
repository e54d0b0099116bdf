//! A world's step allocates nothing in the steady state: after a few steps have sized every
//! buffer (the agents', the planners', the indexes' and the monitor's), further steps of a crowd
//! allocate nothing. Counted by `vrvo_testkit`'s allocator on the stepping thread and the world's
//! planning threads only (enlisted before counting, with `World::on_each_thread`): the harness's
//! other threads, which print and allocate when a loaded machine makes a test slow, are not
//! charged to the step. Crowds without deadlock resolution, as the step benchmarks run them
//! (`vrvo_sim::crowd_world`).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use vrvo_sim::{crowd_world, PlannerKind};
use vrvo_testkit::{CountingAllocator, Meter};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// Steps counted, after [`WARM_UP`]: the number of jobs per block of rayon's queue.
const STEPS: usize = 63;

/// Steps before counting. After them agents still move (of 400: 53 with V-RVO, 79 with ORCA; the
/// BVC crowd has come to rest), and every buffer has grown to what the crowd needs: the growth of
/// buffers is what the warm-up is for, since every agent's buffers start empty.
const WARM_UP: usize = 150;

/// What happened during [`STEPS`] steps of a 400-agent crowd on `threads` threads: the
/// allocations, and the pairs that collided for the first time. The events are read and cleared
/// every step, as a caller that logs them does.
fn allocations(planner: PlannerKind, threads: usize) -> (usize, usize) {
    let mut w = crowd_world(400, planner, threads).unwrap();
    for _ in 0..WARM_UP {
        w.step().unwrap();
        w.clear_events();
    }
    let pairs = w.metrics().colliding_pairs;
    let meter = Meter::start();
    w.on_each_thread(|| meter.enlist_this_thread());
    let (allocations, ()) = meter.count(|| {
        for _ in 0..STEPS {
            w.step().unwrap();
            w.clear_events();
        }
    });
    (allocations, w.metrics().colliding_pairs - pairs)
}

#[test]
fn a_crowd_step_allocates_nothing_in_the_steady_state() {
    let mut counts = Vec::new();
    for planner in [PlannerKind::Vrvo, PlannerKind::Bvc, PlannerKind::Orca] {
        for threads in [1, 2] {
            let (n, new_pairs) = allocations(planner, threads);
            counts.push((planner, threads, n, new_pairs));
        }
    }
    // One thread: nothing, except that a pair colliding for the first time joins the set of
    // distinct colliding pairs (ORCA's crowd collides; V-RVO's and BVC's do not). Two threads: the
    // step is one job for the pool, and rayon's job queue takes a new block of 63 slots once per
    // 63 jobs (crossbeam's `Injector`), so one more at most.
    assert!(
        counts
            .iter()
            .all(|&(_, threads, n, new_pairs)| n <= new_pairs + usize::from(threads > 1)),
        "(planner, threads, allocations in {STEPS} steps, new colliding pairs): {counts:?}"
    );
    // So the cell planners' steps allocate nothing at all on one thread.
    assert!(counts
        .iter()
        .filter(|c| c.0 != PlannerKind::Orca)
        .all(|c| c.3 == 0));
    println!("(planner, threads, allocations in {STEPS} steps, new colliding pairs): {counts:?}");
}

#[test]
fn the_worlds_planning_threads_are_counted_once_enlisted() {
    // What each planning thread allocates, counted with the threads enlisted, and not.
    let counted = |threads: usize, enlist: bool| {
        let w = crowd_world(20, PlannerKind::Vrvo, threads).unwrap();
        let meter = Meter::start();
        if enlist {
            w.on_each_thread(|| meter.enlist_this_thread());
        }
        meter
            .count(|| {
                w.on_each_thread(|| {
                    for k in 0..100u64 {
                        drop(black_box(Box::new(k)));
                    }
                })
            })
            .0
    };
    // One thread: the steps run on the caller, enlisted by the meter.
    assert_eq!(counted(1, true), 100);
    assert!(counted(2, true) >= 200);
    assert!(counted(2, false) < 100);
}
