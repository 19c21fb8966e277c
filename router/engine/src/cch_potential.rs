//! The CCH potential of one query: exact distances to the target under a customized metric
//! (`cch.rs`), computed lazily, node by node, as the search asks (Strasser, Wagner, Zeitz,
//! "Space-efficient, Fast and Exact Routing in Time-dependent Road Networks", ESA 2020).
//!
//! [`CchQuery::start`] runs the backward search of the target: up its elimination tree (its
//! ancestors, in rank order), relaxing each one's upward edges with their downward lengths,
//! so every ancestor `z` gets `back(z)`, its shortest distance to the target over downward
//! paths. The distance from any node `v` is then the best upward path from `v`
//! to some ancestor of the target plus that ancestor's `back`; every node above `v` on an
//! upward path is an ancestor of `v`, so
//! `d(v) = min(back(v), min over v's upward edges (v, h, len) of len + d(h))`, asked with a
//! memo per rank. [`CchQuery::distance`] walks up `v`'s elimination tree to the first rank it
//! knows and fills in the ranks below it from the top down: the memoized ranks are always
//! closed upwards, so every head it needs is known.
//!
//! All buffers are per rank and validated by a generation stamp: a query costs what it
//! touches, and allocates nothing after warm-up.

use crate::cch::{Cch, CchMetric};
use crate::chains::NONE;

/// Per-thread buffers of one target's CCH distances under one metric.
#[derive(Debug, Default)]
pub(crate) struct CchQuery {
    /// Per rank: the backward search's label and the distance to the target, with their
    /// stamps, in one record: a rank the search or the walk reaches costs one cache line, not
    /// one per array.
    memo: Vec<Memo>,
    generation: u32,
    /// The target's ancestors (the backward search's ranks), then the walk of `distance`.
    ranks: Vec<u32>,
}

/// One rank's state in a [`CchQuery`].
#[derive(Debug, Clone, Copy)]
struct Memo {
    /// The distance to the target (valid iff `dist_at == generation`).
    dist: f64,
    /// The backward search's label (valid iff `back_at == generation`).
    back: f64,
    dist_at: u32,
    back_at: u32,
}

const FRESH: Memo = Memo {
    dist: f64::INFINITY,
    back: f64::INFINITY,
    dist_at: 0,
    back_at: 0,
};

impl CchQuery {
    /// Starts a target whose distance from rank `r` is `d` for each `(r, d)` of `seeds` (the
    /// target's own rank with 0, or the ranks an interior target is reached from).
    pub fn start(&mut self, cch: &Cch, m: &CchMetric, seeds: impl IntoIterator<Item = (u32, f64)>) {
        let n = cch.n_nodes();
        if self.memo.len() != n {
            *self = CchQuery {
                memo: vec![FRESH; n],
                generation: 0,
                ranks: Vec::new(),
            };
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.memo.fill(FRESH);
            self.generation = 1;
        }
        let g = self.generation;
        self.ranks.clear();
        let mut several = false;
        for (i, (r, d)) in seeds.into_iter().enumerate() {
            several |= i > 0;
            // Mark the ancestors not yet marked (with infinite labels).
            let mut x = r;
            while x != NONE && self.memo[x as usize].back_at != g {
                self.memo[x as usize].back_at = g;
                self.memo[x as usize].back = f64::INFINITY;
                self.ranks.push(x);
                x = cch.parent[x as usize];
            }
            let b = &mut self.memo[r as usize].back;
            *b = b.min(d);
        }
        if several {
            self.ranks.sort_unstable();
        }
        for &x in &self.ranks {
            let d = self.memo[x as usize].back;
            if d == f64::INFINITY {
                continue;
            }
            for e in cch.edges(x) {
                // Every head is an ancestor of `x`, hence marked.
                let h = cch.head[e] as usize;
                let via = m.down[e] + d;
                if via < self.memo[h].back {
                    self.memo[h].back = via;
                }
            }
        }
    }

    /// The distance from rank `r` to the target of the last [`Self::start`] (`INFINITY` if
    /// there is no path).
    #[inline]
    pub fn distance(&mut self, cch: &Cch, m: &CchMetric, r: u32) -> f64 {
        let memo = &self.memo[r as usize];
        if memo.dist_at == self.generation {
            return memo.dist;
        }
        self.walk(cch, m, r)
    }

