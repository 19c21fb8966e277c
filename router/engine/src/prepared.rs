//! Per-snapshot preparation: make the TD-A* potential admissible for this snapshot.

use tdroute_common::SnapshotView;

use crate::core_graph::LastSlot;
use crate::cost::RelativeView;
use crate::horizon::{HorizonBuffers, TargetRow};
use crate::landmarks::{Landmarks, BOUND_SHRINK, DEFAULT_LANDMARKS};
use crate::parallel::{parts, Parallel, Serial, MAX_WORKERS};
use crate::routing_network::LowerBoundSource;
use crate::RoutingNetwork;

/// A snapshot checked against the network's lower bounds, ready for queries.
///
/// With free-flow landmarks the potential is `scale * ALT(v, t)` where
/// `scale = min over arcs and slots of tt / free_flow`. Any fifo (or static) traversal of an arc
/// takes at least its smallest slot value (it is a convex mix of them), hence at least
/// `scale * free_flow`, so the scaled potential is a feasible (consistent) potential for this
/// snapshot. For snapshots that respect free flow `scale >= 1`, which even tightens the bound.
/// The pass over the payload is the only O(arcs x slots) work here (about a ms on cal); the
/// search reads the payload itself in place.
pub struct PreparedSnapshot<'a> {
    pub(crate) rn: &'a RoutingNetwork,
    pub(crate) snap: SnapshotView<'a>,
    pub(crate) scale: f64,
    /// Landmarks of a [`LowerBoundSource::PerSnapshot`] network, built on this snapshot.
    own: Option<Landmarks>,
    /// Per arc: its last-slot value (contiguous, for the chain sums and the core graph).
    last: Vec<f32>,
    /// Per position `j` of the network's chain arcs: the sum of the last-slot values from arc
    /// `j` to the end of its chain, i.e. the time to drive the rest of the chain once past the
    /// start of the last slot (`chains.rs`).
    tail: Vec<f64>,
    /// Landmarks on the last slot's values, for labels past `late_from` (`horizon.rs`).
    late: Option<Landmarks>,
    /// Start of the last slot, relative to the snapshot's start (`cost.rs`): from here on
    /// every arc costs its last-slot value.
    late_from: f64,
    horizon: HorizonBuffers,
    /// Per arc: its smallest value over the slots.
    mins: Vec<f32>,
    /// Per chain: the sum of its arcs' smallest values, a lower bound on driving it whenever
    /// it is entered (the bounded search's pruning test, `search.rs`).
    chain_min: Vec<f64>,
}

/// The per-snapshot buffers of a [`PreparedSnapshot`], handed from one snapshot to the next so
/// a long-running router allocates them once.
#[derive(Debug, Default)]
pub struct PreparedBuffers {
    last: Vec<f32>,
    tail: Vec<f64>,
    horizon: HorizonBuffers,
    mins: Vec<f32>,
    chain_min: Vec<f64>,
}

impl<'a> PreparedSnapshot<'a> {
    /// `snap` must already be validated for `rn`'s network (`SnapshotView::validate`).
    ///
    /// # Panics
    /// If the snapshot's arc count is not the network's (a validated snapshot never is).
    pub fn new(rn: &'a RoutingNetwork, snap: SnapshotView<'a>) -> Self {
        Self::new_reusing(rn, snap, PreparedBuffers::default())
    }

    /// Like [`Self::new`], writing the per-arc tables and the chain sums into `buf` (resized,
    /// reallocated only if too small). A long-running router hands the buffer of the previous
    /// snapshot back ([`Self::into_buffers`]) so accepting a snapshot allocates nothing on
    /// networks with free-flow landmarks (a [`LowerBoundSource::PerSnapshot`] network builds
    /// landmarks per snapshot, which allocates).
    pub fn new_reusing(
        rn: &'a RoutingNetwork,
        snap: SnapshotView<'a>,
        buf: PreparedBuffers,
    ) -> Self {
        Self::new_parallel(rn, snap, buf, &Serial)
    }

