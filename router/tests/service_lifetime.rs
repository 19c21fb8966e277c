//! What a replanning pass reads lives as long as the pass, by construction: the workers hold
//! `Arc`s of the network, the snapshot with its preparation and the pass state. A pass stalled
//! (one slot's lock held) while the core is dropped or forgotten, and the caller's own handles
//! of the network and the snapshots dropped too, still finishes and computes from valid data:
//! each replanned route equals a fresh search on the same snapshot. Also: every malformed
//! snapshot is refused with its reason and the current one stays.

#[path = "common/fixtures.rs"]
mod fixtures;

use std::sync::{Arc, Mutex, Weak};
use std::time::{Duration, Instant};

use fixtures::{city, snap};
use tdroute_common::snapshot::Reason;
use tdroute_common::wire::boxed_zeroed;
use tdroute_common::wire::request::flags as rflags;
use tdroute_common::wire::response::status;
use tdroute_common::wire::{RouteRequest, RouteResponse};
use tdroute_common::{RoadNetwork, Snapshot};
use tdroute_engine::{Mode, PreparedSnapshot, Route, RoutingNetwork, Searcher, TdQuery};
use tdroute_router::service::{
    OwnedSnapshot, RouterCore, ServiceConfig, Slot, SnapshotOffer, SnapshotOutcome,
};

const ROUTES: u64 = 12;

fn owned(s: &Snapshot) -> OwnedSnapshot {
    OwnedSnapshot::new(s.clone(), tdroute_common::clock::now_ns())
}

fn cfg() -> ServiceConfig {
    ServiceConfig {
        capacity: 16,
        threads: 1,
        ..ServiceConfig::default()
    }
}

/// The (from, to, departure) of tracked route `i`.
fn trip(net: &RoadNetwork, i: u64) -> (u32, u32, f64) {
    let n = net.n_nodes() as u64;
    let (from, to) = (((i * 37) % n) as u32, ((i * 101 + 5) % n) as u32);
    assert_ne!(from, to, "a route that goes somewhere");
    (from, to, 900.0 + i as f64)
}

/// A core with `ROUTES` routes tracked on snapshot 1 (all departing after every snapshot's
/// t0), its slots (lock slot 0 to stall a pass there), and snapshot 2 to replan them on.
fn tracked(
    net: &RoadNetwork,
    rn: Arc<RoutingNetwork>,
) -> (RouterCore<OwnedSnapshot>, Arc<[Mutex<Slot>]>, Snapshot) {
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn, cfg());
    let s1 = snap(net, 1, 600.0);
    assert!(matches!(
        core.handle_snapshot(owned(&s1), |_| true),
        SnapshotOutcome::Accepted { .. }
    ));
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    for i in 0..ROUTES {
        let (from, to, depart) = trip(net, i);
        let mut req = RouteRequest::new(i + 1, 3, from, to);
        req.flags = rflags::KEEP_ACTIVE;
        req.departure_s = depart;
        core.handle_request(&req, tdroute_common::clock::now_ns(), &mut resp);
        assert_eq!(resp.status, status::OK, "track {i}");
    }
    let slots = core.slot_locks();
    (core, slots, snap(net, 2, 600.0))
}

