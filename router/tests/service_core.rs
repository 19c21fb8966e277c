//! The route service's core without transport: statuses, capacity, staleness, rejection by
//! reason, and replanning of tracked routes checked against fresh searches.

#[path = "common/fixtures.rs"]
mod fixtures;

use std::sync::Arc;
use std::time::Duration;

use fixtures::{city, snap};
use tdroute_common::snapshot::Reason;
use tdroute_common::wire::boxed_zeroed;
use tdroute_common::wire::request::flags as rflags;
use tdroute_common::wire::response::{flags, status};
use tdroute_common::wire::{ReplanUpdate, RouteRequest, RouteResponse, RouterStatus};
use tdroute_common::Snapshot;
use tdroute_engine::{Mode, PreparedSnapshot, Route, RoutingNetwork, Searcher, TdQuery};
use tdroute_router::service::{OwnedSnapshot, RouterCore, ServiceConfig, SnapshotOutcome};

fn owned(s: &Snapshot) -> OwnedSnapshot {
    OwnedSnapshot::new(s.clone(), tdroute_common::clock::now_ns())
}

fn cfg(capacity: usize) -> ServiceConfig {
    ServiceConfig {
        capacity,
        threads: 2,
        period: Duration::from_millis(100),
        ..ServiceConfig::default()
    }
}

#[test]
fn statuses_capacity_and_rejections() {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn.clone(), cfg(1));
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    let mut st = RouterStatus::default();
    let now = tdroute_common::clock::now_ns;

    core.handle_request(&RouteRequest::new(1, 9, 0, 5), now(), &mut resp);
    assert_eq!(resp.status, status::NO_SNAPSHOT);
    core.status(7, now(), &mut st);
    assert_eq!(
        (st.request_id, st.has_snapshot, st.snapshot_age_ns),
        (7, 0, u64::MAX)
    );

    let good = snap(&net, 1, 600.0);
    assert!(matches!(
        core.handle_snapshot(owned(&good), |_| true),
        SnapshotOutcome::Accepted { .. }
    ));
    let mut bad = snap(&net, 2, 660.0);
    bad.header.checksum ^= 1;
    assert_eq!(
        core.handle_snapshot(owned(&bad), |_| true),
        SnapshotOutcome::Rejected(Reason::Checksum)
    );
    let mut nan = snap(&net, 3, 660.0);
    nan.tt[17] = f32::NAN;
    nan.seal();
    // Its summaries check (the NaN is skipped by the minimum): used, then withdrawn by the
    // block check.
    assert_eq!(
        core.handle_snapshot(owned(&nan), |_| true),
        SnapshotOutcome::Withdrawn(Reason::Values)
    );
    assert_eq!(core.snapshot_sequence(), 1, "the good one stays");

    let mut req = RouteRequest::new(2, 9, 0, 288);
    core.handle_request(&req, now(), &mut resp);
    assert_eq!(
        (resp.status, resp.snapshot_sequence, resp.departure_s),
        (status::OK, 1, 600.0)
    );
    assert_eq!(resp.path.as_slice().first(), Some(&0));
    assert_eq!(resp.path.as_slice().last(), Some(&288));
    // Same answer as a search of our own on the same snapshot.
    let prep = PreparedSnapshot::new(&rn, good.view()).expect("valid snapshot");
    let mut route = Route::default();
    Searcher::new(&rn)
        .route(&prep, &TdQuery::new(0, 288, 600.0, Mode::Fifo), &mut route)
        .unwrap();
    assert_eq!(resp.arrival_s, route.arrival);
    assert_eq!(resp.path.as_slice(), &route.path[..]);

    req.flags |= rflags::KEEP_ACTIVE;
    core.handle_request(&req, now(), &mut resp);
    assert_eq!(resp.status, status::OK);
    assert_ne!(resp.flags & flags::TRACKED, 0);
    req.request_id = 3;
    core.handle_request(&req, now(), &mut resp);
    assert_eq!(resp.status, status::CAPACITY_FULL, "capacity 1");
    core.handle_request(&RouteRequest::new(4, 9, 0, 100_000), now(), &mut resp);
    assert_eq!(resp.status, status::UNKNOWN_NODE);
    let mut r = RouteRequest::new(5, 9, 0, 1);
    r.mode = 99;
    core.handle_request(&r, now(), &mut resp);
    assert_eq!(resp.status, status::BAD_REQUEST);

    // Stale after stale_after x period without a snapshot: still answers, flagged.
    assert!(!core.is_stale());
    assert!(core.tick(now() + Duration::from_millis(400).as_nanos() as u64));
    core.handle_request(&RouteRequest::new(6, 9, 0, 5), now(), &mut resp);
    assert_eq!(resp.status, status::OK);
    assert_ne!(resp.flags & flags::STALE, 0);

    core.status(8, now(), &mut st);
    assert_eq!(st.stale, 1);
    assert_eq!(st.snapshots_accepted, 1);
    assert_eq!(st.rejected(Reason::Checksum), 1);
    assert_eq!(st.rejected(Reason::Values), 1);
    assert_eq!((st.active_routes, st.active_capacity), (1, 1));
    assert_eq!(st.requests_answered, 7);
    assert_eq!(st.requests_failed, 4);
}

