//! The C-visible types: error codes, the query, the results and the views. Named as C names
//! them (`tdr_...`), since these names are the header's; every struct is `repr(C)` with fixed-size
//! fields only, so the layout is the same for every C compiler on the platform.

#![allow(non_camel_case_types)]

/// What every function returns. `TDR_OK` is 0; every other value is an error whose text
/// `tdr_error_message` gives (and `tdr_last_error_detail` the details of the last one on this
/// thread).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum tdr_error {
    /// Success.
    TDR_OK = 0,
    /// A pointer argument that must not be NULL was NULL.
    TDR_ERR_NULL = 1,
    /// An argument is out of its range: a string that is not UTF-8 or not a valid name, an
    /// unknown mode, a departure that is NaN or infinite, a zero handle.
    TDR_ERR_INVALID_ARGUMENT = 2,
    /// The handle is not open: never opened, closed already, or of another kind.
    TDR_ERR_BAD_HANDLE = 3,
    /// The handle belongs to another thread (iceoryx2 ports stay on the thread that opened them).
    TDR_ERR_WRONG_THREAD = 4,
    /// No router answered within the timeout, or none runs under the prefix.
    TDR_ERR_NO_ROUTER = 5,
    /// Several routers run under the prefix: open the client with a network name.
    TDR_ERR_SEVERAL_ROUTERS = 6,
    /// The caller's path buffer holds fewer nodes than the route has: the result's other fields
    /// are valid, `path_len` is the route's node count and the buffer holds its first
    /// `path_capacity` nodes.
    TDR_ERR_BUFFER_TOO_SMALL = 7,
    /// The router answered: `from` or `to` is not a node of its network.
    TDR_ERR_UNKNOWN_NODE = 8,
    /// The router answered: no path from `from` to `to`.
    TDR_ERR_UNREACHABLE = 9,
    /// The router answered: it has no valid snapshot yet.
    TDR_ERR_NO_SNAPSHOT = 10,
    /// The router answered: every active-route slot is taken (tracking refused).
    TDR_ERR_CAPACITY = 11,
    /// The router answered: the request is invalid (e.g. a departure outside the range it
    /// answers, docs/ROUTING.md "Departure range").
    TDR_ERR_BAD_REQUEST = 12,
    /// The router answered with a route too long to track; the route fields are valid (path
    /// truncated by the router), the route is not tracked.
    TDR_ERR_PATH_TOO_LONG = 13,
    /// (cancel) No route with that id is tracked for this client.
    TDR_ERR_NOT_FOUND = 14,
    /// (cancel) The route is tracked for another client; nothing changed.
    TDR_ERR_NOT_OWNER = 15,
    /// The router failed for a reason of its own; see its log.
    TDR_ERR_ROUTER_INTERNAL = 16,
    /// The router answered with a status this library does not know (a newer router); the raw
    /// value is in the result's `router_status`.
    TDR_ERR_ROUTER_STATUS = 17,
    /// Nothing arrived within the timeout (`tdr_next_update`, `tdr_snapshot_acquire`).
    TDR_ERR_TIMEOUT = 18,
    /// The shared-memory transport failed (see `tdr_last_error_detail`).
    TDR_ERR_IPC = 19,
    /// SIGINT or SIGTERM arrived while waiting.
    TDR_ERR_INTERRUPTED = 20,
    /// The network could not be loaded (`tdr_network_open`; the detail names file and line).
    TDR_ERR_NETWORK = 21,
    /// (`tdr_network_arc`) There is no road from `u` to `v`.
    TDR_ERR_NO_ARC = 22,
    /// A bug inside the library was caught at the boundary (no panic ever crosses it); the
    /// handle involved should be closed.
    TDR_ERR_INTERNAL = 23,
}

/// Search modes of a query (docs/ROUTING.md).
pub const TDR_MODE_FIFO: u32 = 0;
/// Algorithm 1 of the paper: step lookup at the arrival time of each road.
pub const TDR_MODE_PAPER: u32 = 1;
/// Shortest path on the departure slot's weights.
pub const TDR_MODE_STATIC: u32 = 2;

/// An open client of one router (0 is never a valid handle).
pub type tdr_client = u64;
/// An open reader of one network's snapshots (0 is never a valid handle).
pub type tdr_snapshot_reader = u64;
/// A loaded road network, for mapping a road (u, v) to its arc index (0 is never valid).
pub type tdr_network = u64;

/// A route query.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct tdr_query {
    /// Origin node id.
    pub from: u32,
    /// Target node id.
    pub to: u32,
    /// Departure (s, simulation clock); ignored when `depart_now` is not 0.
    pub depart_s: f64,
    /// Not 0: depart at the router's "now" (its snapshot's `t0`).
    pub depart_now: u32,
    /// `TDR_MODE_FIFO`, `TDR_MODE_PAPER` or `TDR_MODE_STATIC`.
    pub mode: u32,
}