    /// Like [`Self::new_reusing`] with the two big parts (the scan of the payload and the
    /// past-the-horizon landmarks' Dijkstra runs) spread over `par`'s workers. Same result.
    pub fn new_parallel(
        rn: &'a RoutingNetwork,
        snap: SnapshotView<'a>,
        buf: PreparedBuffers,
        par: &dyn Parallel,
    ) -> Self {
        let net = rn.network();
        assert_eq!(
            snap.header.n_arcs as usize,
            net.n_arcs(),
            "snapshot for another network"
        );
        let (mut mins, mut last) = (buf.mins, buf.last);
        scan(&snap, &mut mins, &mut last, par);
        let tail = rn.chains.suffix_sums(&last, buf.tail);
        let chain_min = rn.chains.sums(&mins, buf.chain_min);
        let mut horizon = buf.horizon;
        let late = rn.core.has_landmarks().then(|| {
            let ls = LastSlot {
                last: &last,
                tails: &tail,
            };
            crate::horizon::build(rn, ls, &mut horizon, par)
        });
        let late_from = crate::cost::late_from(&RelativeView::of(&snap));
        let (scale, own) = match rn.source {
            LowerBoundSource::FreeFlow => {
                let mut scale = f64::INFINITY;
                for (&lo, &l) in mins.iter().zip(&rn.lower) {
                    scale = scale.min(lo as f64 / l);
                }
                let scale = if scale.is_finite() && scale > 0.0 {
                    scale * BOUND_SHRINK
                } else {
                    0.0
                };
                (scale, None)
            }
            LowerBoundSource::PerSnapshot => {
                let lower: Vec<f64> = mins.iter().map(|&x| x as f64).collect();
                let lm = Landmarks::build(net, &rn.rev, &lower, DEFAULT_LANDMARKS, rn.row.clone());
                (BOUND_SHRINK, Some(lm))
            }
        };
        PreparedSnapshot {
            rn,
            snap,
            scale,
            own,
            last,
            tail,
            late,
            late_from,
            horizon,
            mins,
            chain_min,
        }
    }

    /// Gives back the buffers for [`Self::new_reusing`].
    pub fn into_buffers(self) -> PreparedBuffers {
        let mut horizon = self.horizon;
        if let Some(lm) = self.late {
            horizon.recycle(lm);
        }
        PreparedBuffers {
            last: self.last,
            tail: self.tail,
            horizon,
            mins: self.mins,
            chain_min: self.chain_min,
        }
    }

    /// The snapshot prepared (its absolute clock: `t0_s` is its start).
    pub fn view(&self) -> SnapshotView<'a> {
        self.snap
    }
    /// The network the snapshot was prepared for.
    pub fn routing_network(&self) -> &'a RoutingNetwork {
        self.rn
    }
    /// Factor applied to the landmark bound (see the type's doc).
    pub fn potential_scale(&self) -> f64 {
        self.scale
    }

    /// The past-the-horizon landmarks and the time from which they hold (relative to the
    /// snapshot's start).
    pub(crate) fn late_landmarks(&self) -> Option<(&Landmarks, f64)> {
        self.late.as_ref().map(|lm| (lm, self.late_from))
    }

    /// Interior node `t`'s distances from and to the late landmarks (`horizon::target_row`).
    pub(crate) fn late_target_row(&self, t: u32, out: &mut TargetRow) {
        if let Some(lm) = &self.late {
            let ls = LastSlot {
                last: &self.last,
                tails: &self.tail,
            };
            crate::horizon::target_row(self.rn, ls, lm, t, out);
        }
    }

    /// The chain sums of the last slot (see the field's doc).
    pub(crate) fn chain_tails(&self) -> &[f64] {
        &self.tail
    }

    /// Per chain: the sum of its arcs' smallest values (see the field's doc).
    pub(crate) fn chain_mins(&self) -> &[f64] {
        &self.chain_min
    }

    /// The `fifo` evaluator on this snapshot (on its relative clock, `cost.rs`).
    pub(crate) fn fifo(&self) -> crate::cost::FifoFast<'_> {
        crate::cost::FifoFast {
            view: RelativeView::of(&self.snap),
            late_from: self.late_from,
            last: &self.last,
            tails: &self.tail,
        }
    }

    /// Landmarks built on this snapshot (a [`LowerBoundSource::PerSnapshot`] network's).
    pub(crate) fn own_landmarks(&self) -> Option<&Landmarks> {
        self.own.as_ref()
    }

    pub(crate) fn landmarks(&self) -> Option<&Landmarks> {
        self.own.as_ref().or(self.rn.landmarks.as_ref())
    }
}

