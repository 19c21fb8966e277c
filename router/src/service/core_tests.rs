//! Replanning beside requests (`core.rs` module doc): a pass is stalled deterministically by
//! holding one slot's lock (the single worker waits there), and meanwhile requests are answered
//! on the new snapshot, routes are tracked, slots are freed and reused, newer snapshots queue.

#[path = "../../tests/common/fixtures.rs"]
mod fixtures;

use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use fixtures::{city, snap};
use tdroute_common::wire::boxed_zeroed;
use tdroute_common::wire::request::flags as rflags;
use tdroute_common::wire::response::{flags, status};
use tdroute_common::wire::{ReplanUpdate, RouteRequest, RouteResponse, RouterStatus};
use tdroute_common::Snapshot;

use super::*;
use crate::service::OwnedSnapshot;
use tdroute_engine::{CorePotential, PreparedSnapshot, Route, Searcher};

fn owned(s: &Snapshot) -> OwnedSnapshot {
    OwnedSnapshot::new(s.clone(), tdroute_common::clock::now_ns())
}

fn one_worker(capacity: usize) -> ServiceConfig {
    ServiceConfig {
        capacity,
        threads: 1,
        ..ServiceConfig::default()
    }
}

/// Updates seen, by (snapshot sequence, route id) -> how many and the last one.
#[derive(Default)]
struct Seen {
    n: HashMap<(u64, u64), usize>,
    last: HashMap<(u64, u64), ReplanUpdate>,
}

impl Seen {
    fn add(&mut self, src: &UpdateSource) -> bool {
        let mut u: Box<ReplanUpdate> = boxed_zeroed();
        src.fill(&mut u);
        let k = (u.snapshot_sequence, u.route_id);
        *self.n.entry(k).or_default() += 1;
        self.last.insert(k, *u);
        true
    }
    fn ids(&self, seq: u64) -> Vec<u64> {
        let mut v: Vec<u64> = self.n.keys().filter(|k| k.0 == seq).map(|k| k.1).collect();
        v.sort();
        v
    }
}

fn track(
    core: &mut RouterCore<OwnedSnapshot>,
    id: u64,
    from: u32,
    to: u32,
    depart: f64,
) -> Box<RouteResponse> {
    let mut req = RouteRequest::new(id, 3, from, to);
    req.flags = rflags::KEEP_ACTIVE;
    req.departure_s = depart;
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    core.handle_request(&req, now_ns(), &mut resp);
    assert_eq!(resp.status, status::OK, "track {id}");
    assert_ne!(resp.flags & flags::TRACKED, 0);
    resp
}

fn fresh_arrival(rn: &RoutingNetwork, s: &Snapshot, from: u32, to: u32, depart: f64) -> Route {
    let prep = PreparedSnapshot::new(rn, s.view()).expect("valid snapshot");
    let mut r = Route::default();
    Searcher::new(rn)
        .route(&prep, &TdQuery::new(from, to, depart, Mode::Fifo), &mut r)
        .unwrap();
    r
}

fn pair(i: u32, n: u32) -> (u32, u32) {
    let (from, to) = ((i * 37 + 1) % n, (i * 101 + 150) % n);
    (from, if from == to { (to + 1) % n } else { to })
}

#[test]
fn requests_are_answered_on_the_new_snapshot_while_its_pass_runs() {
    answered_while_the_pass_runs(CorePotential::Auto);
}

/// The same with the free-flow hierarchy instead of the CCH: each tracked route then keeps its
/// target's distances from the tracking search, and every replanning reads them.
#[test]
fn requests_are_answered_while_the_pass_runs_with_kept_target_distances() {
    answered_while_the_pass_runs(CorePotential::Landmarks);
}

