//! Per-snapshot preparation: make the TD-A* potential admissible for this snapshot.
//!
//! What a snapshot needs computed once ([`SnapshotTables`]: per-arc minima and last-slot
//! values, chain sums, the past-the-horizon landmarks, the potential's scale) is an owned
//! value that borrows nothing. A [`PreparedSnapshot`] is a borrowed view of the network, a
//! validated snapshot and its tables, made wherever a search needs one: from a one-off
//! [`PreparedSnapshot::new`], or from a [`Prepared`] that owns the snapshot and its tables and
//! can be shared between threads in an `Arc` (the router's replanning workers). Only a
//! [`ValidView`] can be prepared, so a search never sees an unchecked snapshot.

use std::ops::Deref;
use std::sync::Arc;

use tdroute_common::snapshot::{
    Expected, SnapshotError, SnapshotSource, SnapshotView, ValidView, Validated,
};

use crate::cch::{Cch, CchMetric};
use crate::core_graph::LastSlot;
use crate::cost::RelativeView;
use crate::horizon::{HorizonBuffers, TargetRow};
use crate::landmarks::{Landmarks, BOUND_SHRINK, DEFAULT_LANDMARKS};
use crate::parallel::{parts, Parallel, Serial};
use crate::routing_network::LowerBoundSource;
use crate::RoutingNetwork;

/// A validated snapshot with its per-snapshot tables, ready for queries: a cheap borrowed view
/// (three references and a number), built where it is used.
///
/// With free-flow landmarks the potential is `scale * ALT(v, t)` where
/// `scale = min over arcs of min[arc] / free_flow`, `min[arc]` being the arc's published
/// minimum. The search reads every value under the snapshot contract's read rule, which never
/// gives less than `min[arc]`, so any fifo (or static, or paper) traversal of an arc takes at
/// least `min[arc]` (a fifo traversal is a convex mix of the values read), hence at least
/// `scale * free_flow`, and the scaled potential is a feasible (consistent) potential for the
/// values the search uses, whatever the bulk of the payload holds. For snapshots that respect
/// free flow `scale >= 1`, which even tightens the bound. Nothing in the preparation reads the
/// bulk: the tables come from the published per-arc summaries (`O(arcs)`) and the late
/// landmarks' Dijkstra runs on the core graph, so its cost does not grow with the slot count;
/// the search reads the payload itself in place.
///
/// It borrows the snapshot's bytes, so it cannot outlive them nor see them replaced:
///
/// ```compile_fail
/// use std::sync::Arc;
/// use tdroute_common::load::builtin;
/// use tdroute_common::{CategoryTable, Snapshot};
/// use tdroute_engine::{PreparedSnapshot, RoutingNetwork};
/// let net = Arc::new(builtin::load("small", &CategoryTable::default()).unwrap());
/// let rn = RoutingNetwork::new(net.clone());
/// let mut snap = Snapshot::free_flow(&net, 4, 60.0);
/// let prep = PreparedSnapshot::new(&rn, snap.view()).unwrap();
/// snap.tt[0] = 1.0; // error: `snap` is borrowed by `prep`
/// let _ = prep.potential_scale();
/// ```
pub struct PreparedSnapshot<'a> {
    pub(crate) rn: &'a RoutingNetwork,
    /// Copied from the tables (the search reads it per query).
    pub(crate) scale: f64,
    snap: ValidView<'a>,
    tables: TablesRef<'a>,
}

/// The tables of a [`PreparedSnapshot`]: its own (a one-off preparation) or a [`Prepared`]'s.
enum TablesRef<'a> {
    Owned(Box<SnapshotTables>),
    Borrowed(&'a SnapshotTables),
}

impl Deref for TablesRef<'_> {
    type Target = SnapshotTables;
    #[inline]
    fn deref(&self) -> &SnapshotTables {
        match self {
            TablesRef::Owned(t) => t,
            TablesRef::Borrowed(t) => t,
        }
    }
}

