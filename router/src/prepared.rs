//! Per-snapshot preparation: make the TD-A* potential admissible for this snapshot.

use tdroute_common::SnapshotView;

use crate::landmarks::{Landmarks, DEFAULT_LANDMARKS};
use crate::routing_network::LowerBoundSource;
use crate::RoutingNetwork;

/// Relative safety margin on the potential against floating-point rounding in the landmark
/// distances and the arc evaluation; it keeps the potential strictly on the admissible side.
const SAFETY: f64 = 1.0 - 1e-9;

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
}

impl<'a> PreparedSnapshot<'a> {
    /// `snap` must already be validated for `rn`'s network (`SnapshotView::validate`).
    ///
    /// # Panics
    /// If the snapshot's arc count is not the network's (a validated snapshot never is).
    pub fn new(rn: &'a RoutingNetwork, snap: SnapshotView<'a>) -> Self {
        Self::new_reusing(rn, snap, Vec::new())
    }

    /// Like [`Self::new`], writing the slot-major copy into `buf` (resized, reallocated only if
    /// its capacity is too small). A long-running router hands the buffer of the previous
    /// snapshot back ([`Self::into_buffer`]) so accepting a snapshot allocates nothing on
    /// networks with free-flow landmarks (a [`LowerBoundSource::PerSnapshot`] network builds
    /// landmarks per snapshot, which allocates).
    pub fn new_reusing(rn: &'a RoutingNetwork, snap: SnapshotView<'a>, buf: Vec<f32>) -> Self {
        let net = rn.network();
        assert_eq!(
            snap.header.n_arcs as usize,
            net.n_arcs(),
            "snapshot for another network"
        );
        let ns = snap.n_slots();
        let min_of = |a: usize| {
            snap.tt[a * ns..a * ns + ns]
                .iter()
                .fold(f64::INFINITY, |m, &x| m.min(x as f64))
        };
        let by_slot = transpose(snap.tt, net.n_arcs(), ns, buf);
        match rn.source {
            LowerBoundSource::FreeFlow => {
                let mut scale = f64::INFINITY;
                for a in 0..net.n_arcs() {
                    scale = scale.min(min_of(a) / rn.lower[a]);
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
                }
            }
            LowerBoundSource::PerSnapshot => {
                let lower: Vec<f64> = (0..net.n_arcs()).map(min_of).collect();
                let lm = Landmarks::build(net, &rn.rev, &lower, DEFAULT_LANDMARKS);
                PreparedSnapshot {
                    rn,
                    snap,
                    scale: SAFETY,
                    own: Some(lm),
                    by_slot,
                }
            }
        }
    }

    /// Gives back the slot-major buffer for [`Self::new_reusing`].
    pub fn into_buffer(self) -> Vec<f32> {
        self.by_slot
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
/// cache.
fn transpose(tt: &[f32], n_arcs: usize, n_slots: usize, mut out: Vec<f32>) -> Vec<f32> {
    out.clear();
    out.resize(tt.len(), 0.0);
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
