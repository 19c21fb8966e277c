//! Landmarks for the part of a route past the snapshot's horizon, built per snapshot.
//!
//! From the start of a snapshot's last slot on, every arc costs its last-slot value, whatever the
//! time (the last value holds). A route longer than the horizon (on cal, random routes take hours
//! and the horizon is an hour) spends most of its search there, and in that regime the exact
//! costs are static: ALT landmarks built on the last slot's values give a bound that is tight
//! for them, where the free-flow landmarks of [`crate::RoutingNetwork`] only know that a road is
//! never faster than free flow. The search uses them for labels past the horizon only
//! (`search.rs` explains why that keeps it exact).
//!
//! Building them is 2 x k Dijkstra runs, so they run on the **core graph** (`chains.rs`: the
//! nodes that are not interior, joined by arcs and whole chains: 1,365 of cal's 21,048 nodes),
//! and only the core nodes' rows are stored (175 KB on cal instead of 2.7 MB for every node). A
//! search with chains pushes only core nodes; of the interior ones it needs the target's row,
//! which [`target_row`] computes per query from the target's chains (exact: a path to or from an
//! interior node runs along one of its chains to the chain's ends), and an interior source gets
//! the early bound alone (`search.rs`). The landmark nodes are fixed
//! per network (the free-flow landmarks, moved to a core node), so nothing is chosen per
//! snapshot. The runs are spread over the workers of [`crate::Parallel`] (tasks by landmark and
//! direction), with one heap per worker.

use tdroute_common::RoadNetwork;

use crate::chains::{Chains, NONE};
use crate::heap::MinHeap;
use crate::landmarks::Landmarks;
use crate::prepared::{parts, Parallel};
use std::sync::{Arc, Mutex};

/// The core graph of a network, compact (core nodes renumbered `0..n_core`), built once: an
/// edge per arc between core nodes and per chain. Its weights come from each snapshot.
#[derive(Debug, Default)]
pub(crate) struct CoreGraph {
    /// Core index of each node, or [`NONE`] for interior nodes.
    index: Vec<u32>,
    /// Landmarks (core indices), fixed per network, and the same as node ids.
    landmarks: Vec<u32>,
    landmark_nodes: Vec<u32>,
    fwd: Csr,
    bwd: Csr,
}

/// Adjacency of the core graph; `src[e] < n_arcs` is an arc, `n_arcs + c` chain `c`.
#[derive(Debug, Default)]
struct Csr {
    first: Vec<u32>,
    head: Vec<u32>,
    src: Vec<u32>,
}

impl Csr {
    /// `edges` as (from, to, src) in core indices; sorted here.
    fn of(n_core: usize, mut edges: Vec<(u32, u32, u32)>) -> Self {
        edges.sort_unstable();
        let mut first = vec![0u32; n_core + 1];
        for &(u, _, _) in &edges {
            first[u as usize + 1] += 1;
        }
        for u in 0..n_core {
            first[u + 1] += first[u];
        }
        Csr {
            first,
            head: edges.iter().map(|e| e.1).collect(),
            src: edges.iter().map(|e| e.2).collect(),
        }
    }

    /// Snapshot weights of every edge: an arc's last-slot value or a chain's sum.
    fn weights(&self, m: usize, chains: &Chains, last: &[f32], tails: &[f64], w: &mut Vec<f64>) {
        w.clear();
        w.extend(self.src.iter().map(|&s| {
            let s = s as usize;
            if s < m {
                last[s] as f64
            } else {
                tails[chains.first[s - m] as usize]
            }
        }));
    }
}

impl CoreGraph {
    /// The core graph of `net`, with landmarks at the free-flow landmarks (an interior one
    /// moved to a chain's start).
    pub fn build(net: &RoadNetwork, chains: &Chains, free_flow: &Landmarks) -> Self {
        let (n, m) = (net.n_nodes(), net.n_arcs());
        let mut index = vec![NONE; n];
        let mut n_core = 0u32;
        for (i, &interior) in index.iter_mut().zip(&chains.interior) {
            if !interior {
                *i = n_core;
                n_core += 1;
            }
        }
        let mut edges = Vec::new();
        for a in 0..m {
            let (u, v) = (index[net.tail(a) as usize], index[net.head(a) as usize]);
            if u != NONE && v != NONE {
                edges.push((u, v, a as u32));
            }
        }
        for c in 0..chains.len() {
            let (u, v) = (chains.start[c], chains.end[c]);
            edges.push((index[u as usize], index[v as usize], (m + c) as u32));
        }
        let reversed = edges.iter().map(|&(u, v, s)| (v, u, s)).collect();
        let (mut landmarks, mut landmark_nodes) = (Vec::new(), Vec::new());
        for &v in &free_flow.nodes {
            let core = if chains.interior[v as usize] {
                match chains.through(v).first() {
                    Some(&c) => chains.start[c as usize],
                    None => continue, // on a ring no core node reaches: useless as a landmark
                }
            } else {
                v
            };
            if !landmark_nodes.contains(&core) {
                landmark_nodes.push(core);
                landmarks.push(index[core as usize]);
            }
        }
        CoreGraph {
            index,
            landmarks,
            landmark_nodes,
            fwd: Csr::of(n_core as usize, edges),
            bwd: Csr::of(n_core as usize, reversed),
        }
    }

