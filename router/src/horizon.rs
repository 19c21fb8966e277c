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
//! nodes that are not interior, joined by arcs and whole chains, a tenth of cal's nodes) and are
//! then extended to every interior node along its chains, which is exact: a path to or from an
//! interior node runs along one of its chains to the chain's ends. The landmark nodes are fixed
//! per network (the free-flow landmarks, moved to a core node), so nothing is chosen per
//! snapshot.

use tdroute_common::RoadNetwork;

use crate::chains::{Chains, NONE};
use crate::heap::MinHeap;
use crate::landmarks::{Landmarks, ReverseGraph};

/// Reused storage for [`build`]: the distance arrays of the last snapshot's landmarks and the
/// search buffers, so a long-running router allocates them once.
#[derive(Debug, Default)]
pub(crate) struct HorizonBuffers {
    nodes: Vec<u32>,
    fwd: Vec<f64>,
    bwd: Vec<f64>,
    dist: Vec<f64>,
    heap: MinHeap,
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

/// The landmark nodes of a network for [`build`]: core nodes (a chain's start for an interior
/// free-flow landmark).
pub(crate) fn landmark_nodes(chains: &Chains, free_flow: &Landmarks) -> Vec<u32> {
    let mut nodes: Vec<u32> = Vec::with_capacity(free_flow.nodes.len());
    for &v in &free_flow.nodes {
        let core = if chains.interior[v as usize] {
            match chains.through(v).first() {
                Some(&c) => chains.start[c as usize],
                None => continue, // on a ring no core node reaches: useless as a landmark
            }
        } else {
            v
        };
        if !nodes.contains(&core) {
            nodes.push(core);
        }
    }
    nodes
}

/// Landmarks at `nodes` with distances under the per-arc weights `last` (the last slot's values),
/// `tails` being the chain suffix sums of the same weights (`PreparedSnapshot`).
pub(crate) fn build(
    net: &RoadNetwork,
    rev: &ReverseGraph,
    chains: &Chains,
    nodes: &[u32],
    last: &[f32],
    tails: &[f64],
    buf: &mut HorizonBuffers,
) -> Landmarks {
    let (n, k) = (net.n_nodes(), nodes.len());
    let mut fwd = std::mem::take(&mut buf.fwd);
    let mut bwd = std::mem::take(&mut buf.bwd);
    fwd.clear();
    fwd.resize(n * k, f64::INFINITY);
    bwd.clear();
    bwd.resize(n * k, f64::INFINITY);
    buf.dist.resize(n, f64::INFINITY);
    let g = CoreGraph {
        net,
        rev,
        chains,
        last,
        tails,
    };
    for (i, &l) in nodes.iter().enumerate() {
        debug_assert!(!chains.interior[l as usize], "landmarks are core nodes");
        g.sssp(l, true, &mut buf.dist, &mut buf.heap);
        g.extend(true, &mut buf.dist);
        for (v, &d) in buf.dist.iter().enumerate() {
            fwd[v * k + i] = d;
        }
        g.sssp(l, false, &mut buf.dist, &mut buf.heap);
        g.extend(false, &mut buf.dist);
        for (v, &d) in buf.dist.iter().enumerate() {
            bwd[v * k + i] = d;
        }
    }
    let mut at = std::mem::take(&mut buf.nodes);
    at.clear();
    at.extend_from_slice(nodes);
    Landmarks::from_distances(at, fwd, bwd)
}

/// The core graph under one snapshot's last-slot weights, read straight off the network.
struct CoreGraph<'a> {
    net: &'a RoadNetwork,
    rev: &'a ReverseGraph,
    chains: &'a Chains,
    last: &'a [f32],
    tails: &'a [f64],
}

impl CoreGraph<'_> {
    /// Length of chain `c`.
    fn chain_len(&self, c: u32) -> f64 {
        self.tails[self.chains.first[c as usize] as usize]
    }

    /// Dijkstra from `s` over core nodes only (forward: distances from `s`; backward: to `s`).
    fn sssp(&self, s: u32, forward: bool, dist: &mut [f64], heap: &mut MinHeap) {
        let (net, ch) = (self.net, self.chains);
        crate::landmarks::dijkstra(s, dist, heap, |u, relax| {
            if forward {
                for a in net.out_arcs(u) {
                    let c = ch.start_of[a];
                    if c != NONE {
                        relax(ch.end[c as usize], self.chain_len(c));
                    } else if !ch.interior[net.head(a) as usize] {
                        relax(net.head(a), self.last[a] as f64);
                    }
                }
            } else {
                let r = self.rev.first_in[u as usize] as usize
                    ..self.rev.first_in[u as usize + 1] as usize;
                for &a in &self.rev.arc[r] {
                    let a = a as usize;
                    let c = ch.end_of[a];
                    if c != NONE {
                        relax(ch.start[c as usize], self.chain_len(c));
                    } else if !ch.interior[net.tail(a) as usize] {
                        relax(net.tail(a), self.last[a] as f64);
                    }
                }
            }
        });
    }

    /// Fills in the interior nodes from their chains' ends (core distances already in `dist`).
    fn extend(&self, forward: bool, dist: &mut [f64]) {
        let (net, ch) = (self.net, self.chains);
        for c in 0..ch.len() {
            let (lo, hi) = (ch.first[c] as usize, ch.first[c + 1] as usize);
            if forward {
                // d(L, x) over this chain: d(L, start) plus the arcs up to x.
                let mut acc = dist[ch.start[c] as usize];
                if acc.is_infinite() {
                    continue;
                }
                for &a in &ch.arcs[lo..hi - 1] {
                    acc += self.last[a as usize] as f64;
                    let x = net.head(a as usize) as usize;
                    dist[x] = dist[x].min(acc);
                }
            } else {
                // d(x, L) over this chain: the rest of the chain from x plus d(end, L).
                let de = dist[ch.end[c] as usize];
                if de.is_infinite() {
                    continue;
                }
                for j in lo..hi - 1 {
                    let x = net.head(ch.arcs[j] as usize) as usize;
                    dist[x] = dist[x].min(self.tails[j + 1] + de);
                }
            }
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
            let nodes: Vec<u32> = (0..net.n_nodes() as u32)
                .filter(|&v| !ch.interior[v as usize])
                .take(3)
                .collect();
            let mut buf = HorizonBuffers::default();
            let lm = build(net, &rn.rev, ch, &nodes, &last, &tails, &mut buf);
            let w: Vec<f64> = last.iter().map(|&x| x as f64).collect();
            let (mut dist, mut heap) = (vec![0.0; net.n_nodes()], MinHeap::default());
            for (i, &l) in nodes.iter().enumerate() {
                for forward in [true, false] {
                    crate::landmarks::sssp(net, &rn.rev, &w, l, forward, &mut dist, &mut heap);
                    for (v, &want) in dist.iter().enumerate() {
                        let got = lm.distance(v as u32, i, forward);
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
