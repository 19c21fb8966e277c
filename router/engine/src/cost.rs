//! Arc cost: the time-dependent evaluation of one arc entered at time `t` (docs/ROUTING.md), and
//! the traversal of a fixed arc sequence under it.
//!
//! The search core only asks an [`ArcCost`] "when do I leave this arc if I enter it at `t`?", so
//! the three modes share one Dijkstra loop and differ only here and in the policy.
//!
//! **Relative clock.** Every time here is counted from the snapshot's start `t0_s`
//! ([`RelativeView`]): the search subtracts `t0_s` from a departure on entry and adds it back
//! to the times it reports (docs/ROUTING.md, "Departure range"). Slot boundaries are then exact
//! multiples of the slot length, and the precision of a travel time depends on how far the
//! departure is from the snapshot, not on the absolute clock.

use tdroute_common::snapshot::ArcValues;
use tdroute_common::SnapshotView;

/// A snapshot's payload on the snapshot's own clock: time 0 is its start `t0_s`, slot `k` runs
/// from `k * slot_s` to `(k + 1) * slot_s`, and beyond the last slot its value holds. Every
/// evaluation of this module and the search itself run on this clock (see the module doc).
///
/// Values are read only through [`Self::arc`], under the snapshot contract's read rule
/// (`tdroute_common::snapshot::ArcValues`, docs/WIRE.md): never below the arc's published
/// minimum, never infinite, the last slot from the published last values. So the lower
/// bounds a preparation builds from the minima hold for every value a search reads, whatever
/// the bulk of the payload holds (docs/ROUTING.md, "Per-snapshot preparation").
#[derive(Debug, Clone, Copy)]
pub struct RelativeView<'a> {
    tt: &'a [f32],
    mins: &'a [f32],
    lasts: &'a [f32],
    /// As the header has it: a `u32` bounds `arc * n_slots` (arcs are `u32` too), so the
    /// compiler knows a profile's range cannot overflow and drops that check from every lookup.
    n_slots: u32,
    slot_s: f64,
}

impl<'a> RelativeView<'a> {
    /// The payload of `view` (a validated snapshot: at least one slot, a positive slot length,
    /// the summaries present).
    #[inline]
    pub fn of(view: &SnapshotView<'a>) -> Self {
        RelativeView {
            tt: view.tt,
            mins: view.mins(),
            lasts: view.lasts(),
            n_slots: view.header.n_slots,
            slot_s: view.header.slot_s,
        }
    }

    /// Slots per arc.
    #[inline]
    pub fn n_slots(&self) -> usize {
        self.n_slots as usize
    }

    /// One arc's values under the read rule.
    ///
    /// # Panics
    /// If `arc` is not an arc of the snapshot's network.
    #[inline(always)]
    pub fn arc(&self, arc: usize) -> ArcValues<'a> {
        let k = self.n_slots();
        let start = arc * k;
        ArcValues::new(
            &self.tt[start..start + k - 1],
            self.mins[arc],
            self.lasts[arc],
        )
    }

    /// End of slot `k` (s after the snapshot's start).
    #[inline(always)]
    pub fn slot_end(&self, k: usize) -> f64 {
        (k as f64 + 1.0) * self.slot_s
    }
}

/// Arrival time at the head of `arc` when entering it at `t`, on the relative clock of the
/// snapshot it evaluates ([`RelativeView`]).
pub trait ArcCost {
    /// Arrival at the head of `arc` entered at `t`.
    fn arrival(&self, arc: usize, t: f64) -> f64;

    /// `Some((from, tails))` if for every entry time `t >= from` each arc costs a fixed `w[arc]`
    /// (`arrival(arc, t) = t + w[arc]`, up to rounding), with `tails` the chain suffix sums of
    /// those `w` (`chains.rs`): a chain entered past `from` is crossed in one addition.
    #[inline]
    fn static_tail(&self) -> Option<(f64, &[f64])> {
        None
    }

    /// A hint that `arrival` of each of `arcs` follows soon, at times a little after `t`: an
    /// evaluator that reads memory may start loading it. A chain's (or a path's) arcs are known
    /// before they are driven, but each arc's entry time waits for the one before, so without
    /// the hint their cache misses come one after another (on cal this made routes about 9 %
    /// faster).
    #[inline]
    fn prefetch(&self, _arcs: &[u32], _t: f64) {}

