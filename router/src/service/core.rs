//! The router's state and its reactions, independent of the transport: accept or reject a
//! snapshot (then replan), answer a route request, fill a status. The event loop
//! (`event_loop.rs`) feeds it from iceoryx2; tests feed it directly.
//!
//! After warm-up none of these functions allocates (shown by `tests/service_alloc.rs`): every
//! buffer (active-route slots, search state, the slot-major snapshot copy, histograms) is
//! allocated at start or recycled.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use tdroute_common::clock::{elapsed_ns, now_ns};
use tdroute_common::snapshot::{Expected, Reason};
use tdroute_common::wire::response::{flags, status};
use tdroute_common::wire::status::stage;
use tdroute_common::wire::{
    ReplanUpdate, RouteRequest, RouteResponse, RouterStatus, MAX_PATH_NODES,
};

use super::active::{ActiveRoutes, Cancelled, Outcome, Slot};
use super::config::ServiceConfig;
use super::current::Current;
use super::holder::SnapshotHolder;
use super::pool::WorkerPool;
use super::stats::Stats;
use crate::{Mode, Route, RouteError, Router, RoutingNetwork};

/// Routes handed to a worker at a time while replanning.
const CHUNK: usize = 8;

/// One worker's search engine and result buffer.
struct Worker {
    router: Router,
    route: Route,
}

impl Worker {
    fn new(rn: &RoutingNetwork) -> Self {
        let mut route = Route::default();
        route.path.reserve(MAX_PATH_NODES * 2);
        route.arcs.reserve(MAX_PATH_NODES * 2);
        route.entry_times.reserve(MAX_PATH_NODES * 2);
        Worker {
            router: Router::new(rn),
            route,
        }
    }
}

/// What happened to an incoming snapshot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SnapshotOutcome {
    Accepted {
        updates: usize,
        deadline_missed: bool,
    },
    Rejected(Reason),
}

/// The router without its transport.
pub struct RouterCore<'n, H: SnapshotHolder> {
    rn: &'n RoutingNetwork,
    expected: Expected,
    cfg: ServiceConfig,
    current: Option<Current<'n, H>>,
    spare: crate::PreparedBuffers,
    workers: Vec<Mutex<Worker>>,
    pool: WorkerPool,
    active: ActiveRoutes,
    pub stats: Stats,
    stale: bool,
    /// Transport port of the request being answered (see `handle_request_from`).
    origin: u128,
}

impl<'n, H: SnapshotHolder> RouterCore<'n, H> {
    /// Allocates everything: `cfg.capacity` slots, `cfg.threads` workers (threads spawned now).
    pub fn new(rn: &'n RoutingNetwork, cfg: ServiceConfig) -> Self {
        let threads = cfg.threads.max(1);
        RouterCore {
            rn,
            expected: Expected::of(rn.network()),
            cfg,
            current: None,
            spare: crate::PreparedBuffers::default(),
            workers: (0..threads).map(|_| Mutex::new(Worker::new(rn))).collect(),
            pool: WorkerPool::new(threads),
            active: ActiveRoutes::new(cfg.capacity),
            stats: Stats::new(),
            stale: false,
            origin: 0,
        }
    }

    pub fn config(&self) -> &ServiceConfig {
        &self.cfg
    }
    pub fn has_snapshot(&self) -> bool {
        self.current.is_some()
    }
    pub fn snapshot_sequence(&self) -> u64 {
        self.current.as_ref().map_or(0, |c| c.sequence)
    }
    pub fn active_routes(&self) -> usize {
        self.active.len()
    }
    pub fn is_stale(&self) -> bool {
        self.stale
    }

