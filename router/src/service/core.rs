//! The router's state and its reactions, independent of the transport: accept or reject a
//! snapshot (then replan), answer a route request, fill a status. The event loop
//! (`event_loop.rs`) feeds it from iceoryx2; tests feed it directly.
//!
//! After warm-up none of these functions allocates (shown by `tests/service_alloc.rs`): every
//! buffer (active-route slots, search state, the per-snapshot routing tables, histograms) is
//! allocated at start or recycled.
//!
//! **Replanning runs beside requests.** An accepted snapshot starts a *pass*: the pool's
//! worker threads replan every active route, chunk by chunk, while the caller (the event-loop
//! thread) goes on answering route and status requests on that same, newly accepted snapshot.
//! The caller publishes the updates ([`RouterCore::poll_pass`]) of chunks the workers have
//! finished whenever it runs, and the rest once the pass ends (the last worker wakes it, see
//! `pool.rs`). Consistency during a pass:
//! - a route tracked during the pass was planned on the pass's snapshot: it carries the pass's
//!   epoch, the workers leave it alone, and it gets no update from this pass;
//! - a slot is freed (finished or failed route) only after its chunk is done and published, so
//!   no worker touches it again in this pass, and a route that reuses it is left alone too;
//! - a snapshot arriving while a pass runs is kept pending; when the pass ends it is prepared
//!   and then becomes current and its own pass starts. If a newer one arrives first, the
//!   pending one is dropped (latest wins: only the newest matters) and counted as *superseded*
//!   and as a deadline miss, since its updates were never published. The pass in progress is
//!   never aborted, so updates keep coming even when passes take longer than the snapshot
//!   period.
//!
//! **Requests never wait for bulk work.** Checking a snapshot's summaries and preparing it
//! (`O(arcs)` plus the late landmarks' searches) runs on the preparer thread
//! (`preparer.rs`), the parallel parts on the idle workers; the caller goes on answering
//! requests on the snapshot in use and takes the result when the preparer wakes it
//! ([`RouterCore::poll_pass`]). A cancel or an expiry never waits for a worker's search
//! either: a route whose slot a worker holds is cancelled at once for its client and its slot
//! freed when the worker is done with it (`active.rs`).
//!
//! **The bulk is checked after use starts.** A snapshot is installed as soon as its summaries
//! check (the read rule makes any values safe to route on: docs/WIRE.md); when its pass has
//! ended and no newer snapshot waits, the idle workers check its blocks (`VerifyJob`, `core/jobs.rs`). If one
//! fails, the snapshot is *withdrawn*: counted (rejected by reason, and `withdrawn`), the last
//! verified snapshot reinstated (`current.rs`) and the tracked routes replanned on it.
//!
//! **Nothing a worker reads can be freed under it.** The network is an `Arc`, the snapshot and
//! its preparation another (`current.rs`), the pass's state a third, and a worker holds clones
//! of all three while it works. Dropping or forgetting the core while a pass runs therefore
//! cannot make a worker read freed memory (the pass finishes on what it holds); no lifetime is
//! erased and no destructor has to run for this to hold.

mod jobs;
mod pass;

use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use tdroute_common::clock::{elapsed_ns, now_ns};
use tdroute_common::snapshot::{Expected, Reason, SnapshotError, ValidView};
use tdroute_common::wire::response::{flags, status};
use tdroute_common::wire::status::stage;
use tdroute_common::wire::{
    ReplanUpdate, RouteRequest, RouteResponse, RouterStatus, MAX_PATH_NODES,
};

use super::active::{ActiveRoutes, Cancelled, Outcome, Slot};
use super::admission::Admission;
use super::config::ServiceConfig;
use super::current::Current;
use super::holder::SnapshotHolder;
use super::pool::WorkerPool;
use super::preparer::{Preparer, Ready};
use super::stats::Stats;
use jobs::{route_buffer, PassShared, Replanner, Running, VerifyJob, Worker, CHUNK};
use tdroute_common::ipc::WakeSender;
use tdroute_engine::{Mode, Prepared, RouteError, RoutingNetwork, TdQuery};