fn answered_while_the_pass_runs(potential: CorePotential) {
    let net = city();
    let rn = Arc::new(RoutingNetwork::with_potential(
        Arc::new(net.clone()),
        potential,
    ));
    // The default is the CCH; the hierarchy (and with it the kept distances) only without.
    assert_eq!(rn.has_cch(), potential == CorePotential::Auto);
    assert_eq!(rn.has_hierarchy(), potential == CorePotential::Landmarks);
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn.clone(), one_worker(64));
    let n = net.n_nodes() as u32;
    let s1 = snap(&net, 1, 0.0);
    assert!(matches!(
        core.handle_snapshot(owned(&s1), |_| true),
        SnapshotOutcome::Accepted { updates: 0, .. }
    ));
    // 20 routes leaving ahead of every t0 below: none finishes, all are re-searched.
    let mut ends = HashMap::new();
    for i in 0..20u32 {
        let (from, to) = pair(i, n);
        track(&mut core, i as u64 + 1, from, to, 600.0 + i as f64);
        ends.insert(i as u64 + 1, (from, to, 600.0 + i as f64));
    }
    assert_eq!(core.active_routes(), 20);
    for slot in core.slot_locks().iter() {
        let s = slot.lock().unwrap();
        // Kept from the tracking search, for every replanning of the route (with the
        // hierarchy); the CCH's potential needs none.
        assert_eq!(
            s.targets.target(),
            (s.used && rn.has_hierarchy()).then_some(s.to)
        );
    }

    // Stall the single worker at slot 0 (the first route's), then hand over snapshot 2.
    let locks = core.slot_locks();
    let gate = locks[0].lock().unwrap();
    let s2 = snap(&net, 2, 0.0);
    assert_eq!(core.offer_snapshot(owned(&s2)), SnapshotOffer::Preparing);
    core.wait_prepared();
    assert!(core.replanning());
    let mut seen = Seen::default();
    assert_eq!(core.poll_pass(&mut |u| seen.add(u)), None, "stalled");

    // A plain request meanwhile: answered on snapshot 2, same answer as a fresh search.
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    let mut req = RouteRequest::new(100, 9, 0, 288);
    req.departure_s = 300.0;
    req.flags = 0; // not "depart now"
    core.handle_request(&req, now_ns(), &mut resp);
    assert_eq!((resp.status, resp.snapshot_sequence), (status::OK, 2));
    let r = fresh_arrival(&rn, &s2, 0, 288, 300.0);
    assert_eq!(resp.arrival_s, r.arrival);
    assert_eq!(resp.path.as_slice(), &r.path[..]);
    let mut st = RouterStatus::default();
    core.status(1, now_ns(), &mut st);
    assert_eq!((st.snapshot_sequence, st.active_routes), (2, 20));

    // A route tracked meanwhile: planned on snapshot 2, kept, and not replanned by its pass.
    let (from, to) = pair(77, n);
    let resp = track(&mut core, 21, from, to, 900.0);
    assert_eq!(resp.snapshot_sequence, 2);
    ends.insert(21, (from, to, 900.0));
    assert!(core.replanning(), "still stalled at slot 0");
    assert!(
        seen.n.is_empty(),
        "nothing published while chunk 0 is not done"
    );

    // Two more snapshots while the pass runs: 3 waits, then 4 supersedes it (latest wins).
    let (s3, s4) = (snap(&net, 3, 0.0), snap(&net, 4, 0.0));
    assert_eq!(
        core.offer_snapshot(owned(&s3)),
        SnapshotOffer::Queued { superseded: false }
    );
    assert_eq!(
        core.offer_snapshot(owned(&s4)),
        SnapshotOffer::Queued { superseded: true }
    );
    assert_eq!(
        core.snapshot_sequence(),
        2,
        "requests still on the pass's snapshot"
    );
    assert_eq!(core.stats.superseded, 1);

    drop(gate);
    // Finish pass 2 alone first (4 is pending and starts when 2 ends).
    core.pool.wait_idle();
    assert_eq!(
        core.last_pass_replanned(),
        20,
        "route 21, tracked during the pass, is not searched again by it"
    );
    let first = core.poll_pass(&mut |u| seen.add(u)).expect("idle: ended");
    assert_eq!((first.sequence, first.updates), (2, 20));
    assert!(core.replanning(), "snapshot 4's pass started at once");
    let last = core
        .finish_pass(&mut |u| seen.add(u))
        .expect("passes ended");
    assert_eq!(last.sequence, 4);
    assert!(!core.replanning() && !core.has_pending());
    assert_eq!(core.snapshot_sequence(), 4);

    // Snapshot 2: exactly one update per route tracked before its pass, none for route 21.
    let before: Vec<u64> = (1..=20).collect();
    assert_eq!(seen.ids(2), before);
    assert!(seen.ids(3).is_empty(), "superseded: never replanned");
    let all: Vec<u64> = (1..=21).collect();
    assert_eq!(seen.ids(4), all, "route 21 replanned by the next pass");
    assert!(seen.n.values().all(|&k| k == 1), "each update once");
    for (seq, s) in [(2, &s2), (4, &s4)] {
        for id in seen.ids(seq) {
            let u = seen.last[&(seq, id)];
            let (from, to, dep) = ends[&id];
            let r = fresh_arrival(&rn, s, from, to, dep);
            assert_eq!(u.new_arrival_s, r.arrival, "route {id} on snapshot {seq}");
            assert_eq!(u.path.as_slice(), &r.path[..]);
        }
    }
    // Route 21's old arrival is what it was told when tracked on snapshot 2.
    assert_eq!(seen.last[&(4, 21)].old_arrival_s, resp.arrival_s);
    core.status(2, now_ns(), &mut st);
    // 1, 2 and 4: the superseded 3 was dropped before it was checked.
    assert_eq!(st.snapshots_accepted, 3);
    assert_eq!(st.latency[stage::REPLAN].count, 3, "passes of 1, 2 and 4");
    // The search part of each pass ends before its last update is published.
    let (search, all) = (st.latency[stage::REPLAN_SEARCH], st.latency[stage::REPLAN]);
    assert_eq!(search.count, 3);
    assert!(
        search.max_ns > 0 && search.max_ns <= all.max_ns,
        "{search:?} {all:?}"
    );
    assert!(st.deadline_misses >= 1, "the superseded snapshot is a miss");
    assert_eq!(st.snapshots_superseded, 1, "reported in the status");
}

