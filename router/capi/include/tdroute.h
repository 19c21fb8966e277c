/* tdroute C API: ask a running tdroute router for routes, track them, read its status and
 * its latest travel-time snapshot without copying (docs/C_API.md).
 *
 * Generated from router/capi/src by cbindgen; do not edit (tests/header.rs checks it). */

#ifndef TDROUTE_H
#define TDROUTE_H

#include <stddef.h>
#include <stdint.h>

// Search modes of a query (docs/ROUTING.md).
#define TDR_MODE_FIFO 0

// Algorithm 1 of the paper: step lookup at the arrival time of each road.
#define TDR_MODE_PAPER 1

// Shortest path on the departure slot's weights.
#define TDR_MODE_STATIC 2

// What every function returns. `TDR_OK` is 0; every other value is an error whose text
// `tdr_error_message` gives (and `tdr_last_error_detail` the details of the last one on this
// thread).
typedef enum {
  // Success.
  TDR_OK = 0,
  // A pointer argument that must not be NULL was NULL.
  TDR_ERR_NULL = 1,
  // An argument is out of its range: a string that is not UTF-8 or not a valid name, an
  // unknown mode, a departure that is NaN or infinite, a zero handle.
  TDR_ERR_INVALID_ARGUMENT = 2,
  // The handle is not open: never opened, closed already, or of another kind.
  TDR_ERR_BAD_HANDLE = 3,
  // The handle belongs to another thread (iceoryx2 ports stay on the thread that opened them).
  TDR_ERR_WRONG_THREAD = 4,
  // No router answered within the timeout, or none runs under the prefix.
  TDR_ERR_NO_ROUTER = 5,
  // Several routers run under the prefix: open the client with a network name.
  TDR_ERR_SEVERAL_ROUTERS = 6,
  // The caller's path buffer holds fewer nodes than the route has: the result's other fields
  // are valid, `path_len` is the route's node count and the buffer holds its first
  // `path_capacity` nodes.
  TDR_ERR_BUFFER_TOO_SMALL = 7,
  // The router answered: `from` or `to` is not a node of its network.
  TDR_ERR_UNKNOWN_NODE = 8,
  // The router answered: no path from `from` to `to`.
  TDR_ERR_UNREACHABLE = 9,
  // The router answered: it has no valid snapshot yet.
  TDR_ERR_NO_SNAPSHOT = 10,
  // The router answered: every active-route slot is taken (tracking refused).
  TDR_ERR_CAPACITY = 11,
  // The router answered: the request is invalid (e.g. a departure outside the range it
  // answers, docs/ROUTING.md "Departure range").
  TDR_ERR_BAD_REQUEST = 12,
  // The router answered with a route too long to track; the route fields are valid (path
  // truncated by the router), the route is not tracked.
  TDR_ERR_PATH_TOO_LONG = 13,
  // (cancel) No route with that id is tracked for this client.
  TDR_ERR_NOT_FOUND = 14,
  // (cancel) The route is tracked for another client; nothing changed.
  TDR_ERR_NOT_OWNER = 15,
  // The router failed for a reason of its own; see its log.
  TDR_ERR_ROUTER_INTERNAL = 16,
  // The router answered with a status this library does not know (a newer router); the raw
  // value is in the result's `router_status`.
  TDR_ERR_ROUTER_STATUS = 17,
  // Nothing arrived within the timeout (`tdr_next_update`, `tdr_snapshot_acquire`).
  TDR_ERR_TIMEOUT = 18,
  // The shared-memory transport failed (see `tdr_last_error_detail`).
  TDR_ERR_IPC = 19,
  // SIGINT or SIGTERM arrived while waiting.
  TDR_ERR_INTERRUPTED = 20,
  // The network could not be loaded (`tdr_network_open`; the detail names file and line).
  TDR_ERR_NETWORK = 21,
  // (`tdr_network_arc`) There is no road from `u` to `v`.
  TDR_ERR_NO_ARC = 22,
  // A bug inside the library was caught at the boundary (no panic ever crosses it); the
  // handle involved should be closed.
  TDR_ERR_INTERNAL = 23,
} tdr_error;

// An open client of one router (0 is never a valid handle).
typedef uint64_t tdr_client;