    /// Re-evaluates staleness at `now`; returns true if the snapshot just turned stale.
    pub fn tick(&mut self, now: u64) -> bool {
        let stale = match &self.current {
            Some(c) => elapsed_ns(c.received_ns, now) > self.cfg.stale_ns(),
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
        let c = self.current.as_ref()?;
        let age = elapsed_ns(c.received_ns, now);
        (!self.stale).then(|| self.cfg.stale_ns().saturating_sub(age) + 1)
    }

    /// Validates `holder`; if good, makes it current (the previous one is released), replans
    /// every active route and calls `publish` for each update (the transport loans, fills
    /// with [`UpdateSource::fill`] and sends). `publish` returns false if sending failed.
    pub fn handle_snapshot(
        &mut self,
        holder: H,
        mut publish: impl FnMut(&UpdateSource) -> bool,
    ) -> SnapshotOutcome {
        let received = holder.received_ns();
        let header = *holder.view().header;
        self.stats.record(
            stage::SNAPSHOT_TRANSPORT,
            elapsed_ns(header.producer_timestamp_ns, received),
        );
        if let Err(e) = holder.view().validate(&self.expected) {
            let r = e.reason();
            self.stats.reject(r);
            return SnapshotOutcome::Rejected(r);
        }
        self.stats
            .record(stage::SNAPSHOT_VALIDATE, elapsed_ns(received, now_ns()));
        self.stats.accepted += 1;
        let buf = match self.current.take() {
            Some(old) => old.into_buffers(),
            None => std::mem::take(&mut self.spare),
        };
        let cur = self.current.insert(Current::new(self.rn, holder, buf));
        self.stale = false;

        // Replan every slot on all workers.
        let (prep, t0) = (cur.prepared(), cur.t0_s);
        let (slots, workers) = (&self.active.slots, &self.workers);
        let next = AtomicUsize::new(0);
        if !self.active.is_empty() {
            self.pool.run(&|w| {
                let mut wk = workers[w].lock().unwrap_or_else(|e| e.into_inner());
                let Worker { router, route } = &mut *wk;
                loop {
                    let i = next.fetch_add(CHUNK, Ordering::Relaxed);
                    if i >= slots.len() {
                        break;
                    }
                    for s in &slots[i..(i + CHUNK).min(slots.len())] {
                        let mut s = s.lock().unwrap_or_else(|e| e.into_inner());
                        s.replan(prep, t0, router, route);
                    }
                }
            });
        }
        // Publish on this thread (ports are single-threaded), free finished slots.
        let (seq, stale) = (cur.sequence, false);
        let mut updates = 0;
        for i in 0..self.active.slots.len() {
            let outcome = {
                let s = self.active.slots[i]
                    .get_mut()
                    .unwrap_or_else(|e| e.into_inner());
                if !s.used || s.outcome == Outcome::Unchanged {
                    continue;
                }
                let src = UpdateSource {
                    slot: s,
                    snapshot_sequence: seq,
                    snapshot_received_ns: received,
                    stale,
                };
                if publish(&src) {
                    self.stats.updates_published += 1;
                    updates += 1;
                } else {
                    self.stats.publish_failures += 1;
                }
                s.outcome
            };
            if matches!(outcome, Outcome::Finished | Outcome::Failed) {
                self.active.remove(i);
                self.stats.routes_finished += 1;
            }
        }
        let took = elapsed_ns(received, now_ns());
        self.stats.record(stage::REPLAN, took);
        let missed = took > self.cfg.deadline.as_nanos() as u64;
        if missed {
            self.stats.deadline_misses += 1;
        }
        SnapshotOutcome::Accepted {
            updates,
            deadline_missed: missed,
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
        self.origin = origin;
        out.reset_for(req, status::OK);
        out.router_received_ns = received_ns;
        if req.client_send_ns != 0 {
            self.stats.record(
                stage::REQUEST_TRANSPORT,
                elapsed_ns(req.client_send_ns, received_ns),
            );
        }
        out.status = self.answer(req, out);
        self.stats.requests_answered += 1;
        if out.status != status::OK {
            self.stats.requests_failed += 1;
        }
        out.router_answered_ns = now_ns();
    }

    fn answer(&mut self, req: &RouteRequest, out: &mut RouteResponse) -> u32 {
        if req.check_fields().is_err() {
            return status::BAD_REQUEST;
        }
        if req.cancels() {
            return self.cancel(req.request_id, req.client_id);
        }
        let Some(cur) = &self.current else {
            return status::NO_SNAPSHOT;
        };
        if self.stale {
            out.flags |= flags::STALE;
        }
        out.snapshot_sequence = cur.sequence;
        if req.keep_active() && self.active.is_full() {
            return status::CAPACITY_FULL;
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
        let mut wk = self.workers[0].lock().unwrap_or_else(|e| e.into_inner());
        let Worker { router, route } = &mut *wk;
        let t = now_ns();
        let r = router.route(cur.prepared(), req.from, req.to, depart, mode, route);
        out.compute_ns = elapsed_ns(t, now_ns());
        self.stats
            .record(stage::ROUTE_COMPUTE, out.compute_ns.max(1));
        match r {
            Err(RouteError::UnknownNode(_)) => return status::UNKNOWN_NODE,
            Err(RouteError::Unreachable) => return status::UNREACHABLE,
            Ok(()) => {}
        }
        out.arrival_s = route.arrival;
        out.travel_time_s = route.planned_travel_time.unwrap_or(route.travel_time);
        if out.path.set(&route.path) {
            out.flags |= flags::PATH_TRUNCATED;
        }
        if req.keep_active() {
            if route.path.len() > MAX_PATH_NODES {
                return status::PATH_TOO_LONG;
            }
            let inserted =
                self.active
                    .insert_from(req.request_id, req.client_id, self.origin, route);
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
        match &self.current {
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

    pub fn route_id(&self) -> u64 {
        self.slot.route_id
    }
}
