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
//! Building them is 2 x k Dijkstra runs, so they run on the **core graph** (`core_graph.rs`:
//! the nodes that are not interior, joined by arcs and whole chains: 1,365 of cal's 21,048 nodes),
//! and only the core nodes' rows are stored (175 KB on cal instead of 2.7 MB for every node). A
//! search with chains pushes only core nodes; of the interior ones it needs the target's row,
//! which [`target_row`] computes per query from the target's chains (exact: a path to or from an
//! interior node runs along one of its chains to the chain's ends), and an interior source gets
//! the early bound alone (`search.rs`). The landmark nodes are fixed
//! per network (the free-flow landmarks, moved to a core node), so nothing is chosen per
//! snapshot. The runs are spread over the workers of [`crate::Parallel`] (tasks by landmark and
//! direction), with one heap per worker.

use std::sync::Mutex;

use crate::chains::NONE;
use crate::core_graph::{LastSlot, MAX_LANDMARKS};
use crate::heap::MinHeap;
use crate::landmarks::Landmarks;
use crate::parallel::{parts, Parallel, MAX_WORKERS};
use crate::RoutingNetwork;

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
    /// One heap per worker (at most [`MAX_WORKERS`] work).
    heaps: heapless::Vec<Mutex<MinHeap>, MAX_WORKERS>,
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
const MAX_TASKS: usize = 2 * MAX_LANDMARKS;

/// The distances of one target to and from the late landmarks, as a search keeps them for
/// its potential: `from_lm[i] = d(L_i, t)`, `to_lm[i] = d(t, L_i)` (the first `k` entries).
#[derive(Debug, Clone, Copy)]
pub(crate) struct TargetRow {
    pub from_lm: [f64; MAX_LANDMARKS],
    pub to_lm: [f64; MAX_LANDMARKS],
}

impl TargetRow {
    /// Nothing known: every distance infinite.
    pub const UNKNOWN: TargetRow = TargetRow {
        from_lm: [f64::INFINITY; MAX_LANDMARKS],
        to_lm: [f64::INFINITY; MAX_LANDMARKS],
    };
}

/// The network's core landmarks with distances under the last slot's values `ls`. The 2 x k
/// core Dijkstra runs, then the two directions' fill-in, are spread over `par` (at most
/// [`MAX_WORKERS`] of its workers).
pub(crate) fn build(
    rn: &RoutingNetwork,
    ls: LastSlot,
    buf: &mut HorizonBuffers,
    par: &dyn Parallel,
) -> Landmarks {
    let (net, core, rows) = (rn.network(), &rn.core, &rn.row);
    let (m, k, nc) = (net.n_arcs(), core.landmarks.len(), core.n_core());
    let workers = par.workers().clamp(1, MAX_WORKERS);
    while buf.heaps.len() < workers {
        // Cannot fail: `workers <= MAX_WORKERS`, the capacity.
        let _ = buf.heaps.push(Mutex::default());
    }
    let csrs = [&core.fwd, &core.bwd];
    for (csr, w) in csrs.iter().zip(buf.weights.iter_mut()) {
        csr.weights(m, &rn.chains, ls, w);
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
            // Workers past `MAX_WORKERS` have no heap and no task.
            let Some(heap) = heaps.get(me) else { return };
            let mut heap = heap.lock().unwrap_or_else(|e| e.into_inner());
            for t in (me..2 * k).step_by(workers) {
                let dir = usize::from(t >= k);
                let (csr, w) = (csrs[dir], &weights[dir]);
                let Some(dist) = dists.get(t) else { continue };
                let mut dist = dist.lock().unwrap_or_else(|e| e.into_inner());
                crate::landmarks::dijkstra(
                    core.landmarks[t % k],
                    &mut dist,
                    &mut heap,
                    |u, relax| {
                        let r = csr.first[u as usize] as usize..csr.first[u as usize + 1] as usize;
                        for e in r {
                            relax(csr.head[e], w[e]);
                        }
                    },
                );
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
/// the last slot's values `ls`), from its chains' ends: a path to or from an interior node runs
/// along one of its chains. Infinite where no chain leads there.
pub(crate) fn target_row(
    rn: &RoutingNetwork,
    ls: LastSlot,
    lm: &Landmarks,
    t: u32,
    out: &mut TargetRow,
) {
    let (net, ch, rows) = (rn.network(), &rn.chains, &rn.row);
    let k = lm.k;
    *out = TargetRow::UNKNOWN;
    for &c in ch.through(t) {
        let Some((j, acc)) = ch.reach(net, c, t, |a| f64::from(ls.last[a])) else {
            continue;
        };
        let (start, _) = lm.row(rows[ch.start[c as usize] as usize]);
        let (_, end) = lm.row(rows[ch.end[c as usize] as usize]);
        // d(L, t) over this chain: d(L, start) plus the arcs up to t; d(t, L): the rest of the
        // chain from t plus d(end, L).
        for i in 0..k {
            out.from_lm[i] = out.from_lm[i].min(start[i] + acc);
            out.to_lm[i] = out.to_lm[i].min(ls.tails[j + 1] + end[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_networks::roads;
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
            let tails = ch.suffix_sums(&last, Vec::new());
            let ls = LastSlot {
                last: &last,
                tails: &tails,
            };
            let mut buf = HorizonBuffers::default();
            let lm = build(&rn, ls, &mut buf, &crate::Serial);
            let nodes = lm.nodes.clone();
            assert!(
                nodes.iter().all(|&l| !ch.interior[l as usize]),
                "core landmarks"
            );
            let w: Vec<f64> = last.iter().map(|&x| x as f64).collect();
            let (mut dist, mut heap) = (vec![0.0; net.n_nodes()], MinHeap::default());
            // Core nodes from the table, interior ones from their chains' ends.
            assert!(lm.k == 0 || lm.n_rows() == rn.core.n_core());
            let mut row = TargetRow::UNKNOWN;
            let g = crate::landmarks::Weighted {
                net,
                rev: &rn.rev,
                weight: &w,
            };
            for (i, &l) in nodes.iter().enumerate() {
                for forward in [true, false] {
                    g.sssp(l, forward, &mut dist, &mut heap);
                    for (v, &want) in dist.iter().enumerate() {
                        let got = if (rn.row[v] as usize) < lm.n_rows() {
                            lm.distance(v as u32, i, forward)
                        } else {
                            target_row(&rn, ls, &lm, v as u32, &mut row);
                            if forward {
                                row.from_lm[i]
                            } else {
                                row.to_lm[i]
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
