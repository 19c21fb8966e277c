//! Wire types: every struct that crosses a process boundary (besides the snapshot header in
//! [`crate::snapshot`]). Each is `#[repr(C)]`, padding-free (checked by [`layout`]), derives
//! iceoryx2's `ZeroCopySend` with an explicit cross-language `type_name`, and is documented
//! field by field, with offsets, in docs/WIRE.md.

pub mod layout;
pub mod path;
pub mod replan;
pub mod request;
pub mod response;
pub mod status;

pub use path::{PathList, MAX_PATH_NODES};
pub use replan::ReplanUpdate;
pub use request::{RouteRequest, StatusRequest};
pub use response::RouteResponse;
pub use status::{LatencySummary, RouterStatus, MAX_STAGES, N_REASONS};

/// Wire types for which every byte zero is a valid value (they hold only integers, floats and
/// fixed arrays of them).
///
/// # Safety
/// Implement only for such plain-data types.
pub unsafe trait Zeroable: Sized {}

// SAFETY: integers, floats and fixed arrays of them only (see each type's field list).
unsafe impl Zeroable for PathList {}
unsafe impl Zeroable for ReplanUpdate {}
unsafe impl Zeroable for RouteRequest {}
unsafe impl Zeroable for RouteResponse {}
unsafe impl Zeroable for StatusRequest {}
unsafe impl Zeroable for RouterStatus {}

/// A zeroed wire message on the heap: a buffer for a response or an update outside shared
/// memory (tests, benches, a process that fills one with `RouterCore`). Responses and updates
/// carry a fixed path of [`MAX_PATH_NODES`] ids (8 KB), too big to keep on a small stack.
pub fn boxed_zeroed<T: Zeroable>() -> Box<T> {
    // SAFETY: `Zeroable` promises that all-zero bytes are a valid `T`.
    Box::new(unsafe { std::mem::zeroed() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxed_zeroed_messages_are_all_zero() {
        let r: Box<RouteResponse> = boxed_zeroed();
        assert_eq!((r.status, r.path.len), (0, 0));
        let u: Box<ReplanUpdate> = boxed_zeroed();
        assert!(u.path.as_slice().is_empty());
        assert_eq!(*boxed_zeroed::<RouterStatus>(), RouterStatus::default());
    }
}
