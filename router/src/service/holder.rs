//! Whatever keeps a received snapshot's bytes alive while the router uses it.

use tdroute_common::ipc::SnapshotSample;
use tdroute_common::{Snapshot, SnapshotView};

/// A snapshot the router can hold on to and view in place. The shared-memory sample is the
/// production holder (zero copy: the router reads the predictor's bytes where they were
/// written); an owned [`Snapshot`] lets tests drive the service core without iceoryx2.
///
/// # Safety
/// `view()` must return slices whose addresses do not change while `self` lives, even if
/// `self` is moved: the router keeps a [`tdroute_engine::PreparedSnapshot`] borrowing them next to the
/// holder (see `current.rs`). True for a shared-memory sample (the bytes are in the mapped
/// segment) and for `Snapshot` (the payload is a heap `Vec`, the header is boxed by the impl).
pub unsafe trait SnapshotHolder {
    fn view(&self) -> SnapshotView<'_>;
    /// CLOCK_MONOTONIC (ns) when this process received it.
    fn received_ns(&self) -> u64;
}

// SAFETY: header and payload live in the shared-memory segment, not in the `Sample` struct.
unsafe impl SnapshotHolder for SnapshotSample {
    fn view(&self) -> SnapshotView<'_> {
        SnapshotSample::view(self)
    }
    fn received_ns(&self) -> u64 {
        SnapshotSample::received_ns(self)
    }
}

/// An owned snapshot with its receive time (tests, files).
pub struct OwnedSnapshot {
    snap: Box<Snapshot>,
    received_ns: u64,
}

impl OwnedSnapshot {
    pub fn new(snap: Snapshot, received_ns: u64) -> Self {
        OwnedSnapshot {
            snap: Box::new(snap),
            received_ns,
        }
    }

    /// The same snapshot received at `ns` (benches stamp it when they hand it over).
    pub fn received_at(mut self, ns: u64) -> Self {
        self.received_ns = ns;
        self
    }
}

// SAFETY: the snapshot is boxed, so its header and its payload `Vec` stay put when moved.
unsafe impl SnapshotHolder for OwnedSnapshot {
    fn view(&self) -> SnapshotView<'_> {
        self.snap.view()
    }
    fn received_ns(&self) -> u64 {
        self.received_ns
    }
}
