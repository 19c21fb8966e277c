//! A contraction hierarchy of the core graph under free-flow times, for an exact lower bound
//! on the time left to the target: the search's early potential (CH potentials, Strasser &
//! Zeitz 2021).
//!
//! Why: on cal, the bound of eight ALT landmarks is about 0.91 of a route's travel time, while
//! the free-flow time itself is about 0.995 of it (routes on a predicted snapshot). A search
//! guided by the exact free-flow time pops far fewer nodes (docs/ROUTING.md has the figures).
//!
//! **Built once per network** on the core graph (`horizon.rs`: core nodes, joined by arcs and
//! chains; 1,365 nodes on cal). Nodes are contracted one by one, the one with the smallest
//! edge difference first (lazy updates); contracting `v` adds a shortcut `u -> w` for each pair
//! of remaining neighbours unless a witness search finds a path from `u` to `w` avoiding `v`
//! that is no longer. The witness search gives up after a few hundred nodes and then adds the
//! shortcut: that is never wrong, only a larger hierarchy. Each node keeps the edges to the
//! nodes contracted after it: its **upward** edges (out of it) and **downward** ones (into it).
//!
//! **Per query** ([`Query`]): a backward search from the target over the edges into each node
//! from above labels the target's upward space. The distance from any `v` is then
//! `d(v) = min(label(v), min over v's upward edges (v, w, len) of len + d(w))`: a shortest path
//! in a contraction hierarchy goes up, then down. One sweep from the top rank down computes it
//! for every node (PHAST). That is linear in the core, so only small cores get a hierarchy
//! ([`MAX_NODES`]); asking node by node with memos (Strasser & Zeitz) was tried on cal and
//! cost as much as the pops it saved.

use crate::heap::MinHeap;

/// Core graphs up to this many nodes get a hierarchy. A query computes the distances of every
/// core node ([`Query::start`], linear in the core: about 9 us on cal's 1,365 nodes); on
/// larger cores that costs more than the search saves, and the landmarks' bound stays.
pub(crate) const MAX_NODES: usize = 8192;

/// Nodes a witness search settles at most before it gives up (and the shortcut is added).
const WITNESS_SETTLED: usize = 400;

/// A contraction hierarchy: per rank, the edges to higher ranks, both directions.
#[derive(Debug, Default)]
pub(crate) struct Hierarchy {
    /// Per node: its rank (the order of contraction).
    rank: Vec<u32>,
    /// Per rank `r`: its upward edges `r -> up_head[e]`, `e` in `up_first[r]..up_first[r + 1]`.
    up: Csr,
    /// Per rank `r`: the edges `down_head[e] -> r` from higher ranks.
    down: Csr,
}

/// Edges by rank, in CSR form.
#[derive(Debug, Default)]
struct Csr {
    first: Vec<u32>,
    head: Vec<u32>,
    len: Vec<f64>,
}

impl Csr {
    fn of(lists: Vec<Vec<(u32, f64)>>) -> Self {
        let mut c = Csr {
            first: Vec::with_capacity(lists.len() + 1),
            ..Csr::default()
        };
        c.first.push(0);
        for list in lists {
            for (h, l) in list {
                c.head.push(h);
                c.len.push(l);
            }
            c.first.push(c.head.len() as u32);
        }
        c
    }

    #[inline]
    fn edges(&self, r: u32) -> std::ops::Range<usize> {
        self.first[r as usize] as usize..self.first[r as usize + 1] as usize
    }
}