/// What a [`PreparedSnapshot`] computes per snapshot, owned and borrowing nothing, so it can be
/// kept beside the snapshot it was computed from and recomputed in place for the next one
/// (the vectors keep their capacity: a long-running router allocates them once).
#[derive(Debug, Default)]
pub(crate) struct SnapshotTables {
    scale: f64,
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
    /// On a network with a CCH (`cch.rs`): its customization on the per-arc minima (the
    /// early potential) and on the last-slot values (past the horizon, instead of the late
    /// landmarks).
    cch: [CchMetric; 2],
}

/// Refuses a snapshot validated for another network than `rn`'s.
fn check_network(rn: &RoutingNetwork, snap: &ValidView<'_>) -> Result<(), SnapshotError> {
    let want = Expected::of(rn.network());
    let got = snap.expected();
    if got.fingerprint != want.fingerprint {
        return Err(SnapshotError::WrongFingerprint {
            expected: want.fingerprint,
            found: got.fingerprint,
        });
    }
    if got.n_arcs != want.n_arcs {
        return Err(SnapshotError::WrongArcCount {
            expected: want.n_arcs,
            found: got.n_arcs,
        });
    }
    Ok(())
}

impl SnapshotTables {
    /// Recomputes every table for `snap` (validated for `rn`'s network: checked by the
    /// callers), reusing the vectors' room. The big part (the past-the-horizon landmarks'
    /// Dijkstra runs) is spread over `par`'s workers; the rest is `O(arcs)`.
    fn compute(&mut self, rn: &RoutingNetwork, snap: ValidView<'_>, par: &dyn Parallel) {
        let net = rn.network();
        if let Some(lm) = self.late.take() {
            self.horizon.recycle(lm);
        }
        // The published summaries, not a scan of the values: checked finite, positive and
        // `min <= last` by validation, and the read rule keeps every value read >= `min`.
        self.mins.clear();
        self.mins.extend_from_slice(snap.mins());
        self.last.clear();
        self.last.extend_from_slice(snap.lasts());
        self.tail = rn
            .chains
            .suffix_sums(&self.last, std::mem::take(&mut self.tail));
        self.chain_min = rn
            .chains
            .sums(&self.mins, std::mem::take(&mut self.chain_min));
        if let Some(cch) = &rn.cch {
            customize(rn, cch, self, par);
        }
        let (last, tail, horizon) = (&self.last, &self.tail, &mut self.horizon);
        self.late = (rn.core.has_landmarks() && rn.cch.is_none()).then(|| {
            let ls = LastSlot { last, tails: tail };
            crate::horizon::build(rn, ls, horizon, par)
        });
        self.late_from = crate::cost::late_from(&RelativeView::of(&snap.view()));
        (self.scale, self.own) = match rn.source {
            LowerBoundSource::FreeFlow => {
                let mut scale = f64::INFINITY;
                for (&lo, &l) in self.mins.iter().zip(&rn.lower) {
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
                let lower: Vec<f64> = self.mins.iter().map(|&x| x as f64).collect();
                let lm = Landmarks::build(net, &rn.rev, &lower, DEFAULT_LANDMARKS, rn.row.clone());
                (BOUND_SHRINK, Some(lm))
            }
        };
    }
}

/// The two customizations of `rn`'s CCH for the snapshot whose minima, last values and chain
/// sums `t` holds, one per worker of `par` if it has two. An input edge of the CCH is a core
/// graph edge: an arc (its minimum, its last value) or a chain (the sums of those).
fn customize(rn: &RoutingNetwork, cch: &Cch, t: &mut SnapshotTables, par: &dyn Parallel) {
    let (m, src, first) = (rn.network().n_arcs(), &rn.core.fwd.src, &rn.chains.first);
    let (mins, chain_min, last, tail) = (&t.mins, &t.chain_min, &t.last, &t.tail);
    let tasks = parts::<2, _>(t.cch.iter_mut().enumerate());
    let workers = par.workers().max(1);
    par.run(&|me| {
        for task in tasks.iter().skip(me).step_by(workers) {
            let mut task = task.lock().unwrap_or_else(|e| e.into_inner());
            let (i, metric) = &mut *task;
            let early = *i == 0;
            metric.customize(cch, |e| match src[e] as usize {
                a if a < m && early => f64::from(mins[a]),
                a if a < m => f64::from(last[a]),
                c if early => chain_min[c - m],
                c => tail[first[c - m] as usize],
            });
        }
    });
}

impl<'a> PreparedSnapshot<'a> {
    /// Validates `snap` for `rn`'s network ([`SnapshotView::validate`]) and prepares it.
    /// A snapshot that fails any check is refused with the reason.
    pub fn new(rn: &'a RoutingNetwork, snap: SnapshotView<'a>) -> Result<Self, SnapshotError> {
        let valid = snap.validate(&Expected::of(rn.network()))?;
        Self::from_valid(rn, valid)
    }