/// Waits until every tracked slot (`before`: slot index and arrival before) has a new plan
/// (its arrival changed), then checks each against a fresh search on `s2` with a network of
/// our own.
fn expect_replanned(
    slots: &[Mutex<Slot>],
    before: &[(usize, f64)],
    net: &RoadNetwork,
    s2: &Snapshot,
) {
    let t = Instant::now();
    while !before.iter().all(|&(i, b)| {
        let s = slots[i].lock().unwrap();
        s.used && s.arrival() != b
    }) {
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "the pass never finished"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    let rn = RoutingNetwork::new(Arc::new(net.clone()));
    let prep = PreparedSnapshot::new(&rn, s2.view()).expect("valid snapshot");
    let mut router = Searcher::new(&rn);
    for &(i, _) in before {
        let s = slots[i].lock().unwrap();
        let (from, to, depart) = trip(net, s.route_id - 1);
        let mut fresh = Route::default();
        let q = TdQuery::new(from, to, depart, Mode::Fifo);
        router.route(&prep, &q, &mut fresh).unwrap();
        assert_eq!(s.arrival(), fresh.arrival, "route {}", s.route_id);
        assert_eq!(&s.path[..], &fresh.path[..], "route {}", s.route_id);
    }
}

/// The used slots and their arrivals.
fn arrivals(slots: &[Mutex<Slot>]) -> Vec<(usize, f64)> {
    let used = slots.iter().map(|s| s.lock().unwrap()).enumerate();
    used.filter(|(_, s)| s.used)
        .map(|(i, s)| (i, s.arrival()))
        .collect()
}

/// Until `weak`'s value is freed (the last worker thread let go of it).
fn expect_freed<T>(weak: &Weak<T>) {
    let t = Instant::now();
    while weak.upgrade().is_some() {
        assert!(t.elapsed() < Duration::from_secs(60), "never freed");
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn a_pass_outlives_a_dropped_core_and_reads_valid_data() {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let weak_rn = Arc::downgrade(&rn);
    let (mut core, slots, s2) = tracked(&net, rn);
    let before = arrivals(&slots);
    assert_eq!(before.len(), ROUTES as usize);
    let gate = slots[0].lock().unwrap();
    assert_eq!(core.offer_snapshot(owned(&s2)), SnapshotOffer::Preparing);
    core.wait_prepared();
    assert!(core.replanning());
    // The core goes, and so does the only handle of the network outside it: a dropped core
    // does not wait for the pass (it cannot finish while we hold the gate).
    let t = Instant::now();
    drop(core);
    assert!(t.elapsed() < Duration::from_secs(5), "the drop waited");
    let alive = weak_rn.upgrade();
    assert!(
        alive.is_some(),
        "the stalled worker still holds the network"
    );
    drop(alive);
    drop(gate);
    expect_replanned(&slots, &before, &net, &s2);
    // Once the worker is done and gone, nothing is left holding the network: no leak.
    expect_freed(&weak_rn);
}

#[test]
fn a_pass_outlives_a_forgotten_core_and_reads_valid_data() {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let weak_rn = Arc::downgrade(&rn);
    let (mut core, slots, s2) = tracked(&net, rn);
    let before = arrivals(&slots);
    let gate = slots[0].lock().unwrap();
    assert_eq!(core.offer_snapshot(owned(&s2)), SnapshotOffer::Preparing);
    core.wait_prepared();
    // Forgotten: no destructor runs, the core's own handles leak (so the network stays),
    // and the pass still finishes on valid data.
    std::mem::forget(core);
    drop(gate);
    expect_replanned(&slots, &before, &net, &s2);
    assert!(
        weak_rn.upgrade().is_some(),
        "leaked with the forgotten core"
    );
}

/// A preparation held across installs keeps its snapshot, unchanged, after the core is gone.
#[test]
fn a_held_preparation_keeps_its_snapshot_past_installs_and_the_core() {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn, cfg());
    let s1 = snap(&net, 1, 600.0);
    core.handle_snapshot(owned(&s1), |_| true);
    let kept = core.prepared().expect("installed");
    for seq in 2..5 {
        core.handle_snapshot(owned(&snap(&net, seq, 600.0)), |_| true);
    }
    assert_eq!(core.snapshot_sequence(), 4);
    drop(core);
    let p = kept.get();
    assert_eq!(p.view().header.sequence, 1);
    assert_eq!(p.view().tt, &s1.tt[..]);
    // And it still routes: the same as a fresh preparation of snapshot 1.
    let rn = kept.routing_network();
    let fresh = PreparedSnapshot::new(rn, s1.view()).expect("valid snapshot");
    let (mut a, mut b) = (Route::default(), Route::default());
    let mut router = Searcher::new(rn);
    let q = TdQuery::new(0, 288, 700.0, Mode::Fifo);
    router.route(&p, &q, &mut a).unwrap();
    router.route(&fresh, &q, &mut b).unwrap();
    assert_eq!((a.arrival, &a.path), (b.arrival, &b.path));
}

/// Each malformed snapshot is refused with its reason, counted, and the good one stays.
#[test]
fn malformed_snapshots_are_refused_with_their_reason() {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn, cfg());
    let good = snap(&net, 1, 600.0);
    assert!(matches!(
        core.handle_snapshot(owned(&good), |_| true),
        SnapshotOutcome::Accepted { .. }
    ));
    // Changed after sealing: each change breaks a check that comes before the summaries'
    // checksum, so only the intended check fails.
    let broken = |f: &dyn Fn(&mut Snapshot)| {
        let mut s = snap(&net, 2, 660.0);
        f(&mut s);
        s
    };
    let n_slots = good.header.n_slots as usize;
    let cases: Vec<(&str, Snapshot, Reason)> = vec![
        (
            "no slots",
            broken(&|s| {
                s.header.n_slots = 0;
                s.tt.clear();
            }),
            Reason::Size,
        ),
        (
            "reserved flags",
            broken(&|s| s.header.flags = 4),
            Reason::Format,
        ),
        (
            "payload too long",
            broken(&|s| s.tt.extend(vec![1.0; n_slots])),
            Reason::Size,
        ),
        (
            "payload too short",
            broken(&|s| s.tt.truncate(s.tt.len() - 1)),
            Reason::Size,
        ),
        (
            "wrong arc count",
            broken(&|s| {
                s.header.n_arcs += 1;
                s.tt.extend(vec![1.0; n_slots]);
            }),
            Reason::Size,
        ),
    ];
    for (what, s, reason) in &cases {
        assert_eq!(
            core.handle_snapshot(owned(s), |_| true),
            SnapshotOutcome::Rejected(*reason),
            "{what}"
        );
        assert_eq!(core.snapshot_sequence(), 1, "{what}: the good one stays");
    }
    let mut st = tdroute_common::wire::RouterStatus::default();
    core.status(1, tdroute_common::clock::now_ns(), &mut st);
    assert_eq!(st.rejected(Reason::Size), 4);
    assert_eq!(st.rejected(Reason::Format), 1);
    assert_eq!(st.snapshots_accepted, 1);
    // Still answering on the good one.
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    core.handle_request(
        &RouteRequest::new(9, 1, 0, 288),
        tdroute_common::clock::now_ns(),
        &mut resp,
    );
    assert_eq!((resp.status, resp.snapshot_sequence), (status::OK, 1));
}
