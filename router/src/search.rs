//! The one Dijkstra loop shared by every mode, and the per-thread [`Router`] owning its buffers.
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
//! All per-node arrays are validated by generation stamps, so a query costs O(nodes touched),
//! not O(n), and after warm-up allocates nothing.

use tdroute_common::NodeId;

use crate::eval::{fifo_arrival, ArcCost, FifoFast, PaperFast, StaticFast};
use crate::heap::MinHeap;
use crate::landmarks::Landmarks;
use crate::{Mode, PreparedSnapshot, Route, RouteError, RoutingNetwork};

const NO_PRED: u32 = u32::MAX;

/// Per-thread query engine; owns every search buffer.
#[derive(Debug)]
pub struct Router {
    generation: u32,
    /// Everything the search keeps per node, in one 32-byte record (one cache line access).
    nodes: Vec<NodeState>,
    heap: MinHeap,
    astar: bool,
    chains: bool,
    popped: usize,
}

/// Per-node search state, valid by generation stamps.
#[derive(Debug, Clone, Copy)]
#[repr(C)]
struct NodeState {
    /// Label (arrival time); with `pred` valid iff `reached == generation`.
    time: f64,
    /// Cached potential, valid iff `pot_at == generation`.
    pot: f64,
    reached: u32,
    /// Settled iff `settled == generation` (label setting only).
    settled: u32,
    pot_at: u32,
    pred: u32,
}

const FRESH: NodeState = NodeState {
    time: f64::INFINITY,
    pot: 0.0,
    reached: 0,
    settled: 0,
    pot_at: 0,
    pred: NO_PRED,
};

/// The potential of one query: a scaled landmark bound towards the target, or none.
#[derive(Clone, Copy)]
struct Potential<'a> {
    lm: Option<&'a Landmarks>,
    scale: f64,
    target: u32,
}

impl Router {
    pub fn new(rn: &RoutingNetwork) -> Self {
        let mut r = Router {
            generation: 0,
            nodes: Vec::new(),
            heap: MinHeap::default(),
            astar: true,
            chains: true,
            popped: 0,
        };
        r.ensure(rn.network().n_nodes());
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

    /// Queue entries popped by the last query (search effort).
    pub fn last_popped(&self) -> usize {
        self.popped
    }

    fn ensure(&mut self, n: usize) {
        if self.nodes.len() != n {
            self.nodes = vec![FRESH; n];
            self.generation = 0;
        }
    }

    fn next_generation(&mut self) {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            // Wrapped after 4 billion queries: reset once so old stamps cannot alias.
            self.nodes.fill(FRESH);
            self.generation = 1;
        }
        self.heap.clear();
        self.popped = 0;
    }

    #[inline]
    fn time_of(&self, v: u32) -> f64 {
        if self.nodes[v as usize].reached == self.generation {
            self.nodes[v as usize].time
        } else {
            f64::INFINITY
        }
    }

    #[inline]
    fn potential(&mut self, p: &Potential, v: u32) -> f64 {
        let Some(lm) = p.lm else { return 0.0 };
        let i = v as usize;
        if self.nodes[i].pot_at != self.generation {
            self.nodes[i].pot_at = self.generation;
            self.nodes[i].pot = p.scale * lm.bound(v, p.target);
        }
        self.nodes[i].pot
    }