// A route query.
typedef struct {
  // Origin node id.
  uint32_t from;
  // Target node id.
  uint32_t to;
  // Departure (s, simulation clock); ignored when `depart_now` is not 0.
  double depart_s;
  // Not 0: depart at the router's "now" (its snapshot's `t0`).
  uint32_t depart_now;
  // `TDR_MODE_FIFO`, `TDR_MODE_PAPER` or `TDR_MODE_STATIC`.
  uint32_t mode;
} tdr_query;

// A route answer, filled by `tdr_ask` and `tdr_track`.
typedef struct {
  // The request's id; for a tracked route, the route id its updates carry and
  // `tdr_cancel` takes.
  uint64_t route_id;
  // The router's raw status (docs/WIRE.md, "Route response"); 0 is ok.
  uint32_t router_status;
  // The router's flags (stale snapshot 1, path truncated 2, tracked 4).
  uint32_t flags;
  // The snapshot the route was computed on.
  uint64_t snapshot_sequence;
  // Departure used (s).
  double departure_s;
  // Arrival at the target (s); NaN unless the route was found.
  double arrival_s;
  // Travel time (s); in static mode the planned time.
  double travel_time_s;
  // Time the router's search took (ns).
  uint64_t compute_ns;
  // Request sent -> answer received, measured here (ns).
  uint64_t round_trip_ns;
  // Nodes of the route (may exceed the buffer's capacity: `TDR_ERR_BUFFER_TOO_SMALL`).
  size_t path_len;
} tdr_route;

// A replan update of one of this client's tracked routes, filled by `tdr_next_update`.
typedef struct {
  // The tracked route (the `route_id` of its `tdr_track` answer).
  uint64_t route_id;
  // The router's raw status of the replan (0 ok).
  uint32_t router_status;
  // Flags: path changed 8, finished 16 (the route's last update), stale 1, truncated 2.
  uint32_t flags;
  // The snapshot the route was replanned on.
  uint64_t snapshot_sequence;
  // Arrival before this replan (s).
  double old_arrival_s;
  // Arrival after it (s).
  double new_arrival_s;
  // CLOCK_MONOTONIC (ns) when the router published it.
  uint64_t published_ns;
  // CLOCK_MONOTONIC (ns) when this process received it.
  uint64_t received_ns;
  // Nodes of the remaining path (may exceed the buffer: `TDR_ERR_BUFFER_TOO_SMALL`).
  size_t path_len;
} tdr_update;

// The router's status (a subset of docs/WIRE.md's `RouterStatus`, the fields an application
// acts on).
typedef struct {
  // 1 when the router has a valid snapshot.
  uint32_t has_snapshot;
  // 1 when that snapshot is stale (none arrived for the configured multiple of the period).
  uint32_t stale;
  // Sequence of the snapshot in use.
  uint64_t snapshot_sequence;
  // Age of that snapshot (ns since it was received).
  uint64_t snapshot_age_ns;
  // Snapshots accepted since start.
  uint64_t snapshots_accepted;
  // Snapshots refused since start (every reason).
  uint64_t snapshots_rejected;
  // Routes tracked now.
  uint32_t active_routes;
  // Routes that can be tracked at most.
  uint32_t active_capacity;
  // Route requests answered.
  uint64_t requests_answered;
  // Route requests answered with an error status.
  uint64_t requests_failed;
  // Replan updates published.
  uint64_t updates_published;
  // The replanning deadline (ns).
  uint64_t deadline_ns;
  // Replanning passes over the deadline.
  uint64_t deadline_misses;
  // Clients connected to the route service.
  uint32_t connected_clients;
  // Clients the router serves at most.
  uint32_t max_clients;
} tdr_router_status;

// An open reader of one network's snapshots (0 is never a valid handle).
typedef uint64_t tdr_snapshot_reader;

