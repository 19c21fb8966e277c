//! Admission control and late passes (docs/CLI.md, "Admission control"), on the route
//! service's core without transport: a tracked route the deadline cannot hold is refused with
//! `capacity`, a pass past its deadline replans the most urgent routes first and carries the
//! rest, and the status reports both.

#[path = "common/fixtures.rs"]
mod fixtures;

use std::sync::Arc;
use std::time::Duration;

use fixtures::{city, snap};
use tdroute_common::snapshot::Snapshot;
use tdroute_common::wire::boxed_zeroed;
use tdroute_common::wire::request::flags as rflags;
use tdroute_common::wire::response::status;
use tdroute_common::wire::status_rt::capacity_basis;
use tdroute_common::wire::{ReplanUpdate, RouteRequest, RouteResponse, RouterStatus};
use tdroute_engine::RoutingNetwork;
use tdroute_router::service::{OwnedSnapshot, RouterCore, ServiceConfig};

fn owned(s: &Snapshot) -> OwnedSnapshot {
    OwnedSnapshot::new(s.clone(), tdroute_common::clock::now_ns())
}

fn core(deadline: Duration, admission: bool, cut: bool) -> (RouterCore<OwnedSnapshot>, Snapshot) {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let cfg = ServiceConfig {
        capacity: 64,
        threads: 2,
        deadline,
        admission,
        cut_late_passes: cut,
        ..ServiceConfig::default()
    };
    let mut core = RouterCore::new(rn, cfg);
    let first = snap(&net, 1, 600.0);
    core.handle_snapshot(owned(&first), |_| true);
    (core, snap(&net, 2, 660.0))
}

fn track(core: &mut RouterCore<OwnedSnapshot>, id: u64, from: u32, depart: f64) -> u32 {
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    let mut req = RouteRequest::new(id, 9, from, 288);
    req.departure_s = depart;
    req.flags = rflags::KEEP_ACTIVE; // not DEPART_NOW: at `depart`
    core.handle_request(&req, tdroute_common::clock::now_ns(), &mut resp);
    resp.status
}

fn status_of(core: &RouterCore<OwnedSnapshot>) -> RouterStatus {
    let mut st = RouterStatus::default();
    core.status(1, tdroute_common::clock::now_ns(), &mut st);
    st
}

#[test]
fn a_route_the_deadline_cannot_hold_is_refused_with_capacity() {
    // 1 us: no pass can hold even one more route once anything is measured.
    let (mut c, _) = core(Duration::from_micros(1), true, true);
    let st = status_of(&c);
    assert_eq!(st.realtime.capacity_basis, capacity_basis::NONE);
    assert_eq!(st.realtime.route_capacity, u32::MAX, "nothing measured yet");
    // Nothing measured: admitted; its search is the first measurement.
    assert_eq!(track(&mut c, 1, 0, 700.0), status::OK);
    assert_eq!(track(&mut c, 2, 1, 700.0), status::CAPACITY);
    assert_eq!(track(&mut c, 3, 2, 700.0), status::CAPACITY);
    // An untracked ask is answered as before.
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    c.handle_request(
        &RouteRequest::new(4, 9, 3, 288),
        tdroute_common::clock::now_ns(),
        &mut resp,
    );
    assert_eq!(resp.status, status::OK);
    let st = status_of(&c);
    assert_eq!(st.active_routes, 1, "refused routes are not tracked");
    assert_eq!(st.realtime.capacity_refusals, 2);
    assert_eq!(st.realtime.capacity_basis, capacity_basis::TRACKING);
    assert_eq!(st.realtime.route_capacity, 0);
    assert!(st.realtime.replan_ns_per_route > 0);
    assert_eq!(
        tdroute_common::wire::response::status::name(status::CAPACITY),
        "capacity"
    );
}

#[test]
fn without_admission_the_same_routes_are_tracked() {
    let (mut c, _) = core(Duration::from_micros(1), false, false);
    for i in 0..5 {
        assert_eq!(
            track(&mut c, i + 1, i as u32, 700.0),
            status::OK,
            "route {i}"
        );
    }
    assert_eq!(status_of(&c).realtime.capacity_refusals, 0);
}

#[test]
fn a_generous_deadline_admits_and_the_passes_measure_the_capacity() {
    let (mut c, next) = core(Duration::from_secs(60), true, true);
    for i in 0..20u64 {
        assert_eq!(
            track(&mut c, i + 1, i as u32, 700.0),
            status::OK,
            "route {i}"
        );
    }
    c.handle_snapshot(owned(&next), |_| true);
    let st = status_of(&c);
    assert_eq!(st.realtime.capacity_basis, capacity_basis::PASSES);
    assert!(
        st.realtime.route_capacity > 20 && st.realtime.route_capacity != u32::MAX,
        "{:?}",
        st.realtime
    );
    assert_eq!(
        (st.realtime.late_passes, st.realtime.routes_carried),
        (0, 0)
    );
    assert!(
        st.realtime.steady_since_ns > 0,
        "the first pass began the steady state"
    );
}

#[test]
fn a_late_pass_replans_the_most_urgent_routes_first_and_carries_the_rest() {
    // A deadline already over when the pass starts: only the first chunk (8 routes) is done.
    let (mut c, next) = core(Duration::from_micros(1), false, true);
    let n = 40u64;
    // Departures shuffled against the slot order (route i gets slot i).
    let depart = |i: u64| 700.0 + 100.0 * ((i * 17) % n) as f64;
    for i in 0..n {
        assert_eq!(track(&mut c, i + 1, i as u32, depart(i)), status::OK);
    }
    let mut updated = Vec::new();
    c.handle_snapshot(owned(&next), |u| {
        let mut m: Box<ReplanUpdate> = boxed_zeroed();
        u.fill(&mut m);
        updated.push(m.route_id);
        true
    });
    updated.sort_unstable();
    let mut urgent: Vec<u64> = (0..n).collect();
    urgent.sort_by(|&a, &b| depart(a).total_cmp(&depart(b)));
    let mut want: Vec<u64> = urgent[..8].iter().map(|i| i + 1).collect();
    want.sort_unstable();
    assert_eq!(
        updated, want,
        "the 8 earliest departures, not the first 8 slots"
    );
    let st = status_of(&c);
    assert_eq!(st.realtime.late_passes, 1);
    assert_eq!(st.realtime.routes_carried, n - 8);
    assert_eq!(st.active_routes as u64, n, "carried routes stay tracked");
}

#[test]
fn without_cutting_a_late_pass_replans_every_route() {
    let (mut c, next) = core(Duration::from_micros(1), false, false);
    for i in 0..40u64 {
        assert_eq!(track(&mut c, i + 1, i as u32, 700.0 + i as f64), status::OK);
    }
    let mut updates = 0;
    c.handle_snapshot(owned(&next), |_| {
        updates += 1;
        true
    });
    assert_eq!(updates, 40);
    let st = status_of(&c);
    assert_eq!(
        (st.realtime.late_passes, st.realtime.routes_carried),
        (0, 0)
    );
}