/// What happened to an incoming snapshot ([`RouterCore::handle_snapshot`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SnapshotOutcome {
    /// Valid, made current, and its pass ran.
    Accepted {
        /// Replan updates published.
        updates: usize,
        /// Received -> last update published took longer than the deadline.
        deadline_missed: bool,
    },
    /// Refused, for this reason; the previous snapshot stays current.
    Rejected(Reason),
    /// Its summaries checked, so it was made current and its pass ran, but its block check
    /// failed for this reason: withdrawn, the last verified snapshot reinstated and replanned
    /// on (see [`RouterCore::take_withdrawal`]).
    Withdrawn(Reason),
}

/// What [`RouterCore::offer_snapshot`] did with a snapshot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SnapshotOffer {
    /// Handed to the preparer, which checks and prepares it off the caller's thread; it
    /// becomes current and its pass starts when [`RouterCore::poll_pass`] takes the result, or
    /// it is refused then ([`RouterCore::take_rejection`]).
    Preparing,
    /// A pass, a block check or a preparation is running: kept pending until it ends.
    /// `superseded`: an older pending snapshot was dropped for it.
    Queued {
        /// An older pending snapshot was dropped for this one.
        superseded: bool,
    },
}

/// A replanning pass that ended (see [`RouterCore::poll_pass`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PassEnd {
    /// The snapshot it replanned on.
    pub sequence: u64,
    /// When that snapshot was received (CLOCK_MONOTONIC ns).
    pub received_ns: u64,
    /// Received -> last update published (the `replan` stage of this pass).
    pub replan_ns: u64,
    /// Replan updates published.
    pub updates: usize,
    /// Snapshot received -> last update published took longer than the deadline.
    pub deadline_missed: bool,
}

/// A snapshot withdrawn after use began: its block check failed ([`RouterCore::poll_pass`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Withdrawal {
    /// The withdrawn snapshot's sequence.
    pub sequence: u64,
    /// What its block check found.
    pub error: SnapshotError,
    /// The sequence of the snapshot in use afterwards (the reinstated fallback or a newer
    /// pending one); `None`: there is none.
    pub now_in_use: Option<u64>,
}