// A borrowed view of the latest snapshot in shared memory, filled by `tdr_snapshot_acquire`:
// valid until `tdr_snapshot_release`, the next `tdr_snapshot_acquire` or the reader's close on
// the same reader, whichever comes first. Arc `a`'s travel time (s) in slot `k` is
// `values[a * n_slots + k]`; slot `k` starts at `t0_s + k * slot_s`.
typedef struct {
  // The snapshot's sequence number (grows by one per publish of a producer run).
  uint64_t sequence;
  // Fingerprint of the network the values are for (`tdr_network_get_info`'s).
  uint64_t fingerprint;
  // Simulation time (s) at the start of slot 0.
  double t0_s;
  // Slot length (s).
  double slot_s;
  // Slots per arc.
  uint32_t n_slots;
  // Arcs (the network's).
  uint32_t n_arcs;
  // The contract version of the snapshot (docs/WIRE.md).
  uint32_t version;
  // Reserved, 0.
  uint32_t reserved;
  // `n_arcs * n_slots` travel times (s), arc-major, in shared memory (not copied).
  const float *values;
  // Length of `values` (`n_arcs * n_slots`).
  size_t n_values;
  // CLOCK_MONOTONIC (ns) when this process received it.
  uint64_t received_ns;
} tdr_snapshot_view;

// A loaded road network, for mapping a road (u, v) to its arc index (0 is never valid).
typedef uint64_t tdr_network;

// Counts of a loaded network.
typedef struct {
  // Nodes (ids `0 .. n_nodes - 1`).
  uint32_t n_nodes;
  // Arcs (the snapshot's columns).
  uint32_t n_arcs;
  // The fingerprint a snapshot of this network carries.
  uint64_t fingerprint;
} tdr_network_info;

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

// The version of this C ABI (grows when a struct or function changes incompatibly).
uint32_t tdr_abi_version(void);

// The fixed English message of an error code (any value; unknown ones get a message saying
// so). The string is static: never free it.
const char *tdr_error_message(int32_t code);

// The details of the last failure on the calling thread (the service, file, line or value
// involved), or "" if none. Valid until the next failing call on this thread; never free it.
const char *tdr_last_error_detail(void);

// Opens a client of the router serving `network` under the service-name `prefix` (as
// `tdroute-router run --prefix P --network N` names them; the network part of a spec, e.g.
// `city` for `builtin`). With `network == NULL`, connects to the one router running under
// `prefix`, waiting up to `timeout_ms` for it (`TDR_ERR_SEVERAL_ROUTERS` if more than one
// runs). `timeout_ms` is also every later call's wait for an answer. On success writes the
// handle to `*out`; the client belongs to the calling thread. Allocates (once, here).
//
// # Safety
// `prefix` is a NUL-terminated string; `network` is NULL or one; `out` is valid for writing a
// `tdr_client`.
tdr_error tdr_client_open(const char *prefix,
                          const char *network,
                          uint32_t timeout_ms,
                          tdr_client *out);

// Closes a client (its tracked routes expire at the router once it notices the client is
// gone; cancel them first to free their slots at once). The handle is invalid afterwards.
tdr_error tdr_client_close(tdr_client client);

// How long each later call of `client` waits for the router's answer.
tdr_error tdr_client_set_timeout(tdr_client client, uint32_t timeout_ms);

// Asks the router for one route and waits for the answer (up to the client's timeout).
// Whenever the router answered, `*out` is filled (with `router_status` and, for a route, its
// times); the first `min(path_len, path_capacity)` nodes go to `path` (source first). Returns
// `TDR_OK`, `TDR_ERR_BUFFER_TOO_SMALL` (route found, path cut), the router's refusal
// (`TDR_ERR_UNREACHABLE`, `TDR_ERR_UNKNOWN_NODE`, ...) or a local error. No allocation.
//
// # Safety
// `query` points at a `tdr_query`; `out` is valid for writing a `tdr_route`; `path` is NULL
// (then `path_capacity` must be 0: no path wanted) or valid for writing `path_capacity` nodes.
tdr_error tdr_ask(tdr_client client,
                  const tdr_query *query,
                  tdr_route *out,
                  uint32_t *path,
                  size_t path_capacity);

// As `tdr_ask`, and the router keeps the route active: it replans it on every new snapshot
// and sends updates (`tdr_next_update`) until it is finished or cancelled. `out->route_id` is
// the route's id. `TDR_ERR_CAPACITY` when the router tracks as many routes as it can.
//
// # Safety
// As `tdr_ask`.
tdr_error tdr_track(tdr_client client,
                    const tdr_query *query,
                    tdr_route *out,
                    uint32_t *path,
                    size_t path_capacity);

// Stops tracking `route_id` of this client. After `TDR_OK` no update of it is returned any
// more. `TDR_ERR_NOT_FOUND` if it is not tracked (finished, cancelled, expired, never).
tdr_error tdr_cancel(tdr_client client, uint64_t route_id);

