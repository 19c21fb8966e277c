//! The statements of docs/WIRE.md about what the router writes into a `RouteResponse` and a
//! `RouterStatus` that a client in another language relies on: in `static` mode `arrival_s` is
//! the realized arrival and `travel_time_s` the planned time; `DEPART_NOW` wins over
//! `departure_s`; what `requests_answered` and `requests_failed` count. Checked on the service
//! core without transport, against values computed here from the snapshot alone.

#[path = "common/fixtures.rs"]
mod fixtures;

use std::sync::Arc;
use std::time::Duration;

use fixtures::{city, snap};
use tdroute_common::clock::now_ns;
use tdroute_common::traverse::traverse_fifo as drive_path;
use tdroute_common::wire::boxed_zeroed;
use tdroute_common::wire::request::{flags as rflags, mode};
use tdroute_common::wire::response::status;
use tdroute_common::wire::{RouteRequest, RouteResponse, RouterStatus};
use tdroute_common::{ArcId, RoadNetwork, Snapshot};
use tdroute_engine::RoutingNetwork;
use tdroute_router::service::{OwnedSnapshot, RouterCore, ServiceConfig, SnapshotOutcome};

const T0: f64 = 600.0;

fn cfg() -> ServiceConfig {
    ServiceConfig {
        capacity: 4,
        threads: 1,
        period: Duration::from_millis(100),
        ..ServiceConfig::default()
    }
}

fn accept(core: &mut RouterCore<'_, OwnedSnapshot>, s: &Snapshot) {
    let held = OwnedSnapshot::new(s.clone(), now_ns());
    assert!(matches!(
        core.handle_snapshot(held, |_| true),
        SnapshotOutcome::Accepted { .. }
    ));
}

