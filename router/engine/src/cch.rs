//! A customizable contraction hierarchy (CCH) of the core graph: exact lower bounds on the time
//! left to the target for networks of any size (Dibbelt, Strasser, Wagner, JEA 2016; as A*
//! potentials for time-dependent routing: Strasser, Wagner, Zeitz, ESA 2020).
//!
//! Three phases, split the way a snapshot stream needs them:
//!
//! - **Once per network** ([`Cch::build`]): a nested-dissection order of the core graph
//!   (`dissection.rs`), then the metric-independent contraction: contracting the nodes in that
//!   order, each node's higher neighbours become a clique. The result is a chordal supergraph
//!   of the core graph, kept as each rank's upward edges (to higher ranks, sorted), and its
//!   elimination tree (a rank's parent is its lowest higher neighbour). No weights are used.
//! - **Once per snapshot** ([`CchMetric::customize`]): the core graph's per-edge weights (here
//!   the snapshot's per-arc minima, or its last-slot values) are put on the supergraph's edges,
//!   then every lower triangle `{r, x, y}` (`r` below `x` below `y`) shortens `x -> y` by
//!   `x -> r -> y` and `y -> x` by `y -> r -> x`, in rank order. Afterwards for every pair of
//!   nodes some shortest path runs up the ranks and then down (the CCH property), so an
//!   upward search from one node and one from the other meet on its top.
//! - **Per query** (`cch_potential.rs`): from the target, one backward search up the
//!   elimination tree; then a node's distance to the target is asked lazily, node by node, as
//!   the TD-A* search reaches it.
//!
//! Why a CCH and not the contraction hierarchy of `hierarchy.rs`: that one is built on free-flow
//! times once per network and swept in full for every target, fine on cal's core of 1,365 nodes
//! and too slow above a few thousand; the CCH is customized for each snapshot on its own per-arc
//! minima (a tighter bound than scaled free flow) and asked only where the search goes.

use crate::chains::NONE;
use crate::dissection::{self, Graph};

/// The metric-independent part: order, chordal supergraph, elimination tree.
#[derive(Debug, Default)]
pub(crate) struct Cch {
    /// Per core index: its rank.
    pub rank: Vec<u32>,
    /// Per rank `r`: its upward edges `first[r]..first[r + 1]` (into `head`), heads ascending.
    pub first: Vec<u32>,
    pub head: Vec<u32>,
    /// Per rank: the parent in the elimination tree (its lowest higher neighbour), or `NONE`.
    pub parent: Vec<u32>,
    /// Per input edge (in the order given to [`Cch::build`]): the supergraph edge it lies on
    /// and whether it runs upward (from the lower rank); `NONE` for a loop.
    input: Vec<(u32, bool)>,
}

impl Cch {
    /// The CCH of the graph on `0..n` with the directed `edges` `(from, to)` (parallel edges
    /// and loops allowed) at positions `xy` (for the order only).
    #[cfg(test)]
    pub fn build(n: usize, xy: &[(f64, f64)], edges: &[(u32, u32)]) -> Self {
        Self::with_order(&Self::order(n, xy, edges), edges)
    }

    /// The nested-dissection order (`dissection.rs`) of the graph on `0..n` with the directed
    /// `edges` at positions `xy`: `order[i]` is the node ranked `i`.
    pub fn order(n: usize, xy: &[(f64, f64)], edges: &[(u32, u32)]) -> Vec<u32> {
        debug_assert_eq!(xy.len(), n);
        // Undirected adjacency for the order.
        let mut deg = vec![0u32; n + 1];
        for &(u, v) in edges {
            if u != v {
                deg[u as usize + 1] += 1;
                deg[v as usize + 1] += 1;
            }
        }
        for i in 0..n {
            deg[i + 1] += deg[i];
        }
        let first = deg;
        let mut fill = first.clone();
        let mut adj = vec![0u32; first[n] as usize];
        for &(u, v) in edges {
            if u != v {
                adj[fill[u as usize] as usize] = v;
                fill[u as usize] += 1;
                adj[fill[v as usize] as usize] = u;
                fill[v as usize] += 1;
            }
        }
        dissection::order(&Graph {
            first: &first,
            adj: &adj,
            xy,
        })
    }

