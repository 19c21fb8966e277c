//! Random small networks and snapshots shared by the router's integration tests.
#![allow(dead_code)]

use std::sync::Arc;

use rand::Rng;
use tdroute_common::{CategoryTable, CoordSystem, NetworkBuilder, NodeId, RoadNetwork, Snapshot};

/// A random digraph on `n` nodes with parallel arcs and the odd self loop. With `geometry`
/// false every node sits at the origin (like a profile network).
pub fn random_network(rng: &mut impl Rng, n: usize, m: usize, geometry: bool) -> Arc<RoadNetwork> {
    let mut b = NetworkBuilder::new("rand");
    for _ in 0..n {
        if geometry {
            b.add_node(rng.gen_range(0.0..1000.0), rng.gen_range(0.0..1000.0));
        } else {
            b.add_node(0.0, 0.0);
        }
    }
    for _ in 0..m {
        let u = rng.gen_range(0..n) as u32;
        let mut v = rng.gen_range(0..n) as u32;
        if u == v && !rng.gen_bool(0.1) {
            v = (v + 1) % n as u32;
        }
        b.add_arc(u, v, rng.gen_range(20.0..800.0), rng.gen_range(0..3));
    }
    Arc::new(b.build(
        CoordSystem::Planar {
            metres_per_unit: 1.0,
        },
        CategoryTable::default(),
    ))
}

/// A random snapshot: per arc and slot `free_flow * U(lo, hi)`, so values may go below free flow
/// and decrease from slot to slot.
pub fn random_snapshot(rng: &mut impl Rng, net: &RoadNetwork, lo: f32, hi: f32) -> Snapshot {
    let n_slots = rng.gen_range(1..=6);
    let slot_s = rng.gen_range(2.0..60.0);
    let t0 = rng.gen_range(-30.0..30.0);
    let mut s = Snapshot::filled(net.fingerprint(), net.n_arcs(), n_slots, t0, slot_s, 1.0);
    for a in 0..net.n_arcs() {
        let ff = net.free_flow_time_s(a);
        for k in 0..n_slots {
            s.tt[a * n_slots + k] = ff * rng.gen_range(lo..hi);
        }
    }
    s.seal();
    s
}

/// The fifo speed integration (docs/ROUTING.md) on the snapshot's absolute clock, transcribed
/// independently of the library.
pub fn fifo_reference(s: &Snapshot, arc: usize, t: f64) -> f64 {
    let h = &s.header;
    let ns = h.n_slots as usize;
    let tt = |k: usize| s.tt[arc * ns + k] as f64;
    let slot_end = |k: usize| h.t0_s + (k as f64 + 1.0) * h.slot_s;
    let mut k = (((t - h.t0_s) / h.slot_s).floor().max(0.0) as usize).min(ns - 1);
    let mut t = t;
    let mut rem = 1.0;
    while k + 1 < ns && t + rem * tt(k) > slot_end(k) {
        rem -= (slot_end(k) - t) / tt(k);
        t = slot_end(k);
        k += 1;
    }
    t + rem * tt(k)
}

/// Slot of `t` for snapshot `s`, clamped.
pub fn slot(s: &Snapshot, t: f64) -> usize {
    let h = &s.header;
    (((t - h.t0_s) / h.slot_s).floor().max(0.0) as usize).min(h.n_slots as usize - 1)
}

pub fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// Earliest fifo arrival over all simple paths (exact for FIFO arcs: waiting or cycling never
/// helps), by depth-first enumeration.
pub fn brute_fifo(net: &RoadNetwork, s: &Snapshot, from: NodeId, to: NodeId, t: f64) -> f64 {
    /// Earliest arrival at `to` from `u` entered at `t`, avoiding the nodes `on` the path.
    fn dfs(g: (&RoadNetwork, &Snapshot, NodeId), u: NodeId, t: f64, on: &mut Vec<bool>) -> f64 {
        let (net, s, to) = g;
        if u == to {
            return t;
        }
        let mut best = f64::INFINITY;
        on[u as usize] = true;
        for a in net.out_arcs(u) {
            let v = net.head(a);
            if !on[v as usize] {
                best = best.min(dfs(g, v, fifo_reference(s, a, t), on));
            }
        }
        on[u as usize] = false;
        best
    }
    dfs((net, s, to), from, t, &mut vec![false; net.n_nodes()])
}

/// A searcher in every configuration: TD-A* on or off, chain pass-through on or off, the
/// hierarchy's exact free-flow bound or the landmarks' (each must give the exact answer).
pub fn every_searcher(rn: &tdroute_engine::RoutingNetwork) -> Vec<tdroute_engine::Searcher> {
    (0..8)
        .map(|c| {
            let mut r = tdroute_engine::Searcher::new(rn);
            r.set_astar(c & 1 == 1);
            r.set_chains(c & 2 == 2);
            r.set_hierarchy(c < 4);
            r
        })
        .collect()
}