impl Hierarchy {
    /// The hierarchy of the graph on nodes `0..n` with the directed `edges` `(from, to, len)`
    /// (`len >= 0`; loops are dropped, of parallel edges the shortest counts).
    pub fn build(n: usize, edges: impl IntoIterator<Item = (u32, u32, f64)>) -> Self {
        let mut g = Contraction::new(n);
        for (u, v, len) in edges {
            debug_assert!(len >= 0.0, "edge lengths are non-negative");
            if u != v {
                g.add(u, v, len);
            }
        }
        let mut queue = MinHeap::default();
        for v in 0..n as u32 {
            let p = g.priority(v);
            queue.push(p, v);
        }
        let mut order = Vec::with_capacity(n);
        let (mut ups, mut downs) = (vec![Vec::new(); n], vec![Vec::new(); n]);
        while let Some((p, v)) = queue.pop() {
            if g.done[v as usize] {
                continue;
            }
            // Lazy update: the priority may have grown since it was queued.
            let now = g.priority(v);
            if now > p && queue.peek_key().is_some_and(|next| now > next) {
                queue.push(now, v);
                continue;
            }
            let (up, down) = g.contract(v);
            ups[v as usize] = up;
            downs[v as usize] = down;
            order.push(v);
        }
        debug_assert_eq!(order.len(), n);
        let mut rank = vec![0u32; n];
        for (r, &v) in order.iter().enumerate() {
            rank[v as usize] = r as u32;
        }
        let by_rank = |mut lists: Vec<Vec<(u32, f64)>>| {
            let lists = order.iter().map(|&v| {
                let mut l = std::mem::take(&mut lists[v as usize]);
                for e in &mut l {
                    e.0 = rank[e.0 as usize];
                }
                l
            });
            Csr::of(lists.collect())
        };
        let (up, down) = (by_rank(ups), by_rank(downs));
        Hierarchy { rank, up, down }
    }

    /// Node `v`'s rank, the index of its distance in [`Query::distances`].
    #[inline]
    pub fn rank(&self, v: u32) -> u32 {
        self.rank[v as usize]
    }

    pub fn n_nodes(&self) -> usize {
        self.rank.len()
    }
}

/// The graph being contracted: adjacency of the nodes not contracted yet.
struct Contraction {
    out: Vec<Vec<(u32, f64)>>,
    inc: Vec<Vec<(u32, f64)>>,
    done: Vec<bool>,
    /// Per node: neighbours contracted before it (spreads the contraction over the graph).
    deleted: Vec<u32>,
    witness: Witness,
}

impl Contraction {
    fn new(n: usize) -> Self {
        Contraction {
            out: vec![Vec::new(); n],
            inc: vec![Vec::new(); n],
            done: vec![false; n],
            deleted: vec![0; n],
            witness: Witness::new(n),
        }
    }

    /// Adds `u -> v` or shortens the one there.
    fn add(&mut self, u: u32, v: u32, len: f64) {
        fn set(list: &mut Vec<(u32, f64)>, x: u32, len: f64) {
            match list.iter_mut().find(|e| e.0 == x) {
                Some(e) => e.1 = e.1.min(len),
                None => list.push((x, len)),
            }
        }
        set(&mut self.out[u as usize], v, len);
        set(&mut self.inc[v as usize], u, len);
    }

    /// The shortcuts contracting `v` now needs, passed to `f(u, w, len)`.
    fn shortcuts(&mut self, v: u32, mut f: impl FnMut(u32, u32, f64)) {
        let (inc, out) = (&self.inc[v as usize], &self.out[v as usize]);
        for &(u, lu) in inc {
            let far = out.iter().filter(|e| e.0 != u).map(|e| lu + e.1);
            let Some(limit) = far.reduce(f64::max) else {
                continue;
            };
            self.witness.run(&self.out, u, v, limit);
            for &(w, lw) in out {
                if w != u && self.witness.dist(w) > lu + lw {
                    f(u, w, lu + lw);
                }
            }
        }
    }

    /// Edge difference (shortcuts added minus edges removed) plus the contracted neighbours.
    fn priority(&mut self, v: u32) -> f64 {
        let mut added = 0i64;
        self.shortcuts(v, |_, _, _| added += 1);
        let removed = (self.inc[v as usize].len() + self.out[v as usize].len()) as i64;
        (added - removed) as f64 + f64::from(self.deleted[v as usize])
    }