/// Tracked routes follow the documented vehicle model; each update equals a fresh search from
/// the node and time the model says.
#[test]
fn replanning_follows_the_vehicle_and_matches_fresh_searches() {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn.clone(), cfg(64));
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    let now = tdroute_common::clock::now_ns;
    let s1 = snap(&net, 1, 0.0);
    core.handle_snapshot(owned(&s1), |_| true);
    let n = net.n_nodes() as u32;
    // Per route: (node path, time at each node) as last sent.
    let mut plans = std::collections::HashMap::new();
    for i in 0..40u32 {
        let (from, to) = ((i * 37) % n, (i * 101 + 150) % n);
        if from == to {
            continue;
        }
        let mut req = RouteRequest::new(i as u64 + 1, 5, from, to);
        req.flags = rflags::KEEP_ACTIVE;
        req.departure_s = (i % 4) as f64 * 200.0; // some leave later than others
        core.handle_request(&req, now(), &mut resp);
        assert_eq!(resp.status, status::OK);
        // Recompute the entry times the router keeps, from a search of our own.
        let prep = PreparedSnapshot::new(&rn, s1.view()).expect("valid snapshot");
        let mut r = Route::default();
        Searcher::new(&rn)
            .route(
                &prep,
                &TdQuery::new(from, to, req.departure_s, Mode::Fifo),
                &mut r,
            )
            .unwrap();
        assert_eq!(resp.path.as_slice(), &r.path[..]);
        let mut times = r.entry_times.clone();
        times.push(r.arrival);
        plans.insert(req.request_id, (r.path.clone(), times, to));
    }
    let tracked = core.active_routes();
    let mut finished = 0;
    for seq in 2..12u64 {
        let t0 = (seq - 1) as f64 * 150.0;
        let s = snap(&net, seq, t0);
        let mut ups: Vec<ReplanUpdate> = Vec::new();
        let mut u: Box<ReplanUpdate> = boxed_zeroed();
        core.handle_snapshot(owned(&s), |src| {
            src.fill(&mut u);
            ups.push(*u);
            true
        });
        let prep = PreparedSnapshot::new(&rn, s.view()).expect("valid snapshot");
        let mut router = Searcher::new(&rn);
        for u in &ups {
            assert_eq!((u.client_id, u.snapshot_sequence), (5, seq));
            let (path, times, to) = plans.get(&u.route_id).cloned().expect("known route");
            assert_eq!(u.old_arrival_s, *times.last().unwrap());
            if u.flags & flags::FINISHED != 0 {
                assert!(*times.last().unwrap() <= t0, "finished only once arrived");
                plans.remove(&u.route_id);
                finished += 1;
                continue;
            }
            // Where the model puts the vehicle.
            let i = if times[0] >= t0 {
                0
            } else {
                times.partition_point(|&t| t < t0)
            };
            assert!(i + 1 < path.len());
            let mut r = Route::default();
            router
                .route(
                    &prep,
                    &TdQuery::new(path[i], to, times[i], Mode::Fifo),
                    &mut r,
                )
                .unwrap();
            assert_eq!(
                u.path.as_slice(),
                &r.path[..],
                "route {} at t0 {t0}",
                u.route_id
            );
            assert_eq!(u.new_arrival_s, r.arrival);
            assert_eq!(u.flags & flags::PATH_CHANGED != 0, r.path[..] != path[i..]);
            let mut t = r.entry_times.clone();
            t.push(r.arrival);
            plans.insert(u.route_id, (r.path.clone(), t, to));
        }
        // Routes without an update: unchanged (on their last arc, or the same plan again).
        let updated: std::collections::HashSet<u64> = ups.iter().map(|u| u.route_id).collect();
        for (id, (path, times, to)) in &plans {
            if updated.contains(id) {
                continue;
            }
            assert!(
                *times.last().unwrap() > t0,
                "route {id} arrived but got no FINISHED"
            );
            let i = if times[0] >= t0 {
                0
            } else {
                times.partition_point(|&t| t < t0)
            };
            if i + 1 >= path.len() {
                continue;
            }
            let mut r = Route::default();
            router
                .route(
                    &prep,
                    &TdQuery::new(path[i], *to, times[i], Mode::Fifo),
                    &mut r,
                )
                .unwrap();
            assert_eq!(&r.path[..], &path[i..], "route {id}: unchanged path");
            assert!(
                (r.arrival - times.last().unwrap()).abs() <= 1e-6,
                "route {id}"
            );
        }
        assert_eq!(core.active_routes(), plans.len());
    }
    assert!(finished > 0, "some routes finished and freed their slots");
    assert!(core.active_routes() < tracked);
}

