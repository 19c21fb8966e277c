//! Byte views of the snapshot's plain-data types: the only `unsafe` code of the snapshot
//! contract. Each function is safe to call with any argument.
#![allow(unsafe_code)]

use super::SnapshotHeader;

// The size the blocks below rely on, checked at compile time (no padding: see `header_bytes`).
const _: () = assert!(std::mem::size_of::<SnapshotHeader>() == 128);

/// The header's 128 bytes in memory order (little-endian on every target the tool runs on).
pub(super) fn header_bytes(h: &SnapshotHeader) -> &[u8] {
    // SAFETY: `SnapshotHeader` is `repr(C)`, 128 bytes with no padding (every field is naturally
    // aligned and the sizes add up to 128: the layout test in tests/snapshot.rs and the size
    // assertion above), so all 128 bytes behind `h` are initialised; the slice borrows `h` and
    // so cannot outlive it, and `u8` has no alignment requirement.
    unsafe {
        std::slice::from_raw_parts(
            h as *const SnapshotHeader as *const u8,
            std::mem::size_of::<SnapshotHeader>(),
        )
    }
}

/// Reads a header from the first 128 bytes of `bytes`, which the caller has checked to be at
/// least that long.
///
/// # Panics
/// If `bytes` is shorter than 128 (the caller checks first; `SnapshotHeader::from_bytes`).
pub(super) fn read_header(bytes: &[u8]) -> SnapshotHeader {
    let head = &bytes[..std::mem::size_of::<SnapshotHeader>()];
    // SAFETY: `head` is exactly 128 readable bytes (the slicing above panics otherwise); every
    // bit pattern is a valid `SnapshotHeader` (integers, floats and byte arrays only, no
    // padding, no references, no enums or bools); `read_unaligned` copes with any alignment
    // of `bytes`.
    unsafe { std::ptr::read_unaligned(head.as_ptr() as *const SnapshotHeader) }
}

/// The bytes of `tt` (no copy).
pub(super) fn f32_bytes(tt: &[f32]) -> &[u8] {
    // SAFETY: `f32` has no padding, so all `size_of_val(tt)` bytes are initialised; the slice
    // borrows `tt` and so cannot outlive it; `u8` has no alignment requirement.
    unsafe { std::slice::from_raw_parts(tt.as_ptr() as *const u8, std::mem::size_of_val(tt)) }
}