    /// Contracts `v`: returns its upward and downward edges and adds its shortcuts.
    #[allow(clippy::type_complexity)]
    fn contract(&mut self, v: u32) -> (Vec<(u32, f64)>, Vec<(u32, f64)>) {
        let mut adds = Vec::new();
        self.shortcuts(v, |u, w, len| adds.push((u, w, len)));
        let up = std::mem::take(&mut self.out[v as usize]);
        let down = std::mem::take(&mut self.inc[v as usize]);
        self.done[v as usize] = true;
        for &(w, _) in &up {
            self.inc[w as usize].retain(|e| e.0 != v);
            self.deleted[w as usize] += 1;
        }
        for &(u, _) in &down {
            self.out[u as usize].retain(|e| e.0 != v);
            self.deleted[u as usize] += 1;
        }
        for (u, w, len) in adds {
            self.add(u, w, len);
        }
        (up, down)
    }
}

/// Bounded Dijkstra among the nodes not contracted yet, around one node being contracted.
struct Witness {
    dist: Vec<f64>,
    at: Vec<u32>,
    generation: u32,
    heap: MinHeap,
}

impl Witness {
    fn new(n: usize) -> Self {
        Witness {
            dist: vec![f64::INFINITY; n],
            at: vec![0; n],
            generation: 0,
            heap: MinHeap::default(),
        }
    }

    fn dist(&self, v: u32) -> f64 {
        if self.at[v as usize] == self.generation {
            self.dist[v as usize]
        } else {
            f64::INFINITY
        }
    }

    /// Distances from `s` avoiding `skip`, exact up to `limit` unless it gave up (then some are
    /// left too long, which only adds shortcuts).
    fn run(&mut self, out: &[Vec<(u32, f64)>], s: u32, skip: u32, limit: f64) {
        self.generation += 1;
        self.heap.clear();
        self.at[s as usize] = self.generation;
        self.dist[s as usize] = 0.0;
        self.heap.push(0.0, s);
        let mut settled = 0;
        while let Some((d, u)) = self.heap.pop() {
            if d > self.dist(u) {
                continue;
            }
            settled += 1;
            if d > limit || settled > WITNESS_SETTLED {
                break;
            }
            for &(w, len) in &out[u as usize] {
                let nd = d + len;
                if w != skip && nd < self.dist(w) {
                    self.at[w as usize] = self.generation;
                    self.dist[w as usize] = nd;
                    self.heap.push(nd, w);
                }
            }
        }
    }
}

/// Per-thread buffers of the distances to one target at a time.
#[derive(Debug, Default)]
pub(crate) struct Query {
    /// Per rank: the backward search's label, then the distance to the target.
    dist: Vec<f64>,
    heap: MinHeap,
}

impl Query {
    /// Computes every node's distance to a target: `seeds` are `(node, d)` with `d` the
    /// distance from the node to the target (the target itself with 0, or the ends a target
    /// off the graph is reached from). A backward search from the seeds over the downward
    /// edges labels their upward space; one sweep from the top rank down then takes
    /// `d(x) = min(label(x), min over x's upward edges of len + d(head))`, whose heads all
    /// come later in the order and so are final (PHAST, Delling et al. 2011). Both are
    /// linear passes over small arrays, cheaper than asking node by node.
    pub fn start(&mut self, h: &Hierarchy, seeds: impl IntoIterator<Item = (u32, f64)>) {
        let n = h.n_nodes();
        self.dist.clear();
        self.dist.resize(n, f64::INFINITY);
        self.heap.clear();
        for (v, d) in seeds {
            let r = h.rank[v as usize];
            self.label(r, d);
        }
        while let Some((d, r)) = self.heap.pop() {
            if d > self.dist[r as usize] {
                continue;
            }
            for e in h.down.edges(r) {
                self.label(h.down.head[e], d + h.down.len[e]);
            }
        }
        let (up, dist) = (&h.up, &mut self.dist);
        for x in (0..n).rev() {
            let mut d = dist[x];
            for e in up.edges(x as u32) {
                let w = up.head[e] as usize;
                debug_assert!(w > x, "upward edges go to higher ranks");
                d = d.min(up.len[e] + dist[w]);
            }
            dist[x] = d;
        }
    }