    /// The one search loop. `LITERAL` selects Algorithm 1's policy (see the module doc).
    #[allow(clippy::too_many_arguments)]
    fn search<C: ArcCost, const LITERAL: bool>(
        &mut self,
        rn: &RoutingNetwork,
        chains: bool,
        cost: &C,
        pot: Potential,
        from: u32,
        to: u32,
        t0: f64,
    ) {
        self.next_generation();
        let net = rn.network();
        let pass = &rn.pass_through;
        let g = self.generation;
        self.nodes[from as usize].reached = g;
        self.nodes[from as usize].time = t0;
        self.nodes[from as usize].pred = NO_PRED;
        let k0 = t0 + self.potential(&pot, from);
        if k0.is_finite() {
            self.heap.push(k0, from);
        }
        let mut last_key = f64::NEG_INFINITY;
        while let Some((key, u)) = self.heap.pop() {
            self.popped += 1;
            let ui = u as usize;
            if LITERAL {
                if key > self.nodes[ui].time {
                    continue; // outdated entry: expanding it would change nothing
                }
            } else {
                if self.nodes[ui].settled == g {
                    continue;
                }
                self.nodes[ui].settled = g;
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
            for arc in net.out_arcs(u) {
                let v = net.head(arc);
                let vi = v as usize;
                if !LITERAL && self.nodes[vi].settled == g {
                    continue;
                }
                let alt = cost.arrival(arc, tu);
                debug_assert!(alt > tu, "travel times are positive");
                if alt < self.time_of(v) {
                    self.nodes[vi].reached = g;
                    self.nodes[vi].time = alt;
                    self.nodes[vi].pred = arc as u32;
                    if LITERAL {
                        if v != to {
                            self.heap.push(alt, v);
                        }
                    } else if chains && pass[vi] && v != to {
                        self.walk_chain(rn, cost, &pot, arc, alt, to);
                    } else {
                        self.push_settling(&pot, v, alt);
                    }
                }
            }
        }
    }

    #[inline]
    fn push_settling(&mut self, pot: &Potential, v: u32, time: f64) {
        let k = time + self.potential(pot, v);
        if k.is_finite() {
            self.heap.push(k, v); // infinite: v provably cannot reach the target
        }
    }

    /// Follows a chain from the head of `arc` (just labelled `t`) until a node that is not
    /// pass-through, the target, or a node already labelled at least as early; pushes the end.
    fn walk_chain<C: ArcCost>(
        &mut self,
        rn: &RoutingNetwork,
        cost: &C,
        pot: &Potential,
        mut arc: usize,
        mut t: f64,
        to: u32,
    ) {
        let g = self.generation;
        loop {
            // Ways on, without the U-turn or loops (never faster under FIFO).
            let ways = &rn.cont[rn.cont_first[arc] as usize..rn.cont_first[arc + 1] as usize];
            let mut best = f64::INFINITY;
            let mut next = None;
            for c in ways {
                let arr = cost.arrival(c.arc as usize, t);
                if arr < best {
                    best = arr;
                    next = Some(*c);
                }
            }
            let Some(c) = next else {
                return; // dead end
            };
            let hi = c.head as usize;
            if self.nodes[hi].settled == g || best >= self.time_of(c.head) {
                return;
            }
            self.nodes[hi].reached = g;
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

    /// Earliest-arrival (or paper/static) route from `from` to `to` leaving at `depart_s`.
    pub fn route(
        &mut self,
        snap: &PreparedSnapshot,
        from: NodeId,
        to: NodeId,
        depart_s: f64,
        mode: Mode,
        out: &mut Route,
    ) -> Result<(), RouteError> {
        let net = snap.rn.network();
        let n = net.n_nodes();
        for u in [from, to] {
            if u as usize >= n {
                return Err(RouteError::UnknownNode(u));
            }
        }
        self.ensure(n);
        let view = snap.view();
        let pot = Potential {
            lm: if self.astar && mode != Mode::Paper && snap.scale > 0.0 {
                snap.landmarks()
            } else {
                None
            },
            scale: snap.scale,
            target: to,
        };
        let slot = view.slot_of(depart_s);
        let (rn, chains) = (snap.rn, self.chains);
        match mode {
            Mode::Fifo => {
                let cost = FifoFast(snap.slot_major());
                self.search::<_, false>(rn, chains, &cost, pot, from, to, depart_s)
            }
            Mode::Paper => {
                let cost = PaperFast(snap.slot_major());
                self.search::<_, true>(rn, false, &cost, pot, from, to, depart_s)
            }
            Mode::Static => self.search::<_, false>(
                rn,
                chains,
                &StaticFast(snap.slot_weights(slot)),
                pot,
                from,
                to,
                depart_s,
            ),
        }
        let label = self.time_of(to);
        if !label.is_finite() {
            return Err(RouteError::Unreachable);
        }
        out.clear();
        out.mode = mode;
        out.from = from;
        out.to = to;
        out.depart = depart_s;
        // Walk the predecessor arcs back from the target.
        let mut v = to;
        out.path.push(v);
        while v != from {
            let a = self.nodes[v as usize].pred;
            debug_assert_ne!(a, NO_PRED);
            out.arcs.push(a);
            v = net.tail(a as usize);
            out.path.push(v);
        }
        out.path.reverse();
        out.arcs.reverse();
        match mode {
            Mode::Paper => {
                // Algorithm 1's own labels: the time each path node was reached with.
                for &u in &out.path[..out.path.len() - 1] {
                    out.entry_times.push(self.nodes[u as usize].time);
                }
                out.arrival = label;
            }
            Mode::Fifo | Mode::Static => {
                // Drive the path under fifo evaluation.
                let mut t = depart_s;
                let mut planned = 0.0;
                for &a in &out.arcs {
                    out.entry_times.push(t);
                    t = fifo_arrival(&view, a as usize, t);
                    planned += view.profile(a as usize)[slot] as f64;
                }
                debug_assert!(
                    mode != Mode::Fifo || t == label,
                    "re-driven arrival {t} != label {label}"
                );
                out.arrival = t;
                if mode == Mode::Static {
                    out.planned_travel_time = Some(planned);
                }
            }
        }
        out.travel_time = out.arrival - depart_s;
        Ok(())
    }
}