/// A route answer, filled by `tdr_ask` and `tdr_track`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct tdr_route {
    /// The request's id; for a tracked route, the route id its updates carry and
    /// `tdr_cancel` takes.
    pub route_id: u64,
    /// The router's raw status (docs/WIRE.md, "Route response"); 0 is ok.
    pub router_status: u32,
    /// The router's flags (stale snapshot 1, path truncated 2, tracked 4).
    pub flags: u32,
    /// The snapshot the route was computed on.
    pub snapshot_sequence: u64,
    /// Departure used (s).
    pub departure_s: f64,
    /// Arrival at the target (s); NaN unless the route was found.
    pub arrival_s: f64,
    /// Travel time (s); in static mode the planned time.
    pub travel_time_s: f64,
    /// Time the router's search took (ns).
    pub compute_ns: u64,
    /// Request sent -> answer received, measured here (ns).
    pub round_trip_ns: u64,
    /// Nodes of the route (may exceed the buffer's capacity: `TDR_ERR_BUFFER_TOO_SMALL`).
    pub path_len: usize,
}

/// A replan update of one of this client's tracked routes, filled by `tdr_next_update`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct tdr_update {
    /// The tracked route (the `route_id` of its `tdr_track` answer).
    pub route_id: u64,
    /// The router's raw status of the replan (0 ok).
    pub router_status: u32,
    /// Flags: path changed 8, finished 16 (the route's last update), stale 1, truncated 2.
    pub flags: u32,
    /// The snapshot the route was replanned on.
    pub snapshot_sequence: u64,
    /// Arrival before this replan (s).
    pub old_arrival_s: f64,
    /// Arrival after it (s).
    pub new_arrival_s: f64,
    /// CLOCK_MONOTONIC (ns) when the router published it.
    pub published_ns: u64,
    /// CLOCK_MONOTONIC (ns) when this process received it.
    pub received_ns: u64,
    /// Nodes of the remaining path (may exceed the buffer: `TDR_ERR_BUFFER_TOO_SMALL`).
    pub path_len: usize,
}

/// The router's status (a subset of docs/WIRE.md's `RouterStatus`, the fields an application
/// acts on).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct tdr_router_status {
    /// 1 when the router has a valid snapshot.
    pub has_snapshot: u32,
    /// 1 when that snapshot is stale (none arrived for the configured multiple of the period).
    pub stale: u32,
    /// Sequence of the snapshot in use.
    pub snapshot_sequence: u64,
    /// Age of that snapshot (ns since it was received).
    pub snapshot_age_ns: u64,
    /// Snapshots accepted since start.
    pub snapshots_accepted: u64,
    /// Snapshots refused since start (every reason).
    pub snapshots_rejected: u64,
    /// Routes tracked now.
    pub active_routes: u32,
    /// Routes that can be tracked at most.
    pub active_capacity: u32,
    /// Route requests answered.
    pub requests_answered: u64,
    /// Route requests answered with an error status.
    pub requests_failed: u64,
    /// Replan updates published.
    pub updates_published: u64,
    /// The replanning deadline (ns).
    pub deadline_ns: u64,
    /// Replanning passes over the deadline.
    pub deadline_misses: u64,
    /// Clients connected to the route service.
    pub connected_clients: u32,
    /// Clients the router serves at most.
    pub max_clients: u32,
}

/// A borrowed view of the latest snapshot in shared memory, filled by `tdr_snapshot_acquire`:
/// valid until `tdr_snapshot_release`, the next `tdr_snapshot_acquire` or the reader's close on
/// the same reader, whichever comes first. Arc `a`'s travel time (s) in slot `k` is
/// `values[a * n_slots + k]`; slot `k` starts at `t0_s + k * slot_s`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct tdr_snapshot_view {
    /// The snapshot's sequence number (grows by one per publish of a producer run).
    pub sequence: u64,
    /// Fingerprint of the network the values are for (`tdr_network_get_info`'s).
    pub fingerprint: u64,
    /// Simulation time (s) at the start of slot 0.
    pub t0_s: f64,
    /// Slot length (s).
    pub slot_s: f64,
    /// Slots per arc.
    pub n_slots: u32,
    /// Arcs (the network's).
    pub n_arcs: u32,
    /// The contract version of the snapshot (docs/WIRE.md).
    pub version: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// `n_arcs * n_slots` travel times (s), arc-major, in shared memory (not copied).
    pub values: *const f32,
    /// Length of `values` (`n_arcs * n_slots`).
    pub n_values: usize,
    /// CLOCK_MONOTONIC (ns) when this process received it.
    pub received_ns: u64,
}

/// Counts of a loaded network.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct tdr_network_info {
    /// Nodes (ids `0 .. n_nodes - 1`).
    pub n_nodes: u32,
    /// Arcs (the snapshot's columns).
    pub n_arcs: u32,
    /// The fingerprint a snapshot of this network carries.
    pub fingerprint: u64,
}
