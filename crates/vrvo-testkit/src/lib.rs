#![doc = include_str!("../README.md")]
// The global allocator is the one place of the workspace's tests that needs `unsafe`: it forwards
// every call to the system allocator.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// The id of the meter whose window is open, 0 when none is.
static WINDOW: AtomicU64 = AtomicU64::new(0);

/// Allocations counted since the open window opened.
static COUNTED: AtomicUsize = AtomicUsize::new(0);

/// The next meter's id; ids start at 1 and are never reused.
static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// Held by the live meter: one at a time per process.
static ONE_METER: Mutex<()> = Mutex::new(());

thread_local! {
    /// The id of the meter this thread is enlisted with, 0 for none. Const-initialised and without
    /// a destructor: reading it never allocates (the allocator reads it) and works while the
    /// thread exits.
    static ENLISTED: Cell<u64> = const { Cell::new(0) };
}

/// Counts one allocation if a window is open and this thread is enlisted with its meter.
#[inline]
fn note_allocation() {
    let window = WINDOW.load(Ordering::Acquire);
    if window != 0 && ENLISTED.try_with(Cell::get).is_ok_and(|id| id == window) {
        COUNTED.fetch_add(1, Ordering::Relaxed);
    }
}

/// The system allocator, counting the allocations and reallocations of the threads a [`Meter`]
/// enlisted while its window is open (deallocations are not counted). Install it in the test
/// binary:
///
/// ```
/// #[global_allocator]
/// static ALLOCATOR: vrvo_testkit::CountingAllocator = vrvo_testkit::CountingAllocator;
/// # fn main() {}
/// ```
#[derive(Debug, Clone, Copy, Default)]
pub struct CountingAllocator;

// SAFETY: every call is forwarded to the system allocator with the caller's arguments; counting
// touches only atomics and a const-initialised thread-local, and allocates nothing.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: the caller's contract is `GlobalAlloc::alloc`'s, which `System` has too.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: as for `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from this allocator, that is from `System`, with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        // SAFETY: `ptr` came from `System` with `layout`; the caller's contract is `realloc`'s.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Counts the allocations of the threads it enlisted while a closure runs ([`Meter::count`]).
///
/// The thread that starts a meter is enlisted; others enlist themselves with
/// [`Meter::enlist_this_thread`] (a `&Meter` can be shared with them). Only one meter lives at a
/// time in a process: [`Meter::start`] waits for the previous one to be dropped.
#[derive(Debug)]
pub struct Meter {
    id: u64,
    _one_at_a_time: MutexGuard<'static, ()>,
}

impl Meter {
    /// A new meter, once no other is alive, with the calling thread enlisted.
    ///
    /// Panics if [`CountingAllocator`] is not the global allocator (a probe allocation is not
    /// counted), so that a test cannot pass by counting nothing.
    pub fn start() -> Self {
        let guard = ONE_METER.lock().unwrap_or_else(PoisonError::into_inner);
        let meter = Meter {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            _one_at_a_time: guard,
        };
        meter.enlist_this_thread();
        let (probe, ()) = meter.count(|| drop(std::hint::black_box(Box::new(0u8))));
        assert!(
            probe == 1,
            "vrvo_testkit::CountingAllocator is not the global allocator (a probe allocation \
             counted {probe}): add `#[global_allocator] static ALLOCATOR: \
             vrvo_testkit::CountingAllocator = vrvo_testkit::CountingAllocator;` to the test"
        );
        meter
    }

    /// Enlists the calling thread: its allocations count in this meter's windows (and no other
    /// meter's). Enlist before [`Meter::count`], so that what enlisting takes (a pool's
    /// broadcast) is not counted.
    pub fn enlist_this_thread(&self) {
        ENLISTED.with(|e| e.set(self.id));
    }

    /// Runs `f` with the window open: returns how many allocations the enlisted threads made
    /// meanwhile, and what `f` returned. Windows do not nest: panics if called from inside `f`.
    pub fn count<R>(&self, f: impl FnOnce() -> R) -> (usize, R) {
        assert!(
            WINDOW.load(Ordering::Acquire) != self.id,
            "Meter::count does not nest"
        );
        COUNTED.store(0, Ordering::Relaxed);
        let window = Window::open(self.id);
        let result = f();
        drop(window);
        (COUNTED.load(Ordering::Relaxed), result)
    }
}

/// The open window; closed when dropped, also when the measured closure panics.
struct Window;

impl Window {
    fn open(id: u64) -> Self {
        WINDOW.store(id, Ordering::Release);
        Window
    }
}

impl Drop for Window {
    fn drop(&mut self) {
        WINDOW.store(0, Ordering::Release);
    }
}