    pub fn has_landmarks(&self) -> bool {
        !self.landmarks.is_empty()
    }

    /// Core nodes; core index `c` is the node of row `c` (`RoutingNetwork::row` puts the core
    /// nodes first, in id order, as the indices are given here).
    pub fn n_core(&self) -> usize {
        self.fwd.first.len().saturating_sub(1)
    }

    /// Every edge as `(from, to, src)` in core indices, `src` as in [`Csr`].
    pub fn edges(&self) -> impl Iterator<Item = (u32, u32, u32)> + '_ {
        let f = &self.fwd;
        (0..self.n_core() as u32).flat_map(move |u| {
            let r = f.first[u as usize] as usize..f.first[u as usize + 1] as usize;
            r.map(move |e| (u, f.head[e], f.src[e]))
        })
    }
}

/// Reused storage for [`build`]: the distance arrays of the last snapshot's landmarks and the
/// search buffers, so a long-running router allocates them once.
#[derive(Debug, Default)]
pub(crate) struct HorizonBuffers {
    nodes: Vec<u32>,
    fwd: Vec<f64>,
    bwd: Vec<f64>,
    /// Core distances per direction, landmark-major: `core[i * n_core + c]`.
    core: [Vec<f64>; 2],
    weights: [Vec<f64>; 2],
    /// One heap per worker.
    heaps: Vec<Mutex<MinHeap>>,
}

impl HorizonBuffers {
    /// Takes back a finished snapshot's landmarks.
    pub fn recycle(&mut self, lm: Landmarks) {
        let (nodes, fwd, bwd) = lm.into_parts();
        self.nodes = nodes;
        self.fwd = fwd;
        self.bwd = bwd;
    }
}

/// Dijkstra runs of one build at most (forward and backward per landmark).
const MAX_TASKS: usize = 32;
/// Landmarks of one build at most.
pub(crate) const MAX_LANDMARKS: usize = MAX_TASKS / 2;

/// The network's landmarks with distances under the per-arc weights `last` (the last slot's
/// values), `tails` being the chain suffix sums of the same weights (`PreparedSnapshot`). The
/// 2 x k core Dijkstra runs, then the two directions' fill-in, are spread over `par`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn build(
    net: &RoadNetwork,
    chains: &Chains,
    core: &CoreGraph,
    rows: &Arc<[u32]>,
    last: &[f32],
    tails: &[f64],
    buf: &mut HorizonBuffers,
    par: &dyn Parallel,
) -> Landmarks {
    let (m, k, nc) = (net.n_arcs(), core.landmarks.len(), core.n_core());
    assert!(2 * k <= MAX_TASKS, "at most {} landmarks", MAX_TASKS / 2);
    let workers = par.workers().max(1);
    if buf.heaps.len() < workers {
        buf.heaps.resize_with(workers, Default::default);
    }
    let csrs = [&core.fwd, &core.bwd];
    for (csr, w) in csrs.iter().zip(buf.weights.iter_mut()) {
        csr.weights(m, chains, last, tails, w);
    }
    for d in buf.core.iter_mut() {
        d.clear();
        d.resize(k * nc, f64::INFINITY);
    }
    {
        // Task t: landmark t % k, forward if t < k.
        let [cf, cb] = &mut buf.core;
        let dists = parts::<MAX_TASKS, _>(cf.chunks_mut(nc.max(1)).chain(cb.chunks_mut(nc.max(1))));
        let (heaps, weights) = (&buf.heaps, &buf.weights);
        par.run(&|me| {
            let mut heap = heaps[me].lock().unwrap_or_else(|e| e.into_inner());
            for t in (me..2 * k).step_by(workers) {
                let dir = usize::from(t >= k);
                let (csr, w) = (csrs[dir], &weights[dir]);
                let mut dist = dists[t].lock().unwrap_or_else(|e| e.into_inner());
                let Some(dist) = dist.as_deref_mut() else {
                    continue;
                };
                crate::landmarks::dijkstra(core.landmarks[t % k], dist, &mut heap, |u, relax| {
                    let r = csr.first[u as usize] as usize..csr.first[u as usize + 1] as usize;
                    for e in r {
                        relax(csr.head[e], w[e]);
                    }
                });
            }
        });
    }
    // Core rows only: a search looks up the rows of the nodes it pushes, which are core nodes,
    // and of its target, whose row an interior target gets from `target_row`.
    let mut fwd = std::mem::take(&mut buf.fwd);
    let mut bwd = std::mem::take(&mut buf.bwd);
    for (out, dist) in [(&mut fwd, &buf.core[0]), (&mut bwd, &buf.core[1])] {
        out.clear();
        out.resize(nc * k, f64::INFINITY);
        for (v, &ci) in core.index.iter().enumerate() {
            if ci != NONE {
                let r = rows[v] as usize;
                debug_assert!(r < nc, "core nodes have the first rows");
                for i in 0..k {
                    out[r * k + i] = dist[i * nc + ci as usize];
                }
            }
        }
    }
    let mut at = std::mem::take(&mut buf.nodes);
    at.clear();
    at.extend_from_slice(&core.landmark_nodes);
    Landmarks::from_distances(at, rows.clone(), fwd, bwd)
}

