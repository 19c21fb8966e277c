//! Router status: counters and latency summaries, the answer of the `status` service.

use iceoryx2::prelude::ZeroCopySend;

use crate::snapshot::Reason;

/// Number of snapshot rejection reasons, one counter each ([`Reason::ALL`], indexed by
/// `Reason as u32`).
pub const N_REASONS: usize = Reason::ALL.len();

/// Latency stages the router measures, index into [`RouterStatus::latency`].
pub mod stage {
    /// Snapshot `producer_timestamp_ns` (payload written) -> router received the sample.
    pub const SNAPSHOT_TRANSPORT: usize = 0;
    /// The check of a snapshot's header and summaries, on the router's preparer thread.
    pub const SNAPSHOT_VALIDATE: usize = 1;
    /// Router received the snapshot -> last replan update published (the replanning deadline).
    pub const REPLAN: usize = 2;
    /// Client sent a request (`client_send_ns`) -> router received it.
    pub const REQUEST_TRANSPORT: usize = 3;
    /// The route computation alone (`compute_ns`).
    pub const ROUTE_COMPUTE: usize = 4;
    /// Router received a request -> answer sent.
    pub const REQUEST_SERVICE: usize = 5;
    /// Router received the snapshot -> the replanning workers finished the last route (so
    /// `REPLAN` minus this is publishing the updates after the search).
    pub const REPLAN_SEARCH: usize = 6;
    /// Router received the snapshot -> checked, prepared and in use for route requests (a
    /// snapshot that waited for a pass to end includes that wait).
    pub const SNAPSHOT_USABLE: usize = 7;
    /// Number of stages in use; the rest of [`super::MAX_STAGES`] is zero.
    pub const COUNT: usize = 8;
    /// Stable names, in index order.
    pub const NAMES: [&str; COUNT] = [
        "snapshot_transport",
        "snapshot_validate",
        "replan",
        "request_transport",
        "route_compute",
        "request_service",
        "replan_search",
        "snapshot_usable",
    ];
}

/// Capacity of [`RouterStatus::latency`]: room for stages added later without a layout change.
pub const MAX_STAGES: usize = 8;
const _: () = assert!(stage::COUNT <= MAX_STAGES);

/// Percentiles of one stage's latency, all in nanoseconds. 48 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
#[type_name("tdroute::LatencySummary")]
pub struct LatencySummary {
    /// Samples recorded (0: the percentiles are meaningless).
    pub count: u64,
    /// Median (ns).
    pub p50_ns: u64,
    /// 90th percentile (ns).
    pub p90_ns: u64,
    /// 99th percentile (ns).
    pub p99_ns: u64,
    /// 99.9th percentile (ns).
    pub p999_ns: u64,
    /// Largest sample (ns).
    pub max_ns: u64,
}

