//! The engine's one use of `unsafe`: a cache prefetch hint while traversing a path (the next chunk
//! of arcs is loaded while the current one is evaluated; docs/BENCHMARKS.md). A prefetch is only
//! a hint, so the block below can neither fault nor change what the program observes.
#![allow(unsafe_code)]

/// Starts loading the cache line of `x` (a no-op where there is no prefetch instruction).
#[inline(always)]
pub(crate) fn read<T>(x: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch is only a hint: it never faults and changes nothing the program can
    // observe; `x` is a valid reference anyway.
    unsafe {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        _mm_prefetch::<_MM_HINT_T0>((x as *const T).cast::<i8>());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = x;
}
