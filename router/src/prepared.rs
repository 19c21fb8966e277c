//! Per-snapshot preparation: make the TD-A* potential admissible for this snapshot.

use tdroute_common::SnapshotView;

use crate::horizon::HorizonBuffers;
use crate::landmarks::{Landmarks, DEFAULT_LANDMARKS};
use crate::routing_network::LowerBoundSource;
use crate::RoutingNetwork;

/// Relative safety margin on the potential against floating-point rounding in the landmark
/// distances and the arc evaluation; it keeps the potential strictly on the admissible side.
pub(crate) const SAFETY: f64 = 1.0 - 1e-9;

/// A snapshot checked against the network's lower bounds, ready for queries.
///
/// With free-flow landmarks the potential is `scale * ALT(v, t)` where
/// `scale = min over arcs and slots of tt / free_flow`. Any fifo (or static) traversal of an arc
/// takes at least its smallest slot value (it is a convex mix of them), hence at least
/// `scale * free_flow`, so the scaled potential is a feasible (consistent) potential for this
/// snapshot. For snapshots that respect free flow `scale >= 1`, which even tightens the bound.
/// The pass over the payload is the only O(arcs x slots) work here (a few ms on cal).
pub struct PreparedSnapshot<'a> {
    pub(crate) rn: &'a RoutingNetwork,
    pub(crate) snap: SnapshotView<'a>,
    pub(crate) scale: f64,
    /// Landmarks of a [`LowerBoundSource::PerSnapshot`] network, built on this snapshot.
    own: Option<Landmarks>,
    /// The payload slot-major: `by_slot[k * n_arcs + arc]` (see [`crate::eval::SlotMajor`]).
    by_slot: Vec<f32>,
    /// Per position `j` of the network's chain arcs: the sum of the last-slot values from arc
    /// `j` to the end of its chain, i.e. the time to drive the rest of the chain once past the
    /// start of the last slot (`chains.rs`).
    tail: Vec<f64>,
    /// Landmarks on the last slot's values, for labels past `late_from` (`horizon.rs`).
    late: Option<Landmarks>,
    /// Start of the last slot: from here on every arc costs its last-slot value.
    late_from: f64,
    horizon: HorizonBuffers,
    /// Per arc: its smallest value over the slots.
    mins: Vec<f32>,
}

/// The per-snapshot buffers of a [`PreparedSnapshot`], handed from one snapshot to the next so
/// a long-running router allocates them once.
#[derive(Debug, Default)]
pub struct PreparedBuffers {
    by_slot: Vec<f32>,
    tail: Vec<f64>,
    horizon: HorizonBuffers,
    mins: Vec<f32>,
}

impl<'a> PreparedSnapshot<'a> {
    /// `snap` must already be validated for `rn`'s network (`SnapshotView::validate`).
    ///
    /// # Panics
    /// If the snapshot's arc count is not the network's (a validated snapshot never is).
    pub fn new(rn: &'a RoutingNetwork, snap: SnapshotView<'a>) -> Self {
        Self::new_reusing(rn, snap, PreparedBuffers::default())
    }

    /// Like [`Self::new`], writing the slot-major copy and the chain sums into `buf` (resized,
    /// reallocated only if too small). A long-running router hands the buffer of the previous
    /// snapshot back ([`Self::into_buffer`]) so accepting a snapshot allocates nothing on
    /// networks with free-flow landmarks (a [`LowerBoundSource::PerSnapshot`] network builds
    /// landmarks per snapshot, which allocates).
    pub fn new_reusing(
        rn: &'a RoutingNetwork,
        snap: SnapshotView<'a>,
        buf: PreparedBuffers,
    ) -> Self {
        let net = rn.network();
        assert_eq!(
            snap.header.n_arcs as usize,
            net.n_arcs(),
            "snapshot for another network"
        );
        let ns = snap.n_slots();
        let mut mins = buf.mins;
        let by_slot = transpose(snap.tt, net.n_arcs(), ns, buf.by_slot, &mut mins);
        let last = &by_slot[(ns - 1) * net.n_arcs()..];
        let tail = chain_tails(rn, last, buf.tail);
        let mut horizon = buf.horizon;
        let late = rn
            .core
            .has_landmarks()
            .then(|| crate::horizon::build(net, &rn.chains, &rn.core, last, &tail, &mut horizon));
        let late_from = crate::eval::late_from(&snap);
        match rn.source {
            LowerBoundSource::FreeFlow => {
                let mut scale = f64::INFINITY;
                for (&lo, &l) in mins.iter().zip(&rn.lower) {
                    scale = scale.min(lo as f64 / l);
                }
                let scale = if scale.is_finite() && scale > 0.0 {
                    scale * SAFETY
                } else {
                    0.0
                };
                PreparedSnapshot {
                    rn,
                    snap,
                    scale,
                    own: None,
                    by_slot,
                    tail,
                    late,
                    late_from,
                    horizon,
                    mins,
                }
            }
            LowerBoundSource::PerSnapshot => {
                let lower: Vec<f64> = mins.iter().map(|&x| x as f64).collect();
                let lm = Landmarks::build(net, &rn.rev, &lower, DEFAULT_LANDMARKS);
                PreparedSnapshot {
                    rn,
                    snap,
                    scale: SAFETY,
                    own: Some(lm),
                    by_slot,
                    tail,
                    late,
                    late_from,
                    horizon,
                    mins,
                }
            }
        }
    }

