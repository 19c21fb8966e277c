//! Driving a given arc sequence through a snapshot: how the time of a route chosen one way is
//! judged another way (e.g. the paper-mode route driven under fifo evaluation, so it can be
//! compared with the exact fifo route on equal terms). The fifo version is the reference one in
//! common (the predictor's probe uses it too); tests check it against the router's own.

use tdroute_common::{ArcId, SnapshotView};

pub use tdroute_common::drive::drive_path;

use crate::eval::paper_arrival;

/// Like [`drive_path`] with the paper's step evaluation (the weight at the entry time held for
/// the whole arc).
pub fn drive_path_paper(snap: &SnapshotView, arcs: &[ArcId], depart: f64) -> f64 {
    arcs.iter()
        .fold(depart, |t, &a| paper_arrival(snap, a as usize, t))
}
