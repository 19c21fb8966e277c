//! Nothing on the request path waits on bulk work. A snapshot's check and preparation run on
//! the preparer thread: while one is slowed down (its lock held by a helper thread that lets
//! go after `STALL`), route requests, status and cancels are answered at once on the snapshot
//! in use. A cancel or an expiry of a route whose slot a worker holds (here: the test, for the
//! whole of a "search") returns at once too, and no update is published for that route.
//!
//! "At once" is checked against the stall: had the call waited, it would have returned only
//! after the helper let go, `STALL` later; the bound below is a tenth of that, so the check
//! cannot fail on a slow machine unless the call really waited.

#[path = "common/fixtures.rs"]
mod fixtures;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use fixtures::{city, snap};
use tdroute_common::clock::now_ns;
use tdroute_common::snapshot::Reason;
use tdroute_common::wire::boxed_zeroed;
use tdroute_common::wire::request::flags as rflags;
use tdroute_common::wire::response::status;
use tdroute_common::wire::{ReplanUpdate, RouteRequest, RouteResponse, RouterStatus};
use tdroute_common::{RoadNetwork, Snapshot};
use tdroute_engine::{Mode, PreparedSnapshot, Route, RoutingNetwork, Searcher, TdQuery};
use tdroute_router::service::{
    OwnedSnapshot, RouterCore, ServiceConfig, SnapshotOffer, SnapshotOutcome, UpdateSource,
};

/// How long a helper thread holds a lock before it lets go.
const STALL: Duration = Duration::from_secs(10);
/// What "at once" allows.
const AT_ONCE: Duration = Duration::from_secs(1);

fn owned(s: &Snapshot) -> OwnedSnapshot {
    OwnedSnapshot::new(s.clone(), now_ns())
}

/// A lock held on a helper thread until `STALL` has passed or [`Stall::release`].
struct Stall {
    release: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Stall {
    /// Runs `lock_then_wait` on a helper thread: it takes its lock and calls the `wait` it is
    /// given, which returns once the stall is over. Returns when the lock is held.
    fn start(lock_then_wait: impl FnOnce(&dyn Fn()) + Send + 'static) -> Self {
        let release = Arc::new(AtomicBool::new(false));
        let (held_tx, held_rx) = std::sync::mpsc::channel();
        let r = release.clone();
        let thread = std::thread::spawn(move || {
            lock_then_wait(&|| {
                held_tx.send(()).unwrap();
                let t = Instant::now();
                while t.elapsed() < STALL && !r.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(1));
                }
            })
        });
        held_rx.recv().unwrap();
        Stall {
            release,
            thread: Some(thread),
        }
    }

    /// The preparer's lock: the next preparation stalls at its start.
    fn preparation(core: &RouterCore<OwnedSnapshot>) -> Self {
        let gate = core.prepare_gate();
        Self::start(move |wait| {
            let _g = gate.lock().unwrap_or_else(|e| e.into_inner());
            wait()
        })
    }

    /// Slot `i`'s lock, as a worker holds it for the whole of that route's search.
    fn search(core: &RouterCore<OwnedSnapshot>, i: usize) -> Self {
        let slots = core.slot_locks();
        Self::start(move |wait| {
            let _g = slots[i].lock().unwrap_or_else(|e| e.into_inner());
            wait()
        })
    }

    fn release(mut self) {
        self.release.store(true, Ordering::Relaxed);
        self.thread.take().unwrap().join().unwrap();
    }
}

fn cfg() -> ServiceConfig {
    ServiceConfig {
        capacity: 16,
        threads: 1,
        ..ServiceConfig::default()
    }
}

fn request(id: u64, from: u32, to: u32, depart: f64, flags: u32) -> RouteRequest {
    let mut r = RouteRequest::new(id, 3, from, to);
    r.departure_s = depart;
    r.flags = flags;
    r
}

fn fresh(net: &RoadNetwork, s: &Snapshot, from: u32, to: u32, depart: f64) -> Route {
    let rn = RoutingNetwork::new(Arc::new(net.clone()));
    let prep = PreparedSnapshot::new(&rn, s.view()).unwrap();
    let mut out = Route::default();
    Searcher::new(&rn)
        .route(&prep, &TdQuery::new(from, to, depart, Mode::Fifo), &mut out)
        .unwrap();
    out
}

