//! The snapshot in use: the held sample and its [`PreparedSnapshot`], kept together.
//!
//! The preparation sits in a shared read-write cell because two threads read it at once while a
//! replanning pass runs: the replanning workers (the pass) and the event-loop thread (route
//! requests answered meanwhile, on the same snapshot). It is replaced only between passes
//! (`install` takes the write lock, which no one contends then).

use std::sync::{Arc, RwLock, RwLockReadGuard};

use tdroute_common::SnapshotView;

use super::holder::SnapshotHolder;
use tdroute_engine::{Parallel, PreparedBuffers, PreparedSnapshot, RoutingNetwork};

/// The preparation of the held snapshot, shared with the replanning workers. Its `'n` is
/// partly nominal: the view inside borrows the holder kept in [`Current`], which clears the
/// cell before it releases the holder.
pub type SharedPrepared<'n> = Arc<RwLock<Option<PreparedSnapshot<'n>>>>;

/// What is known of the held snapshot without looking at its bytes.
#[derive(Debug, Clone, Copy)]
pub struct Meta {
    /// Its `t0_s`: "now" on the simulation clock for requests that depart now.
    pub t0_s: f64,
    pub sequence: u64,
    pub received_ns: u64,
}

/// The accepted snapshot (if any) and its preparation.
pub struct Current<'n, H: SnapshotHolder> {
    rn: &'n RoutingNetwork,
    prepared: SharedPrepared<'n>,
    /// The buffers of the previous preparation, recycled by the next.
    spare: PreparedBuffers,
    held: Option<(H, Meta)>,
}

impl<'n, H: SnapshotHolder> Current<'n, H> {
    pub fn new(rn: &'n RoutingNetwork) -> Self {
        Current {
            rn,
            prepared: Arc::new(RwLock::new(None)),
            spare: PreparedBuffers::default(),
            held: None,
        }
    }

    /// The cell the replanning workers read (a clone of the handle, taken once at start).
    pub fn shared(&self) -> SharedPrepared<'n> {
        self.prepared.clone()
    }

    pub fn meta(&self) -> Option<&Meta> {
        self.held.as_ref().map(|(_, m)| m)
    }

    /// The preparation of the held snapshot, borrowed no longer than `self` (covariance
    /// shortens `'n`). `None` before the first snapshot.
    pub fn read(&self) -> RwLockReadGuard<'_, Option<PreparedSnapshot<'_>>> {
        self.prepared.read().unwrap_or_else(|e| e.into_inner())
    }

    pub fn view(&self) -> Option<SnapshotView<'_>> {
        self.held.as_ref().map(|(h, _)| h.view())
    }

    /// Makes `holder` (validated for `rn`'s network) current; the previous one is released.
    /// Blocks while a reader holds the cell: call it only when no replanning pass runs.
    /// The preparation's parallel parts run on `par` (the replanning pool, idle then).
    pub fn install(&mut self, holder: H, par: &dyn Parallel) {
        let mut cell = self.prepared.write().unwrap_or_else(|e| e.into_inner());
        // The old preparation borrows the old holder: drop it first.
        if let Some(old) = cell.take() {
            self.spare = old.into_buffers();
        }
        drop(self.held.take());
        let view = holder.view();
        // SAFETY: SnapshotHolder guarantees the bytes do not move while `holder` lives; the
        // holder is kept in `self.held` until the preparation is dropped (above, and in Drop).
        let view: SnapshotView<'n> = unsafe { std::mem::transmute(view) };
        let meta = Meta {
            t0_s: view.header.t0_s,
            sequence: view.header.sequence,
            received_ns: holder.received_ns(),
        };
        let buf = std::mem::take(&mut self.spare);
        *cell = Some(PreparedSnapshot::new_parallel(self.rn, view, buf, par));
        drop(cell);
        self.held = Some((holder, meta));
    }
}

impl<H: SnapshotHolder> Drop for Current<'_, H> {
    fn drop(&mut self) {
        // The preparation before the holder it borrows (a worker's clone of the cell may
        // outlive us, but then it holds `None`).
        self.prepared
            .write()
            .unwrap_or_else(|e| e.into_inner())
            .take();
    }
}