    /// Prepares a snapshot already validated (e.g. by a loader that reports the error itself).
    /// Refused only if it was validated for another network than `rn`'s.
    pub fn from_valid(rn: &'a RoutingNetwork, snap: ValidView<'a>) -> Result<Self, SnapshotError> {
        check_network(rn, &snap)?;
        let mut tables = Box::<SnapshotTables>::default();
        tables.compute(rn, snap, &Serial);
        Ok(Self::over(rn, snap, TablesRef::Owned(tables)))
    }

    /// The view over tables computed from `snap` on `rn` (the callers' invariant).
    fn over(rn: &'a RoutingNetwork, snap: ValidView<'a>, tables: TablesRef<'a>) -> Self {
        PreparedSnapshot {
            rn,
            scale: tables.scale,
            snap,
            tables,
        }
    }

    /// The snapshot prepared, validated (its absolute clock: `t0_s` is its start).
    pub fn view(&self) -> SnapshotView<'a> {
        self.snap.view()
    }
    /// The snapshot, as the validated view the preparation was made from.
    pub fn valid_view(&self) -> ValidView<'a> {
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
        self.tables
            .late
            .as_ref()
            .map(|lm| (lm, self.tables.late_from))
    }

    /// The start of the last slot (relative to the snapshot's start): from here on every arc
    /// costs its last-slot value.
    pub(crate) fn late_from(&self) -> f64 {
        self.tables.late_from
    }

    /// Interior node `t`'s distances from and to the late landmarks (`horizon::target_row`).
    pub(crate) fn late_target_row(&self, t: u32, out: &mut TargetRow) {
        if let Some(lm) = &self.tables.late {
            let ls = LastSlot {
                last: &self.tables.last,
                tails: &self.tables.tail,
            };
            crate::horizon::target_row(self.rn, ls, lm, t, out);
        }
    }

    /// The chain sums of the last slot (see the field's doc).
    pub(crate) fn chain_tails(&self) -> &[f64] {
        &self.tables.tail
    }

    /// Per chain: the sum of its arcs' smallest values (see the field's doc).
    pub(crate) fn chain_mins(&self) -> &[f64] {
        &self.tables.chain_min
    }

    /// The `fifo` evaluator on this snapshot (on its relative clock, `cost.rs`).
    pub(crate) fn fifo(&self) -> crate::cost::FifoFast<'_> {
        crate::cost::FifoFast {
            view: RelativeView::of(&self.snap.view()),
            late_from: self.tables.late_from,
            last: &self.tables.last,
            tails: &self.tables.tail,
        }
    }

    /// The network's CCH with this snapshot's metrics: on the per-arc minima, and on the
    /// last-slot values.
    pub(crate) fn cch(&self) -> Option<(&'a Cch, &CchMetric, &CchMetric)> {
        let [early, late] = &self.tables.cch;
        self.rn.cch.as_ref().map(|c| (c, early, late))
    }

    /// The snapshot's per-arc minima and last-slot values.
    pub(crate) fn mins_and_lasts(&self) -> (&[f32], &[f32]) {
        (&self.tables.mins, &self.tables.last)
    }

    /// Landmarks built on this snapshot (a [`LowerBoundSource::PerSnapshot`] network's).
    pub(crate) fn own_landmarks(&self) -> Option<&Landmarks> {
        self.tables.own.as_ref()
    }

    pub(crate) fn landmarks(&self) -> Option<&Landmarks> {
        self.tables.own.as_ref().or(self.rn.landmarks.as_ref())
    }
}

