//! What the pool's workers run for the router core: the replanning pass over the tracked
//! routes ([`PassShared`], chunk by chunk) and the block check of the snapshot in use
//! ([`VerifyJob`]), with the search engines they own. The core (`core.rs`) sets them up
//! between passes; `pass.rs` starts them and publishes what they did.

use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use tdroute_common::clock::now_ns;
use tdroute_common::snapshot::SnapshotError;
use tdroute_common::wire::MAX_PATH_NODES;
use tdroute_engine::{Prepared, Route, RoutingNetwork, Searcher};

use super::super::active::{Outcome, Slot};
use super::super::holder::SnapshotHolder;
use super::super::pool::Job;

/// Routes handed to a worker at a time while replanning.
pub(super) const CHUNK: usize = 8;

/// A search engine and its result buffer (one per replanning worker, one for requests).
pub(super) struct Worker {
    pub(super) router: Searcher,
    pub(super) route: Route,
}

/// A route buffer with room for the longest path a slot holds, so filling it never allocates.
pub(super) fn route_buffer() -> Route {
    let mut r = Route::default();
    r.path.reserve(MAX_PATH_NODES * 2);
    r.arcs.reserve(MAX_PATH_NODES * 2);
    r.entry_times.reserve(MAX_PATH_NODES * 2);
    r
}

impl Worker {
    pub(super) fn new(rn: &RoutingNetwork) -> Self {
        Worker {
            router: Searcher::new(rn),
            route: route_buffer(),
        }
    }
}

/// A replanning worker: its engine, and the buffer for a route's old plan driven on the new
/// snapshot (`Slot::replan`).
pub(super) struct Replanner {
    pub(super) engine: Worker,
    pub(super) plan: Route,
}

/// The block check of the snapshot in use, run by the idle workers after its pass: each claims
/// blocks until none are left; the failure in the lowest block is kept.
pub(super) struct VerifyJob<H: SnapshotHolder> {
    /// The snapshot checked (a clone of the current one) while the check runs.
    pub(super) prepared: Mutex<Option<Arc<Prepared<H>>>>,
    pub(super) next: AtomicUsize,
    /// The failing block with the lowest index, and its error.
    pub(super) failed: Mutex<Option<(usize, SnapshotError)>>,
}

impl<H: SnapshotHolder> Job for VerifyJob<H> {
    fn work(&self, _w: usize) {
        let Some(held) = self
            .prepared
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
        else {
            return;
        };
        let view = held.snapshot().view();
        let n = view.n_blocks();
        loop {
            let b = self.next.fetch_add(1, Ordering::Relaxed);
            if b >= n {
                break;
            }
            if let Err(e) = view.check_block(b) {
                let mut f = self.failed.lock().unwrap_or_else(|e| e.into_inner());
                if f.as_ref().is_none_or(|(at, _)| b < *at) {
                    *f = Some((b, e));
                }
            }
        }
    }
}

/// What the replanning workers share with the event-loop thread. Set by the event loop
/// before a pass starts, read-only (or behind the slot locks) while it runs.
pub(super) struct PassShared<H: SnapshotHolder> {
    /// The pass's snapshot and its preparation (a clone of the current one), from the pass's
    /// start to its end; `None` between passes, so the current one is not shared then and the
    /// next install can recycle it.
    pub(super) prepared: Mutex<Option<Arc<Prepared<H>>>>,
    pub(super) slots: Arc<[Mutex<Slot>]>,
    pub(super) workers: Box<[Mutex<Replanner>]>,
    /// Next chunk to claim.
    pub(super) next: AtomicUsize,
    /// Per chunk: the workers are done with it in this pass.
    pub(super) done: Box<[AtomicBool]>,
    /// The pass's routes, most urgent first (slot indices; see `order_by_urgency`): chunk `c`
    /// is `order[c * CHUNK..]`. Written between passes only.
    pub(super) order: Box<[AtomicU32]>,
    /// Entries of `order` in this pass (its chunks: `div_ceil(CHUNK)`).
    pub(super) n_routes: AtomicUsize,
    /// CLOCK_MONOTONIC ns after which no chunk but the first is taken (0: none): a late pass
    /// publishes what is done and carries the rest (`admission.rs`).
    pub(super) cutoff_ns: AtomicU64,
    pub(super) t0_bits: AtomicU64,
    pub(super) epoch: AtomicU64,
    /// Routes the running (or last) pass replanned.
    pub(super) replanned: AtomicUsize,
    /// When the last worker ran out of chunks (CLOCK_MONOTONIC ns; 0 before).
    pub(super) finished_ns: AtomicU64,
    /// When the first worker began this pass (CLOCK_MONOTONIC ns; `u64::MAX` before): the
    /// threads' wake-up belongs to the pass's fixed part, not to its routes (`admission.rs`).
    pub(super) began_ns: AtomicU64,
}