/// The router without its transport.
///
/// Nothing it lends out outlives the snapshot it came from: a view of the current snapshot
/// borrows the core, so it cannot be kept past the next install:
///
/// ```compile_fail
/// use std::sync::Arc;
/// use tdroute_common::{CategoryTable, NetworkSpec, Snapshot};
/// use tdroute_engine::RoutingNetwork;
/// use tdroute_router::service::{OwnedSnapshot, RouterCore, ServiceConfig};
/// let spec: NetworkSpec = "builtin:small".parse().unwrap();
/// let net = spec.load(&CategoryTable::default()).unwrap();
/// let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
/// let mut core = RouterCore::new(rn, ServiceConfig::default());
/// let snap = |seq| OwnedSnapshot::new(Snapshot::free_flow(&net, 4, 60.0), seq);
/// core.handle_snapshot(snap(1), |_| true);
/// let view = core.snapshot().unwrap();
/// core.handle_snapshot(snap(2), |_| true); // error: `core` is borrowed by `view`
/// println!("{}", view.header().sequence);
/// ```
///
/// To keep a snapshot past an install, hold its preparation ([`Self::prepared`], an `Arc`):
///
/// ```
/// use std::sync::Arc;
/// use tdroute_common::{CategoryTable, NetworkSpec, Snapshot};
/// use tdroute_engine::RoutingNetwork;
/// use tdroute_router::service::{OwnedSnapshot, RouterCore, ServiceConfig};
/// let spec: NetworkSpec = "builtin:small".parse().unwrap();
/// let net = spec.load(&CategoryTable::default()).unwrap();
/// let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
/// let mut core = RouterCore::new(rn, ServiceConfig::default());
/// let snap = |seq| {
///     let mut s = Snapshot::free_flow(&net, 4, 60.0);
///     s.header.sequence = seq;
///     OwnedSnapshot::new(s, 0)
/// };
/// core.handle_snapshot(snap(1), |_| true);
/// let kept = core.prepared().unwrap();
/// core.handle_snapshot(snap(2), |_| true);
/// drop(core);
/// assert_eq!(kept.get().view().header.sequence, 1);
/// ```
pub struct RouterCore<H: SnapshotHolder> {
    cfg: ServiceConfig,
    current: Current<H>,
    pass: Arc<PassShared<H>>,
    /// The caller's own search engine, for requests (the workers' may be busy).
    request: Worker,
    pool: Arc<WorkerPool>,
    /// Checks and prepares snapshots off the caller's thread.
    preparer: Preparer<H>,
    /// A snapshot is with the preparer: its (receive time, sequence).
    preparing: Option<(u64, u64)>,
    /// The last snapshot the preparer refused, not yet taken by [`Self::take_rejection`].
    rejection: Option<(u64, Reason)>,
    active: ActiveRoutes,
    /// Counters and latency histograms (the status's).
    pub stats: Stats,
    stale: bool,
    running: Option<Running>,
    /// A snapshot that arrived while a pass (or a preparation) ran, not checked yet.
    pending: Option<H>,
    /// The replanning cost per route, for admission and the late-pass cutoff.
    admission: Admission,
    /// (next decision time, slot) of the routes of the next pass, sorted; sized at start.
    urgency: Vec<(f64, u32)>,
    /// The block check of the current snapshot, shared with the workers.
    verify: Arc<VerifyJob<H>>,
    /// The block check runs on the workers.
    verifying: bool,
    /// Withdrawals not yet taken by [`Self::take_withdrawal`] (the latest).
    withdrawal: Option<Withdrawal>,
}

impl<H: SnapshotHolder> RouterCore<H> {
    /// Allocates everything: `cfg.capacity` slots, `cfg.threads` workers (threads spawned now).
    pub fn new(rn: Arc<RoutingNetwork>, cfg: ServiceConfig) -> Self {
        Self::with_waker(rn, cfg, None)
    }

    /// Like [`Self::new`]; `waker` is woken each time the workers finish a pass (the event
    /// loop's WaitSet watches its receiver, so it needs no polling to learn of it).
    pub fn with_waker(
        rn: Arc<RoutingNetwork>,
        cfg: ServiceConfig,
        waker: Option<WakeSender>,
    ) -> Self {
        let threads = cfg.threads.max(1);
        let active = ActiveRoutes::new(cfg.capacity, Some(&rn));
        let pass = Arc::new(PassShared {
            prepared: Mutex::new(None),
            slots: active.slots.clone(),
            workers: (0..threads)
                .map(|_| {
                    Mutex::new(Replanner {
                        engine: Worker::new(&rn),
                        plan: route_buffer(),
                    })
                })
                .collect(),
            next: AtomicUsize::new(0),
            done: (0..cfg.capacity.div_ceil(CHUNK))
                .map(|_| AtomicBool::new(false))
                .collect(),
            order: (0..cfg.capacity as u32).map(AtomicU32::new).collect(),
            n_routes: AtomicUsize::new(0),
            cutoff_ns: AtomicU64::new(0),
            t0_bits: AtomicU64::new(0),
            epoch: AtomicU64::new(0),
            replanned: AtomicUsize::new(0),
            finished_ns: AtomicU64::new(0),
            began_ns: AtomicU64::new(u64::MAX),
        });
        let expected = Expected::of(rn.network());
        let pool = Arc::new(WorkerPool::new(threads, waker));
        RouterCore {
            cfg,
            pass,
            request: Worker::new(&rn),
            preparer: Preparer::new(rn.clone(), expected, pool.clone()),
            preparing: None,
            rejection: None,
            current: Current::new(),
            pool,
            active,
            stats: Stats::new(),
            stale: false,
            running: None,
            pending: None,
            admission: Admission::default(),
            urgency: Vec::with_capacity(cfg.capacity),
            verify: Arc::new(VerifyJob {
                prepared: Mutex::new(None),
                next: AtomicUsize::new(0),
                failed: Mutex::new(None),
            }),
            verifying: false,
            withdrawal: None,
        }
    }

