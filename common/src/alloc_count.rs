//! A counting global allocator for the "no allocation after warm-up" tests.
//!
//! Each test binary that checks allocations installs it once and compares counts around the
//! code under test:
//!
//! ```
//! use tdroute_common::alloc_count::{self, CountingAllocator};
//!
//! #[global_allocator]
//! static GLOBAL: CountingAllocator = CountingAllocator;
//!
//! fn main() {
//!     let before = alloc_count::this_thread();
//!     let v = std::hint::black_box(vec![1u8; 8]);
//!     assert_eq!(alloc_count::this_thread() - before, 1);
//!     drop(v);
//! }
//! ```
//!
//! It compares [`all_threads`] (every thread, e.g. worker pools) or [`this_thread`] (immune to
//! other tests running in parallel) before and after the code under test. Allocations and
//! reallocations count; frees do not.
//!
//! One of the crate's unsafe modules (see the crate docs): the `GlobalAlloc` impl.
#![warn(missing_docs)]
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

/// Forwards to the system allocator and counts every allocation.
pub struct CountingAllocator;

static ALL: AtomicU64 = AtomicU64::new(0);

thread_local! {
    static MINE: Cell<u64> = const { Cell::new(0) };
}

#[inline]
fn count() {
    ALL.fetch_add(1, Ordering::Relaxed);
    // `try_with`: a thread's last frees run while its thread-locals are being destroyed.
    let _ = MINE.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every call is forwarded unchanged to `System`, which upholds the `GlobalAlloc`
// contract; counting touches only an atomic and a const-initialised thread-local, never the
// heap (so it cannot recurse into the allocator).
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc_zeroed(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        System.realloc(ptr, layout, new_size)
    }
}

/// Allocations so far, over all threads (only meaningful with [`CountingAllocator`] installed).
pub fn all_threads() -> u64 {
    ALL.load(Ordering::SeqCst)
}

/// Allocations so far by the calling thread.
pub fn this_thread() -> u64 {
    MINE.with(|c| c.get())
}
