//! The snapshot in use: the held sample plus its [`PreparedSnapshot`], kept together.

use tdroute_common::SnapshotView;

use super::holder::SnapshotHolder;
use crate::{PreparedBuffers, PreparedSnapshot, RoutingNetwork};

/// The accepted snapshot and its preparation. The preparation borrows the holder's bytes; the
/// borrow is erased to `'n` inside and only handed out for as long as `&self`, and the
/// preparation is dropped before the holder (field order, and `into_parts`).
pub struct Current<'n, H: SnapshotHolder> {
    // Declared first: dropped before `holder`.
    prepared: PreparedSnapshot<'n>,
    holder: H,
    /// Its `t0_s`: "now" on the simulation clock for requests that depart now.
    pub t0_s: f64,
    pub sequence: u64,
    pub received_ns: u64,
}

impl<'n, H: SnapshotHolder> Current<'n, H> {
    /// `holder` must be validated for `rn`'s network. `buf` is recycled for the preparation.
    pub fn new(rn: &'n RoutingNetwork, holder: H, buf: PreparedBuffers) -> Self {
        let view = holder.view();
        // SAFETY: SnapshotHolder guarantees the bytes do not move while `holder` lives; the
        // erased view is only reachable through `&self` (see `prepared`) and dropped first.
        let view: SnapshotView<'n> = unsafe { std::mem::transmute(view) };
        let (t0_s, sequence) = (view.header.t0_s, view.header.sequence);
        let received_ns = holder.received_ns();
        Current {
            prepared: PreparedSnapshot::new_reusing(rn, view, buf),
            holder,
            t0_s,
            sequence,
            received_ns,
        }
    }

    /// The preparation, borrowed no longer than `self` (covariance shortens `'n`).
    pub fn prepared(&self) -> &PreparedSnapshot<'_> {
        &self.prepared
    }

    pub fn view(&self) -> SnapshotView<'_> {
        self.holder.view()
    }

    /// Releases the holder and returns the preparation's buffers for the next snapshot.
    pub fn into_buffers(self) -> PreparedBuffers {
        let Current {
            prepared, holder, ..
        } = self;
        let buf = prepared.into_buffers();
        drop(holder);
        buf
    }
}
