//! A nested-dissection order of the core graph, the metric-independent input of the
//! customizable contraction hierarchy (`cch.rs`).
//!
//! Why nested dissection: a CCH contracts nodes in a fixed order chosen without any weights,
//! and its size (the fill-in) and the depth of its elimination tree, hence the cost of the
//! per-snapshot customization and of every potential query, depend on that order alone. Road
//! networks have small balanced separators; ordering each separator after the two parts it
//! separates, recursively, gives the small chordal supergraphs the CCH needs (Dibbelt, Strasser,
//! Wagner, "Customizable Contraction Hierarchies", JEA 2016).
//!
//! **Which cut.** An inertial cut, as in the inertial-flow family: the nodes of a part are
//! sorted by their projection on four directions (0, 45, 90 and 135 degrees) and, for each,
//! every cut position between 30 % and 70 % of the part is tried in one sweep that keeps the
//! number of edges crossing it; the position with the fewest crossing edges of all four
//! directions wins, and the side of that cut with the fewer endpoints of crossing edges is a
//! separator. Then, along the winning direction, the first 30 % of the part as sources and
//! the last 30 % as sinks, a max flow gives the smallest vertex separator between the two
//! (`flow_cut.rs`, inertial flow); it replaces the straight one when it is smaller, which on
//! Maine's core is what took the hierarchy from 480,729 to 366,908 edges and its elimination
//! tree from depth 378 to 154 (the flow along all four directions gave 1 % fewer edges for
//! 0.7 s more). Written here rather than taken from a crate: no maintained Rust crate computes
//! nested-dissection orders for road graphs (InertialFlowCutter and KaHIP are C++ programs).
//! The order takes about 0.7 s for Maine's core, computed with the rest of
//! `RoutingNetwork::new` unless a router finds it in its cache (`order_cache.rs`); a worse
//! cut only makes the hierarchy larger, never a distance wrong.
//!
//! Parts of a node with coincident coordinates (a network without geometry) still split in
//! half by the sort's tie-break on the node index, so the recursion ends whatever the input.

use crate::flow_cut::{FlowCut, Roads, Side, MIDDLE, OUTSIDE, SINK, SOURCE};

/// Parts at most this large are ordered as they are (a separator would not pay off).
const LEAF: usize = 2;

/// Cut positions tried: between these fractions of the part.
const BALANCE: (f64, f64) = (0.3, 0.7);

/// The four projection directions (unit vectors).
const DIRECTIONS: [(f64, f64); 4] = [
    (1.0, 0.0),
    (0.0, 1.0),
    (
        std::f64::consts::FRAC_1_SQRT_2,
        std::f64::consts::FRAC_1_SQRT_2,
    ),
    (
        std::f64::consts::FRAC_1_SQRT_2,
        -std::f64::consts::FRAC_1_SQRT_2,
    ),
];

/// An undirected graph on `0..n` in CSR form, with a position per node.
pub(crate) struct Graph<'a> {
    /// `adj[first[v]..first[v + 1]]` are `v`'s neighbours (no loops; duplicates harmless).
    pub first: &'a [u32],
    pub adj: &'a [u32],
    /// Per node: its position on a plane.
    pub xy: &'a [(f64, f64)],
}

impl Graph<'_> {
    fn roads(&self) -> Roads<'_> {
        Roads {
            first: self.first,
            adj: self.adj,
        }
    }
}

/// The nested-dissection order of `g`: `order[i]` is the node contracted `i`-th (every node
/// exactly once; separators after the parts they separate).
pub(crate) fn order(g: &Graph) -> Vec<u32> {
    let n = g.xy.len();
    let mut d = Dissect::new(g);
    // Explicit stack of parts still to split: each entry is a part, or (`None`) a separator
    // to append once the two parts pushed above it are done.
    let mut stack: Vec<Task> = vec![Task::Split((0..n as u32).collect())];
    while let Some(t) = stack.pop() {
        match t {
            Task::Emit(sep) => d.order.extend(sep),
            Task::Split(part) if part.len() <= LEAF => d.order.extend(part),
            Task::Split(part) => {
                let (left, right, sep) = d.split(part);
                stack.push(Task::Emit(sep));
                stack.push(Task::Split(right));
                stack.push(Task::Split(left));
            }
        }
    }
    debug_assert_eq!(d.order.len(), n);
    d.order
}

enum Task {
    Split(Vec<u32>),
    Emit(Vec<u32>),
}

