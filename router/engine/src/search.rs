//! The one Dijkstra loop shared by every mode, and the per-thread [`Searcher`] owning its
//! buffers.
//!
//! Arc evaluation is pluggable ([`ArcCost`]); the policy is a const flag:
//!
//! - **literal** (`paper`): Algorithm 1 as written. No visited array, a node is pushed again
//!   whenever its time improves, the destination is never pushed (so never expanded), and the
//!   loop runs until the queue is empty. A popped entry whose key is above the node's current
//!   time is skipped. That is equivalent to Algorithm 1 expanding it: such an entry is outdated
//!   because the node's time improved after it was pushed, and the improvement pushed a fresher
//!   entry whose key equals the current time. That entry has the smaller key, so it was popped and
//!   expanded first, with exactly the time the outdated entry would use; the node's time has not
//!   changed since (it would have pushed yet another entry), and times only decrease, so expanding
//!   again computes the same `alt` values, none of which is `<` the already lowered `time[v]`:
//!   no change at all.
//! - **label setting** (`fifo`, `static`): each node is settled once, in key order, with key =
//!   time + potential; the search stops when the target is settled. Exact for FIFO arcs with a
//!   consistent potential (Dreyfus 1969; A* with a feasible potential).
//!
//! **Chains** (label setting only): a node with at most two distinct neighbours, reached from
//! one of them, can only be left towards the other one, since in a FIFO network a U-turn returns
//! later than the vehicle was there. Such nodes (most of cal's) never enter the heap: the search
//! walks along the chain, labelling each node, until it reaches a node of another degree (or the
//! target), which it pushes. This is Dijkstra on the graph with every chain contracted into one
//! time-dependent arc (a composition of FIFO functions, itself FIFO; with a consistent potential
//! the shortcut's reduced cost is the sum of non-negative ones), so it stays exact. A chain node's
//! label can never be improved from its other side once it leads the target's path (that would
//! need leaving the other neighbour before reaching it), so the predecessor arcs stay a path.
//! `paper` mode does not use chains: Algorithm 1 is not FIFO and is kept literal.
//!
//! **Shortcuts**: the chains of interior nodes between two core nodes are precomputed
//! (`chains.rs`); from a settled core node the search relaxes such a chain as one arc to its far
//! end, labelling none of the nodes in between (the end's predecessor then names the chain, not
//! an arc). Chains running through the target are walked node by node as above, so the target
//! gets its label. The per-node walk stays for everything else: runs starting at a pass-through
//! source, pass-through nodes that are not interior (parallel arcs, one-way ends).
//!
//! **Bounded** ([`TdQuery::known_arrival`]; label setting only): told an arrival some route
//! achieves (a replanned route's old plan replayed on the new snapshot), the search does not push
//! labels whose key is above it and does not drive chains that cannot lead under it. Every node
//! of the best route has a key of at most the best arrival, so the answer is the same; if the
//! target is not settled under the bound, the search runs again without it.
//!
//! All per-node arrays are validated by generation stamps, so a query costs O(nodes touched),
//! not O(n), and after warm-up allocates nothing.
//!
//! **Clock**: the search runs on the snapshot's relative clock (`cost.rs`): [`Searcher::route`]
//! subtracts the snapshot's start from the departure (refusing one too far from it,
//! [`crate::MAX_DEPARTURE_OFFSET_S`]) and adds it back to the times it reports.

use tdroute_common::NodeId;

use crate::cch::{Cch, CchMetric};
use crate::cch_potential::CchQuery;
use crate::chains::NONE;
use crate::cost::{ArcCost, PaperFast, RelativeView, StaticFast};
use crate::departure::relative_departure;
use crate::distances::TargetDistances;
use crate::heap::MinHeap;
use crate::hierarchy::{self, Hierarchy};
use crate::horizon::TargetRow;
use crate::landmarks::{Landmarks, BOUND_SHRINK};
use crate::query::TdQuery;
use crate::{Mode, PreparedSnapshot, Route, RouteError, RoutingNetwork};

const NO_PRED: u32 = u32::MAX;
// A predecessor `p < n_arcs` is an arc; `n_arcs + c` is chain `c` (`Chains::build` keeps both
// below `NO_PRED`).

/// The early CCH bound's factor: shrunk twice, where the late one is shrunk once. The late
/// bound is the exact distance under the last-slot values, the early one under the per-arc
/// minima, and every last value is at least its minimum, so the late distance is at least the
/// early one up to the rounding of the sums (about 1e-15 of them); with the extra margin of
/// 1e-9 the late bound is at least the early one outright, which is what lets a label past the
/// horizon take the late bound alone as the maximum of both (the regime argument of
/// [`Potential`]).
const CCH_EARLY: f64 = BOUND_SHRINK * BOUND_SHRINK;

/// The per-thread search: owns every buffer a query needs and answers queries
/// ([`Self::route`]) on any prepared snapshot. One per thread (it is `Send`, not shared);
/// the network and snapshot data it reads are shared by all threads.
#[derive(Debug)]
pub struct Searcher {
    generation: u32,
    /// Everything the search keeps per node, in one 32-byte record (one cache line),
    /// indexed by the node's row (`RoutingNetwork::row`: core nodes first, packed).
    nodes: Vec<NodeState>,
    heap: MinHeap,
    /// The distance queries of the hierarchy potential.
    hq: hierarchy::Query,
    /// The CCH potential's distance queries: under the snapshot's minima (early) and its
    /// last-slot values (late, started on first use: many searches never get past the
    /// horizon).
    cq: [CchQuery; 2],
    late_started: bool,
    astar: bool,
    chains: bool,
    use_hierarchy: bool,
    popped: usize,
}

/// Per-node search state, valid by generation stamps: 32 bytes, aligned to 32, so a node
/// is one cache line (a 48-byte record straddled two lines for half the nodes, and a search
/// on a large network misses the cache on nearly every node it touches).
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
struct NodeState {
    /// Label (arrival time); with `pred` valid iff flagged [`REACHED`].
    time: f64,
    /// Cached potential, valid iff flagged [`POT`].
    pot: f64,
    /// Cached potential past the horizon, valid iff flagged [`LATE`].
    pot_late: f64,
    pred: u32,
    /// The query's generation shifted by [`FLAG_BITS`], with the flags below in the low bits:
    /// a record stamped by another generation has no flag set.
    stamp: u32,
}