/// A validated snapshot, its [`PreparedSnapshot`] tables and the network they are for, owned
/// together and borrowing nothing: [`Self::get`] lends the prepared view for as long as it is
/// borrowed. Put it in an `Arc` to share it with other threads (the router's replanning
/// workers each hold a clone while they search, so the snapshot's bytes, its tables and the
/// network stay alive exactly as long as anyone reads them: no lifetime to erase, no
/// destructor to rely on).
///
/// [`Self::replace`] swaps in the next snapshot and recomputes the tables in place; the
/// exclusive borrow it takes means no view of the old one can still be in use:
///
/// ```compile_fail
/// use std::sync::Arc;
/// use tdroute_common::load::builtin;
/// use tdroute_common::snapshot::{Expected, Validated};
/// use tdroute_common::{CategoryTable, Snapshot};
/// use tdroute_engine::{Prepared, RoutingNetwork, Serial};
/// let net = Arc::new(builtin::load("small", &CategoryTable::default()).unwrap());
/// let rn = Arc::new(RoutingNetwork::new(net.clone()));
/// let valid = |s| Validated::new(s, &Expected::of(&net)).unwrap();
/// let mut p = Prepared::new(rn, valid(Snapshot::free_flow(&net, 4, 60.0)), &Serial).unwrap();
/// let view = p.get();
/// // error: `p` is borrowed by `view`
/// let old = p.replace(valid(Snapshot::free_flow(&net, 4, 30.0)), &Serial).unwrap();
/// let _ = view.potential_scale();
/// ```
#[derive(Debug)]
pub struct Prepared<S> {
    rn: Arc<RoutingNetwork>,
    snap: Validated<S>,
    tables: SnapshotTables,
}

impl<S: SnapshotSource> Prepared<S> {
    /// Prepares `snap` for `rn`, the parallel parts on `par`. Refused if `snap` was validated
    /// for another network.
    pub fn new(
        rn: Arc<RoutingNetwork>,
        snap: Validated<S>,
        par: &dyn Parallel,
    ) -> Result<Self, SnapshotError> {
        check_network(&rn, &snap.view())?;
        let mut tables = SnapshotTables::default();
        tables.compute(&rn, snap.view(), par);
        Ok(Prepared { rn, snap, tables })
    }

    /// Makes `snap` the prepared snapshot, recomputing the tables in place (their vectors keep
    /// their room: on a network with free-flow landmarks this allocates nothing once warm), and
    /// returns the previous one for the caller to release. Refused, and nothing changed, if
    /// `snap` was validated for another network.
    pub fn replace(
        &mut self,
        snap: Validated<S>,
        par: &dyn Parallel,
    ) -> Result<Validated<S>, SnapshotError> {
        check_network(&self.rn, &snap.view())?;
        self.tables.compute(&self.rn, snap.view(), par);
        Ok(std::mem::replace(&mut self.snap, snap))
    }

    /// The prepared view, for searches.
    pub fn get(&self) -> PreparedSnapshot<'_> {
        PreparedSnapshot::over(
            &self.rn,
            self.snap.view(),
            TablesRef::Borrowed(&self.tables),
        )
    }

    /// The validated snapshot.
    pub fn snapshot(&self) -> &Validated<S> {
        &self.snap
    }

    /// Gives the validated snapshot back, dropping the tables (e.g. to keep it as a fallback
    /// and prepare it again later).
    pub fn into_snapshot(self) -> Validated<S> {
        self.snap
    }

    /// The network the tables are for.
    pub fn routing_network(&self) -> &Arc<RoutingNetwork> {
        &self.rn
    }

    /// Splits it into its snapshot and its tables, the tables kept for their room: a caller
    /// that prepares the next snapshot elsewhere (the router, on a thread of its own, while the
    /// current one stays in use) recycles them with [`Self::from_parts`] and allocates nothing.
    pub fn into_parts(self) -> (Validated<S>, SpareTables) {
        (self.snap, SpareTables(self.tables))
    }

    /// [`Self::new`] into recycled tables (their vectors keep their room; on a network with
    /// free-flow landmarks this allocates nothing once warm). Refused, and the tables lost, if
    /// `snap` was validated for another network.
    pub fn from_parts(
        rn: Arc<RoutingNetwork>,
        spare: SpareTables,
        snap: Validated<S>,
        par: &dyn Parallel,
    ) -> Result<Self, SnapshotError> {
        check_network(&rn, &snap.view())?;
        let mut tables = spare.0;
        tables.compute(&rn, snap.view(), par);
        Ok(Prepared { rn, snap, tables })
    }
}