/// One pass over the payload (arc-major `[arc][slot]`), the arcs split over the workers:
/// `mins[arc]` gets the arc's smallest value, `last[arc]` its last-slot value.
fn scan(snap: &SnapshotView, mins: &mut Vec<f32>, last: &mut Vec<f32>, par: &dyn Parallel) {
    let (tt, n_slots) = (snap.tt, snap.n_slots());
    let n_arcs = snap.header.n_arcs as usize;
    // Same size as last time for a running router: no reallocation.
    mins.clear();
    mins.resize(n_arcs, f32::INFINITY);
    last.clear();
    last.resize(n_arcs, 0.0);
    let w = par.workers().clamp(1, MAX_WORKERS);
    let a_per = n_arcs.div_ceil(w).max(1);
    let per = parts::<MAX_WORKERS, _>(mins.chunks_mut(a_per).zip(last.chunks_mut(a_per)));
    par.run(&|me| {
        let Some(part) = per.get(me) else { return };
        let mut part = part.lock().unwrap_or_else(|e| e.into_inner());
        let (m, l) = &mut *part;
        let first = me * a_per;
        for (i, (x, y)) in m.iter_mut().zip(l.iter_mut()).enumerate() {
            let p = &tt[(first + i) * n_slots..(first + i + 1) * n_slots];
            // Contiguous per arc, so this vectorises (values are validated: no NaN).
            *x = p
                .iter()
                .fold(f32::INFINITY, |m, &x| if x < m { x } else { m });
            *y = p[n_slots - 1];
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_networks::roads;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::sync::Arc;
    use tdroute_common::Snapshot;

    /// `n` scoped threads per run.
    struct Threads(usize);
    impl Parallel for Threads {
        fn workers(&self) -> usize {
            self.0
        }
        fn run(&self, job: &(dyn Fn(usize) + Sync)) {
            std::thread::scope(|s| {
                for w in 0..self.0 {
                    s.spawn(move || job(w));
                }
            });
        }
    }

    #[test]
    fn parallel_preparation_equals_serial() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for case in 0..60 {
            let net = Arc::new(roads(&mut rng));
            let rn = RoutingNetwork::new(net.clone());
            let n_slots = rng.gen_range(1..9);
            let mut s = Snapshot::filled(net.fingerprint(), net.n_arcs(), n_slots, 0.0, 30.0, 1.0);
            for (a, x) in s.tt.iter_mut().enumerate() {
                *x = net.free_flow_time_s(a / n_slots) * rng.gen_range(0.8..3.0f32);
            }
            s.seal();
            let serial = PreparedSnapshot::new(&rn, s.view());
            // Reused buffers from a bigger worker count, too.
            let mut buf = PreparedBuffers::default();
            for workers in [2, 3, 5, 1] {
                let p = PreparedSnapshot::new_parallel(&rn, s.view(), buf, &Threads(workers));
                assert_eq!(p.last, serial.last, "case {case}, {workers} workers");
                assert_eq!(p.mins, serial.mins, "case {case}");
                assert_eq!(p.scale.to_bits(), serial.scale.to_bits(), "case {case}");
                assert_eq!(p.tail, serial.tail, "case {case}");
                match (&p.late, &serial.late) {
                    (Some(a), Some(b)) => {
                        assert_eq!(a.nodes, b.nodes);
                        assert_eq!(a.n_rows(), b.n_rows());
                        let stored = (0..net.n_nodes() as u32)
                            .filter(|&v| (rn.row[v as usize] as usize) < a.n_rows());
                        for v in stored {
                            for i in 0..a.k {
                                for fwd in [true, false] {
                                    let (x, y) = (a.distance(v, i, fwd), b.distance(v, i, fwd));
                                    assert_eq!(x.to_bits(), y.to_bits(), "case {case}");
                                }
                            }
                        }
                    }
                    (None, None) => {}
                    _ => panic!("case {case}: landmarks differ"),
                }
                buf = p.into_buffers();
            }
        }
    }
}