/// The low bits of [`NodeState::stamp`] that hold flags.
const FLAG_BITS: u32 = 4;
/// The node has a label this query.
const REACHED: u32 = 1;
/// The node is settled (label setting only).
const SETTLED: u32 = 2;
/// `pot` holds this query's potential.
const POT: u32 = 4;
/// `pot_late` holds this query's potential past the horizon.
const LATE: u32 = 8;
/// The largest generation: it must fit above the flags.
const MAX_GENERATION: u32 = u32::MAX >> FLAG_BITS;

const FRESH: NodeState = NodeState {
    time: f64::INFINITY,
    pot: 0.0,
    pot_late: 0.0,
    pred: NO_PRED,
    stamp: 0,
};

/// The free-flow lower bound a potential is scaled from.
#[derive(Clone, Copy)]
enum Early<'a> {
    /// None (plain Dijkstra).
    Zero,
    /// The ALT bound of these landmarks.
    Alt(&'a Landmarks),
    /// The exact free-flow time, from the core graph's hierarchy: needs chains, as only core
    /// nodes have a row there. A tracked route's kept distances (by row), or (`None`) the
    /// router's own, computed for this query.
    Exact(&'a Hierarchy, Option<&'a [f64]>),
    /// The exact distance under the snapshot's per-arc minima, from the network's CCH
    /// customized for the snapshot (`cch.rs`); needs chains, like `Exact`.
    Cch(&'a Cch, &'a CchMetric),
}

/// The bound for labels past the horizon, where every arc costs its last-slot value.
#[derive(Clone, Copy)]
enum Late<'a> {
    /// None (the early bound holds alone).
    None,
    /// The ALT bound of the snapshot's last-slot landmarks (`horizon.rs`).
    Alt(&'a Landmarks),
    /// The exact distance under the last-slot values, from the CCH customized on them.
    Cch(&'a Cch, &'a CchMetric),
}

/// The potential of one query: a scaled free-flow lower bound towards the target ([`Early`]), or
/// none; for labels from `late_from` on (past the horizon, where every arc costs its last-slot
/// value) the larger of that and the bound of the snapshot's own last-slot landmarks
/// (`horizon.rs`).
///
/// Why this stays exact: each of the two bounds is a feasible potential for the costs it is
/// used on (free-flow ALT scaled for every cost, last-slot ALT for last-slot costs), and the
/// maximum of two feasible potentials is feasible, so keys never decrease along an arc inside
/// either regime. An arc entered before `late_from` and left after it goes from the early
/// potential `e` to the late one `max(l, e) >= e`, so its reduced cost is at least the early
/// regime's, which is non-negative. Labels only go from early to late along a path (time
/// increases), so no arc goes the other way.
#[derive(Clone, Copy)]
struct Potential<'a> {
    early: Early<'a>,
    scale: f64,
    late: Late<'a>,
    late_from: f64,
    /// The target's distances to and from the late landmarks (its row in `late` if it is a
    /// core node, else computed from its chains: `late` stores core rows only).
    late_t: TargetRow,
    target: u32,
    /// Key ceiling of a bounded search ([`TdQuery::known_arrival`]), `+inf` otherwise: a label
    /// whose key (a lower bound on any arrival through it) is above it is not pushed, and a
    /// chain whose end cannot be reached with a key below it is not driven.
    ceiling: f64,
    /// Per chain: a lower bound on its driving time (empty when `ceiling` is infinite).
    chain_min: &'a [f64],
    /// Where the CCH queries' seeds come from: the network, the target node and the
    /// snapshot's per-arc last-slot values (for the late query, started on first use).
    rn: &'a RoutingNetwork,
    to: NodeId,
    lasts: &'a [f32],
}

/// What one run of the search loop works with besides the searcher's buffers, fixed before the
/// loop starts.
struct Pass<'p, C> {
    rn: &'p RoutingNetwork,
    cost: &'p C,
    pot: Potential<'p>,
    /// Chain pass-through and shortcuts (label setting only).
    chains: bool,
}

/// One query's search as [`Searcher::run`] starts it: on which snapshot and payload, in which
/// mode (and departure slot), between which rows, leaving when (relative clock).
struct Leg<'s> {
    snap: &'s PreparedSnapshot<'s>,
    view: RelativeView<'s>,
    mode: Mode,
    slot: usize,
    src: u32,
    dst: u32,
    depart: f64,
}

impl Searcher {
    /// A searcher with buffers for `rn` (it may search other networks too: the buffers are
    /// resized on the first query there).
    pub fn new(rn: &RoutingNetwork) -> Self {
        let mut r = Searcher {
            generation: 0,
            nodes: Vec::new(),
            heap: MinHeap::default(),
            hq: hierarchy::Query::default(),
            cq: Default::default(),
            late_started: false,
            astar: true,
            chains: true,
            use_hierarchy: false,
            popped: 0,
        };
        r.ensure(rn);
        r
    }

    /// Whether `fifo` and `static` use the TD-A* potential (default true). Answers are identical
    /// either way; off gives plain (TD-)Dijkstra, e.g. to compare speed.
    pub fn set_astar(&mut self, on: bool) {
        self.astar = on;
    }

    /// Whether `fifo` and `static` pass through chain nodes without the heap (default true).
    /// Answers are identical either way (tested); off is plain label setting.
    pub fn set_chains(&mut self, on: bool) {
        self.chains = on;
    }

    /// Whether a `fifo` or `static` search not given its target's distances
    /// ([`TdQuery::distances`]) computes them for its potential (the network's hierarchy; with
    /// chains on) rather than taking the landmarks' bound (default false). Answers are
    /// identical either way (tested). Off by default: computing them costs about as much as
    /// the tighter bound saves a single search on cal (docs/ROUTING.md). A tracked route,
    /// searched again on every snapshot, computes them once ([`Self::target_distances`]).
    pub fn set_hierarchy(&mut self, on: bool) {
        self.use_hierarchy = on;
    }