/// Calls `f`, returns its result and how long it took.
fn timed<T>(f: impl FnOnce() -> T) -> (T, Duration) {
    let t = Instant::now();
    let r = f();
    (r, t.elapsed())
}

/// A one-worker core on `city` with snapshot 1 in use, the network and that snapshot.
fn on_snapshot_1() -> (RoadNetwork, RouterCore<OwnedSnapshot>, Snapshot) {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn, cfg());
    let s1 = snap(&net, 1, 0.0);
    assert!(matches!(
        core.handle_snapshot(owned(&s1), |_| true),
        SnapshotOutcome::Accepted { .. }
    ));
    (net, core, s1)
}

#[test]
fn requests_status_and_cancels_are_answered_while_a_snapshot_is_prepared() {
    let (net, mut core, s1) = on_snapshot_1();
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    for id in 1..=4u64 {
        let req = request(id, id as u32, 200 + id as u32, 900.0, rflags::KEEP_ACTIVE);
        core.handle_request(&req, now_ns(), &mut resp);
        assert_eq!(resp.status, status::OK);
    }

    // The preparation of snapshot 2 is stalled at its start.
    let stall = Stall::preparation(&core);
    let s2 = snap(&net, 2, 0.0);
    let offered = Instant::now();
    assert_eq!(core.offer_snapshot(owned(&s2)), SnapshotOffer::Preparing);
    assert!(core.preparing() && core.replanning());
    assert_eq!(core.poll_pass(&mut |_| true), None, "still preparing");

    // A request meanwhile: answered at once, on snapshot 1, the same as a fresh search.
    let req = request(100, 9, 288, 300.0, 0);
    let ((), took) = timed(|| core.handle_request(&req, now_ns(), &mut resp));
    assert!(
        took < AT_ONCE,
        "the request waited {took:?} for the preparation"
    );
    assert_eq!((resp.status, resp.snapshot_sequence), (status::OK, 1));
    let want = fresh(&net, &s1, 9, 288, 300.0);
    assert_eq!(resp.arrival_s, want.arrival);
    assert_eq!(resp.path.as_slice(), &want.path[..]);

    // Status and a cancel, at once too.
    let mut st = RouterStatus::default();
    let ((), took) = timed(|| core.status(1, now_ns(), &mut st));
    assert!(took < AT_ONCE, "status waited {took:?}");
    assert_eq!((st.snapshot_sequence, st.active_routes), (1, 4));
    let cancel = RouteRequest::cancel(2, 3);
    let ((), took) = timed(|| core.handle_request(&cancel, now_ns(), &mut resp));
    assert!(took < AT_ONCE, "the cancel waited {took:?}");
    assert_eq!(resp.status, status::OK);
    assert_eq!(core.active_routes(), 3);

    // A newer snapshot meanwhile waits for the preparation (the sample limit).
    let s3 = snap(&net, 3, 0.0);
    assert_eq!(
        core.offer_snapshot(owned(&s3)),
        SnapshotOffer::Queued { superseded: false }
    );
    assert_eq!(core.snapshot_sequence(), 1, "requests stay on snapshot 1");

    // Let go: 2 becomes current and its pass runs, then 3 is prepared and its pass runs.
    let held_for = offered.elapsed();
    stall.release();
    let mut updates: Vec<(u64, u64)> = Vec::new();
    let mut buf: Box<ReplanUpdate> = boxed_zeroed();
    let mut publish = |u: &UpdateSource| {
        u.fill(&mut buf);
        updates.push((buf.snapshot_sequence, buf.route_id));
        true
    };
    let end = core.finish_pass(&mut publish).expect("passes ran");
    assert_eq!(end.sequence, 3);
    assert_eq!(core.snapshot_sequence(), 3);
    let mut on2: Vec<u64> = updates.iter().filter(|u| u.0 == 2).map(|u| u.1).collect();
    on2.sort_unstable();
    assert_eq!(on2, vec![1, 3, 4], "the cancelled route 2 gets no update");
    let mut st = RouterStatus::default();
    core.status(2, now_ns(), &mut st);
    let usable = st.latency[tdroute_common::wire::status::stage::SNAPSHOT_USABLE];
    assert_eq!(usable.count, 3, "snapshots 1, 2 and 3 became usable");
    // Snapshot 2 waited for the stall: received -> usable at least as long as it was held
    // after the offer, which the requests above did not wait for.
    assert!(
        usable.max_ns >= held_for.as_nanos() as u64,
        "usable max {} ns, stalled {held_for:?}",
        usable.max_ns
    );
}