    /// The configuration it was made with.
    pub fn config(&self) -> &ServiceConfig {
        &self.cfg
    }
    /// A snapshot has been accepted (requests can be answered).
    pub fn has_snapshot(&self) -> bool {
        self.current.meta().is_some()
    }
    /// The current snapshot's sequence (0 before the first).
    pub fn snapshot_sequence(&self) -> u64 {
        self.current.meta().map_or(0, |c| c.sequence)
    }
    /// The current snapshot, validated; borrowed from the core, so it cannot outlive the next
    /// install (see the type's doc).
    pub fn snapshot(&self) -> Option<ValidView<'_>> {
        self.current.get().map(|p| p.snapshot().view())
    }
    /// The current snapshot with its preparation, shared: it stays alive (and unchanged) as
    /// long as the clone is held, installs or not. Holding it across an install makes that
    /// install allocate a fresh preparation instead of recycling this one.
    pub fn prepared(&self) -> Option<Arc<Prepared<H>>> {
        self.current.get().cloned()
    }
    /// A replanning pass, the block check after it, or the preparation of a snapshot for
    /// its pass is in flight (started and not yet ended by [`Self::poll_pass`]).
    pub fn replanning(&self) -> bool {
        self.running.is_some() || self.verifying || self.preparing.is_some()
    }
    /// A snapshot is being checked and prepared (off this thread). The event loop takes no
    /// new sample meanwhile: the fallback, the one in use and this one are all it may hold.
    pub fn preparing(&self) -> bool {
        self.preparing.is_some()
    }
    /// The last snapshot refused since the previous call: its sequence and why (the event
    /// loop logs it; the counters have every one).
    pub fn take_rejection(&mut self) -> Option<(u64, Reason)> {
        self.rejection.take()
    }
    /// For tests: the lock the preparer holds while it checks and prepares a snapshot.
    /// Holding it stalls the next preparation, which makes "a request while a snapshot is
    /// prepared" deterministic.
    #[doc(hidden)]
    pub fn prepare_gate(&self) -> Arc<Mutex<()>> {
        self.preparer.gate()
    }
    /// Every block of the snapshot in use has been checked.
    pub fn snapshot_verified(&self) -> bool {
        self.current.is_verified()
    }
    /// The last withdrawal since the previous call (the event loop logs it).
    pub fn take_withdrawal(&mut self) -> Option<Withdrawal> {
        self.withdrawal.take()
    }
    /// A snapshot waits for the running pass (or preparation) to end.
    pub fn has_pending(&self) -> bool {
        self.pending.is_some()
    }
    /// For tests: the slot locks the workers take. Holding one stalls a pass at that slot,
    /// which makes "a request while a pass runs" deterministic.
    #[doc(hidden)]
    pub fn slot_locks(&self) -> Arc<[Mutex<Slot>]> {
        self.active.slots.clone()
    }

    /// Routes the running or last pass replanned (routes tracked during a pass are not).
    pub fn last_pass_replanned(&self) -> usize {
        self.pass.replanned.load(Ordering::Relaxed)
    }

    /// The newest snapshot's receive time (pending, being prepared, or current).
    fn newest_received_ns(&self) -> Option<u64> {
        match (&self.pending, self.preparing) {
            (Some(p), _) => Some(p.received_ns()),
            (None, Some((received, _))) => Some(received),
            (None, None) => self.current.meta().map(|m| m.received_ns),
        }
    }
    /// Routes tracked now.
    pub fn active_routes(&self) -> usize {
        self.active.len()
    }
    /// No snapshot arrived within the configured staleness limit ([`Self::tick`]).
    pub fn is_stale(&self) -> bool {
        self.stale
    }

    /// Re-evaluates staleness at `now`; returns true if the snapshot just turned stale.
    pub fn tick(&mut self, now: u64) -> bool {
        let stale = match self.newest_received_ns() {
            Some(r) => elapsed_ns(r, now) > self.cfg.stale_ns(),
            None => false,
        };
        let turned = stale && !self.stale;
        if turned {
            self.stats.stale_events += 1;
        }
        self.stale = stale;
        turned
    }

    /// Nanoseconds until the snapshot in use turns stale (None: no snapshot or already stale).
    pub fn ns_until_stale(&self, now: u64) -> Option<u64> {
        let age = elapsed_ns(self.newest_received_ns()?, now);
        (!self.stale).then(|| self.cfg.stale_ns().saturating_sub(age) + 1)
    }

    /// Validates `holder`; if good, makes it current (the previous one is kept as the
    /// fallback until this one's blocks are checked), replans every active route and calls
    /// `publish` for each update (the transport loans, fills with [`UpdateSource::fill`] and
    /// sends). `publish` returns false if sending failed.
    ///
    /// Blocking: a pass still running is finished first, and this returns when the snapshot's
    /// own pass and block check have ended (and, if it was withdrawn, the pass on the
    /// reinstated one) (tests and benches; the event loop uses [`Self::offer_snapshot`]
    /// and [`Self::poll_pass`] to go on answering requests meanwhile).
    pub fn handle_snapshot(
        &mut self,
        holder: H,
        mut publish: impl FnMut(&UpdateSource) -> bool,
    ) -> SnapshotOutcome {
        self.finish_pass(&mut publish);
        let withdrawn = self.stats.withdrawn;
        self.rejection = None;
        self.offer_snapshot(holder);
        // An accepted snapshot always runs a pass; a refused one runs none.
        let end = self.finish_pass(&mut publish);
        if let Some((_, r)) = self.rejection.take() {
            return SnapshotOutcome::Rejected(r);
        }
        if self.stats.withdrawn > withdrawn {
            if let Some(w) = &self.withdrawal {
                return SnapshotOutcome::Withdrawn(w.error.reason());
            }
        }
        SnapshotOutcome::Accepted {
            updates: end.map_or(0, |e| e.updates),
            deadline_missed: end.is_some_and(|e| e.deadline_missed),
        }
    }

    /// Takes `holder` and returns at once. If nothing runs, hands it to the preparer, which
    /// checks its summaries and prepares it off this thread; when that ends
    /// ([`Self::poll_pass`] takes the result) it becomes current and its replanning pass
    /// starts, or it is refused and counted ([`Self::take_rejection`]). If a pass, a block
    /// check or a preparation runs, keeps it pending (replacing, and counting as superseded,
    /// an older pending one). Call [`Self::poll_pass`] afterwards and whenever the workers or
    /// the preparer wake the caller.
    pub fn offer_snapshot(&mut self, holder: H) -> SnapshotOffer {
        let received = holder.received_ns();
        let produced = holder.view().header.producer_timestamp_ns;
        self.stats
            .record(stage::SNAPSHOT_TRANSPORT, elapsed_ns(produced, received));
        if self.replanning() {
            let superseded = self.release_pending().is_some();
            self.pending = Some(holder);
            return SnapshotOffer::Queued { superseded };
        }
        self.submit(holder);
        SnapshotOffer::Preparing
    }

    /// Hands `holder` to the preparer with the spare tables (nothing else runs).
    fn submit(&mut self, holder: H) {
        debug_assert!(!self.replanning() && self.pool.is_idle());
        let sequence = holder.view().header.sequence;
        self.preparing = Some((holder.received_ns(), sequence));
        let spare = self.current.take_spare();
        self.preparer.submit(holder, spare);
    }

    /// The preparer's result: the snapshot becomes current and its pass starts, or it is
    /// refused (the one in use stays) and a pending one goes to the preparer.
    fn take_prepared(&mut self, ready: Ready<H>) {
        let Some((received, sequence)) = self.preparing.take() else {
            return;
        };
        match ready.result {
            Ok(p) => {
                self.stats.record(
                    stage::SNAPSHOT_VALIDATE,
                    elapsed_ns(ready.started_ns, ready.checked_ns),
                );
                self.stats
                    .record(stage::SNAPSHOT_USABLE, elapsed_ns(received, now_ns()));
                self.stats.accepted += 1;
                self.stale = false;
                self.current.install(p);
                self.start_pass();
            }
            Err(e) => {
                if let Some(t) = ready.spare {
                    self.current.give_spare(t);
                }
                // `None`: the preparation panicked (reported on stderr); no reason to count.
                if let Some(e) = e {
                    let r = e.reason();
                    self.stats.reject(r);
                    self.rejection = Some((sequence, r));
                }
                if let Some(next) = self.pending.take() {
                    self.submit(next);
                }
            }
        }
    }

    /// Drops the pending snapshot (if any) and counts it as superseded and as a deadline
    /// miss; returns its sequence. The event loop calls this before taking a newer sample
    /// (it may hold only three: the verified fallback, the current one and one more).
    pub fn release_pending(&mut self) -> Option<u64> {
        let p = self.pending.take()?;
        self.stats.superseded += 1;
        self.stats.deadline_misses += 1;
        Some(p.view().header.sequence)
    }

    /// Blocks until the snapshot with the preparer (if any) is current and its pass started,
    /// or refused (then a pending one may be with the preparer: call again while
    /// [`Self::preparing`]). For tests and benches; the event loop never waits.
    pub fn wait_prepared(&mut self) {
        if self.preparing.is_some() {
            match self.preparer.wait() {
                Some(ready) => self.take_prepared(ready),
                None => self.preparing = None,
            }
        }
    }

    /// Answers `req` (taken at `received_ns`) into `out`, which arrives zeroed or stale: every
    /// field is written. Never fails: problems become a status.
    pub fn handle_request(
        &mut self,
        req: &RouteRequest,
        received_ns: u64,
        out: &mut RouteResponse,
    ) {
        self.handle_request_from(req, 0, received_ns, out)
    }

    /// [`Self::handle_request`] for a request sent by transport port `origin` (iceoryx2
    /// `UniqueClientId`; 0: unknown). A route it keeps active expires when `origin`
    /// disconnects ([`Self::expire_routes`]).
    pub fn handle_request_from(
        &mut self,
        req: &RouteRequest,
        origin: u128,
        received_ns: u64,
        out: &mut RouteResponse,
    ) {
        out.reset_for(req, status::OK);
        out.router_received_ns = received_ns;
        if req.client_send_ns != 0 {
            self.stats.record(
                stage::REQUEST_TRANSPORT,
                elapsed_ns(req.client_send_ns, received_ns),
            );
        }
        out.status = self.answer(req, origin, out);
        self.stats.requests_answered += 1;
        if out.status != status::OK {
            self.stats.requests_failed += 1;
        }
        out.router_answered_ns = now_ns();
    }

    fn answer(&mut self, req: &RouteRequest, origin: u128, out: &mut RouteResponse) -> u32 {
        if req.check_fields().is_err() {
            return status::BAD_REQUEST;
        }
        if req.cancels() {
            return self.cancel(req.request_id, req.client_id);
        }
        let (Some(cur), Some(held)) = (self.current.meta(), self.current.get()) else {
            return status::NO_SNAPSHOT;
        };
        if self.stale {
            out.flags |= flags::STALE;
        }
        out.snapshot_sequence = cur.sequence;
        if req.keep_active() && self.active.is_full() {
            return status::CAPACITY_FULL;
        }
        if req.keep_active() && !self.admits_one_more() {
            self.stats.capacity_refusals += 1;
            return status::CAPACITY;
        }
        let depart = if req.departs_now() {
            cur.t0_s
        } else {
            req.departure_s
        };
        out.departure_s = depart;
        let mode = match req.mode {
            tdroute_common::wire::request::mode::PAPER => Mode::Paper,
            tdroute_common::wire::request::mode::STATIC => Mode::Static,
            _ => Mode::Fifo,
        };
        // The request thread's own engine: the workers may be replanning on this snapshot.
        let Worker { router, route } = &mut self.request;
        let prep = held.get();
        let t = now_ns();
        let query = TdQuery::new(req.from, req.to, depart, mode);
        let r = router.route(&prep, &query, route);
        out.compute_ns = elapsed_ns(t, now_ns());
        self.stats
            .record(stage::ROUTE_COMPUTE, out.compute_ns.max(1));
        match r {
            Err(RouteError::UnknownNode(_)) => return status::UNKNOWN_NODE,
            Err(RouteError::Unreachable) => return status::UNREACHABLE,
            // Too far from the snapshot's start to be answered precisely (docs/WIRE.md).
            Err(RouteError::DepartureOutOfRange { .. }) => return status::BAD_REQUEST,
            Ok(()) => {}
        }
        out.arrival_s = route.arrival;
        out.travel_time_s = route.planned_travel_time.unwrap_or(route.travel_time);
        if out.path.set(&route.path) {
            out.flags |= flags::PATH_TRUNCATED;
        }
        if req.keep_active() {
            self.admission.observe_tracking(out.compute_ns);
            if route.path.len() > MAX_PATH_NODES {
                return status::PATH_TOO_LONG;
            }
            let inserted = self.active.insert_from(
                req.request_id,
                req.client_id,
                origin,
                route,
                Some((router, prep.routing_network())),
            );
            debug_assert!(inserted, "capacity was checked above");
            out.flags |= flags::TRACKED;
        }
        status::OK
    }

    /// Stops tracking `route_id` for `client_id` (a `CANCEL` request); needs no snapshot.
    fn cancel(&mut self, route_id: u64, client_id: u64) -> u32 {
        match self.active.cancel(route_id, client_id) {
            Cancelled::Ok => {
                self.stats.routes_cancelled += 1;
                status::OK
            }
            Cancelled::NotFound => status::NOT_FOUND,
            Cancelled::NotOwner => status::NOT_OWNER,
        }
    }

    /// Drops the tracked routes whose request came from a transport port that is no longer
    /// `connected` (its client ended or died); returns how many.
    pub fn expire_routes(&mut self, connected: impl FnMut(u128) -> bool) -> usize {
        let n = self.active.expire(connected);
        self.stats.routes_expired += n as u64;
        n
    }

    /// Records the service time of an answer that was sent at `sent_ns`.
    pub fn record_answered(&mut self, received_ns: u64, sent_ns: u64) {
        self.stats
            .record(stage::REQUEST_SERVICE, elapsed_ns(received_ns, sent_ns));
    }

    /// Fills `out` (every field) for a status request with id `request_id` at `now`.
    pub fn status(&self, request_id: u64, now: u64, out: &mut RouterStatus) {
        *out = RouterStatus::default();
        out.request_id = request_id;
        out.router_timestamp_ns = now;
        match self.current.meta() {
            Some(c) => {
                out.has_snapshot = 1;
                out.snapshot_sequence = c.sequence;
                out.snapshot_age_ns = elapsed_ns(c.received_ns, now);
            }
            None => out.snapshot_age_ns = u64::MAX,
        }
        out.stale = self.stale as u32;
        out.active_routes = self.active.len() as u32;
        out.active_capacity = self.active.capacity() as u32;
        out.deadline_ns = self.cfg.deadline.as_nanos() as u64;
        out.max_clients = self.cfg.max_clients as u32;
        self.stats.fill(out);
        self.fill_capacity(&mut out.realtime);
    }

    /// Admission: one more tracked route keeps the predicted pass within the deadline (always
    /// true without `admission`).
    fn admits_one_more(&self) -> bool {
        !self.cfg.admission
            || self.admission.admits(
                self.active.len(),
                self.cfg.deadline.as_nanos() as u64,
                self.cfg.threads,
            )
    }

    /// The capacity fields of the status.
    fn fill_capacity(&self, rt: &mut tdroute_common::wire::RealtimeStatus) {
        let threads = self.cfg.threads;
        rt.capacity_basis = self.admission.basis();
        rt.replan_ns_per_route = self.admission.estimate(threads).map_or(0, |e| e.1);
        rt.route_capacity = self
            .admission
            .capacity(self.cfg.deadline.as_nanos() as u64, threads)
            .map_or(u32::MAX, |c| c.min(u32::MAX as u64 - 1) as u32);
    }

    /// Runs `f(w)` once on every replanning worker `w`, on that worker's thread, and returns
    /// when all are done: how the real-time profile reaches the workers (each thread applies
    /// its own scheduling). Between passes only.
    pub fn run_on_workers(&self, f: &(dyn Fn(usize) + Sync)) {
        debug_assert!(self.running.is_none(), "between passes only");
        self.pool.run(f)
    }

    /// Runs `f` on the snapshot preparer's thread and returns when it has run: how the
    /// real-time profile reaches that thread. At set-up only (no snapshot being prepared).
    pub fn run_on_preparer(&self, f: Box<dyn FnOnce() + Send>) {
        debug_assert!(self.preparing.is_none(), "between preparations only");
        self.preparer.call(f)
    }

    /// The worker threads.
    pub fn workers(&self) -> usize {
        self.pool.workers()
    }
}

