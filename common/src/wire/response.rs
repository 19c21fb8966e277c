//! Route response: the router's answer to a [`crate::wire::RouteRequest`].

use iceoryx2::prelude::ZeroCopySend;

use super::path::PathList;

/// Values of [`RouteResponse::status`] (also used by [`crate::wire::ReplanUpdate::status`]).
pub mod status {
    /// A route was found; departure, arrival, travel time and path are valid.
    pub const OK: u32 = 0;
    /// `from` or `to` is not a node of the network.
    pub const UNKNOWN_NODE: u32 = 1;
    /// No path from `from` to `to`.
    pub const UNREACHABLE: u32 = 2;
    /// The router has not received a valid snapshot yet.
    pub const NO_SNAPSHOT: u32 = 3;
    /// `KEEP_ACTIVE` was asked but every active-route slot is taken; nothing was computed.
    pub const CAPACITY_FULL: u32 = 4;
    /// Unknown mode or flag bits, or a non-finite departure.
    pub const BAD_REQUEST: u32 = 5;
    /// The router failed for a reason of its own (a bug); see its log.
    pub const INTERNAL_ERROR: u32 = 6;
    /// `KEEP_ACTIVE` was asked and a route found, but it has more than
    /// [`crate::wire::MAX_PATH_NODES`] nodes, too many to track; the route fields are valid
    /// (path truncated), the route is not kept active.
    pub const PATH_TOO_LONG: u32 = 7;
    /// (`CANCEL`) no route with that id is tracked: never tracked, already finished,
    /// cancelled or expired.
    pub const NOT_FOUND: u32 = 8;
    /// (`CANCEL`) the route is tracked for another `client_id`; nothing changed.
    pub const NOT_OWNER: u32 = 9;
    /// `KEEP_ACTIVE` was asked, but one more tracked route would make the predicted replanning
    /// pass take longer than the deadline (admission control, docs/CLI.md); nothing was
    /// computed or tracked. Unlike [`CAPACITY_FULL`] (every slot taken), this limit follows the
    /// measured replanning cost.
    pub const CAPACITY: u32 = 10;

    /// Stable short name of a status, e.g. for the CLI's JSON output.
    pub fn name(status: u32) -> &'static str {
        match status {
            OK => "ok",
            UNKNOWN_NODE => "unknown_node",
            UNREACHABLE => "unreachable",
            NO_SNAPSHOT => "no_snapshot",
            CAPACITY_FULL => "capacity_full",
            BAD_REQUEST => "bad_request",
            INTERNAL_ERROR => "internal_error",
            PATH_TOO_LONG => "path_too_long",
            NOT_FOUND => "not_found",
            NOT_OWNER => "not_owner",
            CAPACITY => "capacity",
            _ => "unknown_status",
        }
    }
}

/// Bits of [`RouteResponse::flags`] and [`crate::wire::ReplanUpdate::flags`].
pub mod flags {
    /// The snapshot used is stale: none arrived for the configured multiple of the period.
    pub const STALE: u32 = 1 << 0;
    /// The path had more than [`crate::wire::MAX_PATH_NODES`] nodes and was truncated.
    pub const PATH_TRUNCATED: u32 = 1 << 1;
    /// The route is being tracked (kept active); updates carry `route_id = request_id`.
    pub const TRACKED: u32 = 1 << 2;
    /// (Replan updates) the path differs from the previously sent one.
    pub const PATH_CHANGED: u32 = 1 << 3;
    /// (Replan updates) the vehicle has reached the target by the new snapshot's `t0`: this is
    /// the route's last update and its active-route slot is free again.
    pub const FINISHED: u32 = 1 << 4;
}

/// A route answer. 8280 bytes, no implicit padding.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("tdroute::RouteResponse")]
pub struct RouteResponse {
    /// [`crate::wire::RouteRequest::request_id`] of the request answered.
    pub request_id: u64,
    /// [`crate::wire::RouteRequest::client_id`] of the request answered.
    pub client_id: u64,
    /// One of [`status`].
    pub status: u32,
    /// Bits of [`flags`].
    pub flags: u32,
    /// `sequence` of the snapshot the route was computed on (0 if none).
    pub snapshot_sequence: u64,
    /// Departure used, simulation time (s) (the router's "now" if the request said so).
    pub departure_s: f64,
    /// Arrival at the target, simulation time (s); NaN unless `status == OK`.
    pub arrival_s: f64,
    /// `arrival_s - departure_s` (s); for `static` mode the planned time.
    pub travel_time_s: f64,
    /// Time (ns) the route computation itself took.
    pub compute_ns: u64,
    /// CLOCK_MONOTONIC (ns) when the router took the request.
    pub router_received_ns: u64,
    /// CLOCK_MONOTONIC (ns) when the router sent the answer.
    pub router_answered_ns: u64,
    /// The path, source first.
    pub path: PathList,
}

const _: () = assert!(std::mem::size_of::<RouteResponse>() == 80 + std::mem::size_of::<PathList>());

impl RouteResponse {
    /// Makes `self` an answer with `status` and no route for `req`, clearing everything else.
    pub fn reset_for(&mut self, req: &crate::wire::RouteRequest, status: u32) {
        self.request_id = req.request_id;
        self.client_id = req.client_id;
        self.status = status;
        self.flags = 0;
        self.snapshot_sequence = 0;
        self.departure_s = req.departure_s;
        self.arrival_s = f64::NAN;
        self.travel_time_s = f64::NAN;
        self.compute_ns = 0;
        self.router_received_ns = 0;
        self.router_answered_ns = 0;
        self.path.set(&[]);
    }
}
