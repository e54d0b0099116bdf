//! Bytes per agent of a crowd world (`vrvo_sim::crowd_world`): the heap it holds after
//! [`CROWD_START_STEPS`] + 5 steps, counted by a global allocator that tracks live bytes, plus
//! the world's own size, divided by the number of agents. The measurement of
//! `docs/performance.md`, "Memory per agent":
//!
//! `cargo run --release -p vrvo-sim --example world_memory -- 100000`
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use vrvo_sim::{crowd_world, PlannerKind, World, CROWD_START_STEPS};

struct Tracking;

static LIVE: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts bytes.
unsafe impl GlobalAlloc for Tracking {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size(), Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LIVE.fetch_add(new_size, Ordering::Relaxed);
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Tracking = Tracking;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = match std::env::args().nth(1) {
        Some(a) => a.parse().map_err(|e| format!("agent count `{a}`: {e}"))?,
        None => 10_000,
    };
    println!("agents {n}, after {} steps", CROWD_START_STEPS + 5);
    for planner in [PlannerKind::Orca, PlannerKind::Vrvo, PlannerKind::Bvc] {
        let before = LIVE.load(Ordering::Relaxed);
        let mut world = crowd_world(n, planner, 1)?;
        for _ in 0..5 {
            world.step()?;
            world.clear_events();
        }
        let bytes = LIVE.load(Ordering::Relaxed) - before + std::mem::size_of::<World>();
        println!("{planner}: {} bytes per agent", bytes / n);
    }
    Ok(())
}
