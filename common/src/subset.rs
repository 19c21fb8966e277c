//! Cutting a small connected piece out of a large road network, reproducibly.
//!
//! The paper (Section IV) runs its 10,000-pair experiment on "a subset of 80 nodes and 150 edges"
//! of California without saying how it was chosen. [`cut`] makes such a subset in a documented,
//! deterministic way:
//!
//! 1. the start node is drawn from the seed (SplitMix64 of the seed, modulo `n`);
//! 2. region growing from it over the *undirected* structure (an arc in either direction makes
//!    two nodes neighbours) until `target` nodes are taken, either breadth first (neighbours in CSR
//!    order: a compact disc) or greedy dense ([`Growth::Dense`]: always the frontier node with the
//!    most roads into the region, which keeps the few cycles a sparse network has). Every node
//!    taken after the first is a neighbour of an earlier one, so the piece is connected;
//! 3. the induced subgraph: every arc whose two ends were taken, with its length, category and
//!    twin; coordinates are kept. Nodes are renumbered `0..target` in increasing original id.
//!
//! If the start node's component is smaller than `target`, the next start (seed + 1, ...) is tried,
//! up to 64 times, so a seed keeps naming one fixed subset.
//!
//! Edge counts: an induced subgraph of a sparse network stays sparse. cal has an average degree of
//! 2.06 (21,048 nodes, 21,693 edges), so 80 connected cal nodes carry about 80-90 undirected
//! edges, not the paper's 150 (average degree 3.75, which no connected 80-node piece of cal has).
//! See docs/RESULTS.md.

use std::collections::VecDeque;

use crate::network::NO_ARC;
use crate::{NetworkBuilder, NodeId, RoadNetwork};

/// A subnetwork and where its nodes came from.
#[derive(Debug, Clone)]
pub struct Subset {
    /// The subnetwork, with node ids `0..original.len()`.
    pub network: RoadNetwork,
    /// `original[i]` is the id in the source network of subset node `i` (increasing).
    pub original: Vec<NodeId>,
    /// The node the region grew from (an original id).
    pub start: NodeId,
}

/// Why no subset could be cut.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SubsetError {
    /// Fewer than 2 nodes were asked for.
    #[error("a subset needs at least 2 nodes, {0} requested")]
    TooSmall(usize),
    /// The source network has fewer nodes than asked for.
    #[error("the network has {have} nodes, fewer than the {want} requested")]
    NetworkTooSmall {
        /// Nodes asked for.
        want: usize,
        /// Nodes the network has.
        have: usize,
    },
    /// No start node reaches enough nodes.
    #[error("no connected component of {want} nodes found from 64 seeded start nodes")]
    NoLargeComponent {
        /// Nodes asked for.
        want: usize,
    },
}

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Undirected neighbour lists in CSR order (out-arcs first, then in-arcs), duplicates kept: BFS
/// ignores them.
fn undirected_adjacency(net: &RoadNetwork) -> Vec<Vec<NodeId>> {
    let mut adj = vec![Vec::new(); net.n_nodes()];
    for a in 0..net.n_arcs() {
        let (u, v) = (net.tail(a), net.head(a));
        if u != v {
            adj[u as usize].push(v);
            adj[v as usize].push(u);
        }
    }
    adj
}

/// The first `target` nodes of a BFS from `start`, or `None` if its component is smaller.
fn grow(adj: &[Vec<NodeId>], start: NodeId, target: usize) -> Option<Vec<NodeId>> {
    let mut taken = vec![false; adj.len()];
    let mut order = Vec::with_capacity(target);
    let mut queue = VecDeque::new();
    taken[start as usize] = true;
    queue.push_back(start);
    while let Some(u) = queue.pop_front() {
        order.push(u);
        if order.len() == target {
            return Some(order);
        }
        for &v in &adj[u as usize] {
            if !taken[v as usize] {
                taken[v as usize] = true;
                queue.push_back(v);
            }
        }
    }
    None
}

/// How the region grows from its start node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Growth {
    /// Breadth first: a compact disc around the start.
    Bfs,
    /// Greedy dense: always take the frontier node with the most roads into the region (ties:
    /// the one found first). Keeps the cycles a sparse network has, so routes have alternatives.
    #[default]
    Dense,
}

impl std::str::FromStr for Growth {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "bfs" => Ok(Growth::Bfs),
            "dense" => Ok(Growth::Dense),
            _ => Err(format!("unknown growth '{s}', expected bfs or dense")),
        }
    }
}

