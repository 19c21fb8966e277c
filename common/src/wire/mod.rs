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
pub mod status_rt;
mod zeroable;

pub use path::{PathList, MAX_PATH_NODES};
pub use replan::ReplanUpdate;
pub use request::{RouteRequest, StatusRequest};
pub use response::RouteResponse;
pub use status::{LatencySummary, RouterStatus, MAX_STAGES, N_REASONS};
pub use status_rt::{RealtimeStatus, ThreadSched};
pub use zeroable::{boxed_zeroed, Zeroable};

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
