//! Time-dependent evaluation of one arc entered at time `t` (DESIGN.md section 4).
//!
//! The search core only asks an [`ArcCost`] "when do I leave this arc if I enter it at `t`?", so
//! the three modes share one Dijkstra loop and differ only here and in the policy.

use tdroute_common::SnapshotView;

/// Arrival time at the head of `arc` when entering it at `t`.
pub trait ArcCost {
    fn arrival(&self, arc: usize, t: f64) -> f64;
}

/// `paper`: the weight of the entry slot, held for the whole arc (a step function, not FIFO).
#[inline]
pub fn paper_arrival(snap: &SnapshotView, arc: usize, t: f64) -> f64 {
    t + snap.profile(arc)[snap.slot_of(t)] as f64
}

/// `fifo`: speed integration (Ichoua, Gendreau, Potvin 2003). While in slot `k` the vehicle
/// covers `1 / tt[k]` of the arc per second; crossing a slot boundary changes its speed. The
/// result is strictly increasing in `t`, so label-setting Dijkstra is exact.
#[inline]
pub fn fifo_arrival(snap: &SnapshotView, arc: usize, t: f64) -> f64 {
    let p = snap.profile(arc);
    let mut k = snap.slot_of(t);
    let mut t = t;
    let mut rem = 1.0f64;
    while k + 1 < p.len() {
        let end = snap.slot_end(k);
        let tt = p[k] as f64;
        if t + rem * tt > end {
            rem -= (end - t) / tt;
            t = end;
            k += 1;
        } else {
            break;
        }
    }
    t + rem * p[k] as f64
}

/// Arc evaluation of `paper` mode.
pub struct PaperCost<'a>(pub SnapshotView<'a>);
impl ArcCost for PaperCost<'_> {
    #[inline]
    fn arrival(&self, arc: usize, t: f64) -> f64 {
        paper_arrival(&self.0, arc, t)
    }
}

/// Arc evaluation of `fifo` mode.
pub struct FifoCost<'a>(pub SnapshotView<'a>);
impl ArcCost for FifoCost<'_> {
    #[inline]
    fn arrival(&self, arc: usize, t: f64) -> f64 {
        let a = fifo_arrival(&self.0, arc, t);
        debug_assert!(
            fifo_arrival(&self.0, arc, t + 1.0) >= a - 1e-9 * a.abs().max(1.0),
            "FIFO violated on arc {arc} at {t}"
        );
        a
    }
}

/// Arc evaluation of `static` mode: the weight of one fixed slot (the departure's), as time
/// independent cost.
pub struct StaticCost<'a> {
    pub snap: SnapshotView<'a>,
    pub slot: usize,
}
impl ArcCost for StaticCost<'_> {
    #[inline]
    fn arrival(&self, arc: usize, t: f64) -> f64 {
        t + self.snap.profile(arc)[self.slot] as f64
    }
}
