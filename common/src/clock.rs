//! CLOCK_MONOTONIC timestamps that mean the same in every process of the machine.
//!
//! `std::time::Instant` cannot be sent to another process (its epoch is opaque), so every
//! cross-process timestamp (snapshot producer time, request send time, ...) is
//! `clock_gettime(CLOCK_MONOTONIC)` in nanoseconds.
//!
//! One of the crate's unsafe modules (see the crate docs): the `clock_gettime` call.
#![warn(missing_docs)]
#![allow(unsafe_code)]

/// Nanoseconds of CLOCK_MONOTONIC (since an unspecified boot-time epoch shared by all
/// processes of this machine).
#[inline]
pub fn now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a live local `timespec`, a valid out-pointer for the call; the call keeps
    // no reference to it. CLOCK_MONOTONIC always exists on Linux (the rc is checked in debug).
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    debug_assert_eq!(rc, 0);
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// `later - earlier` in ns, 0 if the clock readings are out of order (never negative).
#[inline]
pub fn elapsed_ns(earlier: u64, later: u64) -> u64 {
    later.saturating_sub(earlier)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotonic_and_close_to_instant() {
        let a = now_ns();
        let i = std::time::Instant::now();
        std::thread::sleep(std::time::Duration::from_millis(5));
        let b = now_ns();
        let d = i.elapsed().as_nanos() as u64;
        assert!(b > a);
        // Instant is CLOCK_MONOTONIC too on Linux: the two spans agree within 2 ms.
        assert!((b - a).abs_diff(d) < 2_000_000, "{} vs {}", b - a, d);
        assert_eq!(elapsed_ns(b, a), 0);
    }
}
