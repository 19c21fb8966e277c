#!/usr/bin/env python3
"""Join a running tdroute pipeline from Python with iceoryx2 0.10 (pip install iceoryx2==0.10.0).

Reads the current snapshot (header and a few travel times) from the predictor's snapshot service,
asks the router for a route over its request-response service and reads the router's status. Everything here follows
docs/WIRE.md: service names, type names, struct layouts and the event-id wake-up protocol.

    python3 tdroute_client.py --network city --from 0 --to 42 [--prefix tdroute] [--json]

Exit status: 0 route found, 1 the router answered with another status, 2 bad arguments,
3 no snapshot or no answer within --timeout.
"""

import argparse
import ctypes
import json
import math
import os
import sys
import time
import zlib

import iceoryx2 as iox2

MAX_PATH_NODES = 2048
STATUS_NAMES = [
    "ok", "unknown_node", "unreachable", "no_snapshot", "capacity_full",
    "bad_request", "internal_error", "path_too_long", "not_found", "not_owner",
    "capacity",  # 10: tracking one more route would make the replanning pass miss its deadline
]
# Event ids (docs/WIRE.md, "Event ids and the wake-up protocol").
SNAPSHOT_SAMPLE, SNAPSHOT_HISTORY, SUBSCRIBER_CONNECTED = 1, 2, 3
# Snapshot layout version this example reads, and values per checksum block (docs/WIRE.md).
SNAPSHOT_VERSION, BLOCK_VALUES = 2, 16384
REQUEST = 1
FLAG_KEEP_ACTIVE, FLAG_DEPART_NOW, FLAG_CANCEL = 1 << 0, 1 << 1, 1 << 2
MODE_FIFO = 0
N_REASONS, MAX_STAGES = 6, 8


class ModelParams(ctypes.Structure):
    """tdroute::ModelParams, 56 bytes (part of the snapshot header)."""
    _fields_ = [
        ("seed", ctypes.c_uint64), ("alpha", ctypes.c_float), ("beta", ctypes.c_float),
        ("sim_dt_s", ctypes.c_float), ("n_vehicles", ctypes.c_uint32),
        ("speed_law", ctypes.c_uint32), ("turn_transform", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32 * 6),
    ]


class SnapshotHeader(ctypes.Structure):
    """tdroute::SnapshotHeader, 128 bytes: the iceoryx2 user header of a snapshot sample."""
    _fields_ = [
        ("magic", ctypes.c_uint8 * 8), ("version", ctypes.c_uint32),
        ("header_size", ctypes.c_uint32), ("fingerprint", ctypes.c_uint64),
        ("sequence", ctypes.c_uint64), ("producer_timestamp_ns", ctypes.c_uint64),
        ("t0_s", ctypes.c_double), ("slot_s", ctypes.c_double), ("n_slots", ctypes.c_uint32),
        ("n_arcs", ctypes.c_uint32), ("checksum", ctypes.c_uint32), ("flags", ctypes.c_uint32),
        ("params", ModelParams),
    ]

    @staticmethod
    def type_name():
        return "tdroute::SnapshotHeader"