    /// [`Self::arrival`] for the next arc of a sequence (a chain, a path): `slot` carries,
    /// from one call to the next, the slot the previous arc ended in, which is most often the
    /// slot of this entry time, so an evaluator may skip looking it up. Same result.
    #[inline]
    fn arrival_seq(&self, arc: usize, t: f64, _slot: &mut usize) -> f64 {
        self.arrival(arc, t)
    }
}

/// Traverses `arcs` one after the other from `t` under `cost`, calling `entered` with each
/// arc's entry time; returns the arrival. The next eight arcs' lines are prefetched while eight
/// are evaluated, and the slot is carried from arc to arc. The search's fast counterpart of the
/// reference [`crate::traverse`] functions.
#[inline]
pub(crate) fn traverse<C: ArcCost>(
    cost: &C,
    arcs: &[u32],
    t: f64,
    mut entered: impl FnMut(f64),
) -> f64 {
    let (mut t, mut k) = (t, 0);
    let mut ahead = arcs.chunks(8).skip(1);
    for eight in arcs.chunks(8) {
        cost.prefetch(ahead.next().unwrap_or(&[]), t);
        for &a in eight {
            entered(t);
            t = cost.arrival_seq(a as usize, t, &mut k);
        }
    }
    t
}

/// `paper`: the weight of the entry slot, held for the whole arc (a step function, not FIFO).
#[inline]
pub fn paper_arrival(snap: &RelativeView, arc: usize, t: f64) -> f64 {
    t + snap.arc(arc).get(slot_of(snap, t)) as f64
}

/// `fifo`: speed integration (Ichoua, Gendreau, Potvin 2003). While in slot `k` the vehicle
/// covers `1 / tt[k]` of the arc per second; crossing a slot boundary changes its speed. The
/// result is strictly increasing in `t`, so label-setting Dijkstra is exact.
#[inline]
pub fn fifo_arrival(snap: &RelativeView, arc: usize, t: f64) -> f64 {
    let p = snap.arc(arc);
    integrate(snap, t, |k| p.get(k))
}

/// The speed-integration loop (docs/ROUTING.md, "One loop, three modes") over any storage of one arc's slot values
/// (`tt(k)` is the arc's value in slot `k`).
#[inline(always)]
pub fn integrate(snap: &RelativeView, t: f64, tt: impl Fn(usize) -> f32) -> f64 {
    integrate_from(snap, t, slot_of(snap, t), tt).0
}

/// [`integrate`] from slot `k`, which must be `slot_of(snap, t)`; also returns the slot the
/// vehicle is in when it leaves the arc (the last one the loop reached).
#[inline(always)]
pub fn integrate_from(
    snap: &RelativeView,
    t: f64,
    k: usize,
    tt: impl Fn(usize) -> f32,
) -> (f64, usize) {
    debug_assert_eq!(k, slot_of(snap, t));
    let n = snap.n_slots();
    let mut k = k;
    let mut t = t;
    let mut rem = 1.0f64;
    while k + 1 < n {
        let end = snap.slot_end(k);
        let x = tt(k) as f64;
        if t + rem * x > end {
            rem -= (end - t) / x;
            t = end;
            k += 1;
        } else {
            break;
        }
    }
    (t + rem * tt(k) as f64, k)
}

/// [`slot_of`] given a guess `k`: `k` itself when `t` lies inside slot `k` by more than any
/// rounding of the lookup's division (then the division gives `k` as well), else the lookup.
/// The margin is relative to the magnitudes involved, so huge times just fall back.
#[inline(always)]
pub fn slot_near(snap: &RelativeView, t: f64, k: usize) -> usize {
    let n = snap.n_slots();
    let m = 1e-9 * (t.abs() + snap.slot_s);
    let above = k == 0 || t >= snap.slot_end(k - 1) + m;
    let below = k + 1 >= n || t < snap.slot_end(k) - m;
    if k < n && above && below {
        k
    } else {
        slot_of(snap, t)
    }
}

/// Start of the last slot: an arc entered at or after it takes its last-slot value (up to the
/// rounding of [`slot_of`] at the boundary), since beyond the last slot the last value holds.
#[inline]
pub fn late_from(snap: &RelativeView) -> f64 {
    match snap.n_slots() {
        0 | 1 => f64::NEG_INFINITY,
        n => snap.slot_end(n - 2),
    }
}