/// A replanned route, ready to be written into a loaned [`ReplanUpdate`].
pub struct UpdateSource<'a> {
    slot: &'a Slot,
    snapshot_sequence: u64,
    snapshot_received_ns: u64,
    stale: bool,
}

impl UpdateSource<'_> {
    /// Writes every field but `published_ns` (the publisher stamps it).
    pub fn fill(&self, u: &mut ReplanUpdate) {
        let s = self.slot;
        u.route_id = s.route_id;
        u.client_id = s.client_id;
        u.snapshot_sequence = self.snapshot_sequence;
        u.old_arrival_s = s.old_arrival;
        u.snapshot_received_ns = self.snapshot_received_ns;
        u.flags = if self.stale { flags::STALE } else { 0 };
        match s.outcome {
            Outcome::Changed { path_changed } => {
                u.status = status::OK;
                u.new_arrival_s = s.arrival();
                if path_changed {
                    u.flags |= flags::PATH_CHANGED;
                }
                u.path.set(&s.path);
            }
            Outcome::Finished => {
                u.status = status::OK;
                u.new_arrival_s = s.arrival();
                u.flags |= flags::FINISHED;
                u.path.set(&[]);
            }
            Outcome::Failed | Outcome::Unchanged => {
                u.status = status::UNREACHABLE;
                u.new_arrival_s = f64::NAN;
                u.flags |= flags::FINISHED;
                u.path.set(&[]);
            }
        }
    }

    /// The tracked route's id (the request's `request_id`).
    pub fn route_id(&self) -> u64 {
        self.slot.route_id
    }
}

#[cfg(test)]
#[path = "core_tests.rs"]
mod tests;