// The next replan update of this client's tracked routes, waiting up to `timeout_ms` (0: do
// not wait). `TDR_ERR_TIMEOUT` when none arrived; otherwise `*out` is filled and the remaining
// path copied as in `tdr_ask`. No allocation.
//
// # Safety
// `out` is valid for writing a `tdr_update`; `path`/`path_capacity` as in `tdr_ask`.
tdr_error tdr_next_update(tdr_client client,
                          uint32_t timeout_ms,
                          tdr_update *out,
                          uint32_t *path,
                          size_t path_capacity);

// A file descriptor for the application's own `poll`/`epoll`/`select`: readable when an
// update may be waiting. After it wakes, call `tdr_next_update(client, 0, ...)` until it
// returns `TDR_ERR_TIMEOUT` (one wake-up can stand for several updates; route answers wake it
// too). Valid until the client is closed; never close or read it yourself.
//
// # Safety
// `fd` is valid for writing an `int`.
tdr_error tdr_update_fd(tdr_client client, int32_t *fd);

// The router's status (waits up to the client's timeout). No allocation.
//
// # Safety
// `out` is valid for writing a `tdr_router_status`.
tdr_error tdr_status(tdr_client client, tdr_router_status *out);

// Opens a reader of the snapshots of `network` under `prefix` (as `tdr_client_open` names
// them; `network` is required here). Works before the predictor starts. Allocates (here).
//
// # Safety
// `prefix` and `network` are NUL-terminated strings; `out` is valid for writing a handle.
tdr_error tdr_snapshot_reader_open(const char *prefix,
                                   const char *network,
                                   tdr_snapshot_reader *out);

// Closes a reader (and releases the snapshot it holds: its view is invalid afterwards).
tdr_error tdr_snapshot_reader_close(tdr_snapshot_reader reader);

// Borrows the newest snapshot, zero-copy: `*out` describes it and points into shared memory.
// Releases the one held before (its view's pointers are then invalid). Waits up to
// `timeout_ms` when nothing new has arrived; with nothing new, the one held stays and is
// described again, and `TDR_ERR_TIMEOUT` is returned only when none was ever received. The
// values are the producer's as published: the router validates before it uses them
// (docs/WIRE.md); check `fingerprint` and `n_arcs` against your network. No allocation.
//
// # Safety
// `out` is valid for writing a `tdr_snapshot_view`.
tdr_error tdr_snapshot_acquire(tdr_snapshot_reader reader,
                               uint32_t timeout_ms,
                               tdr_snapshot_view *out);

// Gives the held snapshot back (its view's pointers are invalid afterwards), so the producer
// can reuse its memory. Holding one for long is allowed but keeps that sample from the
// producer's pool.
tdr_error tdr_snapshot_release(tdr_snapshot_reader reader);

// Writes the held snapshot to the file `path` in the snapshot file format (atomically: a
// temporary file, then a rename), e.g. to reproduce an answer offline with `tdroute-router
// route --snapshot`. A copy: not for the steady-state path.
//
// # Safety
// `path` is a NUL-terminated string.
tdr_error tdr_snapshot_save(tdr_snapshot_reader reader, const char *path);

// Loads a road network from a spec as the commands take it (`builtin`, `builtin:small`,
// `sstd:PREFIX`, `dimacs:PREFIX`; docs/NETWORKS.md), to map roads to snapshot columns.
// Allocates (here).
//
// # Safety
// `spec` is a NUL-terminated string; `out` is valid for writing a handle.
tdr_error tdr_network_open(const char *spec, tdr_network *out);

// Frees a network.
tdr_error tdr_network_close(tdr_network network);

// The network's node and arc counts and its fingerprint.
//
// # Safety
// `out` is valid for writing a `tdr_network_get_info`.
tdr_error tdr_network_get_info(tdr_network network, tdr_network_info *out);

// The arc index of the road `u -> v` (its column in a snapshot: `values[arc * n_slots + k]`);
// the lowest one if parallel roads exist. `TDR_ERR_NO_ARC` if there is none,
// `TDR_ERR_INVALID_ARGUMENT` if a node is out of range. No allocation on success.
//
// # Safety
// `arc` is valid for writing a `uint32_t`.
tdr_error tdr_network_arc(tdr_network network, uint32_t u, uint32_t v, uint32_t *arc);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* TDROUTE_H */