#[test]
fn a_refused_snapshot_is_reported_after_its_check_and_the_next_one_goes_on() {
    let (net, mut core, _) = on_snapshot_1();
    let stall = Stall::preparation(&core);
    let mut bad = snap(&net, 2, 0.0);
    bad.header.checksum ^= 1;
    assert_eq!(core.offer_snapshot(owned(&bad)), SnapshotOffer::Preparing);
    let s3 = snap(&net, 3, 0.0);
    assert_eq!(
        core.offer_snapshot(owned(&s3)),
        SnapshotOffer::Queued { superseded: false }
    );
    assert_eq!(core.take_rejection(), None, "not checked yet");
    stall.release();
    core.wait_prepared();
    assert_eq!(
        core.take_rejection(),
        Some((2, Reason::Checksum)),
        "refused once checked"
    );
    assert_eq!(core.snapshot_sequence(), 1, "the one in use stays");
    assert!(
        core.preparing(),
        "the pending snapshot 3 went to the preparer"
    );
    core.finish_pass(&mut |_| true);
    assert_eq!(core.snapshot_sequence(), 3);
    assert_eq!(core.stats.accepted, 2);
}

#[test]
fn a_cancel_or_expiry_never_waits_for_a_search_holding_the_slot() {
    let (net, mut core, _) = on_snapshot_1();
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    // Route id 1 from port 11 (slot 0), 2 from port 22 (slot 1), 3 from port 11 (slot 2).
    for (id, origin) in [(1u64, 11u128), (2, 22), (3, 11)] {
        let req = request(id, id as u32, 200 + id as u32, 900.0, rflags::KEEP_ACTIVE);
        core.handle_request_from(&req, origin, now_ns(), &mut resp);
        assert_eq!(resp.status, status::OK);
    }
    // Slots 0 and 1 are "being searched" for the whole stall; the pass on snapshot 2 starts
    // and the single worker blocks at slot 0.
    let search0 = Stall::search(&core, 0);
    let search1 = Stall::search(&core, 1);
    let s2 = snap(&net, 2, 0.0);
    assert_eq!(core.offer_snapshot(owned(&s2)), SnapshotOffer::Preparing);
    core.wait_prepared();
    assert!(core.replanning(), "the pass runs, stalled at slot 0");

    let cancel = RouteRequest::cancel(1, 3);
    let ((), took) = timed(|| core.handle_request(&cancel, now_ns(), &mut resp));
    assert!(took < AT_ONCE, "the cancel waited {took:?} for the search");
    assert_eq!(resp.status, status::OK);
    core.handle_request(&cancel, now_ns(), &mut resp);
    assert_eq!(resp.status, status::NOT_FOUND, "cancelled already");
    let (expired, took) = timed(|| core.expire_routes(|origin| origin != 22));
    assert!(took < AT_ONCE, "the expiry waited {took:?} for the search");
    assert_eq!(expired, 1, "route 2 of the gone port 22");
    assert_eq!(
        core.active_routes(),
        3,
        "their slots are freed once the searches end"
    );

    search0.release();
    search1.release();
    let mut ids = Vec::new();
    core.finish_pass(&mut |u: &UpdateSource| {
        ids.push(u.route_id());
        true
    });
    assert_eq!(
        ids,
        vec![3],
        "no update for the cancelled and the expired route"
    );
    assert_eq!(
        core.active_routes(),
        1,
        "both slots freed at the end of the pass"
    );
    // The freed slots take new routes.
    for id in [10u64, 11] {
        let req = request(id, 5, 250, 900.0, rflags::KEEP_ACTIVE);
        core.handle_request(&req, now_ns(), &mut resp);
        assert_eq!(resp.status, status::OK);
    }
    assert_eq!(core.active_routes(), 3);
    let s3 = snap(&net, 3, 0.0);
    let mut ids = Vec::new();
    core.handle_snapshot(owned(&s3), |u| {
        ids.push(u.route_id());
        true
    });
    ids.sort_unstable();
    assert_eq!(ids, vec![3, 10, 11]);
}
