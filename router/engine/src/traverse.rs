//! Traversal: the arrival at the end of a fixed arc sequence entered at a departure, each arc
//! entered when the one before is left. How a route chosen one way is judged another way (e.g.
//! the paper-mode route traversed under fifo evaluation, so it can be compared with the exact
//! fifo route on equal terms; the static route's *realized* time is its path traversed under
//! fifo). These are the reference versions on a snapshot's absolute clock: the fifo one lives in
//! common (the predictor's probe uses it too), and tests check them against the search's own
//! (`cost.rs`). A route with its per-arc times is [`crate::PreparedSnapshot::replay`]'s.

use tdroute_common::{ArcId, SnapshotView};

pub use tdroute_common::traverse::traverse_fifo;

use crate::cost::{paper_arrival, RelativeView};

/// Like [`traverse_fifo`] with the paper's step evaluation (the weight at the entry time held
/// for the whole arc), for comparing the paper's Algorithm 1 with what its path takes.
pub fn traverse_paper(snap: &SnapshotView, arcs: &[ArcId], depart: f64) -> f64 {
    let (view, t0) = (RelativeView::of(snap), snap.header.t0_s);
    let arrival = arcs
        .iter()
        .fold(depart - t0, |t, &a| paper_arrival(&view, a as usize, t));
    t0 + arrival
}