class RouteRequest(ctypes.Structure):
    """tdroute::RouteRequest, 48 bytes."""
    _fields_ = [
        ("request_id", ctypes.c_uint64), ("from_node", ctypes.c_uint32),
        ("to_node", ctypes.c_uint32), ("departure_s", ctypes.c_double),
        ("mode", ctypes.c_uint32), ("flags", ctypes.c_uint32), ("client_id", ctypes.c_uint64),
        ("client_send_ns", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name():
        return "tdroute::RouteRequest"


class PathList(ctypes.Structure):
    """tdroute::PathList, 8200 bytes."""
    _fields_ = [
        ("len", ctypes.c_uint32), ("total_len", ctypes.c_uint32),
        ("nodes", ctypes.c_uint32 * MAX_PATH_NODES),
    ]


class RouteResponse(ctypes.Structure):
    """tdroute::RouteResponse, 8280 bytes."""
    _fields_ = [
        ("request_id", ctypes.c_uint64), ("client_id", ctypes.c_uint64),
        ("status", ctypes.c_uint32), ("flags", ctypes.c_uint32),
        ("snapshot_sequence", ctypes.c_uint64), ("departure_s", ctypes.c_double),
        ("arrival_s", ctypes.c_double), ("travel_time_s", ctypes.c_double),
        ("compute_ns", ctypes.c_uint64), ("router_received_ns", ctypes.c_uint64),
        ("router_answered_ns", ctypes.c_uint64), ("path", PathList),
    ]

    @staticmethod
    def type_name():
        return "tdroute::RouteResponse"


class StatusRequest(ctypes.Structure):
    """tdroute::StatusRequest, 16 bytes."""
    _fields_ = [("request_id", ctypes.c_uint64), ("client_send_ns", ctypes.c_uint64)]

    @staticmethod
    def type_name():
        return "tdroute::StatusRequest"


class LatencySummary(ctypes.Structure):
    """tdroute::LatencySummary, 48 bytes (part of RouterStatus)."""
    _fields_ = [(n, ctypes.c_uint64) for n in
                ("count", "p50_ns", "p90_ns", "p99_ns", "p999_ns", "max_ns")]


class ThreadSched(ctypes.Structure):
    """tdroute::ThreadSched, 24 bytes (part of RealtimeStatus)."""
    _fields_ = [("role", ctypes.c_uint32), ("index", ctypes.c_uint32),
                ("policy", ctypes.c_uint32), ("priority", ctypes.c_uint32),
                ("cpu_mask", ctypes.c_uint64)]


MAX_STATUS_THREADS = 16
POLICY_NAMES = {0: "other", 1: "fifo", 2: "rr", 3: "batch", 5: "idle"}


class RealtimeStatus(ctypes.Structure):
    """tdroute::RealtimeStatus, 472 bytes: the real-time profile and admission control."""
    _fields_ = [
        ("flags", ctypes.c_uint32), ("n_threads", ctypes.c_uint32),
        ("threads", ThreadSched * MAX_STATUS_THREADS),
        ("locked_bytes", ctypes.c_uint64), ("steady_since_ns", ctypes.c_uint64),
        ("steady_minor_faults", ctypes.c_uint64), ("steady_major_faults", ctypes.c_uint64),
        ("steady_allocations", ctypes.c_uint64), ("replan_ns_per_route", ctypes.c_uint64),
        ("route_capacity", ctypes.c_uint32), ("capacity_basis", ctypes.c_uint32),
        ("capacity_refusals", ctypes.c_uint64), ("late_passes", ctypes.c_uint64),
        ("routes_carried", ctypes.c_uint64),
    ]


class RouterStatus(ctypes.Structure):
    """tdroute::RouterStatus, 1064 bytes (fields from offset 528 on were appended later)."""
    _fields_ = [
        ("request_id", ctypes.c_uint64), ("router_timestamp_ns", ctypes.c_uint64),
        ("snapshot_sequence", ctypes.c_uint64), ("snapshot_age_ns", ctypes.c_uint64),
        ("has_snapshot", ctypes.c_uint32), ("stale", ctypes.c_uint32),
        ("snapshots_accepted", ctypes.c_uint64),
        ("snapshots_rejected", ctypes.c_uint64 * N_REASONS),
        ("active_routes", ctypes.c_uint32), ("active_capacity", ctypes.c_uint32),
        ("requests_answered", ctypes.c_uint64), ("requests_failed", ctypes.c_uint64),
        ("updates_published", ctypes.c_uint64), ("deadline_ns", ctypes.c_uint64),
        ("deadline_misses", ctypes.c_uint64), ("latency", LatencySummary * MAX_STAGES),
        ("stale_events", ctypes.c_uint64), ("publish_failures", ctypes.c_uint64),
        ("routes_cancelled", ctypes.c_uint64), ("routes_expired", ctypes.c_uint64),
        ("routes_finished", ctypes.c_uint64), ("max_clients", ctypes.c_uint32),
        ("connected_clients", ctypes.c_uint32), ("snapshots_superseded", ctypes.c_uint64),
        ("snapshots_withdrawn", ctypes.c_uint64),
        ("realtime", RealtimeStatus),
    ]

    @staticmethod
    def type_name():
        return "tdroute::RouterStatus"


# The layouts must match docs/WIRE.md byte for byte, or iceoryx2 refuses to connect.
assert ctypes.sizeof(ModelParams) == 56
assert ctypes.sizeof(SnapshotHeader) == 128 and ctypes.alignment(SnapshotHeader) == 8
assert ctypes.sizeof(RouteRequest) == 48 and ctypes.alignment(RouteRequest) == 8
assert ctypes.sizeof(PathList) == 8200
assert ctypes.sizeof(RouteResponse) == 8280 and ctypes.alignment(RouteResponse) == 8
assert RouteResponse.path.offset == 80 and SnapshotHeader.params.offset == 72
assert ctypes.sizeof(StatusRequest) == 16 and ctypes.sizeof(LatencySummary) == 48
assert ctypes.sizeof(RouterStatus) == 1064 and ctypes.alignment(RouterStatus) == 8
assert RouterStatus.latency.offset == 144 and RouterStatus.stale_events.offset == 528
assert RouterStatus.routes_finished.offset == 560 and RouterStatus.connected_clients.offset == 572
assert RouterStatus.snapshots_superseded.offset == 576 and RouterStatus.snapshots_withdrawn.offset == 584
assert RouterStatus.realtime.offset == 592
assert ctypes.sizeof(ThreadSched) == 24 and ctypes.sizeof(RealtimeStatus) == 472
assert RealtimeStatus.locked_bytes.offset == 392 and RealtimeStatus.routes_carried.offset == 464


def now_ns():
    return time.clock_gettime_ns(time.CLOCK_MONOTONIC)


def service(prefix, network, name):
    return iox2.ServiceName.new(f"{prefix}/{network}/{name}")


def wait_for(listener, deadline, ready):
    """Waits on `listener` (draining every notification) until `ready()` returns a value."""
    while True:
        value = ready()
        if value is not None:
            return value
        left = deadline - time.monotonic()
        if left <= 0:
            return None
        listener.timed_wait(iox2.Duration.from_secs_f64(min(left, 0.1)))


def read_snapshot(node, prefix, network, n_values, timeout_s):
    """Header fields and the first `n_values` travel times of the current snapshot."""
    snapshots = (
        node.service_builder(service(prefix, network, "snapshot"))
        .publish_subscribe(iox2.Slice[ctypes.c_float])
        .user_header(SnapshotHeader)
        .open()
    )
    subscriber = snapshots.subscriber_builder().create()
    events = node.service_builder(service(prefix, network, "snapshot-event")).event().open_or_create()
    listener = events.listener_builder().create()
    # Ask the publisher to connect us now: it then delivers the latest snapshot (history 1).
    events.notifier_builder().create().notify_with_custom_event_id(
        iox2.EventId.new(SUBSCRIBER_CONNECTED))

    def newest():
        sample, s = None, subscriber.receive()
        while s is not None:  # keep only the newest pending sample
            sample, s = s, subscriber.receive()
        return sample

    sample = wait_for(listener, time.monotonic() + timeout_s, newest)
    if sample is None:
        return None
    h = sample.user_header().contents
    # iceoryx2 0.10's Python `Sample.payload()` builds the `Slice` with the payload size in
    # *bytes* as its length (266,880 for 66,720 floats), so indexing it could run past the end.
    # The sample header's `number_of_elements` is the true slice length: build the view from it.
    n = sample.header.number_of_elements
    payload = iox2.Slice(sample.payload_ptr, n, ctypes.c_float, owner=sample)
    values = [payload[i] for i in range(min(n_values, n))]
    # Layout version 2 (docs/WIRE.md, "Snapshot sample"): V values, then min[A] and last[A],
    # then one CRC-32 per block of 16,384 values; the header's checksum covers the last two.
    n_values_all = h.n_arcs * h.n_slots
    n_blocks = -(-n_values_all // BLOCK_VALUES)
    words = n_values_all + 2 * h.n_arcs + n_blocks
    summary_ok = None
    arc0_min = arc0_last = None
    if h.version == SNAPSHOT_VERSION and n == words and h.n_arcs > 0:
        summary = ctypes.string_at(int(sample.payload_ptr) + 4 * n_values_all, 4 * (n - n_values_all))
        summary_ok = zlib.crc32(summary) == h.checksum
        arc0_min, arc0_last = payload[n_values_all], payload[n_values_all + h.n_arcs]
    result = {
        "magic": bytes(h.magic).rstrip(b"\0").decode("ascii", "replace"),
        "version": h.version, "fingerprint": f"{h.fingerprint:016x}", "sequence": h.sequence,
        "t0_s": h.t0_s, "slot_s": h.slot_s, "n_slots": h.n_slots, "n_arcs": h.n_arcs,
        "payload_len": n,  # must equal V + 2*A + B (docs/WIRE.md, "Validation")
        "layout_words": words,
        "summary_checksum_ok": summary_ok,
        "age_ms": (now_ns() - h.producer_timestamp_ns) / 1e6,
        # tt[arc * n_slots + k]: the first values are arc 0's profile.
        "arc0_tt_s": values,
        # Arc 0's published minimum and last-slot value (the summaries after the values).
        "arc0_min_s": arc0_min, "arc0_last_s": arc0_last,
    }
    sample.delete()  # release the sample (the publisher's pool is small)
    subscriber.delete()
    return result


def ask_route(node, prefix, network, frm, to, timeout_s):
    """Sends one fifo route request departing now; returns the RouteResponse copy or None."""
    route = (
        node.service_builder(service(prefix, network, "route"))
        .request_response(RouteRequest, RouteResponse)
        .open()
    )
    client = route.client_builder().create()
    request_event = node.service_builder(service(prefix, network, "request-event")).event().open_or_create()
    answer_event = node.service_builder(service(prefix, network, "answer-event")).event().open_or_create()
    listener = answer_event.listener_builder().create()
    notifier = request_event.notifier_builder().create()
    req = RouteRequest(
        request_id=1, from_node=frm, to_node=to, departure_s=math.nan, mode=MODE_FIFO,
        flags=FLAG_DEPART_NOW, client_id=(os.getpid() << 32) | 0x7079, client_send_ns=now_ns())
    pending = client.send_copy(req)
    notifier.notify_with_custom_event_id(iox2.EventId.new(REQUEST))

    def answer():
        r = pending.receive()
        if r is None:
            return None
        copy = RouteResponse()
        ctypes.memmove(ctypes.byref(copy), r.payload_ptr, ctypes.sizeof(RouteResponse))
        r.delete()
        return copy

    resp = wait_for(listener, time.monotonic() + timeout_s, answer)
    received = now_ns()
    return resp, (received - req.client_send_ns)


def realtime_dict(rt):
    """The real-time part of a RouterStatus as plain values (docs/WIRE.md, RealtimeStatus)."""
    threads = [{
        "role": "event_loop" if t.role == 0 else "worker", "index": t.index,
        "policy": POLICY_NAMES.get(t.policy, str(t.policy)), "priority": t.priority,
        "cpus": [c for c in range(64) if t.cpu_mask >> c & 1],
    } for t in rt.threads[: min(rt.n_threads, MAX_STATUS_THREADS)]]
    unknown64, unknown32 = (1 << 64) - 1, (1 << 32) - 1
    return {
        "requested": bool(rt.flags & 1), "degraded": bool(rt.flags & 2),
        "memory_locked": bool(rt.flags & 8), "locked_bytes": rt.locked_bytes,
        "threads": threads, "steady": rt.steady_since_ns != 0,
        "steady_minor_faults": rt.steady_minor_faults,
        "steady_major_faults": rt.steady_major_faults,
        "steady_allocations": None if rt.steady_allocations == unknown64
        else rt.steady_allocations,
        "replan_us_per_route": rt.replan_ns_per_route / 1e3,
        "route_capacity": None if rt.route_capacity == unknown32 else rt.route_capacity,
        "capacity_refusals": rt.capacity_refusals, "late_passes": rt.late_passes,
        "routes_carried": rt.routes_carried,
    }


def ask_status(node, prefix, network, timeout_s):
    """The router's status (a RouterStatus copy) or None; same protocol as a route request."""
    svc = (
        node.service_builder(service(prefix, network, "status"))
        .request_response(StatusRequest, RouterStatus)
        .open()
    )
    client = svc.client_builder().create()
    request_event = node.service_builder(service(prefix, network, "request-event")).event().open_or_create()
    answer_event = node.service_builder(service(prefix, network, "answer-event")).event().open_or_create()
    listener = answer_event.listener_builder().create()
    notifier = request_event.notifier_builder().create()
    pending = client.send_copy(StatusRequest(request_id=2, client_send_ns=now_ns()))
    notifier.notify_with_custom_event_id(iox2.EventId.new(REQUEST))

    def answer():
        r = pending.receive()
        if r is None:
            return None
        copy = RouterStatus()
        ctypes.memmove(ctypes.byref(copy), r.payload_ptr, ctypes.sizeof(RouterStatus))
        r.delete()
        return copy

    return wait_for(listener, time.monotonic() + timeout_s, answer)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--network", required=True,
                    help="network name in the service names (builtin:city -> city, sstd:/x/cal -> cal)")
    ap.add_argument("--prefix", default=os.environ.get("TDROUTE_PREFIX") or "tdroute")
    ap.add_argument("--from", dest="frm", type=int, required=True)
    ap.add_argument("--to", type=int, required=True)
    ap.add_argument("--values", type=int, default=5, help="travel times to print")
    ap.add_argument("--timeout", type=float, default=5.0, help="seconds to wait for each answer")
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout")
    a = ap.parse_args()
    if a.frm < 0 or a.to < 0 or a.frm >= 2**32 or a.to >= 2**32:
        ap.error("--from/--to: expected node ids in 0..2^32")

    iox2.set_log_level_from_env_or(iox2.LogLevel.Warn)
    # iceoryx2's built-in defaults, as the Rust processes use (docs/WIRE.md "Node and config").
    node = iox2.NodeBuilder.new().config(iox2.config.default()).create(iox2.ServiceType.Ipc)
    try:
        snap = read_snapshot(node, a.prefix, a.network, a.values, a.timeout)
    except Exception as e:  # iceoryx2 raises e.g. PublishSubscribeOpenError.DoesNotExist
        print(f"error: cannot open the snapshot service of {a.prefix}/{a.network}: {e!r} "
              "(is tdroute-predictor run running with the same --prefix and network?)",
              file=sys.stderr)
        return 3
    if snap is None:
        print(f"error: no snapshot within {a.timeout} s", file=sys.stderr)
        return 3
    try:
        got = ask_route(node, a.prefix, a.network, a.frm, a.to, a.timeout)
    except Exception as e:
        print(f"error: cannot open the route service of {a.prefix}/{a.network}: {e!r} "
              "(is tdroute-router run running?)", file=sys.stderr)
        return 3
    resp, rtt_ns = got
    if resp is None:
        print(f"error: no answer from the router within {a.timeout} s", file=sys.stderr)
        return 3
    try:
        st = ask_status(node, a.prefix, a.network, a.timeout)
    except Exception as e:
        print(f"error: cannot open the status service of {a.prefix}/{a.network}: {e!r}",
              file=sys.stderr)
        return 3
    if st is None:
        print(f"error: no status from the router within {a.timeout} s", file=sys.stderr)
        return 3
    router = {k: getattr(st, k) for k in (
        "snapshot_sequence", "has_snapshot", "stale", "snapshots_accepted", "active_routes",
        "active_capacity", "requests_answered", "requests_failed", "updates_published",
        "stale_events", "publish_failures", "routes_cancelled", "routes_expired",
        "routes_finished", "max_clients", "connected_clients", "snapshots_superseded",
        "snapshots_withdrawn")}
    router["realtime"] = realtime_dict(st.realtime)
    status = STATUS_NAMES[resp.status] if resp.status < len(STATUS_NAMES) else str(resp.status)
    path = list(resp.path.nodes[: resp.path.len])
    route = {
        "status": status, "snapshot_sequence": resp.snapshot_sequence,
        "departure_s": resp.departure_s, "arrival_s": resp.arrival_s,
        "travel_time_s": resp.travel_time_s, "compute_us": resp.compute_ns / 1e3,
        "round_trip_us": rtt_ns / 1e3, "path_len": resp.path.total_len, "path": path,
    }
    if a.json:
        print(json.dumps({"snapshot": snap, "route": route, "router": router}))
    else:
        print(f"snapshot {snap['sequence']}: {snap['n_arcs']} arcs x {snap['n_slots']} slots of "
              f"{snap['slot_s']} s from t0 = {snap['t0_s']} s, age {snap['age_ms']:.1f} ms")
        print(f"  arc 0 travel times (s): {', '.join(f'{v:.2f}' for v in snap['arc0_tt_s'])}")
        print(f"route {a.frm} -> {a.to}: {status} on snapshot {resp.snapshot_sequence}")
        if status == "ok":
            print(f"  depart {resp.departure_s:.1f} s, arrive {resp.arrival_s:.1f} s "
                  f"({resp.travel_time_s:.1f} s), {resp.path.total_len} nodes: "
                  f"{' '.join(map(str, path[:12]))}{' ...' if len(path) > 12 else ''}")
        print(f"  compute {resp.compute_ns / 1e3:.1f} us, round trip {rtt_ns / 1e3:.1f} us")
        print(f"router: snapshot {st.snapshot_sequence}, {st.requests_answered} requests answered, "
              f"{st.active_routes}/{st.active_capacity} routes tracked, "
              f"clients {st.connected_clients}/{st.max_clients}")
        rt = router["realtime"]
        print(f"  real-time: {'degraded' if rt['degraded'] else 'on' if rt['requested'] else 'off'}"
              f", memory {'locked' if rt['memory_locked'] else 'not locked'}, capacity "
              f"{rt['route_capacity'] if rt['route_capacity'] is not None else 'not measured'} "
              f"tracked routes ({rt['capacity_refusals']} refused)")
    return 0 if status == "ok" else 1


if __name__ == "__main__":
    sys.exit(main())
