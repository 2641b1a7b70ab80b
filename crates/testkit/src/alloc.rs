//! A counting global allocator, for the tests that prove a hot path does not allocate
//! and the real-time examples that report it. Install it in a test or example crate
//! with `#[global_allocator] static GLOBAL: Counting = Counting;` and count with
//! [`allocations`] or [`count`].
//!
//! Counts are per thread, so tests running in parallel do not count each other's.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting each allocation and reallocation of this thread.
pub struct Counting;

thread_local! {
    // `const` and without a destructor: reading it never allocates.
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

// Forwarding to `System` is all it does; `GlobalAlloc` is an unsafe trait.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations made by this thread so far (while [`Counting`] is the global allocator).
pub fn count() -> u64 {
    ALLOCS.with(|c| c.get())
}

/// Runs `f` and returns how many allocations this thread made in it, and its result.
pub fn allocations<R>(f: impl FnOnce() -> R) -> (u64, R) {
    let before = count();
    let r = f();
    (count() - before, r)
}