/// The per-snapshot tables of a [`Prepared`] without their snapshot ([`Prepared::into_parts`]):
/// only room to be recycled by [`Prepared::from_parts`]; nothing in it can be read.
#[derive(Debug, Default)]
pub struct SpareTables(SnapshotTables);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_networks::roads;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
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
            let valid = s.view().validate(&Expected::of(&net)).unwrap();
            let serial = PreparedSnapshot::from_valid(&rn, valid).unwrap();
            let serial = &*serial.tables;
            // Tables recomputed in place, after a bigger worker count, too.
            let mut p = SnapshotTables::default();
            for workers in [2, 3, 5, 1] {
                p.compute(&rn, valid, &Threads(workers));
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
            }
        }
    }

    /// Only a snapshot validated for this network is prepared; an invalid one is refused with
    /// its reason instead of panicking in the preparation.
    #[test]
    fn invalid_or_foreign_snapshots_are_refused() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let net = Arc::new(roads(&mut rng));
        let rn = RoutingNetwork::new(net.clone());
        let good = Snapshot::free_flow(&net, 3, 60.0);
        assert!(PreparedSnapshot::new(&rn, good.view()).is_ok());
        let mut zero = good.clone();
        zero.header.n_slots = 0;
        zero.tt.clear();
        zero.seal();
        let e = PreparedSnapshot::new(&rn, zero.view()).err();
        assert_eq!(e, Some(SnapshotError::ZeroSlots));
        // Validated for another network with the same arc count: refused by the preparation.
        let other = Expected {
            fingerprint: net.fingerprint() ^ 1,
            n_arcs: net.n_arcs() as u32,
        };
        let mut foreign = good.clone();
        foreign.header.fingerprint = other.fingerprint;
        foreign.seal();
        let v = foreign.view().validate(&other).unwrap();
        let e = PreparedSnapshot::from_valid(&rn, v).err();
        assert!(
            matches!(e, Some(SnapshotError::WrongFingerprint { .. })),
            "{e:?}"
        );
        let valid = Validated::new(foreign, &other).unwrap();
        let e = Prepared::new(Arc::new(rn), valid, &Serial).err();
        assert!(
            matches!(e, Some(SnapshotError::WrongFingerprint { .. })),
            "{e:?}"
        );
    }

    /// `replace` recomputes the tables for the new snapshot: the same as a fresh preparation.
    #[test]
    fn replaced_tables_equal_fresh_ones() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let net = Arc::new(roads(&mut rng));
        let rn = Arc::new(RoutingNetwork::new(net.clone()));
        let exp = Expected::of(&net);
        let mut a = Snapshot::free_flow(&net, 4, 60.0);
        a.tt.iter_mut().for_each(|x| *x *= 2.0);
        a.seal();
        let b = Snapshot::free_flow(&net, 6, 30.0);
        let mut p = Prepared::new(rn.clone(), Validated::new(a, &exp).unwrap(), &Serial).unwrap();
        let scale_a = p.get().potential_scale();
        let old = p.replace(Validated::new(b.clone(), &exp).unwrap(), &Serial);
        assert_eq!(
            old.unwrap().view().n_slots(),
            4,
            "the old snapshot comes back"
        );
        let fresh = PreparedSnapshot::new(&rn, b.view()).unwrap();
        let got = p.get();
        assert_eq!(got.view().n_slots(), 6);
        assert_eq!(got.tables.mins, fresh.tables.mins);
        assert_eq!(got.tables.last, fresh.tables.last);
        assert_eq!(
            got.potential_scale().to_bits(),
            fresh.potential_scale().to_bits()
        );
        assert!(
            scale_a > got.potential_scale(),
            "the tables changed with the snapshot"
        );
    }
}
