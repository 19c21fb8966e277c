//! Traversing a fixed arc sequence through a snapshot (the arrival at its end, each arc entered
//! when the one before is left) with the fifo (speed-integration) evaluation of docs/ROUTING.md.
//! The router has its own fast evaluation inside the search; this reference version is here
//! because the predictor needs it too (its `probe` traverses chosen routes in independent
//! traffic runs) and the two crates share nothing but common. Tests in the router check that
//! both agree.

use crate::{ArcId, SnapshotView};

/// Arrival at the head of `arc` when entering it at `t`: while in slot `k` the vehicle covers
/// `1 / tt[k]` of the arc per second; beyond the last slot its value holds. Values are read
/// under the snapshot's read rule ([`SnapshotView::arc`]), as the router reads them.
pub fn fifo_arrival(snap: &SnapshotView, arc: usize, t: f64) -> f64 {
    let p = snap.arc(arc);
    let n = snap.n_slots();
    let mut k = snap.slot_of(t);
    let mut t = t;
    let mut rem = 1.0f64;
    while k + 1 < n {
        let end = snap.slot_end(k);
        let tt = p.get(k) as f64;
        if t + rem * tt > end {
            rem -= (end - t) / tt;
            t = end;
            k += 1;
        } else {
            break;
        }
    }
    t + rem * p.get(k) as f64
}

/// Arrival after entering `arcs` one after the other from `depart`, each under [`fifo_arrival`].
pub fn traverse_fifo(snap: &SnapshotView, arcs: &[ArcId], depart: f64) -> f64 {
    arcs.iter()
        .fold(depart, |t, &a| fifo_arrival(snap, a as usize, t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Snapshot;

    #[test]
    fn speed_changes_at_slot_boundaries() {
        // One arc, slots of 10 s: 20 s to cross in slot 0, 5 s in slot 1 and after.
        let mut s = Snapshot::filled(0, 1, 2, 0.0, 10.0, 20.0);
        s.tt[1] = 5.0;
        s.seal();
        let v = s.view();
        // Enter at 0: half the arc by t = 10, the other half at 1/5 per second: 2.5 s more.
        assert!((fifo_arrival(&v, 0, 0.0) - 12.5).abs() < 1e-12);
        // Enter at 10: 5 s.
        assert!((fifo_arrival(&v, 0, 10.0) - 15.0).abs() < 1e-12);
        // FIFO: later entry, later (or equal) exit.
        let mut last = 0.0;
        for i in 0..200 {
            let a = fifo_arrival(&v, 0, i as f64 * 0.1);
            assert!(a >= last);
            last = a;
        }
        assert!((traverse_fifo(&v, &[0, 0], 0.0) - 17.5).abs() < 1e-12);
    }
}