    /// The exact free-flow times from every core node to `to` into `out` (for
    /// [`TdQuery::with_distances`]); `out` is cleared if the network has no hierarchy (see
    /// `hierarchy::MAX_NODES`) or `to` is not one of its nodes. Allocates nothing once `out`
    /// has room ([`TargetDistances::with_capacity_for`]).
    pub fn target_distances(&mut self, rn: &RoutingNetwork, to: NodeId, out: &mut TargetDistances) {
        out.clear();
        let Some(h) = &rn.hierarchy else { return };
        if to as usize >= rn.network().n_nodes() {
            return;
        }
        self.start_distances(rn, h, to);
        out.target = Some(to);
        let by_rank = self.hq.distances();
        out.dist
            .extend((0..h.n_nodes() as u32).map(|r| by_rank[h.rank(r) as usize]));
    }

    /// Computes `self.hq`'s distances to node `to`: from its row if it is a core node, else
    /// from the ends of its chains.
    fn start_distances(&mut self, rn: &RoutingNetwork, h: &Hierarchy, to: NodeId) {
        let dst = rn.row[to as usize];
        if (dst as usize) < h.n_nodes() {
            self.hq.start(h, [(dst, 0.0)]);
        } else {
            self.hq.start(h, rn.free_flow_entries(to));
        }
    }

    /// Queue entries popped by the last query (search effort).
    pub fn last_popped(&self) -> usize {
        self.popped
    }

    fn ensure(&mut self, rn: &RoutingNetwork) {
        let n = rn.network().n_nodes();
        if self.nodes.len() != n {
            self.nodes = vec![FRESH; n];
            self.generation = 0;
        }
    }

    fn next_generation(&mut self) {
        self.generation = (self.generation + 1) & MAX_GENERATION;
        if self.generation == 0 {
            // Wrapped after 268 million queries: reset once so old stamps cannot alias.
            self.nodes.fill(FRESH);
            self.generation = 1;
        }
        self.heap.clear();
        self.popped = 0;
    }

    /// Whether row `v` has `flag` this query.
    #[inline(always)]
    fn has(&self, v: u32, flag: u32) -> bool {
        let s = self.nodes[v as usize].stamp;
        s >> FLAG_BITS == self.generation && s & flag != 0
    }

    /// Sets `flag` on row `v` for this query (a record of another query loses its flags).
    #[inline(always)]
    fn mark(&mut self, v: u32, flag: u32) {
        let epoch = self.generation << FLAG_BITS;
        let s = &mut self.nodes[v as usize].stamp;
        if *s >> FLAG_BITS != self.generation {
            *s = epoch;
        }
        *s |= flag;
    }

    #[inline]
    fn time_of(&self, v: u32) -> f64 {
        if self.has(v, REACHED) {
            self.nodes[v as usize].time
        } else {
            f64::INFINITY
        }
    }

    /// The potential of row `v` for a label at `time` (see [`Potential`]).
    #[inline]
    fn potential(&mut self, p: &Potential, v: u32, time: f64) -> f64 {
        let i = v as usize;
        if let Late::Cch(cch, m) = p.late {
            if time >= p.late_from {
                // The late CCH bound alone: it is at least the early one (see `CCH_EARLY`), so
                // it is their maximum, and a label past the horizon needs one walk, not two.
                if !self.has(v, LATE) {
                    if !self.late_started {
                        self.late_started = true;
                        start_cch(&mut self.cq[1], p, cch, m, p.lasts);
                    }
                    // Core rows only, as for `Exact`; a core row is its CCH rank.
                    let b = if i < cch.n_nodes() {
                        BOUND_SHRINK * self.cq[1].distance(cch, m, v)
                    } else {
                        0.0
                    };
                    self.mark(v, LATE);
                    self.nodes[i].pot_late = b;
                }
                return self.nodes[i].pot_late;
            }
        }
        let early = match p.early {
            Early::Zero => 0.0,
            _ if self.has(v, POT) => self.nodes[i].pot,
            Early::Alt(lm) => {
                self.mark(v, POT);
                self.nodes[i].pot = p.scale * lm.bound_rows(v, p.target);
                self.nodes[i].pot
            }
            Early::Exact(h, kept) => {
                // Core rows only: with chains, the only other nodes asked are an interior
                // source (a smaller potential keeps every reduced cost non-negative) and an
                // interior target (0 is exact).
                let d = match kept {
                    _ if i >= h.n_nodes() => 0.0,
                    Some(dist) => dist[i],
                    None => self.hq.distance(h, v),
                };
                self.mark(v, POT);
                self.nodes[i].pot = p.scale * d;
                self.nodes[i].pot
            }
            Early::Cch(cch, m) => {
                // Core rows only, as for `Exact`; a core row is its CCH rank.
                let d = if i < cch.n_nodes() {
                    CCH_EARLY * self.cq[0].distance(cch, m, v)
                } else {
                    0.0
                };
                self.mark(v, POT);
                self.nodes[i].pot = d;
                d
            }
        };
        match p.late {
            Late::Alt(late) if time >= p.late_from => {
                if !self.has(v, LATE) {
                    self.mark(v, LATE);
                    // Only core rows are stored; with chains, the only other nodes whose
                    // potential is asked are an interior source, where a smaller potential
                    // keeps every reduced cost non-negative, and an interior target, whose
                    // bound is 0 anyway.
                    let b = if (v as usize) < late.n_rows() {
                        let t = &p.late_t;
                        BOUND_SHRINK * late.bound_to(v, &t.from_lm, &t.to_lm)
                    } else {
                        0.0
                    };
                    self.nodes[i].pot_late = b.max(early);
                }
                self.nodes[i].pot_late
            }
            _ => early,
        }
    }

