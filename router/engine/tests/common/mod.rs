//! Random small networks and snapshots shared by the router's integration tests.
#![allow(dead_code)]

use std::sync::Arc;

use rand::Rng;
use tdroute_common::{CategoryTable, CoordSystem, NetworkBuilder, RoadNetwork, Snapshot};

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