/// The first `target` nodes of a greedy dense growth from `start`, or `None` if its component
/// is smaller.
fn grow_dense(adj: &[Vec<NodeId>], start: NodeId, target: usize) -> Option<Vec<NodeId>> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let mut taken = vec![false; adj.len()];
    let mut score = vec![0u32; adj.len()];
    let mut found = vec![u32::MAX; adj.len()];
    let mut order = Vec::with_capacity(target);
    let mut heap = BinaryHeap::new();
    let mut next_found = 0u32;
    found[start as usize] = 0;
    heap.push((0u32, Reverse(0u32), start));
    while let Some((sc, _, u)) = heap.pop() {
        if taken[u as usize] || sc != score[u as usize] {
            continue; // taken already, or a stale entry
        }
        taken[u as usize] = true;
        order.push(u);
        if order.len() == target {
            return Some(order);
        }
        for &v in &adj[u as usize] {
            if taken[v as usize] {
                continue;
            }
            if found[v as usize] == u32::MAX {
                next_found += 1;
                found[v as usize] = next_found;
            }
            score[v as usize] += 1;
            heap.push((score[v as usize], Reverse(found[v as usize]), v));
        }
    }
    None
}

/// Cuts a connected subnetwork of exactly `target` nodes out of `net` with breadth-first growth,
/// deterministic for `seed`.
pub fn cut(net: &RoadNetwork, target: usize, seed: u64) -> Result<Subset, SubsetError> {
    cut_with(net, target, seed, Growth::Bfs)
}

/// Like [`cut`] with a choice of [`Growth`].
pub fn cut_with(
    net: &RoadNetwork,
    target: usize,
    seed: u64,
    growth: Growth,
) -> Result<Subset, SubsetError> {
    if target < 2 {
        return Err(SubsetError::TooSmall(target));
    }
    let n = net.n_nodes();
    if n < target {
        return Err(SubsetError::NetworkTooSmall {
            want: target,
            have: n,
        });
    }
    let adj = undirected_adjacency(net);
    for attempt in 0..64u64 {
        let start = (splitmix64(seed.wrapping_add(attempt)) % n as u64) as NodeId;
        let nodes = match growth {
            Growth::Bfs => grow(&adj, start, target),
            Growth::Dense => grow_dense(&adj, start, target),
        };
        if let Some(nodes) = nodes {
            return Ok(induced(net, nodes, start, seed));
        }
    }
    Err(SubsetError::NoLargeComponent { want: target })
}

/// The subgraph induced by `nodes`, renumbered by increasing original id.
fn induced(net: &RoadNetwork, mut nodes: Vec<NodeId>, start: NodeId, seed: u64) -> Subset {
    nodes.sort_unstable();
    let mut new_id = vec![NodeId::MAX; net.n_nodes()];
    let name = format!("{}-sub{}-s{}", net.name(), nodes.len(), seed);
    let mut b = NetworkBuilder::new(name);
    for (i, &u) in nodes.iter().enumerate() {
        new_id[u as usize] = i as NodeId;
        let c = net.coord(u);
        b.add_node(c.x, c.y);
    }
    for &u in &nodes {
        for a in net.out_arcs(u) {
            let v = net.head(a);
            let (nu, nv) = (new_id[u as usize], new_id[v as usize]);
            if nv == NodeId::MAX {
                continue;
            }
            let (len, cat) = (net.length_m(a), net.category_of(a));
            let t = net.twin(a);
            if t == NO_ARC {
                b.add_arc(nu, nv, len, cat);
            } else if (t as usize) > a {
                // A two-way road: added once, from its lower arc id.
                let same = net.length_m(t as usize) == len && net.category_of(t as usize) == cat;
                if same {
                    b.add_edge(nu, nv, len, cat);
                } else {
                    b.add_arc(nu, nv, len, cat);
                    b.add_arc(
                        nv,
                        nu,
                        net.length_m(t as usize),
                        net.category_of(t as usize),
                    );
                }
            }
        }
    }
    let network = b.build(net.coord_system(), net.categories().clone());
    Subset {
        network,
        original: nodes,
        start,
    }
}

/// Number of undirected edges: arcs with a twin count once, one-way arcs once each.
pub fn undirected_edge_count(net: &RoadNetwork) -> usize {
    (0..net.n_arcs())
        .filter(|&a| {
            let t = net.twin(a);
            t == NO_ARC || (t as usize) > a
        })
        .count()
}