    #[inline(never)]
    fn walk(&mut self, cch: &Cch, m: &CchMetric, r: u32) -> f64 {
        let g = self.generation;
        // The ranks of the backward search stay in `ranks[..mark]`; the walk goes above them.
        let mark = self.ranks.len();
        let mut x = r;
        while x != NONE && self.memo[x as usize].dist_at != g {
            self.ranks.push(x);
            x = cch.parent[x as usize];
        }
        while self.ranks.len() > mark {
            let x = self.ranks.pop().unwrap_or(r) as usize;
            let memo = &self.memo;
            let own = if memo[x].back_at == g {
                memo[x].back
            } else {
                f64::INFINITY
            };
            let es = cch.edges(x as u32);
            let d = upward_min(own, &cch.head[es.clone()], &m.up[es], |h| {
                debug_assert_eq!(memo[h].dist_at, g, "heads are known ancestors");
                memo[h].dist
            });
            self.memo[x].dist = d;
            self.memo[x].dist_at = g;
        }
        self.memo[r as usize].dist
    }
}

/// `min(own, min over i of len[i] + dist(head[i]))`, with four running minima: one minimum
/// would chain every edge's comparison on the one before (the walk's inner loop, where the
/// top ranks have hundreds of upward edges), four let them overlap. The same value (a minimum
/// does not depend on the order it is taken in).
#[inline(always)]
fn upward_min(own: f64, head: &[u32], len: &[f64], dist: impl Fn(usize) -> f64) -> f64 {
    debug_assert_eq!(head.len(), len.len());
    let mut acc = [own, f64::INFINITY, f64::INFINITY, f64::INFINITY];
    let (h4, len4) = (head.chunks_exact(4), len.chunks_exact(4));
    let (hr, lr) = (h4.remainder(), len4.remainder());
    for (h, l) in h4.zip(len4) {
        for j in 0..4 {
            let via = l[j] + dist(h[j] as usize);
            if via < acc[j] {
                acc[j] = via;
            }
        }
    }
    for (&h, &l) in hr.iter().zip(lr) {
        let via = l + dist(h as usize);
        if via < acc[0] {
            acc[0] = via;
        }
    }
    acc[0].min(acc[1]).min(acc[2].min(acc[3]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Lazy distances, asked in random order and repeatedly, equal Dijkstra's for single and
    /// several seeds, on random graphs (zero lengths, loops, parallel edges, disconnected).
    #[test]
    fn lazy_distances_equal_dijkstra() {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let mut q = CchQuery::default();
        let mut finite = 0;
        for case in 0..400 {
            let n = rng.gen_range(1..60);
            let mut edges = Vec::new();
            let mut w = Vec::new();
            for _ in 0..rng.gen_range(0..4 * n) {
                let (u, v) = (rng.gen_range(0..n as u32), rng.gen_range(0..n as u32));
                edges.push((u, v));
                w.push(f64::from(rng.gen_range(0..20u32)));
            }
            let xy: Vec<(f64, f64)> = (0..n).map(|_| (rng.gen(), rng.gen())).collect();
            let cch = Cch::build(n, &xy, &edges);
            let mut m = CchMetric::default();
            m.customize(&cch, |i| w[i]);
            for _ in 0..4 {
                let k = rng.gen_range(1..4);
                let seeds: Vec<(u32, f64)> = (0..k)
                    .map(|i| {
                        let d = if k == 1 && i == 0 {
                            0.0
                        } else {
                            rng.gen_range(0.0..30.0)
                        };
                        (rng.gen_range(0..n as u32), d)
                    })
                    .collect();
                let weighted: Vec<(u32, u32, f64)> = edges
                    .iter()
                    .zip(&w)
                    .map(|(&(u, v), &l)| (u, v, l))
                    .collect();
                let want = crate::test_networks::to_target(n, &weighted, &seeds);
                q.start(
                    &cch,
                    &m,
                    seeds.iter().map(|&(v, d)| (cch.rank[v as usize], d)),
                );
                for _ in 0..2 * n {
                    let v = rng.gen_range(0..n as u32);
                    let got = q.distance(&cch, &m, cch.rank[v as usize]);
                    let x = want[v as usize];
                    assert!(
                        got == x || (got - x).abs() <= 1e-9 * x.max(1.0),
                        "case {case}: node {v} got {got}, want {x} (seeds {seeds:?})"
                    );
                    finite += x.is_finite() as usize;
                }
            }
        }
        assert!(finite > 10_000, "{finite}");
    }
}
