//! Random networks shaped like roads, for the unit tests of chains, horizon landmarks and the
//! search: junctions joined by roads through many interior nodes.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use tdroute_common::{CategoryTable, CoordSystem, NetworkBuilder, RoadNetwork};

/// A random road-like network: a few junctions joined by roads that run through many
/// interior nodes, some one-way, plus dead ends, parallel arcs and a separate ring.
pub fn roads(rng: &mut ChaCha8Rng) -> RoadNetwork {
    let mut b = NetworkBuilder::new("roads");
    let junctions = rng.gen_range(2..8);
    for _ in 0..junctions {
        b.add_node(rng.gen_range(0.0..5000.0), rng.gen_range(0.0..5000.0));
    }
    let len = |rng: &mut ChaCha8Rng| rng.gen_range(30.0..600.0f32);
    for _ in 0..rng.gen_range(1..12) {
        let (u, v) = (rng.gen_range(0..junctions), rng.gen_range(0..junctions));
        let one_way = rng.gen_bool(0.3);
        let mut prev = u as u32;
        for _ in 0..rng.gen_range(0..6) {
            let x = b.add_node(rng.gen_range(0.0..5000.0), rng.gen_range(0.0..5000.0));
            add(&mut b, prev, x, len(rng), one_way);
            prev = x;
        }
        add(&mut b, prev, v as u32, len(rng), one_way);
        if rng.gen_bool(0.15) {
            b.add_arc(prev, v as u32, len(rng), 0); // a parallel arc
        }
    }
    for _ in 0..rng.gen_range(0..3) {
        // A dead-end spur of a few nodes off any node.
        let mut prev = rng.gen_range(0..b.n_nodes()) as u32;
        for _ in 0..rng.gen_range(1..4) {
            let x = b.add_node(rng.gen_range(0.0..5000.0), rng.gen_range(0.0..5000.0));
            add(&mut b, prev, x, len(rng), false);
            prev = x;
        }
    }
    if rng.gen_bool(0.3) {
        let ring: Vec<u32> = (0..4).map(|_| b.add_node(1.0, 2.0)).collect();
        for i in 0..4 {
            add(&mut b, ring[i], ring[(i + 1) % 4], len(rng), false);
        }
    }
    b.build(
        CoordSystem::Planar {
            metres_per_unit: 1.0,
        },
        CategoryTable::default(),
    )
}

fn add(b: &mut NetworkBuilder, u: u32, v: u32, len: f32, one_way: bool) {
    b.add_arc(u, v, len, 0);
    if !one_way {
        b.add_arc(v, u, len, 0);
    }
}

/// Backward Dijkstra from the seeds (node, distance) over the plain edges (from, to, length):
/// every node's distance to the nearest seed. The reference of the hierarchy and CCH tests.
pub fn to_target(n: usize, edges: &[(u32, u32, f64)], seeds: &[(u32, f64)]) -> Vec<f64> {
    let mut dist = vec![f64::INFINITY; n];
    let mut heap = crate::heap::MinHeap::default();
    for &(v, d) in seeds {
        if d < dist[v as usize] {
            dist[v as usize] = d;
            heap.push(d, v);
        }
    }
    while let Some((d, x)) = heap.pop() {
        if d > dist[x as usize] {
            continue;
        }
        for &(u, v, len) in edges {
            if v == x && d + len < dist[u as usize] {
                dist[u as usize] = d + len;
                heap.push(d + len, u);
            }
        }
    }
    dist
}