#[test]
fn a_slot_freed_during_a_pass_is_reused_without_a_bogus_update() {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn.clone(), one_worker(32));
    let n = net.n_nodes() as u32;
    let s1 = snap(&net, 1, 0.0);
    core.handle_snapshot(owned(&s1), |_| true);
    // Slots 0..8 (chunk 0): routes leaving at 0, arrived long before t0 = 20000 below.
    // Slots 8..16: routes leaving at 30000, ahead of it.
    let mut ends = HashMap::new();
    for i in 0..16u32 {
        let (from, to) = pair(i, n);
        let dep = if i < 8 { 0.0 } else { 30_000.0 };
        track(&mut core, i as u64 + 1, from, to, dep);
        ends.insert(i as u64 + 1, (from, to, dep));
    }
    let locks = core.slot_locks();
    let gate = locks[8].lock().unwrap();
    let s2 = snap(&net, 2, 20_000.0);
    assert_eq!(core.offer_snapshot(owned(&s2)), SnapshotOffer::Preparing);
    core.wait_prepared();
    // The worker finishes chunk 0 and stalls at slot 8; the loop publishes chunk 0 meanwhile.
    let mut seen = Seen::default();
    let until = Instant::now() + Duration::from_secs(30);
    while seen.ids(2).len() < 8 && Instant::now() < until {
        assert_eq!(core.poll_pass(&mut |u| seen.add(u)), None);
        std::thread::sleep(Duration::from_millis(1));
    }
    assert_eq!(seen.ids(2), (1..=8).collect::<Vec<u64>>());
    for id in 1..=8 {
        assert_ne!(seen.last[&(2, id)].flags & flags::FINISHED, 0);
    }
    assert!(core.replanning());
    assert_eq!(
        core.active_routes(),
        8,
        "finished routes freed their slots mid-pass"
    );

    // Reuse a freed slot now: planned on snapshot 2, left alone by its pass.
    let (from, to) = pair(99, n);
    track(&mut core, 50, from, to, 30_000.0);
    ends.insert(50, (from, to, 30_000.0));
    drop(gate);
    let end = core.finish_pass(&mut |u| seen.add(u)).unwrap();
    assert_eq!(end.sequence, 2);
    assert_eq!(end.updates, 16);
    assert_eq!(core.last_pass_replanned(), 16);
    assert_eq!(
        seen.ids(2),
        (1..=16).collect::<Vec<u64>>(),
        "no update for 50"
    );

    let s3 = snap(&net, 3, 20_000.0);
    core.handle_snapshot(owned(&s3), |u| seen.add(u));
    let mut want: Vec<u64> = (9..=16).collect();
    want.push(50);
    assert_eq!(seen.ids(3), want);
    for id in want {
        let (from, to, dep) = ends[&id];
        let r = fresh_arrival(&rn, &s3, from, to, dep);
        assert_eq!(seen.last[&(3, id)].new_arrival_s, r.arrival, "route {id}");
    }
    assert!(seen.n.values().all(|&k| k == 1));
    assert_eq!(core.active_routes(), 9);
}
