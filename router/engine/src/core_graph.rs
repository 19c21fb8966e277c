//! The core graph of a network: its core nodes (the ones that are not interior, `chains.rs`),
//! joined by an edge per arc between two core nodes and per chain. Built once per network; the
//! per-snapshot landmarks past the horizon (`horizon.rs`) run their Dijkstra searches on it
//! and the contraction hierarchy (`hierarchy.rs`) is built on it (1,365 of cal's 21,048 nodes).

use tdroute_common::RoadNetwork;

use crate::chains::{Chains, NONE};
use crate::landmarks::Landmarks;

/// Landmarks of the core graph at most (the past-the-horizon landmarks of each snapshot are
/// built at them, so this also bounds the search's per-query copy of the target's distances).
/// A fixed capacity by design: the free-flow landmarks they come from are
/// [`crate::landmarks::DEFAULT_LANDMARKS`] (8), and a search evaluates every landmark at every
/// node it pushes, so many more would cost more than they tighten.
pub(crate) const MAX_LANDMARKS: usize = 16;

/// A landmark set of the core graph (at most [`MAX_LANDMARKS`]).
pub(crate) type LandmarkSet = heapless::Vec<u32, MAX_LANDMARKS>;

/// The last slot's values of one snapshot as the core graph's weights: `last[arc]` per arc,
/// and `tails`, the chain suffix sums of the same values (`Chains::suffix_sums`), so a whole
/// chain's weight is one lookup.
#[derive(Clone, Copy)]
pub(crate) struct LastSlot<'a> {
    /// Per arc: its last-slot value.
    pub last: &'a [f32],
    /// Per chain arc position `j`: the sum of `last` from arc `j` to the end of its chain.
    pub tails: &'a [f64],
}

/// The core graph of a network, compact (core nodes renumbered `0..n_core`), built once: an
/// edge per arc between core nodes and per chain. Its weights come from each snapshot.
#[derive(Debug, Default)]
pub(crate) struct CoreGraph {
    /// Core index of each node, or [`NONE`] for interior nodes.
    pub index: Vec<u32>,
    /// Landmarks (core indices), fixed per network.
    pub landmarks: LandmarkSet,
    /// The same landmarks as node ids.
    pub landmark_nodes: LandmarkSet,
    pub fwd: Csr,
    pub bwd: Csr,
}

/// Adjacency of the core graph; `src[e] < n_arcs` is an arc, `n_arcs + c` chain `c`.
#[derive(Debug, Default)]
pub(crate) struct Csr {
    pub first: Vec<u32>,
    pub head: Vec<u32>,
    pub src: Vec<u32>,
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

    /// Snapshot weights of every edge into `w`: an arc's last-slot value or a chain's sum
    /// (`m` is the network's arc count).
    pub fn weights(&self, m: usize, chains: &Chains, ls: LastSlot, w: &mut Vec<f64>) {
        w.clear();
        w.extend(self.src.iter().map(|&s| {
            let s = s as usize;
            if s < m {
                ls.last[s] as f64
            } else {
                ls.tails[chains.first[s - m] as usize]
            }
        }));
    }
}

impl CoreGraph {
    /// The core graph of `net`, with landmarks at the free-flow landmarks (an interior one
    /// moved to a chain's start; at most [`MAX_LANDMARKS`], further ones are not used); core
    /// index `c` is node `core_rows[c]` (the core nodes in row order).
    pub fn build(
        net: &RoadNetwork,
        chains: &Chains,
        free_flow: &Landmarks,
        core_rows: &[u32],
    ) -> Self {
        let (n, m) = (net.n_nodes(), net.n_arcs());
        let mut index = vec![NONE; n];
        for (c, &v) in core_rows.iter().enumerate() {
            debug_assert!(!chains.interior[v as usize], "core nodes only");
            index[v as usize] = c as u32;
        }
        let n_core = core_rows.len() as u32;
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
        let (mut landmarks, mut landmark_nodes) = (LandmarkSet::new(), LandmarkSet::new());
        for &v in &free_flow.nodes {
            let core = if chains.interior[v as usize] {
                match chains.through(v).first() {
                    Some(&c) => chains.start[c as usize],
                    None => continue, // on a ring no core node reaches: useless as a landmark
                }
            } else {
                v
            };
            if landmark_nodes.contains(&core) {
                continue;
            }
            // Both sets have the same length, so both pushes succeed or neither.
            if landmark_nodes.push(core).is_err() || landmarks.push(index[core as usize]).is_err() {
                break;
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

    /// Whether per-snapshot landmarks can be built on it (none for a network without
    /// free-flow landmarks, or one whose landmarks all lie on unreachable rings).
    pub fn has_landmarks(&self) -> bool {
        !self.landmarks.is_empty()
    }

    /// Core nodes; core index `c` is the node of row `c` (`RoutingNetwork::row` puts the core
    /// nodes first, and [`Self::build`] is given them in row order).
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