/// The router's state. 1064 bytes, no implicit padding. Fields are only ever appended (the
/// first 528 bytes are the original layout), so offsets never move.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
#[type_name("tdroute::RouterStatus")]
pub struct RouterStatus {
    /// [`crate::wire::StatusRequest::request_id`] echoed.
    pub request_id: u64,
    /// CLOCK_MONOTONIC (ns) when the router filled this status.
    pub router_timestamp_ns: u64,
    /// `sequence` of the snapshot in use (0 if none).
    pub snapshot_sequence: u64,
    /// `router_timestamp_ns` minus the time the snapshot in use was received (ns); `u64::MAX`
    /// if there is none.
    pub snapshot_age_ns: u64,
    /// 1 if a valid snapshot is in use, 0 otherwise.
    pub has_snapshot: u32,
    /// 1 if the snapshot in use is stale (no new one within the configured multiple of the
    /// period), 0 otherwise.
    pub stale: u32,
    /// Snapshots accepted since the router started.
    pub snapshots_accepted: u64,
    /// Snapshots rejected, by [`Reason`] (`Reason as u32` indexes).
    pub snapshots_rejected: [u64; N_REASONS],
    /// Routes currently kept active for replanning.
    pub active_routes: u32,
    /// Maximum number of active routes (fixed at router start).
    pub active_capacity: u32,
    /// Route requests answered (any status).
    pub requests_answered: u64,
    /// Route requests answered with a status other than OK.
    pub requests_failed: u64,
    /// Replan updates published.
    pub updates_published: u64,
    /// Replanning deadline (ns) from snapshot arrival to the last update published.
    pub deadline_ns: u64,
    /// Snapshots whose replanning missed `deadline_ns`.
    pub deadline_misses: u64,
    /// Latency percentiles per [`stage`]; entries `stage::COUNT..` are zero.
    pub latency: [LatencySummary; MAX_STAGES],
    /// Times the snapshot in use turned stale (one per stale period, not per request).
    pub stale_events: u64,
    /// Replan updates that could not be published (loan or send failed); the route stays
    /// tracked and its next change is published.
    pub publish_failures: u64,
    /// Tracked routes cancelled by their client (`CANCEL` answered `OK`).
    pub routes_cancelled: u64,
    /// Tracked routes dropped because the client that asked for them disconnected (its
    /// route-service port is gone: the process ended or died).
    pub routes_expired: u64,
    /// Tracked routes that ended on their own: arrived (`FINISHED`) or no longer computable.
    pub routes_finished: u64,
    /// Most clients connected at once (`tdroute-router run --max-clients`).
    pub max_clients: u32,
    /// Clients connected to the route service when this status was filled.
    pub connected_clients: u32,
    /// Validated snapshots dropped unreplanned because a newer one arrived while they waited
    /// for the running pass (latest wins); each is also a deadline miss.
    pub snapshots_superseded: u64,
    /// Snapshots withdrawn after use began because a block check failed (integrity failures
    /// of the bulk: also counted in `snapshots_rejected` by reason; docs/WIRE.md, "Threat
    /// model").
    pub snapshots_withdrawn: u64,
    // The real-time profile and admission control, one appended block (offset 592).
    /// The real-time profile in force, steady-state faults and allocations, admission control.
    pub realtime: super::status_rt::RealtimeStatus,
}

const _: () = assert!(std::mem::size_of::<LatencySummary>() == 48);
const _: () = assert!(std::mem::size_of::<RouterStatus>() == 1064);

impl RouterStatus {
    /// Rejections counted for `reason`.
    pub fn rejected(&self, reason: Reason) -> u64 {
        self.snapshots_rejected[reason as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reasons_index_their_counter() {
        for (i, r) in Reason::ALL.iter().enumerate() {
            assert_eq!(
                *r as usize, i,
                "Reason discriminants must be 0..N in ALL order"
            );
        }
        let mut s = RouterStatus::default();
        s.snapshots_rejected[Reason::Checksum as usize] = 3;
        assert_eq!(s.rejected(Reason::Checksum), 3);
        assert_eq!(s.rejected(Reason::Values), 0);
    }

    #[test]
    fn appended_counters_keep_the_original_offsets() {
        use std::mem::offset_of;
        // The first 528 bytes are the original layout: these never move.
        assert_eq!(offset_of!(RouterStatus, deadline_misses), 136);
        assert_eq!(offset_of!(RouterStatus, latency), 144);
        assert_eq!(offset_of!(RouterStatus, stale_events), 528);
        assert_eq!(offset_of!(RouterStatus, publish_failures), 536);
        assert_eq!(offset_of!(RouterStatus, routes_cancelled), 544);
        assert_eq!(offset_of!(RouterStatus, routes_expired), 552);
        assert_eq!(offset_of!(RouterStatus, routes_finished), 560);
        assert_eq!(offset_of!(RouterStatus, max_clients), 568);
        assert_eq!(offset_of!(RouterStatus, connected_clients), 572);
        assert_eq!(offset_of!(RouterStatus, snapshots_superseded), 576);
        assert_eq!(offset_of!(RouterStatus, snapshots_withdrawn), 584);
        assert_eq!(offset_of!(RouterStatus, realtime), 592);
    }
}