/// Cancel: only the owner, unknown ids and finished routes are `not_found`, the slot is free
/// again, the counters say so, and a cancelled route gets no more updates.
#[test]
fn cancel_frees_the_slot_for_the_owner_only() {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn.clone(), cfg(2));
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    let mut st = RouterStatus::default();
    let now = tdroute_common::clock::now_ns;
    let cancel = |core: &mut RouterCore<OwnedSnapshot>, resp: &mut RouteResponse, id, cid| {
        core.handle_request(&RouteRequest::cancel(id, cid), now(), resp);
        assert_eq!((resp.request_id, resp.client_id), (id, cid), "echoed");
        resp.status
    };
    // No snapshot yet: nothing is tracked, a cancel still gets its own answer.
    assert_eq!(cancel(&mut core, &mut resp, 1, 5), status::NOT_FOUND);
    core.handle_snapshot(owned(&snap(&net, 1, 0.0)), |_| true);
    let track =
        |core: &mut RouterCore<OwnedSnapshot>, resp: &mut RouteResponse, id, cid, depart| {
            let mut req = RouteRequest::new(id, cid, 0, 288);
            req.flags = rflags::KEEP_ACTIVE;
            req.departure_s = depart;
            core.handle_request(&req, now(), resp);
            resp.status
        };
    // Route 1 departs far ahead (replanned every snapshot); route 2 arrives before t0 = 1e5.
    assert_eq!(track(&mut core, &mut resp, 1, 5, 1e6), status::OK);
    assert_eq!(track(&mut core, &mut resp, 2, 5, 0.0), status::OK);
    assert_eq!(
        track(&mut core, &mut resp, 3, 6, 1e6),
        status::CAPACITY_FULL
    );

    assert_eq!(cancel(&mut core, &mut resp, 1, 6), status::NOT_OWNER);
    assert_eq!(cancel(&mut core, &mut resp, 77, 5), status::NOT_FOUND);
    assert_eq!(core.active_routes(), 2, "refused cancels change nothing");

    // Route 2 finishes with this snapshot; route 1 gets an update.
    let mut ups = Vec::new();
    core.handle_snapshot(owned(&snap(&net, 2, 1e5)), |src| {
        ups.push(src.route_id());
        true
    });
    ups.sort();
    assert_eq!(ups, vec![1, 2]);
    assert_eq!(core.active_routes(), 1);
    assert_eq!(
        cancel(&mut core, &mut resp, 2, 5),
        status::NOT_FOUND,
        "after it finished"
    );

    assert_eq!(cancel(&mut core, &mut resp, 1, 5), status::OK);
    assert_eq!(core.active_routes(), 0);
    assert_eq!(
        cancel(&mut core, &mut resp, 1, 5),
        status::NOT_FOUND,
        "twice"
    );
    let mut after = 0;
    core.handle_snapshot(owned(&snap(&net, 3, 2e5)), |_| {
        after += 1;
        true
    });
    assert_eq!(after, 0, "a cancelled route gets no more updates");

    // Both slots are free again.
    assert_eq!(track(&mut core, &mut resp, 3, 6, 1e6), status::OK);
    assert_eq!(track(&mut core, &mut resp, 4, 6, 1e6), status::OK);
    // Cancel with KEEP_ACTIVE is malformed.
    let mut bad = RouteRequest::cancel(3, 6);
    bad.flags |= rflags::KEEP_ACTIVE;
    core.handle_request(&bad, now(), &mut resp);
    assert_eq!(resp.status, status::BAD_REQUEST);
    assert_eq!(core.active_routes(), 2);

    core.status(9, now(), &mut st);
    assert_eq!(st.routes_cancelled, 1);
    assert_eq!(st.routes_finished, 1);
    assert_eq!(st.routes_expired, 0);
    assert_eq!(
        st.max_clients as usize,
        ServiceConfig::default().max_clients
    );
}