    /// The CCH for a given contraction `order` (every node of `0..order.len()` once).
    pub fn with_order(order: &[u32], edges: &[(u32, u32)]) -> Self {
        let n = order.len();
        let mut rank = vec![0u32; n];
        for (r, &v) in order.iter().enumerate() {
            rank[v as usize] = r as u32;
        }
        // Per rank: the higher neighbours, sorted and without duplicates.
        let mut up: Vec<Vec<u32>> = vec![Vec::new(); n];
        for &(u, v) in edges {
            let (a, b) = (rank[u as usize], rank[v as usize]);
            if a != b {
                up[a.min(b) as usize].push(a.max(b));
            }
        }
        for l in &mut up {
            l.sort_unstable();
            l.dedup();
        }
        let mut parent = vec![NONE; n];
        let mut merged = Vec::new();
        for r in 0..n {
            // Contracting `r` makes its higher neighbours a clique: the lowest of them gets
            // the others (it is contracted next among them).
            let Some(&p) = up[r].first() else { continue };
            parent[r] = p;
            if up[r].len() > 1 {
                let (lo, hi) = up.split_at_mut(p as usize);
                let (mine, theirs) = (&lo[r][1..], &mut hi[0]);
                merged.clear();
                merge_sorted(theirs, mine, &mut merged);
                std::mem::swap(theirs, &mut merged);
            }
        }
        let mut first = Vec::with_capacity(n + 1);
        let mut head = Vec::new();
        first.push(0);
        for l in up {
            head.extend_from_slice(&l);
            first.push(head.len() as u32);
        }
        let mut cch = Cch {
            rank,
            first,
            head,
            parent,
            input: Vec::new(),
        };
        cch.input = edges
            .iter()
            .map(|&(u, v)| {
                let (a, b) = (cch.rank[u as usize], cch.rank[v as usize]);
                if a == b {
                    return (NONE, false);
                }
                let e = cch.edge(a.min(b), a.max(b));
                (e.unwrap_or(NONE), a < b)
            })
            .collect();
        cch
    }

    /// Ranks (nodes of the supergraph).
    pub fn n_nodes(&self) -> usize {
        self.rank.len()
    }

    /// Supergraph edges.
    pub fn n_edges(&self) -> usize {
        self.head.len()
    }

    /// Rank `r`'s upward edges.
    #[inline]
    pub fn edges(&self, r: u32) -> std::ops::Range<usize> {
        self.first[r as usize] as usize..self.first[r as usize + 1] as usize
    }

    /// The edge from rank `lo` up to rank `hi`, if there is one.
    fn edge(&self, lo: u32, hi: u32) -> Option<u32> {
        let r = self.edges(lo);
        let base = r.start;
        self.head[r]
            .binary_search(&hi)
            .ok()
            .map(|i| (base + i) as u32)
    }

    /// Depth of the elimination tree (the longest path from a rank to its root, in nodes).
    pub fn depth(&self) -> usize {
        let mut d = vec![0u32; self.n_nodes()];
        let mut max = 0;
        for r in (0..self.n_nodes()).rev() {
            let p = self.parent[r];
            d[r] = if p == NONE { 1 } else { d[p as usize] + 1 };
            max = max.max(d[r]);
        }
        max as usize
    }
}

/// `a` and `b` (each sorted, without duplicates) merged into `out`, without duplicates.
fn merge_sorted(a: &[u32], b: &[u32], out: &mut Vec<u32>) {
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => {
                out.push(a[i]);
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                out.push(b[j]);
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                out.push(a[i]);
                i += 1;
                j += 1;
            }
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
}

/// One metric on a [`Cch`]: per supergraph edge (lower rank `r` to higher `h`) the length of
/// `r -> h` (`up`) and of `h -> r` (`down`), customized so that the CCH property holds.
/// Recomputed in place for every snapshot (the vectors keep their room).
#[derive(Debug, Default)]
pub(crate) struct CchMetric {
    pub up: Vec<f64>,
    pub down: Vec<f64>,
}

