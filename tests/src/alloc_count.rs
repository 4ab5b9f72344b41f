//! A counting global allocator for the no-allocation tests. A test binary installs it with
//! `#[global_allocator] static A: CountingAllocator = CountingAllocator;` and reads
//! [`allocations`] before and after the code under test. Counts are per thread, so tests that
//! the harness runs in parallel threads do not see each other's allocations.

use core::cell::Cell;
use std::alloc::{GlobalAlloc, Layout, System};

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Forwards to the system allocator and counts every allocation of the calling thread.
pub struct CountingAllocator;

// SAFETY: forwards to the system allocator; the counter is a const-initialized thread local
// without a destructor, which never allocates.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// How many allocations (including reallocations) the calling thread has made so far.
pub fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}