    /// The one search loop, on rows (`RoutingNetwork::row`) from `from` to `to` leaving at
    /// `t0`, with the potential's target the row `to`. `LITERAL` selects Algorithm 1's policy
    /// (see the module doc).
    fn search<C: ArcCost, const LITERAL: bool>(
        &mut self,
        pass: &Pass<C>,
        from: u32,
        to: u32,
        t0: f64,
    ) {
        let (rn, cost, pot, chains) = (pass.rn, pass.cost, &pass.pot, pass.chains);
        self.next_generation();
        let pass_through = &rn.pass_through;
        self.mark(from, REACHED);
        self.nodes[from as usize].time = t0;
        self.nodes[from as usize].pred = NO_PRED;
        let k0 = t0 + self.potential(pot, from, t0);
        if k0.is_finite() {
            self.heap.push(k0, from);
        }
        // The chains through the target (at most two: one each way through an interior
        // node) are walked node by node, so the target gets its label.
        let blocked = rn.chains.through(rn.node_at[to as usize]);
        let mut last_key = f64::NEG_INFINITY;
        while let Some((key, u)) = self.heap.pop() {
            self.popped += 1;
            let ui = u as usize;
            if LITERAL {
                if key > self.nodes[ui].time {
                    continue; // outdated entry: expanding it would change nothing
                }
            } else {
                if self.has(u, SETTLED) {
                    continue;
                }
                self.mark(u, SETTLED);
                debug_assert!(
                    key >= last_key - 1e-9 * key.abs().max(1.0),
                    "settled keys must not decrease: {key} after {last_key}"
                );
                last_key = key;
                if u == to {
                    return;
                }
            }
            let tu = self.nodes[ui].time;
            if !LITERAL {
                // Each hop's far end and its arc's value at `tu` are read below, one after the
                // other: start loading them all now, so their cache misses overlap.
                for hop in rn.hops_of(u) {
                    crate::prefetch::read(&self.nodes[hop.end as usize]);
                    cost.prefetch(std::slice::from_ref(&hop.arc), tu);
                }
            }
            for hop in rn.hops_of(u) {
                if chains && !LITERAL {
                    let c = hop.chain;
                    if c != NONE && !blocked.contains(&c) {
                        self.relax_chain(pass, c, hop.end, tu);
                        continue;
                    }
                }
                let (v, arc) = (hop.head, hop.arc as usize);
                let vi = v as usize;
                if !LITERAL && self.has(v, SETTLED) {
                    continue;
                }
                let alt = cost.arrival(arc, tu);
                // `>=`, not `>`: a positive time added to a much later one can round away.
                debug_assert!(alt >= tu, "travel times are not negative");
                if alt < self.time_of(v) {
                    self.mark(v, REACHED);
                    self.nodes[vi].time = alt;
                    self.nodes[vi].pred = arc as u32;
                    if LITERAL {
                        if v != to {
                            self.heap.push(alt, v);
                        }
                    } else if chains && pass_through[vi] && v != to {
                        self.walk_chain(pass, arc, alt, to);
                    } else {
                        self.push_settling(pot, v, alt);
                    }
                }
            }
        }
    }

    /// Relaxes chain `c` (ending at row `end`) entered at `t` as one arc to its end (see the
    /// module doc).
    #[inline]
    fn relax_chain<C: ArcCost>(&mut self, pass: &Pass<C>, c: u32, end: u32, t: f64) {
        let (rn, pot) = (pass.rn, &pass.pot);
        let ei = end as usize;
        if self.has(end, SETTLED) {
            return;
        }
        if pot.ceiling < f64::INFINITY {
            // The end's key is at least this whenever the chain is entered at `t`: drive the
            // chain only if that can stay under the ceiling.
            let lo = t + pot.chain_min[c as usize];
            if lo + self.potential(pot, end, lo) > pot.ceiling {
                return;
            }
        }
        let alt = rn.chains.arrival(pass.cost, c, t);
        debug_assert!(alt >= t, "travel times are not negative");
        if alt < self.time_of(end) {
            self.mark(end, REACHED);
            self.nodes[ei].time = alt;
            self.nodes[ei].pred = rn.network().n_arcs() as u32 + c;
            self.push_settling(pot, end, alt);
        }
    }

    #[inline]
    fn push_settling(&mut self, pot: &Potential, v: u32, time: f64) {
        let k = time + self.potential(pot, v, time);
        // Infinite: v provably cannot reach the target. Above the ceiling: not through v by then.
        if k <= pot.ceiling && k.is_finite() {
            self.heap.push(k, v);
            // Its out-arcs are read when it is popped, which is often soon.
            if let Some(h) = pot.rn.hops.get(pot.rn.hop_first[v as usize] as usize) {
                crate::prefetch::read(h);
            }
        }
    }

    /// Follows a chain from the head of `arc` (just labelled `t`) until a node that is not
    /// pass-through, the target, or a node already labelled at least as early; pushes the end.
    fn walk_chain<C: ArcCost>(&mut self, pass: &Pass<C>, mut arc: usize, mut t: f64, to: u32) {
        let (rn, cost, pot) = (pass.rn, pass.cost, &pass.pot);
        let mut slot = 0; // carried from arc to arc (`ArcCost::arrival_seq`)
        loop {
            // Ways on, without the U-turn or loops (never faster under FIFO).
            let ways = &rn.cont[rn.cont_first[arc] as usize..rn.cont_first[arc + 1] as usize];
            let (mut best, mut best_slot) = (f64::INFINITY, slot);
            let mut next = None;
            for c in ways {
                let mut k = slot;
                let arr = cost.arrival_seq(c.arc as usize, t, &mut k);
                if arr < best {
                    (best, best_slot) = (arr, k);
                    next = Some(*c);
                }
            }
            let Some(c) = next else {
                return; // dead end
            };
            slot = best_slot;
            let hi = c.head as usize;
            if self.has(c.head, SETTLED) || best >= self.time_of(c.head) {
                return;
            }
            self.mark(c.head, REACHED);
            self.nodes[hi].time = best;
            self.nodes[hi].pred = c.arc;
            if c.pass && c.head != to {
                (arc, t) = (c.arc as usize, best);
            } else {
                self.push_settling(pot, c.head, best);
                return;
            }
        }
    }