impl CchMetric {
    /// Customizes for the input edges' weights (`weight(i)` for the `i`-th edge given to
    /// [`Cch::build`]; non-negative, `INFINITY` allowed): the basic customization, every lower
    /// triangle in rank order.
    pub fn customize(&mut self, cch: &Cch, weight: impl Fn(usize) -> f64) {
        let m = cch.n_edges();
        for v in [&mut self.up, &mut self.down] {
            v.clear();
            v.resize(m, f64::INFINITY);
        }
        for (i, &(e, upward)) in cch.input.iter().enumerate() {
            if e == NONE {
                continue;
            }
            let w = weight(i);
            let slot = if upward {
                &mut self.up[e as usize]
            } else {
                &mut self.down[e as usize]
            };
            *slot = slot.min(w);
        }
        let (up, down, head) = (&mut self.up, &mut self.down, &cch.head);
        for r in 0..cch.n_nodes() as u32 {
            let edges = cch.edges(r);
            for e1 in edges.clone() {
                let (x_up, x_down) = (up[e1], down[e1]); // r -> x, x -> r
                if x_up == f64::INFINITY && x_down == f64::INFINITY {
                    continue;
                }
                let x = head[e1];
                // The higher neighbours of `r` above `x` are higher neighbours of `x` too
                // (chordal): walk both sorted lists together.
                let mut e3 = cch.first[x as usize] as usize;
                for e2 in e1 + 1..edges.end {
                    let y = head[e2];
                    while head[e3] < y {
                        e3 += 1;
                    }
                    debug_assert_eq!(head[e3], y, "the supergraph is chordal");
                    // x -> r -> y, y -> r -> x.
                    up[e3] = up[e3].min(x_down + up[e2]);
                    down[e3] = down[e3].min(down[e2] + x_up);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heap::MinHeap;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// After customization, for every pair the shortest up-then-down path equals Dijkstra's
    /// distance (the CCH property), on random graphs with random orders and with the
    /// nested-dissection one.
    #[test]
    fn up_down_distances_equal_dijkstra() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut finite = 0;
        for case in 0..300 {
            let n = rng.gen_range(1..40);
            let mut edges = Vec::new();
            let mut w = Vec::new();
            for _ in 0..rng.gen_range(0..3 * n) {
                let (u, v) = (rng.gen_range(0..n as u32), rng.gen_range(0..n as u32));
                edges.push((u, v));
                w.push(f64::from(rng.gen_range(0..20u32)));
            }
            let xy: Vec<(f64, f64)> = (0..n).map(|_| (rng.gen(), rng.gen())).collect();
            let cch = if case % 2 == 0 {
                Cch::build(n, &xy, &edges)
            } else {
                let mut order: Vec<u32> = (0..n as u32).collect();
                for i in (1..n).rev() {
                    order.swap(i, rng.gen_range(0..=i));
                }
                Cch::with_order(&order, &edges)
            };
            let mut m = CchMetric::default();
            m.customize(&cch, |i| w[i]);
            for s in 0..n as u32 {
                let want = dijkstra(n, &edges, &w, s);
                // Upward from s (forward lengths), upward from t (backward lengths).
                let fwd = upward(&cch, &m, cch.rank[s as usize], true);
                for t in 0..n as u32 {
                    let bwd = upward(&cch, &m, cch.rank[t as usize], false);
                    let got = (0..n)
                        .map(|r| fwd[r] + bwd[r])
                        .fold(f64::INFINITY, f64::min);
                    assert_eq!(got, want[t as usize], "case {case}: {s} -> {t}");
                    finite += got.is_finite() as usize;
                }
            }
        }
        assert!(finite > 20_000, "{finite}");
    }

    /// Distances from rank `r` over upward edges (`forward`: lengths `up`, else `down`: the
    /// distances *to* `r` of the nodes above), by rank.
    fn upward(cch: &Cch, m: &CchMetric, r: u32, forward: bool) -> Vec<f64> {
        let mut d = vec![f64::INFINITY; cch.n_nodes()];
        d[r as usize] = 0.0;
        for x in r as usize..cch.n_nodes() {
            if d[x] == f64::INFINITY {
                continue;
            }
            for e in cch.edges(x as u32) {
                let len = if forward { m.up[e] } else { m.down[e] };
                let h = cch.head[e] as usize;
                d[h] = d[h].min(d[x] + len);
            }
        }
        d
    }

    fn dijkstra(n: usize, edges: &[(u32, u32)], w: &[f64], s: u32) -> Vec<f64> {
        let mut d = vec![f64::INFINITY; n];
        let mut heap = MinHeap::default();
        d[s as usize] = 0.0;
        heap.push(0.0, s);
        while let Some((k, u)) = heap.pop() {
            if k > d[u as usize] {
                continue;
            }
            for (i, &(a, b)) in edges.iter().enumerate() {
                if a == u && k + w[i] < d[b as usize] {
                    d[b as usize] = k + w[i];
                    heap.push(k + w[i], b);
                }
            }
        }
        d
    }
}
