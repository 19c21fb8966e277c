//! Whatever keeps a received snapshot's bytes alive while the router uses it.

use tdroute_common::ipc::SnapshotSample;
use tdroute_common::snapshot::SnapshotSource;
use tdroute_common::{Snapshot, SnapshotView};

/// A snapshot the router can hold on to and view in place: the shared-memory sample in
/// production (zero copy: the router reads the predictor's bytes where they were written), an
/// owned [`Snapshot`] for tests and benches ([`OwnedSnapshot`]).
///
/// Safe to implement: the router shares a holder with its replanning workers in an `Arc` (so
/// it must be `Send + Sync + 'static`) and views it whenever it needs the bytes; it never
/// keeps a borrow of it beyond that, so nothing relies on where the bytes are.
pub trait SnapshotHolder: SnapshotSource + Send + Sync + 'static {
    /// CLOCK_MONOTONIC (ns) when this process received it.
    fn received_ns(&self) -> u64;
}

impl SnapshotHolder for SnapshotSample {
    fn received_ns(&self) -> u64 {
        SnapshotSample::received_ns(self)
    }
}

/// An owned snapshot with its receive time (tests, files).
#[derive(Debug, Clone)]
pub struct OwnedSnapshot {
    snap: Snapshot,
    received_ns: u64,
}

impl OwnedSnapshot {
    /// `snap`, received at `received_ns` (CLOCK_MONOTONIC).
    pub fn new(snap: Snapshot, received_ns: u64) -> Self {
        OwnedSnapshot { snap, received_ns }
    }

    /// The same snapshot received at `ns` (benches stamp it when they hand it over).
    pub fn received_at(mut self, ns: u64) -> Self {
        self.received_ns = ns;
        self
    }

    /// The snapshot.
    pub fn snapshot(&self) -> &Snapshot {
        &self.snap
    }
}

impl SnapshotSource for OwnedSnapshot {
    fn view(&self) -> SnapshotView<'_> {
        self.snap.view()
    }
}

impl SnapshotHolder for OwnedSnapshot {
    fn received_ns(&self) -> u64 {
        self.received_ns
    }
}
