//! ALT lower bounds (Goldberg & Harrelson 2005): distances to and from a few landmarks under
//! per-arc lower-bound weights give, by the triangle inequality, a lower bound on the remaining
//! distance from any node to the target. Built once per network on free-flow times (a few
//! Dijkstra runs, tens of ms on cal), reused for every snapshot.

use std::sync::Arc;

use tdroute_common::RoadNetwork;

use crate::heap::MinHeap;

/// Relative margin by which every landmark bound is shrunk before the search uses it as a
/// potential: the landmark distances and the arc evaluations are rounded sums, so an exact
/// bound can come out a few ulps above the true remaining time, which would make the potential
/// inadmissible by that much. Shrinking it by 1e-9 keeps it strictly on the admissible side
/// (far below any real difference between routes).
pub(crate) const BOUND_SHRINK: f64 = 1.0 - 1e-9;

/// Incoming arcs per node (reverse CSR), for backward searches (the landmarks' distances to a
/// node need Dijkstra on the reversed arcs).
#[derive(Debug, Clone)]
pub struct ReverseGraph {
    /// Node `v`'s in-arcs are `arc[first_in[v]..first_in[v + 1]]`.
    pub first_in: Vec<u32>,
    /// Arc ids, grouped by head node.
    pub arc: Vec<u32>,
}

impl ReverseGraph {
    /// The in-arcs of every node of `net`.
    pub fn of(net: &RoadNetwork) -> Self {
        let n = net.n_nodes();
        let mut first_in = vec![0u32; n + 1];
        for a in 0..net.n_arcs() {
            first_in[net.head(a) as usize + 1] += 1;
        }
        for u in 0..n {
            first_in[u + 1] += first_in[u];
        }
        let mut next = first_in.clone();
        let mut arc = vec![0u32; net.n_arcs()];
        for a in 0..net.n_arcs() {
            let h = net.head(a) as usize;
            arc[next[h] as usize] = a as u32;
            next[h] += 1;
        }
        ReverseGraph { first_in, arc }
    }
}

/// Landmark distances, row-major: `fwd[r * k + i] = d(L_i, v)`, `bwd[r * k + i] = d(v, L_i)`
/// with `r = rows[v]`, the node's row in the network's search tables (`RoutingNetwork::row`:
/// core nodes first, so the rows a search reads are packed together).
#[derive(Debug, Clone)]
pub struct Landmarks {
    /// How many landmarks (the free-flow set may have fewer than asked for on a small network).
    pub k: usize,
    /// The landmark nodes.
    pub nodes: Vec<u32>,
    rows: Arc<[u32]>,
    fwd: Vec<f64>,
    bwd: Vec<f64>,
}

/// How many landmarks: more tighten the bound but cost per evaluated node.
pub const DEFAULT_LANDMARKS: usize = 8;

impl Landmarks {
    /// Picks up to `k` landmarks by farthest-point selection and computes their distances under
    /// `weight[arc]` (which must be a lower bound on every arc's travel time), stored at the
    /// nodes' `rows` (a permutation of `0..n`).
    pub fn build(
        net: &RoadNetwork,
        rev: &ReverseGraph,
        weight: &[f64],
        k: usize,
        rows: Arc<[u32]>,
    ) -> Self {
        let n = net.n_nodes();
        let k = k.min(n);
        debug_assert_eq!(rows.len(), n);
        let mut lm = Landmarks {
            k,
            nodes: Vec::with_capacity(k),
            rows,
            fwd: vec![f64::INFINITY; n * k],
            bwd: vec![f64::INFINITY; n * k],
        };
        if k == 0 {
            return lm;
        }
        let g = Weighted { net, rev, weight };
        let mut heap = MinHeap::default();
        let mut dist = vec![f64::INFINITY; n];
        // min over chosen landmarks of the (forward + backward) distance: farthest point next.
        let mut closeness = vec![f64::INFINITY; n];
        // Start from the node farthest from node 0.
        g.sssp(0, true, &mut dist, &mut heap);
        let mut next = farthest(&dist).unwrap_or(0);
        for i in 0..k {
            lm.nodes.push(next);
            g.sssp(next, true, &mut dist, &mut heap);
            for (&r, &d) in lm.rows.iter().zip(&dist) {
                lm.fwd[r as usize * k + i] = d;
            }
            g.sssp(next, false, &mut dist, &mut heap);
            for ((&r, &d), c) in lm.rows.iter().zip(&dist).zip(closeness.iter_mut()) {
                let r = r as usize;
                lm.bwd[r * k + i] = d;
                *c = c.min(lm.fwd[r * k + i].min(d));
            }
            match farthest(&closeness) {
                Some(v) if !lm.nodes.contains(&v) => next = v,
                _ => {
                    lm.k = i + 1;
                    break;
                }
            }
        }
        if lm.k < k {
            // Compact to the landmarks actually built.
            let (old, new) = (k, lm.k);
            let compact = |d: &[f64]| -> Vec<f64> {
                (0..n)
                    .flat_map(|r| d[r * old..r * old + new].to_vec())
                    .collect()
            };
            lm.fwd = compact(&lm.fwd);
            lm.bwd = compact(&lm.bwd);
        }
        lm
    }

    /// Landmarks at `nodes` with distances computed elsewhere (row-major, see the type), for
    /// every row or for the first rows only (the core rows of past-the-horizon landmarks,
    /// `horizon.rs`: the other rows are then never looked up).
    pub(crate) fn from_distances(
        nodes: Vec<u32>,
        rows: Arc<[u32]>,
        fwd: Vec<f64>,
        bwd: Vec<f64>,
    ) -> Self {
        debug_assert_eq!(fwd.len(), bwd.len());
        debug_assert!(fwd.len().is_multiple_of(nodes.len().max(1)));
        debug_assert!(fwd.len() <= rows.len() * nodes.len());
        Landmarks {
            k: nodes.len(),
            nodes,
            rows,
            fwd,
            bwd,
        }
    }