/// Whether every node reaches every other along arcs (strong connectivity), checked with a forward
/// and a backward search from node 0.
pub fn is_strongly_connected(net: &RoadNetwork) -> bool {
    let n = net.n_nodes();
    if n == 0 {
        return true;
    }
    let mut rev = vec![Vec::new(); n];
    for a in 0..net.n_arcs() {
        rev[net.head(a) as usize].push(net.tail(a));
    }
    let reach = |forward: bool| {
        let mut seen = vec![false; n];
        let mut stack = vec![0 as NodeId];
        seen[0] = true;
        let mut count = 1;
        while let Some(u) = stack.pop() {
            let next: Vec<NodeId> = if forward {
                net.out_arcs(u).map(|a| net.head(a)).collect()
            } else {
                rev[u as usize].clone()
            };
            for v in next {
                if !seen[v as usize] {
                    seen[v as usize] = true;
                    count += 1;
                    stack.push(v);
                }
            }
        }
        count == n
    };
    reach(true) && reach(false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load::builtin;
    use crate::CategoryTable;

    fn city() -> RoadNetwork {
        builtin::load("city", &CategoryTable::default()).unwrap()
    }

    #[test]
    fn connected_requested_size_and_deterministic() {
        let net = city();
        for growth in [Growth::Bfs, Growth::Dense] {
            for seed in 0..20 {
                for target in [2, 10, 80, 200] {
                    let s = cut_with(&net, target, seed, growth).unwrap();
                    assert_eq!(s.network.n_nodes(), target);
                    assert!(is_strongly_connected(&s.network), "seed {seed} n {target}");
                    let again = cut_with(&net, target, seed, growth).unwrap();
                    assert_eq!(again.original, s.original);
                    assert_eq!(again.network.fingerprint(), s.network.fingerprint());
                }
            }
        }
        let a = cut(&net, 80, 1).unwrap();
        let b = cut(&net, 80, 2).unwrap();
        assert_ne!(a.original, b.original, "different seeds, different pieces");
    }

    #[test]
    fn induced_arcs_keep_length_category_twins_and_coordinates() {
        let net = city();
        let s = cut(&net, 60, 7).unwrap();
        let sub = &s.network;
        // Every source arc between two taken nodes is in the subset, with its attributes.
        let mut want: Vec<(NodeId, NodeId, u32, u8)> = Vec::new();
        for (i, &u) in s.original.iter().enumerate() {
            for a in net.out_arcs(u) {
                if let Ok(j) = s.original.binary_search(&net.head(a)) {
                    want.push((
                        i as NodeId,
                        j as NodeId,
                        net.length_m(a).to_bits(),
                        net.category_of(a),
                    ));
                }
            }
            assert_eq!(sub.coord(i as NodeId), net.coord(u));
        }
        let mut got: Vec<(NodeId, NodeId, u32, u8)> = (0..sub.n_arcs())
            .map(|a| {
                (
                    sub.tail(a),
                    sub.head(a),
                    sub.length_m(a).to_bits(),
                    sub.category_of(a),
                )
            })
            .collect();
        want.sort_unstable();
        got.sort_unstable();
        assert_eq!(got, want);
        assert!((0..sub.n_arcs()).all(|a| sub.twin(a) != NO_ARC));
        assert_eq!(undirected_edge_count(sub) * 2, sub.n_arcs());
    }

    #[test]
    fn dense_growth_keeps_at_least_as_many_roads_on_cal() {
        let Some(prefix) = crate::data::require("tpq-road-networks/cal", ".cnode") else {
            return;
        };
        let cal = crate::load::sstd::load(&prefix, &CategoryTable::default()).unwrap();
        let (mut bfs, mut dense) = (0, 0);
        for seed in 1..=10 {
            let b = cut_with(&cal, 80, seed, Growth::Bfs).unwrap();
            let d = cut_with(&cal, 80, seed, Growth::Dense).unwrap();
            for s in [&b, &d] {
                assert_eq!(s.network.n_nodes(), 80);
                assert!(is_strongly_connected(&s.network));
            }
            assert_eq!(b.start, d.start, "same seed, same start node");
            bfs += undirected_edge_count(&b.network);
            dense += undirected_edge_count(&d.network);
        }
        // A connected piece has at least n - 1 roads; cal's sparsity keeps it far below 150.
        assert!(bfs >= 10 * 79 && dense >= bfs, "bfs {bfs}, dense {dense}");
    }

    #[test]
    fn refuses_impossible_sizes() {
        let net = city();
        assert_eq!(cut(&net, 1, 0).unwrap_err(), SubsetError::TooSmall(1));
        let too_many = net.n_nodes() + 1;
        assert!(matches!(
            cut(&net, too_many, 0),
            Err(SubsetError::NetworkTooSmall { .. })
        ));
        // Two separate roads: no component of 3 nodes exists.
        let mut b = NetworkBuilder::new("two");
        for i in 0..4 {
            b.add_node(i as f64, 0.0);
        }
        b.add_edge(0, 1, 10.0, 0);
        b.add_edge(2, 3, 10.0, 0);
        let two = b.build(
            crate::CoordSystem::Planar {
                metres_per_unit: 1.0,
            },
            CategoryTable::default(),
        );
        assert_eq!(
            cut(&two, 3, 0).unwrap_err(),
            SubsetError::NoLargeComponent { want: 3 }
        );
        assert_eq!(cut(&two, 2, 5).unwrap().network.n_arcs(), 2);
    }
}