/// The distances of interior node `t` to and from the landmarks of `lm` (built by [`build`] on
/// the per-arc weights `last`, `tails` their chain suffix sums), from its chains' ends: a path to
/// or from an interior node runs along one of its chains. Writes `d(L_i, t)` to `ft[i]` and
/// `d(t, L_i)` to `bt[i]` (infinite if no chain leads there).
#[allow(clippy::too_many_arguments)]
pub(crate) fn target_row(
    net: &RoadNetwork,
    ch: &Chains,
    rows: &[u32],
    last: &[f32],
    tails: &[f64],
    lm: &Landmarks,
    t: u32,
    ft: &mut [f64],
    bt: &mut [f64],
) {
    let k = lm.k;
    ft[..k].fill(f64::INFINITY);
    bt[..k].fill(f64::INFINITY);
    for &c in ch.through(t) {
        let Some((j, acc)) = ch.reach(net, c, t, |a| f64::from(last[a])) else {
            continue;
        };
        let (start, _) = lm.row(rows[ch.start[c as usize] as usize]);
        let (_, end) = lm.row(rows[ch.end[c as usize] as usize]);
        // d(L, t) over this chain: d(L, start) plus the arcs up to t; d(t, L): the rest of the
        // chain from t plus d(end, L).
        for i in 0..k {
            ft[i] = ft[i].min(start[i] + acc);
            bt[i] = bt[i].min(tails[j + 1] + end[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_networks::roads;
    use crate::RoutingNetwork;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::sync::Arc;

    #[test]
    fn core_graph_distances_equal_dijkstra_on_the_whole_network() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut checked = 0;
        for case in 0..300 {
            let net = roads(&mut rng);
            let rn = RoutingNetwork::new(Arc::new(net));
            let (net, ch) = (rn.network(), &rn.chains);
            let last: Vec<f32> = (0..net.n_arcs())
                .map(|a| net.free_flow_time_s(a) * rng.gen_range(0.5..3.0f32))
                .collect();
            let tails = crate::prepared::chain_tails(&rn, &last, Vec::new());
            let mut buf = HorizonBuffers::default();
            let lm = build(
                net,
                ch,
                &rn.core,
                &rn.row,
                &last,
                &tails,
                &mut buf,
                &crate::prepared::Serial,
            );
            let nodes = lm.nodes.clone();
            assert!(
                nodes.iter().all(|&l| !ch.interior[l as usize]),
                "core landmarks"
            );
            let w: Vec<f64> = last.iter().map(|&x| x as f64).collect();
            let (mut dist, mut heap) = (vec![0.0; net.n_nodes()], MinHeap::default());
            // Core nodes from the table, interior ones from their chains' ends.
            assert!(lm.k == 0 || lm.n_rows() == rn.core.n_core());
            let (mut ft, mut bt) = ([0.0; MAX_LANDMARKS], [0.0; MAX_LANDMARKS]);
            for (i, &l) in nodes.iter().enumerate() {
                for forward in [true, false] {
                    crate::landmarks::sssp(net, &rn.rev, &w, l, forward, &mut dist, &mut heap);
                    for (v, &want) in dist.iter().enumerate() {
                        let got = if (rn.row[v] as usize) < lm.n_rows() {
                            lm.distance(v as u32, i, forward)
                        } else {
                            target_row(
                                net, ch, &rn.row, &last, &tails, &lm, v as u32, &mut ft, &mut bt,
                            );
                            if forward {
                                ft[i]
                            } else {
                                bt[i]
                            }
                        };
                        let ok = if want.is_finite() {
                            (got - want).abs() <= 1e-9 * want.max(1.0)
                        } else {
                            got.is_infinite()
                        };
                        assert!(
                            ok,
                            "case {case}, landmark {l}, node {v}, fwd {forward}: {got} vs {want}"
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 10_000, "{checked}");
    }
}