impl<H: SnapshotHolder> PassShared<H> {
    pub(super) fn prepared(&self) -> MutexGuard<'_, Option<Arc<Prepared<H>>>> {
        self.prepared.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl<H: SnapshotHolder> Job for PassShared<H> {
    fn work(&self, w: usize) {
        self.began_ns.fetch_min(now_ns(), Ordering::Relaxed);
        // Our own clone, for the whole pass: what we read lives as long as we read it.
        let Some(held) = self.prepared().clone() else {
            return;
        };
        let prep = held.get();
        let prep = &prep;
        let t0 = f64::from_bits(self.t0_bits.load(Ordering::Relaxed));
        let epoch = self.epoch.load(Ordering::Relaxed);
        let mut wk = self.workers[w].lock().unwrap_or_else(|e| e.into_inner());
        let Replanner {
            engine: Worker { router, route },
            plan,
        } = &mut *wk;
        let order = &self.order[..self.n_routes.load(Ordering::Relaxed)];
        let n_chunks = order.len().div_ceil(CHUNK);
        let cutoff = self.cutoff_ns.load(Ordering::Relaxed);
        loop {
            let c = self.next.fetch_add(1, Ordering::Relaxed);
            if c >= n_chunks {
                break;
            }
            // Past the cutoff the rest waits for the next pass (the first chunk, the most
            // urgent routes, is always done).
            if c > 0 && cutoff != 0 && now_ns() >= cutoff {
                break;
            }
            for i in order_chunk(order, c) {
                let i = i.load(Ordering::Relaxed) as usize;
                let mut s = self.slots[i].lock().unwrap_or_else(|e| e.into_inner());
                if s.planned_in == epoch {
                    // Tracked during this pass, on this pass's snapshot: a search would only
                    // find the same plan again.
                    s.outcome = Outcome::Unchanged;
                    continue;
                }
                if s.used {
                    self.replanned.fetch_add(1, Ordering::Relaxed);
                }
                s.replan(prep, t0, router, plan, route);
            }
            self.done[c].store(true, Ordering::Release);
        }
        self.finished_ns.fetch_max(now_ns(), Ordering::Relaxed);
    }
}

/// Chunk `c` of `order`; the caller keeps `c` below the pass's chunk count.
pub(super) fn order_chunk<T>(order: &[T], c: usize) -> &[T] {
    let first = (c * CHUNK).min(order.len());
    &order[first..((c + 1) * CHUNK).min(order.len())]
}

/// The pass in flight.
#[derive(Debug, Clone, Copy)]
pub(super) struct Running {
    pub(super) sequence: u64,
    pub(super) received_ns: u64,
    /// Chunks before this one are published.
    pub(super) cursor: usize,
    pub(super) updates: usize,
    /// Workers were started (an empty pass has nothing to run).
    pub(super) started: bool,
    /// When they were started (CLOCK_MONOTONIC ns).
    pub(super) started_ns: u64,
    /// Routes in the pass's order (used slots at its start).
    pub(super) routes: usize,
}
