//! Per-snapshot preparation: make the TD-A* potential admissible for this snapshot.

use std::sync::Mutex;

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
    /// Start of the last slot: from here on every arc costs its last-slot value.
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
        let ns = snap.n_slots();
        let (mut mins, mut last) = (buf.mins, buf.last);
        scan(snap.tt, net.n_arcs(), ns, &mut mins, &mut last, par);
        let tail = chain_tails(rn, &last, buf.tail);
        let chain_min = chain_sums(rn, &mins, buf.chain_min);
        let mut horizon = buf.horizon;
        let late = rn.core.has_landmarks().then(|| {
            crate::horizon::build(
                net,
                &rn.chains,
                &rn.core,
                &rn.row,
                &last,
                &tail,
                &mut horizon,
                par,
            )
        });
        let late_from = crate::eval::late_from(&snap);
        let (scale, own) = match rn.source {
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
                (scale, None)
            }
            LowerBoundSource::PerSnapshot => {
                let lower: Vec<f64> = mins.iter().map(|&x| x as f64).collect();
                let lm = Landmarks::build(net, &rn.rev, &lower, DEFAULT_LANDMARKS, rn.row.clone());
                (SAFETY, Some(lm))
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

    /// The past-the-horizon landmarks and the time from which they hold.
    pub(crate) fn late_landmarks(&self) -> Option<(&Landmarks, f64)> {
        self.late.as_ref().map(|lm| (lm, self.late_from))
    }

    /// Interior node `t`'s distances from and to the late landmarks (`horizon::target_row`).
    pub(crate) fn late_target_row(&self, t: u32, ft: &mut [f64], bt: &mut [f64]) {
        if let Some(lm) = &self.late {
            let (rn, net) = (self.rn, self.rn.network());
            crate::horizon::target_row(
                net, &rn.chains, &rn.row, &self.last, &self.tail, lm, t, ft, bt,
            );
        }
    }

    /// The chain sums of the last slot (see the field's doc).
    pub(crate) fn chain_tails(&self) -> &[f64] {
        &self.tail
    }

    /// The fifo route along `path` (its `arcs` between the nodes) leaving at `depart_s`, driven
    /// on this snapshot into `out`: arrival and entry times as [`crate::Router::route`] reports
    /// them for a route with these arcs. A replanned route's old plan driven on the new snapshot
    /// is what [`crate::Router::reroute`] starts from.
    ///
    /// # Panics
    /// If `path` is empty (a route has at least its source) or an arc is not in the network.
    pub fn drive_route(
        &self,
        path: &[tdroute_common::NodeId],
        arcs: &[tdroute_common::ArcId],
        depart_s: f64,
        out: &mut crate::Route,
    ) {
        debug_assert_eq!(path.len(), arcs.len() + 1);
        out.clear();
        out.mode = crate::Mode::Fifo;
        (out.from, out.to, out.depart) = (path[0], path[path.len() - 1], depart_s);
        out.path.extend_from_slice(path);
        out.arcs.extend_from_slice(arcs);
        let times = &mut out.entry_times;
        out.arrival = crate::eval::drive(&self.fifo(), arcs, depart_s, |t| times.push(t));
        out.travel_time = out.arrival - depart_s;
    }

    /// Per chain: the sum of its arcs' smallest values (see the field's doc).
    pub(crate) fn chain_mins(&self) -> &[f64] {
        &self.chain_min
    }

    /// The `fifo` evaluator on this snapshot.
    pub(crate) fn fifo(&self) -> crate::eval::FifoFast<'_> {
        crate::eval::FifoFast {
            view: self.snap,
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
fn scan(
    tt: &[f32],
    n_arcs: usize,
    n_slots: usize,
    mins: &mut Vec<f32>,
    last: &mut Vec<f32>,
    par: &dyn Parallel,
) {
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
        let Some((m, l)) = part.as_mut() else { return };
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

/// Most workers a preparation spreads over (more are left idle).
pub const MAX_WORKERS: usize = 16;

/// The first `N` pieces of `it`, one per worker or task, each behind its own lock so the
/// workers of [`Parallel::run`] can take theirs (a fixed array: no allocation per snapshot).
pub(crate) fn parts<const N: usize, I: Iterator>(mut it: I) -> [Mutex<Option<I::Item>>; N] {
    std::array::from_fn(|_| Mutex::new(it.next()))
}

/// Where a preparation runs its parallel parts: a pool's workers, or the caller ([`Serial`]).
pub trait Parallel: Sync {
    fn workers(&self) -> usize;
    /// Runs `job(w)` for every `w` in `0..self.workers()` and returns when all are done.
    fn run(&self, job: &(dyn Fn(usize) + Sync));
}

/// Everything on the calling thread.
pub struct Serial;

impl Parallel for Serial {
    fn workers(&self) -> usize {
        1
    }
    fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        job(0)
    }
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

/// Per chain: the sum of `per_arc` over its arcs.
fn chain_sums(rn: &RoutingNetwork, per_arc: &[f32], mut out: Vec<f64>) -> Vec<f64> {
    let ch = &rn.chains;
    out.clear();
    out.extend((0..ch.len() as u32).map(|c| {
        let arcs = ch.arcs_of(c).iter();
        arcs.map(|&a| f64::from(per_arc[a as usize])).sum::<f64>()
    }));
    out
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