    #[inline]
    fn label(&mut self, r: u32, d: f64) {
        if d < self.dist[r as usize] {
            self.dist[r as usize] = d;
            self.heap.push(d, r);
        }
    }

    /// The distance from node `v` to the target of the last [`Self::start`] (`INFINITY` if
    /// there is no path).
    #[inline]
    pub fn distance(&self, h: &Hierarchy, v: u32) -> f64 {
        self.dist[h.rank[v as usize] as usize]
    }

    /// Every node's distance, by rank ([`Hierarchy::rank`]).
    pub fn distances(&self) -> &[f64] {
        &self.dist
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_graph(rng: &mut ChaCha8Rng) -> (usize, Vec<(u32, u32, f64)>) {
        let n = rng.gen_range(1..60);
        let m = rng.gen_range(0..4 * n);
        let mut edges = Vec::new();
        for _ in 0..m {
            let (u, v) = (rng.gen_range(0..n as u32), rng.gen_range(0..n as u32));
            // Integer lengths make ties (and equal witnesses) common; 0 is allowed.
            let len = f64::from(rng.gen_range(0..20u32));
            edges.push((u, v, len));
            if rng.gen_bool(0.5) {
                edges.push((v, u, len));
            }
        }
        (n, edges)
    }

    #[test]
    fn distances_equal_dijkstra_on_random_graphs() {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut q = Query::default();
        let mut finite = 0;
        for case in 0..400 {
            let (n, edges) = random_graph(&mut rng);
            let h = Hierarchy::build(n, edges.iter().copied());
            for _ in 0..4 {
                // One target, or several seeds (a target reached through them).
                let k = if rng.gen_bool(0.5) {
                    1
                } else {
                    rng.gen_range(1..4)
                };
                let seeds: Vec<(u32, f64)> = (0..k)
                    .map(|i| {
                        let d = if i == 0 && k == 1 {
                            0.0
                        } else {
                            rng.gen_range(0.0..30.0)
                        };
                        (rng.gen_range(0..n as u32), d)
                    })
                    .collect();
                let want = crate::test_networks::to_target(n, &edges, &seeds);
                q.start(&h, seeds.iter().copied());
                for v in 0..n as u32 {
                    let got = q.distance(&h, v);
                    let w = want[v as usize];
                    assert!(
                        got == w || (got - w).abs() <= 1e-9 * w.max(1.0),
                        "case {case}: node {v} got {got}, want {w} (seeds {seeds:?})"
                    );
                    finite += w.is_finite() as usize;
                }
            }
        }
        assert!(
            finite > 10_000,
            "the cases must mostly be connected: {finite}"
        );
    }

    #[test]
    fn a_witness_search_that_gives_up_keeps_distances_exact() {
        // A long path 0 -> 1 -> ... -> k plus a detour through a hub: the witness search around
        // the hub cannot see to the end of the path, so it adds shortcuts; distances must hold.
        let k = (WITNESS_SETTLED + 50) as u32;
        let hub = k + 1;
        let mut edges: Vec<(u32, u32, f64)> = (0..k).map(|i| (i, i + 1, 1.0)).collect();
        edges.push((0, hub, 1.0));
        edges.push((hub, k, 1.0));
        let n = k as usize + 2;
        let h = Hierarchy::build(n, edges.iter().copied());
        let mut q = Query::default();
        q.start(&h, [(k, 0.0)]);
        let want = crate::test_networks::to_target(n, &edges, &[(k, 0.0)]);
        for v in 0..n as u32 {
            assert_eq!(q.distance(&h, v), want[v as usize], "node {v}");
        }
        assert_eq!(q.distance(&h, 0), 2.0);
    }
}
