//! Replan update: published (service `replan`) when a tracked route's path or arrival changed.

use iceoryx2::prelude::ZeroCopySend;

use super::path::PathList;

/// One tracked route after a new snapshot. 8264 bytes, no implicit padding.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("tdroute::ReplanUpdate")]
pub struct ReplanUpdate {
    /// Id of the tracked route: the `request_id` of the request that asked to keep it active.
    pub route_id: u64,
    /// `client_id` of that request; subscribers filter on it.
    pub client_id: u64,
    /// `sequence` of the snapshot the new route was computed on.
    pub snapshot_sequence: u64,
    /// Arrival (simulation time, s) previously sent for this route.
    pub old_arrival_s: f64,
    /// Arrival (simulation time, s) of the new route; NaN if now unreachable.
    pub new_arrival_s: f64,
    /// One of [`crate::wire::response::status`] (`OK` or `UNREACHABLE`).
    pub status: u32,
    /// Bits of [`crate::wire::response::flags`]: `PATH_CHANGED`, `PATH_TRUNCATED`, `STALE`.
    pub flags: u32,
    /// CLOCK_MONOTONIC (ns) when the router received the snapshot that triggered the replan.
    pub snapshot_received_ns: u64,
    /// CLOCK_MONOTONIC (ns) when the router published this update.
    pub published_ns: u64,
    /// The new path, source (the vehicle's current node) first.
    pub path: PathList,
}

const _: () = assert!(std::mem::size_of::<ReplanUpdate>() == 64 + std::mem::size_of::<PathList>());

impl ReplanUpdate {
    /// Whether the path differs from the previously sent one.
    pub fn path_changed(&self) -> bool {
        self.flags & super::response::flags::PATH_CHANGED != 0
    }
}