    /// The search of `leg` under potential `pot`.
    fn run(&mut self, leg: &Leg, pot: Potential) {
        let (rn, chains, view) = (leg.snap.rn, self.chains, leg.view);
        let (src, dst, t) = (leg.src, leg.dst, leg.depart);
        match leg.mode {
            Mode::Fifo => {
                let cost = leg.snap.fifo();
                let pass = Pass {
                    rn,
                    cost: &cost,
                    pot,
                    chains,
                };
                self.search::<_, false>(&pass, src, dst, t)
            }
            Mode::Paper => {
                let cost = PaperFast(view);
                let pass = Pass {
                    rn,
                    cost: &cost,
                    pot,
                    chains: false,
                };
                self.search::<_, true>(&pass, src, dst, t)
            }
            Mode::Static => {
                let cost = StaticFast {
                    view,
                    slot: leg.slot,
                    tails: (leg.slot + 1 == view.n_slots()).then(|| leg.snap.chain_tails()),
                };
                let pass = Pass {
                    rn,
                    cost: &cost,
                    pot,
                    chains,
                };
                self.search::<_, false>(&pass, src, dst, t)
            }
        }
    }

    /// Answers `q` on `snap` into `out`: the earliest-arrival route in `fifo`, Algorithm 1's
    /// in `paper`, the departure slot's shortest path in `static` (docs/ROUTING.md). What `q`
    /// says it knows (a known arrival, a plan, the target's distances) makes the search
    /// cheaper and leaves the answer the same (tested; only where two paths tie exactly might
    /// it be the other one).
    ///
    /// # Errors
    /// [`RouteError::UnknownNode`] for a node not in the network,
    /// [`RouteError::DepartureOutOfRange`] for a departure farther than
    /// [`crate::MAX_DEPARTURE_OFFSET_S`] from the snapshot's start (or not a number),
    /// [`RouteError::Unreachable`] if no path leads to the target.
    pub fn route(
        &mut self,
        snap: &PreparedSnapshot,
        q: &TdQuery,
        out: &mut Route,
    ) -> Result<(), RouteError> {
        let (from, to, mode) = (q.from, q.to, q.mode);
        let net = snap.rn.network();
        let n = net.n_nodes();
        for u in [from, to] {
            if u as usize >= n {
                return Err(RouteError::UnknownNode(u));
            }
        }
        let t0 = snap.view().header.t0_s;
        // From here on every time is relative to the snapshot's start (see the module doc).
        let depart = relative_departure(q.depart_s, t0).ok_or(RouteError::DepartureOutOfRange {
            depart_s: q.depart_s,
            t0_s: t0,
        })?;
        self.ensure(snap.rn);
        let view = RelativeView::of(&snap.view());
        let slot = crate::cost::slot_of(&view, depart);
        let astar = self.astar && mode != Mode::Paper;
        // Past-the-horizon bounds hold for fifo from the last slot's start, and for static
        // everywhere if its one slot is the last. Both kinds store core rows only, so they
        // need chains (without them every node is pushed).
        let cch = snap.cch().filter(|_| astar && self.chains);
        let late_from = match mode {
            Mode::Fifo => Some(snap.late_from()),
            Mode::Static if slot + 1 == view.n_slots() => Some(f64::NEG_INFINITY),
            _ => None,
        }
        .filter(|_| astar && self.chains);
        let late = match (late_from, cch, snap.late_landmarks()) {
            (None, _, _) => Late::None,
            (Some(_), Some((c, _, m)), _) => Late::Cch(c, m),
            (Some(_), None, Some((lm, _))) => Late::Alt(lm),
            (Some(_), None, None) => Late::None,
        };
        // Slack over the known arrival for rounding: the search sums a chain past the horizon
        // in one addition, a traversal arc by arc.
        let known = q.known_arrival.map_or(f64::INFINITY, |k| k - t0);
        let ceiling = if mode == Mode::Paper || !known.is_finite() {
            f64::INFINITY
        } else {
            known + 1e-7 * known.abs().max(1.0)
        };
        let kept = q.distances;
        let rn = snap.rn;
        let early = match (astar && snap.scale > 0.0, snap.landmarks()) {
            _ if cch.is_some() => cch.map_or(Early::Zero, |(c, m, _)| Early::Cch(c, m)),
            (false, _) | (_, None) => Early::Zero,
            (true, Some(lm)) => {
                let kept = |h: &Hierarchy| {
                    kept.filter(|k| k.target == Some(to) && k.dist.len() == h.n_nodes())
                };
                match &rn.hierarchy {
                    Some(h) if self.chains && snap.own_landmarks().is_none() => match kept(h) {
                        Some(k) => Early::Exact(h, Some(&k.dist)),
                        None if self.use_hierarchy => Early::Exact(h, None),
                        None => Early::Alt(lm),
                    },
                    _ => Early::Alt(lm),
                }
            }
        };
        let mut pot = Potential {
            early,
            scale: snap.scale,
            late,
            late_from: late_from.unwrap_or(f64::INFINITY),
            late_t: TargetRow::UNKNOWN,
            target: snap.rn.row[to as usize],
            ceiling,
            chain_min: if ceiling < f64::INFINITY {
                snap.chain_mins()
            } else {
                &[]
            },
            rn,
            to,
            lasts: snap.mins_and_lasts().1,
        };
        let (src, dst) = (rn.row[from as usize], rn.row[to as usize]);
        match pot.early {
            Early::Exact(h, None) => self.start_distances(rn, h, to),
            Early::Cch(c, m) => start_cch(&mut self.cq[0], &pot, c, m, snap.mins_and_lasts().0),
            _ => {}
        }
        self.late_started = false;
        if let Late::Alt(late) = pot.late {
            let t = &mut pot.late_t;
            if (dst as usize) < late.n_rows() {
                let (f, b) = late.row(dst);
                t.from_lm[..f.len()].copy_from_slice(f);
                t.to_lm[..b.len()].copy_from_slice(b);
            } else {
                snap.late_target_row(to, t);
            }
        }
        let leg = Leg {
            snap,
            view,
            mode,
            slot,
            src,
            dst,
            depart,
        };
        self.run(&leg, pot);
        // Bounded, the target can be labelled above the ceiling and never settled: only a
        // settled target is the answer.
        if pot.ceiling < f64::INFINITY && !self.has(dst, SETTLED) {
            (pot.ceiling, pot.chain_min) = (f64::INFINITY, &[]);
            self.run(&leg, pot);
        }
        let label = self.time_of(dst);
        if !label.is_finite() {
            return Err(RouteError::Unreachable);
        }
        out.clear();
        out.mode = mode;
        out.from = from;
        out.to = to;
        out.depart = q.depart_s;
        // Walk the predecessors (arcs, or whole chains) back from the target.
        let m = net.n_arcs() as u32;
        let mut v = to;
        while v != from {
            let p = self.nodes[rn.row[v as usize] as usize].pred;
            debug_assert_ne!(p, NO_PRED);
            if p < m {
                out.arcs.push(p);
            } else {
                out.arcs.extend(snap.rn.chains.arcs_of(p - m).iter().rev());
            }
            v = net.tail(*out.arcs.last().expect("a predecessor was pushed") as usize);
        }
        out.arcs.reverse();
        out.path.push(from);
        out.path
            .extend(out.arcs.iter().map(|&a| net.head(a as usize)));
        match mode {
            Mode::Paper => {
                // Algorithm 1's own labels: the time each path node was reached with.
                for &u in &out.path[..out.path.len() - 1] {
                    let t = self.nodes[rn.row[u as usize] as usize].time;
                    out.entry_times.push(t0 + t);
                }
                out.arrival = t0 + label;
                out.travel_time = label - depart;
            }
            Mode::Fifo | Mode::Static => {
                // Traverse the path under fifo evaluation, unless the plan did (with the same
                // evaluator on the same arcs from the same departure: the same bits).
                let plan = q
                    .plan
                    .filter(|p| p.arcs == out.arcs && p.depart == q.depart_s);
                let arrival = match plan {
                    Some(p) => {
                        out.entry_times.extend_from_slice(&p.entry_times);
                        (out.arrival, out.travel_time) = (p.arrival, p.travel_time);
                        depart + p.travel_time
                    }
                    None => {
                        let entry_times = &mut out.entry_times;
                        let fifo = snap.fifo();
                        let push = |t| entry_times.push(t0 + t);
                        let t = crate::cost::traverse(&fifo, &out.arcs, depart, push);
                        (out.arrival, out.travel_time) = (t0 + t, t - depart);
                        t
                    }
                };
                // Equal up to rounding: a chain's time past the horizon is one precomputed sum.
                debug_assert!(
                    mode != Mode::Fifo || (arrival - label).abs() <= 1e-9 * arrival.abs().max(1.0),
                    "traversed arrival {arrival} != label {label}"
                );
                if mode == Mode::Static {
                    let planned = out.arcs.iter();
                    let planned = planned.map(|&a| view.arc(a as usize).get(slot) as f64);
                    out.planned_travel_time = Some(planned.sum());
                }
            }
        }
        Ok(())
    }
}