/// The slot of relative time `t`: exactly what [`SnapshotView::slot_of`] gives for the same
/// instant (both divide its offset from `t0_s` by the slot length), without `f64::floor`,
/// which baseline x86_64 compiles to a libm call: for a positive quotient truncation is the
/// floor, everything else (including NaN) maps to slot 0 in both. Equality is property-tested.
#[inline(always)]
pub fn slot_of(snap: &RelativeView, t: f64) -> usize {
    let q = t / snap.slot_s;
    if q <= 0.0 {
        0
    } else {
        (q as usize).min(snap.n_slots() - 1)
    }
}

/// Fast `fifo` evaluation, on the snapshot's payload in place (arc-major, as published).
///
/// From `late_from` (the start of the last slot) on, an arc costs its last-slot value `last[arc]`
/// whatever the time, so the evaluation is one addition, without the slot lookup's division
/// (which sits on the dependency chain of every arc of a path); `tails` are the chain sums of the
/// same values. This equals [`fifo_arrival`] bit for bit except for an entry time within
/// rounding of `late_from` that the slot lookup puts in the slot before, where it differs in the
/// last bits (the same boundary [`late_from`] names).
///
/// The router used to copy the payload slot-major per snapshot, so that arcs of nearby ids
/// share cache lines per slot. Measured on cal with predictor snapshots it routed no faster
/// (an arc's consecutive slots, which speed integration reads, already share a line), and the
/// 10 MB copy was the largest part of preparing a snapshot, so the search reads the shared
/// sample directly.
pub struct FifoFast<'a> {
    /// The payload evaluated.
    pub view: RelativeView<'a>,
    /// [`late_from`] of `view`.
    pub late_from: f64,
    /// Per arc: its last-slot value.
    pub last: &'a [f32],
    /// The chain suffix sums of `last` (`chains.rs`).
    pub tails: &'a [f64],
}
impl ArcCost for FifoFast<'_> {
    #[inline]
    fn static_tail(&self) -> Option<(f64, &[f64])> {
        Some((self.late_from, self.tails))
    }

    #[inline]
    fn prefetch(&self, arcs: &[u32], t: f64) {
        if t < self.late_from {
            let k = slot_of(&self.view, t);
            for &a in arcs {
                if let Some(v) = self.view.arc(a as usize).address(k) {
                    crate::prefetch::read(v);
                }
            }
        }
    }

    #[inline]
    fn arrival_seq(&self, arc: usize, t: f64, slot: &mut usize) -> f64 {
        if t >= self.late_from {
            return self.arrival(arc, t);
        }
        let k = slot_near(&self.view, t, *slot);
        let p = self.view.arc(arc);
        let (a, end) = integrate_from(&self.view, t, k, |j| p.get(j));
        debug_assert_eq!(a, fifo_arrival(&self.view, arc, t));
        *slot = end;
        a
    }

    #[inline]
    fn arrival(&self, arc: usize, t: f64) -> f64 {
        if t >= self.late_from {
            let a = t + self.last[arc] as f64;
            debug_assert!((a - fifo_arrival(&self.view, arc, t)).abs() <= 1e-9 * a.abs().max(1.0));
            return a;
        }
        let a = fifo_arrival(&self.view, arc, t);
        debug_assert!(
            fifo_arrival(&self.view, arc, t + 1.0) >= a - 1e-9 * a.abs().max(1.0),
            "FIFO violated on arc {arc} at {t}"
        );
        a
    }
}

/// Fast `paper` evaluation (the floor-free slot lookup of [`slot_of`]) on the payload.
pub struct PaperFast<'a>(pub RelativeView<'a>);
impl ArcCost for PaperFast<'_> {
    #[inline]
    fn arrival(&self, arc: usize, t: f64) -> f64 {
        paper_arrival(&self.0, arc, t)
    }
}

/// Fast `static` evaluation: every arc costs its value in slot `slot`, with the chain sums
/// when that slot is the last one (the only slot whose sums a snapshot keeps).
pub struct StaticFast<'a> {
    /// The payload evaluated.
    pub view: RelativeView<'a>,
    /// The departure slot, whose values are the static costs.
    pub slot: usize,
    /// The chain suffix sums of the slot's values, if it is the last slot.
    pub tails: Option<&'a [f64]>,
}
impl ArcCost for StaticFast<'_> {
    #[inline]
    fn arrival(&self, arc: usize, t: f64) -> f64 {
        t + self.view.arc(arc).get(self.slot) as f64
    }

    #[inline]
    fn static_tail(&self) -> Option<(f64, &[f64])> {
        self.tails.map(|tails| (f64::NEG_INFINITY, tails))
    }
}