    /// Gives back the buffers for [`Self::new_reusing`].
    pub fn into_buffers(self) -> PreparedBuffers {
        let mut horizon = self.horizon;
        if let Some(lm) = self.late {
            horizon.recycle(lm);
        }
        PreparedBuffers {
            by_slot: self.by_slot,
            tail: self.tail,
            horizon,
            mins: self.mins,
        }
    }

    pub fn view(&self) -> SnapshotView<'a> {
        self.snap
    }
    pub fn routing_network(&self) -> &'a RoutingNetwork {
        self.rn
    }
    /// Factor applied to the landmark bound (see the type's doc).
    pub fn potential_scale(&self) -> f64 {
        self.scale
    }

    pub(crate) fn slot_major(&self) -> crate::eval::SlotMajor<'_> {
        crate::eval::SlotMajor {
            view: self.snap,
            by_slot: &self.by_slot,
            n_arcs: self.rn.network().n_arcs(),
        }
    }

    /// The past-the-horizon landmarks and the time from which they hold.
    pub(crate) fn late_landmarks(&self) -> Option<(&Landmarks, f64)> {
        self.late.as_ref().map(|lm| (lm, self.late_from))
    }

    /// The chain sums of the last slot (see the field's doc).
    pub(crate) fn chain_tails(&self) -> &[f64] {
        &self.tail
    }

    /// The weights of slot `k` for every arc, contiguous.
    pub(crate) fn slot_weights(&self, k: usize) -> &[f32] {
        let m = self.rn.network().n_arcs();
        &self.by_slot[k * m..(k + 1) * m]
    }

    pub(crate) fn landmarks(&self) -> Option<&Landmarks> {
        self.own.as_ref().or(self.rn.landmarks.as_ref())
    }
}

/// Arc-major `[arc][slot]` to slot-major `[slot][arc]`, in blocks of arcs so both sides stay in
/// cache; `mins[arc]` gets the arc's smallest value on the way (one pass over the payload).
fn transpose(
    tt: &[f32],
    n_arcs: usize,
    n_slots: usize,
    mut out: Vec<f32>,
    mins: &mut Vec<f32>,
) -> Vec<f32> {
    // Same size as last time for a running router: no zero fill of the whole payload.
    out.resize(tt.len(), 0.0);
    mins.clear();
    // Contiguous per arc, so this vectorises (values are validated: no NaN).
    mins.extend(tt.chunks_exact(n_slots).map(|p| {
        p.iter()
            .fold(f32::INFINITY, |m, &x| if x < m { x } else { m })
    }));
    const B: usize = 64;
    for a0 in (0..n_arcs).step_by(B) {
        let a1 = (a0 + B).min(n_arcs);
        for k in 0..n_slots {
            let row = &mut out[k * n_arcs + a0..k * n_arcs + a1];
            for (i, x) in row.iter_mut().enumerate() {
                *x = tt[(a0 + i) * n_slots + k];
            }
        }
    }
    out
}

/// For each chain arc position, the last-slot time from there to the chain's end, summed from
/// the end (so `tail[j] = last[arc_j] + tail[j + 1]` within a chain).
pub(crate) fn chain_tails(rn: &RoutingNetwork, last: &[f32], mut out: Vec<f64>) -> Vec<f64> {
    let ch = &rn.chains;
    out.clear();
    out.resize(ch.arcs.len(), 0.0);
    for c in 0..ch.len() {
        let (lo, hi) = (ch.first[c] as usize, ch.first[c + 1] as usize);
        let mut sum = 0.0f64;
        for j in (lo..hi).rev() {
            sum += last[ch.arcs[j] as usize] as f64;
            out[j] = sum;
        }
    }
    out
}