/// Starts `q` towards `p`'s target under metric `m` of `cch`, whose input weights are the
/// per-arc `w` (the minima or the last values): a core target from its own rank, an interior
/// one from the starts of its chains, seeded with the sum of `w` along the chain to it. A core
/// row is its rank (`RoutingNetwork::cch`).
fn start_cch(q: &mut CchQuery, p: &Potential, cch: &Cch, m: &CchMetric, w: &[f32]) {
    let rn = p.rn;
    let dst = p.target as usize;
    if dst < cch.n_nodes() {
        q.start(cch, m, [(dst as u32, 0.0)]);
    } else {
        let ch = &rn.chains;
        let seeds = ch.through(p.to).iter().filter_map(|&c| {
            let (_, acc) = ch.reach(rn.network(), c, p.to, |a| f64::from(w[a]))?;
            let start = rn.row[ch.start[c as usize] as usize];
            Some((start, acc))
        });
        q.start(cch, m, seeds);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_networks::roads;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::sync::Arc;
    use tdroute_common::Snapshot;

    /// Two scoped threads per run (a pool's two workers).
    struct TwoThreads;
    impl crate::Parallel for TwoThreads {
        fn workers(&self) -> usize {
            2
        }
        fn run(&self, job: &(dyn Fn(usize) + Sync)) {
            std::thread::scope(|s| {
                s.spawn(|| job(1));
                job(0);
            });
        }
    }

    /// Tables recycled from another snapshot ([`Prepared::into_parts`], then
    /// [`Prepared::from_parts`]) answer exactly as a fresh preparation of the new one, with
    /// the landmarks and (every other case) with the CCH's metrics recycled. (Here rather than
    /// in `prepared.rs`, whose tests would otherwise import the search: a circle of files.)
    /// A searcher whose generation wraps (past [`MAX_GENERATION`], where the stamps' flags
    /// would alias) answers every query like a fresh one, with the CCH and without.
    #[test]
    fn generation_wrap_answers_as_a_fresh_searcher() {
        let mut rng = ChaCha8Rng::seed_from_u64(19);
        for case in 0..10 {
            let net = Arc::new(roads(&mut rng));
            let rn = if case % 2 == 1 {
                RoutingNetwork::with_potential(net.clone(), crate::CorePotential::Cch)
            } else {
                RoutingNetwork::new(net.clone())
            };
            let mut s = Snapshot::filled(net.fingerprint(), net.n_arcs(), 4, 0.0, 30.0, 1.0);
            for (a, x) in s.tt.iter_mut().enumerate() {
                *x = net.free_flow_time_s(a / 4) * rng.gen_range(0.8..3.0f32);
            }
            s.seal();
            let prep = PreparedSnapshot::new(&rn, s.view()).unwrap();
            let mut old = Searcher::new(&rn);
            let (mut a, mut b) = (Route::default(), Route::default());
            let n = net.n_nodes() as u32;
            for i in 0..12 {
                // Generations 1 to 4 stamp records; then the counter is moved to just before
                // the wrap, after which 1 to 4 come again (and must not see those stamps).
                if i == 4 {
                    old.generation = MAX_GENERATION - 3;
                }
                let q = TdQuery::new(rng.gen_range(0..n), rng.gen_range(0..n), 5.0, Mode::Fifo);
                let ra = old
                    .route(&prep, &q, &mut a)
                    .map(|_| (a.arrival, a.path.clone()));
                let mut fresh = Searcher::new(&rn);
                let rb = fresh
                    .route(&prep, &q, &mut b)
                    .map(|_| (b.arrival, b.path.clone()));
                assert_eq!(ra, rb, "case {case}, query {i}");
                assert_eq!(
                    old.last_popped(),
                    fresh.last_popped(),
                    "case {case}, query {i}"
                );
            }
            assert!(old.generation < 8, "wrapped: {}", old.generation);
        }
    }

    #[test]
    fn recycled_tables_answer_as_fresh_ones() {
        use crate::prepared::Prepared;
        use tdroute_common::snapshot::{Expected, Validated};
        let mut rng = ChaCha8Rng::seed_from_u64(18);
        for case in 0..30 {
            let net = Arc::new(roads(&mut rng));
            // Every other case without the CCH (the free-flow hierarchy of small cores).
            let rn = Arc::new(if case % 2 == 1 {
                RoutingNetwork::with_potential(net.clone(), crate::CorePotential::Landmarks)
            } else {
                RoutingNetwork::new(net.clone())
            });
            let snap = |rng: &mut ChaCha8Rng| {
                let n_slots = rng.gen_range(1..9);
                let mut s =
                    Snapshot::filled(net.fingerprint(), net.n_arcs(), n_slots, 0.0, 30.0, 1.0);
                for (a, x) in s.tt.iter_mut().enumerate() {
                    *x = net.free_flow_time_s(a / n_slots) * rng.gen_range(0.8..3.0f32);
                }
                s.seal();
                s
            };
            let valid = |s: Snapshot| Validated::new(s, &Expected::of(&net)).unwrap();
            let first = Prepared::new(rn.clone(), valid(snap(&mut rng)), &crate::Serial).unwrap();
            let (_, spare) = first.into_parts();
            let next = snap(&mut rng);
            let fresh = Prepared::new(rn.clone(), valid(next.clone()), &crate::Serial).unwrap();
            let recycled =
                Prepared::from_parts(rn.clone(), spare, valid(next), &TwoThreads).unwrap();
            let mut searcher = Searcher::new(&rn);
            let (mut a, mut b) = (Route::default(), Route::default());
            let n = net.n_nodes() as u32;
            for _ in 0..20 {
                let q = TdQuery::new(rng.gen_range(0..n), rng.gen_range(0..n), 5.0, Mode::Fifo);
                let ra = searcher.route(&fresh.get(), &q, &mut a).map(|_| a.arrival);
                let rb = searcher
                    .route(&recycled.get(), &q, &mut b)
                    .map(|_| b.arrival);
                assert_eq!(ra, rb, "case {case}");
                if ra.is_ok() {
                    assert_eq!(a.path, b.path, "case {case}");
                }
            }
        }
    }

    /// Chain shortcuts, their sums past the horizon and the horizon landmarks against plain
    /// TD-Dijkstra (no potential, no chains; itself checked against exhaustive search in
    /// `tests/differential.rs`) on road-like networks, where most nodes are interior, with
    /// departures before, across and after the start of the last slot.
    #[test]
    fn shortcuts_and_horizon_landmarks_match_plain_dijkstra_on_road_networks() {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let (mut checked, mut shortcuts) = (0, 0);
        for case in 0..400 {
            let net = Arc::new(roads(&mut rng));
            // Every third case without the CCH (the free-flow hierarchy and the landmarks),
            // the others with it, the default (early and past the horizon).
            let rn = if case % 3 == 2 {
                RoutingNetwork::with_potential(net.clone(), crate::CorePotential::Landmarks)
            } else {
                RoutingNetwork::new(net.clone())
            };
            shortcuts += rn.chain_count();
            let n_slots = rng.gen_range(1..6);
            let slot_s = rng.gen_range(5.0..120.0);
            let mut s =
                Snapshot::filled(net.fingerprint(), net.n_arcs(), n_slots, 0.0, slot_s, 1.0);
            let lo = if case % 4 == 0 { 0.5 } else { 1.0 };
            for a in 0..net.n_arcs() {
                for k in 0..n_slots {
                    s.tt[a * n_slots + k] = net.free_flow_time_s(a) * rng.gen_range(lo..3.0f32);
                }
            }
            s.seal();
            let prep = PreparedSnapshot::new(&rn, s.view()).expect("valid snapshot");
            let mut slow = Searcher::new(&rn);
            slow.set_astar(false);
            slow.set_chains(false);
            let mut fast = Searcher::new(&rn);
            // Every other case with the exact free-flow potential, computed per query.
            fast.set_hierarchy(case % 2 == 1);
            let (mut a, mut b) = (Route::default(), Route::default());
            let n = net.n_nodes() as u32;
            let horizon = n_slots as f64 * slot_s;
            for _ in 0..10 {
                let (from, to) = (rng.gen_range(0..n), rng.gen_range(0..n));
                let depart = rng.gen_range(-20.0..horizon + 50.0);
                for mode in [Mode::Fifo, Mode::Static] {
                    let x = slow.route(&prep, &TdQuery::new(from, to, depart, mode), &mut a);
                    let y = fast.route(&prep, &TdQuery::new(from, to, depart, mode), &mut b);
                    assert_eq!(x, y, "case {case} {mode} {from}->{to}");
                    if x.is_err() {
                        continue;
                    }
                    let close = |p: f64, q: f64| (p - q).abs() <= 1e-9 * p.abs().max(1.0);
                    let what = format!("case {case} {mode} {from}->{to} at {depart}");
                    assert!(
                        close(a.arrival, b.arrival),
                        "{what}: {} vs {}",
                        a.arrival,
                        b.arrival
                    );
                    if let (Some(p), Some(q)) = (a.planned_travel_time, b.planned_travel_time) {
                        assert!(close(p, q), "{what}: planned {p} vs {q}");
                    }
                    // The fast route is a real path whose traversed arrival is its answer.
                    assert_eq!((b.path[0], *b.path.last().unwrap()), (from, to), "{what}");
                    for (i, &arc) in b.arcs.iter().enumerate() {
                        assert_eq!(net.tail(arc as usize), b.path[i], "{what}");
                        assert_eq!(net.head(arc as usize), b.path[i + 1], "{what}");
                    }
                    checked += 1;
                }
            }
        }
        assert!(
            checked > 3000 && shortcuts > 1000,
            "{checked} routes, {shortcuts} chains"
        );
    }

    /// A known arrival ([`TdQuery::with_known_arrival`]) and a replanning query
    /// ([`TdQuery::replan`]) against the unbounded search on road-like networks: with the exact
    /// best arrival, with the previous snapshot's route replayed on this one (what replanning
    /// passes), and with a bound no route meets (the fallback search), the answer is the same,
    /// path, times and arrival; likewise replanned
    /// with the target's distances kept or computed. Random values make exact ties between
    /// paths (where the two may pick different but equally fast paths) practically impossible.
    #[test]
    fn a_known_arrival_changes_no_answer() {
        let mut rng = ChaCha8Rng::seed_from_u64(29);
        let mut checked = 0;
        for case in 0..300 {
            let net = Arc::new(roads(&mut rng));
            // Every third case without the CCH, the others with it (the default).
            let rn = if case % 3 == 2 {
                RoutingNetwork::with_potential(net.clone(), crate::CorePotential::Landmarks)
            } else {
                RoutingNetwork::new(net.clone())
            };
            let n_slots = rng.gen_range(1..6);
            let slot_s = rng.gen_range(5.0..120.0);
            let mut before =
                Snapshot::filled(net.fingerprint(), net.n_arcs(), n_slots, 0.0, slot_s, 1.0);
            for a in 0..net.n_arcs() {
                for k in 0..n_slots {
                    before.tt[a * n_slots + k] =
                        net.free_flow_time_s(a) * rng.gen_range(1.0..3.0f32);
                }
            }
            before.seal();
            // The next prediction: a fifth of the values changed by up to a factor 2.
            let mut after = before.clone();
            for v in after.tt.iter_mut() {
                if rng.gen_bool(0.2) {
                    *v = (*v * rng.gen_range(0.5..2.0f32)).max(1e-3);
                }
            }
            after.seal();
            let (p0, p1) = (
                PreparedSnapshot::new(&rn, before.view()).expect("valid snapshot"),
                PreparedSnapshot::new(&rn, after.view()).expect("valid snapshot"),
            );
            let (mut plain, mut bounded) = (Searcher::new(&rn), Searcher::new(&rn));
            let (mut old, mut want) = (Route::default(), Route::default());
            let (mut got, mut plan) = (Route::default(), Route::default());
            // Target distances kept from the plan's search, and from the previous query's
            // (for another target: must be ignored).
            let (mut kept, mut stale) = (TargetDistances::default(), TargetDistances::default());
            let n = net.n_nodes() as u32;
            for _ in 0..10 {
                let (from, to) = (rng.gen_range(0..n), rng.gen_range(0..n));
                let depart = rng.gen_range(-20.0..n_slots as f64 * slot_s + 50.0);
                for mode in [Mode::Fifo, Mode::Static] {
                    let what = format!("case {case} {mode} {from}->{to} at {depart}");
                    let x = plain.route(&p1, &TdQuery::new(from, to, depart, mode), &mut want);
                    std::mem::swap(&mut kept, &mut stale);
                    let y = plain.route(&p0, &TdQuery::new(from, to, depart, mode), &mut old);
                    plain.target_distances(&rn, to, &mut kept);
                    if x.is_err() || y.is_err() {
                        continue;
                    }
                    assert_eq!(kept.target(), rn.hierarchy.as_ref().map(|_| to), "{what}");
                    // In the mode's own costs (static: the departure slot's sums).
                    let own = |r: &Route| match mode {
                        Mode::Static => depart + r.planned_travel_time.unwrap(),
                        _ => r.arrival,
                    };
                    let replayed = match mode {
                        Mode::Static => own(&want) + 1.0,
                        _ => {
                            p1.replay(&old.path, &old.arcs, depart, &mut plan).unwrap();
                            plan.arrival
                        }
                    };
                    for known in [own(&want), replayed, own(&want) - 1.0] {
                        let z = bounded.route(
                            &p1,
                            &TdQuery::new(from, to, depart, mode).with_known_arrival(known),
                            &mut got,
                        );
                        assert_eq!(z, Ok(()), "{what}, known {known}");
                        assert_eq!(got, want, "{what}, known {known}");
                        checked += 1;
                    }
                    if mode == Mode::Fifo {
                        // Rerouted from the old plan, and from the answer itself (whose times
                        // are then taken from the plan, not traversed again).
                        bounded
                            .route(&p1, &TdQuery::replan(&plan), &mut got)
                            .unwrap();
                        assert_eq!(got, want, "{what}, replanned from the old plan");
                        let alt_pops = bounded.last_popped();
                        bounded.set_hierarchy(true);
                        bounded
                            .route(&p1, &TdQuery::replan(&plan), &mut got)
                            .unwrap();
                        assert_eq!(got, want, "{what}, replanned, distances computed");
                        let exact_pops = bounded.last_popped();
                        bounded.set_hierarchy(false);
                        // Kept distances: the same potential as computed ones, so the same
                        // search; another target's are ignored (the landmarks' bound).
                        let same_target = stale.target() == Some(to);
                        let stale_pops = if same_target { exact_pops } else { alt_pops };
                        for (k, pops) in [(&kept, exact_pops), (&stale, stale_pops)] {
                            bounded
                                .route(&p1, &TdQuery::replan(&plan).with_distances(k), &mut got)
                                .unwrap();
                            assert_eq!(got, want, "{what}, replanned with kept distances");
                            assert_eq!(bounded.last_popped(), pops, "{what}, kept distances");
                        }
                        p1.replay(&want.path, &want.arcs, depart, &mut plan)
                            .unwrap();
                        bounded
                            .route(&p1, &TdQuery::replan(&plan), &mut got)
                            .unwrap();
                        assert_eq!(got, want, "{what}, replanned from the answer");
                    }
                }
            }
        }
        assert!(checked > 3000, "{checked} answers");
    }
}