/// The arcs along `path` (the built-in city has no parallel arcs, so each is unique).
fn arcs_of(net: &RoadNetwork, path: &[u32]) -> Vec<ArcId> {
    path.windows(2)
        .map(|w| {
            let a = net
                .out_arcs(w[0])
                .find(|&a| net.head(a) == w[1])
                .expect("consecutive path nodes are joined by an arc");
            a as ArcId
        })
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn static_mode_reports_the_realized_arrival_and_the_planned_travel_time() {
    let net = city();
    let rn = RoutingNetwork::new(Arc::new(net.clone()));
    let mut core: RouterCore<'_, OwnedSnapshot> = RouterCore::new(&rn, cfg());
    let s = snap(&net, 1, T0);
    accept(&mut core, &s);
    let view = s.view();
    let mut resp: Box<RouteResponse> = boxed_zeroed();

    let mut req = RouteRequest::new(1, 7, 0, 288);
    req.mode = mode::STATIC;
    core.handle_request(&req, now_ns(), &mut resp);
    assert_eq!(resp.status, status::OK);
    assert_eq!(resp.departure_s, T0, "DEPART_NOW: the snapshot's t0");
    let arcs = arcs_of(&net, resp.path.as_slice());
    // Planned: the sum of the departure slot's weights along the path.
    let k = view.slot_of(T0);
    let planned: f64 = arcs
        .iter()
        .map(|&a| f64::from(view.profile(a as usize)[k]))
        .sum();
    // Realized: the same path driven under fifo evaluation from the departure.
    let realized = drive_path(&view, &arcs, T0);
    assert!(
        close(resp.travel_time_s, planned),
        "travel_time_s {} is the planned time {planned}",
        resp.travel_time_s
    );
    assert!(
        close(resp.arrival_s, realized),
        "arrival_s {} is the realized arrival {realized}",
        resp.arrival_s
    );
    // The route crosses slot boundaries whose values differ, so the two really differ here:
    // a client must not compute one from the other.
    assert!(
        (resp.arrival_s - resp.departure_s - resp.travel_time_s).abs() > 1e-3,
        "arrival - departure {} vs planned {}",
        resp.arrival_s - resp.departure_s,
        resp.travel_time_s
    );

    // In fifo (and paper) mode travel_time_s is arrival_s - departure_s.
    req.mode = mode::FIFO;
    core.handle_request(&req, now_ns(), &mut resp);
    assert_eq!(resp.status, status::OK);
    assert_eq!(resp.travel_time_s, resp.arrival_s - resp.departure_s);
}

#[test]
fn depart_now_wins_over_departure_s() {
    let net = city();
    let rn = RoutingNetwork::new(Arc::new(net.clone()));
    let mut core: RouterCore<'_, OwnedSnapshot> = RouterCore::new(&rn, cfg());
    accept(&mut core, &snap(&net, 1, T0));
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    let later = T0 + 1500.0;

    // Explicit departure at t0: the reference.
    let mut at_t0 = RouteRequest::new(1, 7, 0, 288);
    at_t0.flags = 0;
    at_t0.departure_s = T0;
    core.handle_request(&at_t0, now_ns(), &mut resp);
    assert_eq!((resp.status, resp.departure_s), (status::OK, T0));
    let arrival_t0 = resp.arrival_s;

    // Explicit departure later, no flag: used as given, and it arrives elsewhen.
    let mut explicit = at_t0;
    explicit.departure_s = later;
    core.handle_request(&explicit, now_ns(), &mut resp);
    assert_eq!((resp.status, resp.departure_s), (status::OK, later));
    assert_ne!(resp.arrival_s, arrival_t0);

    // DEPART_NOW together with a departure: the flag wins, departure_s is ignored.
    let mut both = explicit;
    both.flags = rflags::DEPART_NOW;
    core.handle_request(&both, now_ns(), &mut resp);
    assert_eq!(
        (resp.status, resp.departure_s, resp.arrival_s),
        (status::OK, T0, arrival_t0)
    );
    // ... even when departure_s is not a number at all.
    both.departure_s = f64::INFINITY;
    core.handle_request(&both, now_ns(), &mut resp);
    assert_eq!((resp.status, resp.departure_s), (status::OK, T0));

    // No flag and a NaN departure also mean now; no flag and infinity is a bad request.
    let mut nan = at_t0;
    nan.departure_s = f64::NAN;
    core.handle_request(&nan, now_ns(), &mut resp);
    assert_eq!((resp.status, resp.departure_s), (status::OK, T0));
    nan.departure_s = f64::INFINITY;
    core.handle_request(&nan, now_ns(), &mut resp);
    assert_eq!(resp.status, status::BAD_REQUEST);
}

#[test]
fn requests_answered_counts_every_route_request_and_no_status_request() {
    let net = city();
    let rn = RoutingNetwork::new(Arc::new(net.clone()));
    let mut core: RouterCore<'_, OwnedSnapshot> = RouterCore::new(&rn, cfg());
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    let mut st = RouterStatus::default();
    let mut counts = |core: &RouterCore<'_, OwnedSnapshot>| {
        core.status(0, now_ns(), &mut st);
        (st.requests_answered, st.requests_failed)
    };
    let mut ask = |core: &mut RouterCore<'_, OwnedSnapshot>, req: RouteRequest| {
        core.handle_request(&req, now_ns(), &mut resp);
        resp.status
    };

    // Before any snapshot: answered no_snapshot, a failure.
    assert_eq!(
        ask(&mut core, RouteRequest::new(1, 7, 0, 5)),
        status::NO_SNAPSHOT
    );
    assert_eq!(counts(&core), (1, 1));
    // Status requests are not route requests: asking for the status many times counts nothing.
    for _ in 0..5 {
        assert_eq!(counts(&core), (1, 1));
    }
    accept(&mut core, &snap(&net, 1, T0));
    assert_eq!(ask(&mut core, RouteRequest::new(2, 7, 0, 5)), status::OK);
    let mut bad = RouteRequest::new(3, 7, 0, 5);
    bad.flags |= 1 << 9;
    assert_eq!(ask(&mut core, bad), status::BAD_REQUEST);
    assert_eq!(
        ask(&mut core, RouteRequest::new(4, 7, 0, 1_000_000)),
        status::UNKNOWN_NODE
    );
    let mut track = RouteRequest::new(5, 7, 0, 288);
    track.flags |= rflags::KEEP_ACTIVE;
    assert_eq!(ask(&mut core, track), status::OK);
    // Cancels are route requests too: ok counts as answered, not_found also as failed.
    assert_eq!(ask(&mut core, RouteRequest::cancel(5, 7)), status::OK);
    assert_eq!(
        ask(&mut core, RouteRequest::cancel(5, 7)),
        status::NOT_FOUND
    );
    assert_eq!(counts(&core), (7, 4));
}