/// Routes expire when the transport port that asked for them is gone; others stay.
#[test]
fn routes_of_disconnected_clients_expire() {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn.clone(), cfg(4));
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    let now = tdroute_common::clock::now_ns;
    core.handle_snapshot(owned(&snap(&net, 1, 0.0)), |_| true);
    for (id, origin) in [(1u64, 11u128), (2, 22), (3, 22)] {
        let mut req = RouteRequest::new(id, 5, 0, 288);
        req.flags = rflags::KEEP_ACTIVE;
        core.handle_request_from(&req, origin, now(), &mut resp);
        assert_eq!(resp.status, status::OK);
    }
    assert_eq!(core.expire_routes(|o| o == 11 || o == 22), 0);
    assert_eq!(core.expire_routes(|o| o == 11), 2);
    assert_eq!(core.active_routes(), 1);
    core.handle_request(&RouteRequest::cancel(2, 5), now(), &mut resp);
    assert_eq!(resp.status, status::NOT_FOUND, "expired routes are gone");
    let mut st = RouterStatus::default();
    core.status(1, now(), &mut st);
    assert_eq!((st.routes_expired, st.active_routes), (2, 1));
}

/// A request's departure must lie within `MAX_DEPARTURE_OFFSET_S` of the snapshot's start:
/// at the limits it is answered like our own search, outside them (and for infinities) the
/// answer is `bad_request`, as for any malformed request, and counted as failed.
#[test]
fn departures_outside_the_range_are_bad_requests() {
    use tdroute_engine::MAX_DEPARTURE_OFFSET_S as MAX;
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn.clone(), cfg(4));
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    let now = tdroute_common::clock::now_ns;
    let t0 = 3600.0;
    let s = snap(&net, 1, t0);
    core.handle_snapshot(owned(&s), |_| true);
    let prep = PreparedSnapshot::new(&rn, s.view()).expect("valid snapshot");
    let mut own = Route::default();
    let request = |id: u64, departure_s: f64, keep: bool| {
        let mut r = RouteRequest::new(id, 9, 3, 250);
        r.flags = if keep { rflags::KEEP_ACTIVE } else { 0 };
        r.departure_s = departure_s;
        r
    };
    for (id, depart) in [(1, t0 + MAX), (2, t0 - MAX)] {
        core.handle_request(&request(id, depart, false), now(), &mut resp);
        assert_eq!(resp.status, status::OK, "{depart}");
        let q = TdQuery::new(3, 250, depart, Mode::Fifo);
        Searcher::new(&rn).route(&prep, &q, &mut own).unwrap();
        assert_eq!(resp.arrival_s, own.arrival, "{depart}");
        assert_eq!(resp.travel_time_s, own.travel_time, "{depart}");
        assert_eq!(resp.path.as_slice(), &own.path[..], "{depart}");
    }
    let bad = [
        t0 + MAX * (1.0 + 1e-15),
        t0 - MAX * (1.0 + 1e-15),
        1e16,
        -1e16,
        1e300,
        -1e300,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for (i, &depart) in bad.iter().enumerate() {
        for keep in [false, true] {
            core.handle_request(&request(10 + i as u64, depart, keep), now(), &mut resp);
            assert_eq!(resp.status, status::BAD_REQUEST, "{depart}, keep {keep}");
            assert_eq!(resp.flags & flags::TRACKED, 0, "{depart}: not tracked");
        }
    }
    let mut st = RouterStatus::default();
    core.status(99, now(), &mut st);
    assert_eq!(st.active_routes, 0, "no refused route is tracked");
    assert_eq!(st.requests_failed, 2 * bad.len() as u64);
}