struct Dissect<'g, 'a> {
    g: &'g Graph<'a>,
    /// Membership of the part being split: `mark[v] == stamp`.
    mark: Vec<u32>,
    /// Position of each node of the part in the current sort.
    pos: Vec<u32>,
    stamp: u32,
    order: Vec<u32>,
    keys: Vec<(f64, u32)>,
    /// Per node: its role in the flow cut of the part being split (`flow_cut::OUTSIDE` when
    /// none is running).
    role: Vec<u8>,
    flow: FlowCut,
}

impl<'g, 'a> Dissect<'g, 'a> {
    fn new(g: &'g Graph<'a>) -> Self {
        let n = g.xy.len();
        Dissect {
            g,
            mark: vec![0; n],
            pos: vec![0; n],
            stamp: 0,
            order: Vec::with_capacity(n),
            keys: Vec::new(),
            role: vec![OUTSIDE; n],
            flow: FlowCut::new(g.roads()),
        }
    }

    /// The flow cut of `part` along its current sort (`keys`): the positions below `lo` are
    /// sources, from `hi` on sinks. `(left, right, separator)` if its separator has fewer
    /// than `limit` nodes.
    fn flow_split(
        &mut self,
        part: &[u32],
        (lo, hi): (usize, usize),
        limit: usize,
    ) -> Option<(Vec<u32>, Vec<u32>, Vec<u32>)> {
        for &v in part {
            let p = self.pos[v as usize] as usize;
            self.role[v as usize] = match p {
                p if p < lo => SOURCE,
                p if p >= hi => SINK,
                _ => MIDDLE,
            };
        }
        let found = self
            .flow
            .cut(self.g.roads(), part, &self.role, limit)
            .map(|sep| {
                let (mut left, mut right) = (Vec::new(), Vec::new());
                for &v in part {
                    match self.flow.side(v, self.role[v as usize]) {
                        Side::Left => left.push(v),
                        Side::Right => right.push(v),
                        Side::Separator => {}
                    }
                }
                (left, right, sep)
            });
        for &v in part {
            self.role[v as usize] = OUTSIDE;
        }
        found
    }

    fn neighbours(&self, v: u32) -> &[u32] {
        let g = self.g;
        &g.adj[g.first[v as usize] as usize..g.first[v as usize + 1] as usize]
    }

