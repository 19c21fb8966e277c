//! Driving a given arc sequence through a snapshot: how the time of a route chosen one way is
//! judged another way (e.g. the paper-mode route driven under fifo evaluation, so it can be
//! compared with the exact fifo route on equal terms).

use tdroute_common::{ArcId, SnapshotView};

use crate::eval::{fifo_arrival, paper_arrival};

/// Arrival time after entering `arcs` one after the other at `depart`, each arc evaluated with
/// speed integration (fifo).
pub fn drive_path(snap: &SnapshotView, arcs: &[ArcId], depart: f64) -> f64 {
    arcs.iter()
        .fold(depart, |t, &a| fifo_arrival(snap, a as usize, t))
}

/// Like [`drive_path`] with the paper's step evaluation (the weight at the entry time held for
/// the whole arc).
pub fn drive_path_paper(snap: &SnapshotView, arcs: &[ArcId], depart: f64) -> f64 {
    arcs.iter()
        .fold(depart, |t, &a| paper_arrival(snap, a as usize, t))
}
