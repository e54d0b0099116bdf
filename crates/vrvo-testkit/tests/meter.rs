//! The meter counts what the enlisted threads allocate in its window, and nothing else: not the
//! other threads of the process, not what happens outside the window.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;
use std::sync::Barrier;

use rayon::prelude::*;
use vrvo_testkit::{CountingAllocator, Meter};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn each_allocation_and_reallocation_of_the_measured_closure_counts_once() {
    let meter = Meter::start();
    assert_eq!(meter.count(|| black_box(1 + 1)).0, 0);
    assert_eq!(meter.count(|| drop(black_box(Box::new(7u64)))).0, 1);
    assert_eq!(meter.count(|| drop(black_box(vec![0u8; 4096]))).0, 1);
    // A vector that outgrows its buffer: one reallocation.
    let mut v: Vec<u64> = Vec::with_capacity(1);
    let (n, ()) = meter.count(|| v.extend([1, 2]));
    assert_eq!(n, 1);
    // Freeing is not allocating.
    assert_eq!(meter.count(|| drop(v)).0, 0);
}

#[test]
#[should_panic(expected = "allocation-free closure allocated")]
fn a_zero_allocation_assertion_fails_when_the_closure_allocates_once() {
    let meter = Meter::start();
    let mut kept: Vec<u64> = Vec::with_capacity(8);
    let (allocations, ()) = meter.count(|| {
        kept.clear();
        kept.extend(0..8);
        // The one allocation.
        drop(black_box(Vec::<u64>::with_capacity(1)));
    });
    assert_eq!(allocations, 0, "allocation-free closure allocated");
}

#[test]
fn allocations_of_an_unrelated_thread_during_the_window_are_not_counted() {
    let meter = Meter::start();
    let (go, done) = (Barrier::new(2), Barrier::new(2));
    std::thread::scope(|s| {
        s.spawn(|| {
            go.wait();
            for k in 0..1000u64 {
                drop(black_box(Box::new(k)));
            }
            done.wait();
        });
        // The other thread allocates only between the two waits, inside the window.
        let (n, ()) = meter.count(|| {
            go.wait();
            done.wait();
        });
        assert_eq!(n, 0);
    });
}

#[test]
fn allocations_of_an_enlisted_thread_during_the_window_are_counted() {
    let meter = Meter::start();
    let (enlisted, go, done) = (Barrier::new(2), Barrier::new(2), Barrier::new(2));
    std::thread::scope(|s| {
        s.spawn(|| {
            meter.enlist_this_thread();
            enlisted.wait();
            go.wait();
            for k in 0..1000u64 {
                drop(black_box(Box::new(k)));
            }
            done.wait();
        });
        enlisted.wait();
        let (n, ()) = meter.count(|| {
            go.wait();
            done.wait();
        });
        assert_eq!(n, 1000);
    });
}

/// How a test enlists the pool's threads.
#[derive(Clone, Copy)]
enum Enlist {
    /// With the meter that counts, by a broadcast.
    ByBroadcast,
    /// With an earlier meter (dropped before the one that counts starts).
    WithAnEarlierMeter,
    /// Not at all.
    Not,
}

/// The allocations counted while a pool's threads allocate 1,000 boxes.
fn pool_allocations(enlist: Enlist) -> usize {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    if let Enlist::WithAnEarlierMeter = enlist {
        let earlier = Meter::start();
        pool.broadcast(|_| earlier.enlist_this_thread());
    }
    let meter = Meter::start();
    if let Enlist::ByBroadcast = enlist {
        pool.broadcast(|_| meter.enlist_this_thread());
    }
    let (n, ()) = meter.count(|| {
        pool.install(|| {
            (0..1000u64)
                .into_par_iter()
                .for_each(|k| drop(black_box(Box::new(k))))
        })
    });
    n
}

#[test]
fn a_pools_threads_count_once_a_broadcast_enlisted_them_with_this_meter() {
    // The boxes are allocated on the pool's threads only (the caller is not one of them): with
    // them enlisted every box counts; without, or enlisted with an earlier meter, at most what
    // the caller's handing over of the job allocates.
    let enlisted = pool_allocations(Enlist::ByBroadcast);
    assert!(enlisted >= 1000, "{enlisted}");
    for enlist in [Enlist::Not, Enlist::WithAnEarlierMeter] {
        let n = pool_allocations(enlist);
        assert!(n < 1000, "{n}");
    }
}

#[test]
#[should_panic(expected = "does not nest")]
fn windows_do_not_nest() {
    let meter = Meter::start();
    meter.count(|| meter.count(|| ()));
}