    /// Rows with distances stored: every node's, or the first ones only (see
    /// [`Self::from_distances`]).
    pub(crate) fn n_rows(&self) -> usize {
        self.fwd.len() / self.k.max(1)
    }

    /// Row `r`'s distances: `(d(L_i, v))_i` and `(d(v, L_i))_i`.
    #[inline]
    pub(crate) fn row(&self, r: u32) -> (&[f64], &[f64]) {
        let (k, r) = (self.k, r as usize * self.k);
        (&self.fwd[r..r + k], &self.bwd[r..r + k])
    }

    /// `d(L_i, v)` if `forward`, else `d(v, L_i)`. `v`'s row must be stored (see `n_rows`).
    pub fn distance(&self, v: u32, i: usize, forward: bool) -> f64 {
        let d = if forward { &self.fwd } else { &self.bwd };
        d[self.rows[v as usize] as usize * self.k + i]
    }

    /// The node list and the distance arrays, for reuse.
    pub(crate) fn into_parts(self) -> (Vec<u32>, Vec<f64>, Vec<f64>) {
        (self.nodes, self.fwd, self.bwd)
    }

    /// Lower bound on `d(v, t)` under the build weights (0 when nothing is known), or
    /// `INFINITY` when the landmarks prove that `v` cannot reach `t` (`t` reaches a landmark that
    /// `v` does not, or a landmark reaches `v` but not `t`). Keeping those cases infinite, rather
    /// than dropping the term, is what keeps the bound consistent along every arc.
    #[inline]
    pub fn bound(&self, v: u32, t: u32) -> f64 {
        self.bound_rows(self.rows[v as usize], self.rows[t as usize])
    }

    /// [`Self::bound`] of the nodes at rows `rv` and `rt`.
    ///
    /// Branch-free: with `a = d(L,t) - d(L,v)` and `b = d(v,L) - d(t,L)` the unreachable cases
    /// are exactly the ones where `a` or `b` is `+inf` (a finite distance minus an infinite one
    /// is `-inf`, two infinite ones give NaN), so the maximum of 0 and every `a`, `b` that is not
    /// NaN is the bound, infinite ones included. `x > m` is false for NaN, so it is skipped.
    #[inline]
    pub(crate) fn bound_rows(&self, rv: u32, rt: u32) -> f64 {
        let (ft, bt) = self.row(rt);
        self.bound_to(rv, ft, bt)
    }

    /// [`Self::bound_rows`] with the target's distances given (`ft[i] = d(L_i, t)`,
    /// `bt[i] = d(t, L_i)`), for a target whose row is not stored.
    #[inline]
    pub(crate) fn bound_to(&self, rv: u32, ft: &[f64], bt: &[f64]) -> f64 {
        let (fv, bv) = self.row(rv);
        let (ft, bt) = (&ft[..self.k], &bt[..self.k]);
        let mut best = 0.0f64;
        for i in 0..self.k {
            // d(v,t) >= d(L,t) - d(L,v)   and   d(v,t) >= d(v,L) - d(t,L)
            let a = ft[i] - fv[i];
            let b = bv[i] - bt[i];
            best = if a > best { a } else { best };
            best = if b > best { b } else { best };
        }
        best
    }
}

/// Node with the largest finite value of `d` (ties: lowest id), skipping `d == 0`.
fn farthest(d: &[f64]) -> Option<u32> {
    let mut best: Option<(f64, u32)> = None;
    for (v, &x) in d.iter().enumerate() {
        if x.is_finite() && x > 0.0 && best.is_none_or(|(b, _)| x > b) {
            best = Some((x, v as u32));
        }
    }
    best.map(|(_, v)| v)
}

/// A network with per-arc weights, both ways round: what a landmark's Dijkstra runs on.
pub(crate) struct Weighted<'a> {
    pub net: &'a RoadNetwork,
    pub rev: &'a ReverseGraph,
    /// Per arc: its weight (a lower bound on its travel time).
    pub weight: &'a [f64],
}

impl Weighted<'_> {
    /// Plain Dijkstra from `s` into `dist`, forward over out-arcs or backward over in-arcs.
    pub fn sssp(&self, s: u32, forward: bool, dist: &mut [f64], heap: &mut MinHeap) {
        let (net, rev, weight) = (self.net, self.rev, self.weight);
        dijkstra(s, dist, heap, |u, relax| {
            if forward {
                for a in net.out_arcs(u) {
                    relax(net.head(a), weight[a]);
                }
            } else {
                let r = rev.first_in[u as usize] as usize..rev.first_in[u as usize + 1] as usize;
                for &a in &rev.arc[r] {
                    relax(net.tail(a as usize), weight[a as usize]);
                }
            }
        });
    }
}

/// The static Dijkstra loop behind every landmark distance: from `s`, `expand(u, relax)` calls
/// `relax(v, w)` for each neighbour `v` of `u` at distance `w`. Leaves `dist[v] = d(s, v)`.
pub(crate) fn dijkstra(
    s: u32,
    dist: &mut [f64],
    heap: &mut MinHeap,
    mut expand: impl FnMut(u32, &mut dyn FnMut(u32, f64)),
) {
    dist.fill(f64::INFINITY);
    heap.clear();
    dist[s as usize] = 0.0;
    heap.push(0.0, s);
    while let Some((d, u)) = heap.pop() {
        if d > dist[u as usize] {
            continue;
        }
        expand(u, &mut |v, w| {
            let nd = d + w;
            if nd < dist[v as usize] {
                dist[v as usize] = nd;
                heap.push(nd, v);
            }
        });
    }
}