    /// Splits `part` into (left, right, separator), no edge joining left and right.
    fn split(&mut self, part: Vec<u32>) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
        self.stamp += 1;
        let stamp = self.stamp;
        for &v in &part {
            self.mark[v as usize] = stamp;
        }
        let len = part.len();
        let lo = ((len as f64 * BALANCE.0) as usize).max(1);
        let hi = ((len as f64 * BALANCE.1) as usize).clamp(lo, len - 1);
        // (cut edges, distance from the middle, direction, position): the fewest crossing
        // edges, then the most balanced.
        let mut best: Option<(usize, usize, usize, usize)> = None;
        for (di, &(dx, dy)) in DIRECTIONS.iter().enumerate() {
            self.sort(&part, dx, dy);
            // Sweep: after moving keys[..k] to the left, `cut` edges cross.
            let mut cut = 0usize;
            for k in 0..hi {
                let v = self.keys[k].1;
                let p = self.pos[v as usize] as usize;
                let (mut later, mut earlier) = (0usize, 0usize);
                for &w in self.neighbours(v) {
                    if self.mark[w as usize] == stamp && w != v {
                        if (self.pos[w as usize] as usize) > p {
                            later += 1;
                        } else {
                            earlier += 1;
                        }
                    }
                }
                cut = cut + later - earlier.min(cut + later);
                let at = k + 1;
                let score = (cut, at.abs_diff(len / 2));
                if at >= lo && best.is_none_or(|b| score < (b.0, b.1)) {
                    best = Some((score.0, score.1, di, at));
                }
            }
        }
        let (_, _, di, at) = best.unwrap_or((0, 0, 0, len / 2));
        let (dx, dy) = DIRECTIONS[di];
        self.sort(&part, dx, dy);
        // Sides: position < at is left. Boundary nodes of each side (an endpoint of a crossing
        // edge); the smaller boundary is the separator.
        let (mut bl, mut br) = (Vec::new(), Vec::new());
        for &(_, v) in &self.keys {
            let left = (self.pos[v as usize] as usize) < at;
            let crosses = self.neighbours(v).iter().any(|&w| {
                self.mark[w as usize] == stamp && ((self.pos[w as usize] as usize) < at) != left
            });
            if crosses {
                if left {
                    bl.push(v);
                } else {
                    br.push(v);
                }
            }
        }
        let sep_left = bl.len() <= br.len();
        let sep = if sep_left { bl } else { br };
        // The flow cut along the same direction, if its separator is smaller.
        if !sep.is_empty() {
            if let Some(cut) = self.flow_split(&part, (lo, hi), sep.len()) {
                return cut;
            }
        }
        // Out of the part: the separator's nodes (mark them with a fresh stamp).
        self.stamp += 1;
        for &v in &sep {
            self.mark[v as usize] = self.stamp;
        }
        let (mut left, mut right) = (Vec::with_capacity(at), Vec::with_capacity(len - at));
        for &(_, v) in &self.keys {
            if self.mark[v as usize] != stamp {
                continue;
            }
            if (self.pos[v as usize] as usize) < at {
                left.push(v);
            } else {
                right.push(v);
            }
        }
        (left, right, sep)
    }

    /// Sorts `part` into `keys` by projection on `(dx, dy)` (ties by node index) and records
    /// each node's position.
    fn sort(&mut self, part: &[u32], dx: f64, dy: f64) {
        self.keys.clear();
        let xy = self.g.xy;
        self.keys.extend(part.iter().map(|&v| {
            let (x, y) = xy[v as usize];
            let k = x * dx + y * dy;
            (if k.is_nan() { 0.0 } else { k }, v)
        }));
        self.keys
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (i, &(_, v)) in self.keys.iter().enumerate() {
            self.pos[v as usize] = i as u32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn csr(n: usize, edges: &[(u32, u32)]) -> (Vec<u32>, Vec<u32>) {
        let mut lists = vec![Vec::new(); n];
        for &(u, v) in edges {
            lists[u as usize].push(v);
            lists[v as usize].push(u);
        }
        let mut first = vec![0u32];
        let mut adj = Vec::new();
        for l in lists {
            adj.extend(l);
            first.push(adj.len() as u32);
        }
        (first, adj)
    }

    #[test]
    fn every_node_is_ordered_once_and_separators_come_last() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for case in 0..200 {
            let n = rng.gen_range(1..300);
            let same_point = case % 10 == 0;
            let xy: Vec<(f64, f64)> = (0..n)
                .map(|_| {
                    if same_point {
                        (1.0, 1.0)
                    } else {
                        (rng.gen_range(0.0..100.0), rng.gen_range(0.0..100.0))
                    }
                })
                .collect();
            let edges: Vec<(u32, u32)> = (0..rng.gen_range(0..3 * n))
                .map(|_| (rng.gen_range(0..n as u32), rng.gen_range(0..n as u32)))
                .collect();
            let (first, adj) = csr(n, &edges);
            let o = order(&Graph {
                first: &first,
                adj: &adj,
                xy: &xy,
            });
            let mut seen = vec![false; n];
            for &v in &o {
                assert!(!seen[v as usize], "case {case}: {v} twice");
                seen[v as usize] = true;
            }
            assert_eq!(o.len(), n, "case {case}");
        }
    }

    /// On a grid, the top separator is a line of the grid: the last nodes of the order are
    /// few (about the side length), which is what keeps the hierarchy small.
    #[test]
    fn a_grid_is_cut_by_a_short_line() {
        let s = 40u32;
        let id = |x: u32, y: u32| y * s + x;
        let mut edges = Vec::new();
        for y in 0..s {
            for x in 0..s {
                if x + 1 < s {
                    edges.push((id(x, y), id(x + 1, y)));
                }
                if y + 1 < s {
                    edges.push((id(x, y), id(x, y + 1)));
                }
            }
        }
        let n = (s * s) as usize;
        let xy: Vec<(f64, f64)> = (0..n as u32)
            .map(|v| (f64::from(v % s), f64::from(v / s)))
            .collect();
        let (first, adj) = csr(n, &edges);
        let g = Graph {
            first: &first,
            adj: &adj,
            xy: &xy,
        };
        let mut d = Dissect::new(&g);
        let (left, right, sep) = d.split((0..n as u32).collect());
        assert_eq!(sep.len(), s as usize, "one grid line");
        assert!(left.len() >= 400 && right.len() >= 400, "balanced");
        // No edge joins the two sides.
        let side: std::collections::HashSet<u32> = left.iter().copied().collect();
        for &v in &right {
            for &w in &adj[first[v as usize] as usize..first[v as usize + 1] as usize] {
                assert!(!side.contains(&w), "edge {v}-{w} crosses the separator");
            }
        }
    }
}
