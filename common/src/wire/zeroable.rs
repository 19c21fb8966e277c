//! Wire types that may be made from zero bytes: the one `unsafe` promise of the wire module.
#![allow(unsafe_code)]

use super::{PathList, ReplanUpdate, RouteRequest, RouteResponse, RouterStatus, StatusRequest};

/// Wire types for which every byte zero is a valid value (they hold only integers, floats and
/// fixed arrays of them).
///
/// # Safety
/// Implement only for such plain-data types.
pub unsafe trait Zeroable: Sized {}

// SAFETY (each impl below): `repr(C)` structs of integers, floats and fixed arrays of them
// only, without padding (see each type's field list and the layout test in `layout.rs`), so
// all-zero bytes are a valid value of each.
unsafe impl Zeroable for PathList {}
unsafe impl Zeroable for ReplanUpdate {}
unsafe impl Zeroable for RouteRequest {}
unsafe impl Zeroable for RouteResponse {}
unsafe impl Zeroable for StatusRequest {}
unsafe impl Zeroable for RouterStatus {}

/// A zeroed wire message on the heap: a buffer for a response or an update outside shared
/// memory (tests, benches, a process that fills one with `RouterCore`). Responses and updates
/// carry a fixed path of [`super::MAX_PATH_NODES`] ids (8 KB), too big to keep on a small stack.
pub fn boxed_zeroed<T: Zeroable>() -> Box<T> {
    // SAFETY: `Zeroable` promises that all-zero bytes are a valid `T`.
    Box::new(unsafe { std::mem::zeroed() })
}
